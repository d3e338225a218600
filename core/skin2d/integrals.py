"""Per-curve integrals of the skinning energy (the paper's Ŵ_j, complexified).

For curve ``c`` with quadrature nodes ``q`` (measure weight ``μ_q``, weights ``w_qj``, rest point
``z_q`` as a complex number, Bernstein basis ``b_q``)::

    gram_c = Σ_q μ_q b_q b_qᵀ                (4,4)   (``length`` measure: ℓ_c · GRAM, exact)
    R_c    = Σ_q μ_q b_q [w_qj z_q | w_qj z̄_q | w_qj]_j     (4, 3k) complex

They depend on one curve and the weight field only, so when curves are split (adaptive
refinement) the integrals of every other curve are reused: :func:`take` and :func:`concat`
rearrange them without recomputation.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from splineskin.core import limits
from splineskin.core.geometry import bezier
from splineskin.core.skin2d import quadrature
from splineskin.core.errors import SolverError


@dataclass(frozen=True)
class CurveIntegrals:
    """Integrals of ``S`` curves. quad: nodes; mu (q,); W (q,k); gram (S,4,4); R (S,4,3k) complex."""

    quad: quadrature.Quadrature
    mu: np.ndarray
    W: np.ndarray
    gram: np.ndarray
    R: np.ndarray

    @property
    def n_curves(self) -> int:
        return len(self.gram)


def drawing_scale(rest: np.ndarray) -> float:
    """Diagonal of the control points' bounding box (≥ 1e-12)."""
    return float(np.hypot(*np.ptp(rest.reshape(-1, 2), axis=0))) or 1.0


def _floored_lengths(rest: np.ndarray, diag: float) -> np.ndarray:
    """(S,) arc lengths, at least 1e-6 of ``diag`` (a zero-length curve still weighs some)."""
    return np.maximum(bezier.arc_lengths(rest), 1e-6 * diag)


def length_gram(rest: np.ndarray, diag: float | None = None, lengths=None) -> np.ndarray:
    """gram (S,4,4) of the ``length`` measure, ℓ_c · GRAM: no weights in it (the operator's
    factorisation for this measure can be made before them). ``diag``: as
    :func:`curve_integrals`'s."""
    if lengths is None:
        lengths = _floored_lengths(rest, drawing_scale(rest) if diag is None else diag)
    return lengths[:, None, None] * bezier.GRAM[None]


def curve_integrals(rest: np.ndarray, field, *, measure: str = "length", diag: float | None = None,
                    quad_density: float = 6.0, quad_order: int = 4,
                    timings: dict | None = None) -> CurveIntegrals:
    """Integrals of curves ``rest`` (S,4,2) against weight ``field``.

    ``diag`` is the whole drawing's size (curves shorter than 1e-6 of it are floored so that a
    zero-length curve still weighs something); by default the size of ``rest`` itself.
    Cost: O(q k), q ≈ S · 4 · panels.
    """
    t0 = time.perf_counter()
    timings = {} if timings is None else timings
    S = len(rest)
    diag = drawing_scale(rest) if diag is None else diag
    lengths = _floored_lengths(rest, diag)
    edge = getattr(field, "mesh_edge_length", None) or diag / 64.0
    panels = limits.cap_panels(quadrature.panel_counts(lengths, edge, density=quad_density),
                               quad_order)
    first, copy = _distinct_curves(rest)
    if len(first) < S:
        # curves stacked on others (an element duplicated in place) have their integrals:
        # those of each distinct curve are made once, then repeated (the nodes were counted
        # and capped over all curves above, so the arrays come out as without this step)
        once = _integrals(rest[first], lengths[first], panels[first], field, measure, quad_order,
                          timings, t0)
        return take(once, copy)
    return _integrals(rest, lengths, panels, field, measure, quad_order, timings, t0)


def _distinct_curves(rest: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(first, copy)``: one index (u,) of each distinct curve of ``rest`` (S,4,2) (equal
    bytes), and for every curve (S,) the position in ``first`` of its equal."""
    rows = np.ascontiguousarray(rest, dtype=np.float64).reshape(len(rest), -1)
    keys = rows.view(np.dtype((np.void, rows.shape[1] * 8))).ravel()
    _, first, copy = np.unique(keys, return_index=True, return_inverse=True)
    return first, copy.ravel()


def _integrals(rest: np.ndarray, lengths: np.ndarray, panels: np.ndarray, field, measure: str,
               quad_order: int, timings: dict, t0: float) -> CurveIntegrals:
    """:func:`curve_integrals` of curves ``rest`` with their floored ``lengths`` and ``panels``."""
    k = len(field.handles)
    quad = quadrature.build(rest, panels, order=quad_order)
    timings["quadrature"] = time.perf_counter() - t0
    t1 = time.perf_counter()
    W = np.ascontiguousarray(field.evaluate(quad.points), dtype=np.float64)
    if W.shape != (quad.size, k):
        raise SolverError(f"weight field returned {W.shape}, expected {(quad.size, k)}")
    timings["evaluate_weights"] = time.perf_counter() - t1
    t1 = time.perf_counter()
    if measure == "length":
        mu = lengths[quad.curve] * quad.w
        gram = length_gram(rest, lengths=lengths)
    else:
        mu = quad.w * np.maximum(quad.speed, 1e-6 * lengths[quad.curve])
        gram = quad.per_curve_sum(mu[:, None, None] * quad.basis[:, :, None] * quad.basis[:, None, :])
    R = _moments(quad, mu[:, None] * W)
    timings["integrals"] = time.perf_counter() - t1
    return CurveIntegrals(quad=quad, mu=mu, W=W, gram=gram, R=R)


def _moments(quad: quadrature.Quadrature, muW: np.ndarray) -> np.ndarray:
    """R (S,4,3k) complex of the module docstring from ``muW`` (q,k) = μ_q w_qj.

    Real moments first: for each curve c, basis function i and factor f ∈ {x, y, 1} of the
    node, Σ_q b_qi f_q μ_q w_qj — a (12 × n) by (n × k) product per curve of n nodes, batched
    over the curves with the same n (a few panel counts) — then z = x + iy and z̄ = x − iy.
    """
    S, (q, k) = len(quad.starts), muW.shape
    f = np.column_stack([quad.points, np.ones(q)])                    # (q,3)
    G = (quad.basis[:, :, None] * f[:, None, :]).reshape(q, 12)        # (q,12), column 3i+f
    n = np.diff(np.append(quad.starts, q))                             # nodes per curve (S,)
    M = np.empty((S, 12, k))
    for m in np.unique(n):
        curves = np.flatnonzero(n == m)
        nodes = quad.starts[curves][:, None] + np.arange(m)            # (s,m)
        M[curves] = np.matmul(G[nodes].transpose(0, 2, 1), muW[nodes])
    M = M.reshape(S, 4, 3, k)
    R = np.empty((S, 4, 3 * k), dtype=np.complex128)
    parts = R.view(np.float64).reshape(S, 4, 3, k, 2)    # [z | z̄ | 1] × (real, imaginary)
    parts[:, :, 0, :, 0] = parts[:, :, 1, :, 0] = M[:, :, 0]
    parts[:, :, 0, :, 1] = M[:, :, 1]
    np.negative(M[:, :, 1], out=parts[:, :, 1, :, 1])
    parts[:, :, 2, :, 0] = M[:, :, 2]
    parts[:, :, 2, :, 1] = 0.0
    return R


def concat(parts: list[CurveIntegrals]) -> CurveIntegrals:
    """Integrals of the curves of all ``parts``, in order."""
    quads = [p.quad for p in parts]
    sizes = np.cumsum([0] + [q.size for q in quads])
    counts = np.cumsum([0] + [p.n_curves for p in parts])
    quad = quadrature.Quadrature(
        curve=np.concatenate([q.curve + c for q, c in zip(quads, counts)]),
        t=np.concatenate([q.t for q in quads]),
        w=np.concatenate([q.w for q in quads]),
        starts=np.concatenate([q.starts + s for q, s in zip(quads, sizes)]),
        basis=np.concatenate([q.basis for q in quads]),
        points=np.concatenate([q.points for q in quads]),
        speed=np.concatenate([q.speed for q in quads]))
    return CurveIntegrals(quad=quad, mu=np.concatenate([p.mu for p in parts]),
                          W=np.concatenate([p.W for p in parts]),
                          gram=np.concatenate([p.gram for p in parts]),
                          R=np.concatenate([p.R for p in parts]))


def take(ci: CurveIntegrals, idx: np.ndarray) -> CurveIntegrals:
    """Integrals of curves ``idx`` (S',) of ``ci``, in that order."""
    idx = np.asarray(idx, dtype=np.int64)
    q = ci.quad
    counts = np.diff(np.append(q.starts, q.size))[idx]
    new_starts = np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(np.int64)
    nodes = np.repeat(q.starts[idx] - new_starts, counts) + np.arange(int(counts.sum()))
    quad = quadrature.Quadrature(curve=np.repeat(np.arange(len(idx), dtype=np.int64), counts),
                                 t=q.t[nodes], w=q.w[nodes], starts=new_starts,
                                 basis=q.basis[nodes], points=q.points[nodes], speed=q.speed[nodes])
    return CurveIntegrals(quad=quad, mu=ci.mu[nodes], W=ci.W[nodes], gram=ci.gram[idx], R=ci.R[idx])
