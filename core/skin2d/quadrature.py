"""Composite Gauss–Legendre quadrature on many curves, and the per-curve integrals it feeds.

Each curve is cut into ``panels`` equal parameter intervals with ``order`` Gauss–Legendre nodes
each. The weight field is piecewise linear on the region mesh (BBW, harmonic), so a curve gets
about ``density`` panels per mesh edge it crosses: within a panel the integrand is then close to
a polynomial of degree 7, which a 4-node rule integrates exactly. All arrays are flat over the
``q`` quadrature points of all curves, sorted by curve.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from splineskin.core.geometry import bezier


@dataclass(frozen=True)
class Quadrature:
    """Flat quadrature of ``S`` curves.

    Attributes
    ----------
    curve : (q,) int64      curve of each node (sorted, every curve has ≥ ``order`` nodes)
    t : (q,) float64        parameter of each node
    w : (q,) float64        weight of each node; they sum to 1 on every curve
    starts : (S,) int64     first node of each curve (for ``np.add.reduceat``)
    basis : (q,4) float64   Bernstein basis at each node
    points : (q,2) float64  rest positions of the nodes
    speed : (q,) float64    |dp/dt| at each node (rest)
    """

    curve: np.ndarray
    t: np.ndarray
    w: np.ndarray
    starts: np.ndarray
    basis: np.ndarray
    points: np.ndarray
    speed: np.ndarray

    @property
    def size(self) -> int:
        return len(self.t)

    def per_curve_sum(self, values: np.ndarray) -> np.ndarray:
        """Sum ``values`` (q,...) over each curve's nodes → (S,...)."""
        return np.add.reduceat(values, self.starts, axis=0)


def panel_counts(lengths: np.ndarray, edge_length: float, *, density: float = 6.0,
                 max_panels: int = 256) -> np.ndarray:
    """Panels per curve: ``density`` per ``edge_length`` of arc length, at least 1."""
    h = max(float(edge_length), 1e-12)
    n = np.ceil(density * np.asarray(lengths) / h).astype(np.int64)
    return np.clip(n, 1, max_panels)


def build(rest: np.ndarray, panels: np.ndarray, order: int = 4) -> Quadrature:
    """Quadrature nodes for curves ``rest`` (S,4,2) with ``panels`` (S,) panels each."""
    rest = np.asarray(rest, dtype=np.float64)
    panels = np.asarray(panels, dtype=np.int64)
    S = len(rest)
    gt, gw = bezier.gauss_legendre(order)
    n_nodes = panels * order
    curve = np.repeat(np.arange(S, dtype=np.int64), n_nodes)
    starts = np.concatenate([[0], np.cumsum(n_nodes)[:-1]]).astype(np.int64)
    local = np.arange(len(curve)) - np.repeat(starts, n_nodes)  # node index within its curve
    panel = local // order
    node = local % order
    width = 1.0 / panels[curve]
    t = (panel + gt[node]) * width
    w = gw[node] * width
    basis = bezier.bernstein(t)
    dbasis = bezier.bernstein_derivative(t)
    points = np.einsum("qi,qid->qd", basis, rest[curve])
    speed = np.linalg.norm(np.einsum("qi,qid->qd", dbasis, rest[curve]), axis=1)
    return Quadrature(curve=curve, t=t, w=w, starts=starts, basis=basis, points=points,
                      speed=speed)
