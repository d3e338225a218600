"""Geometric comparison of splines (for tests, benchmarks and the paper's cases).

Control points are compared as *curves*: the reference implementation parameterises lines
differently (``(A,A,B,B)``), so only the traced geometry is meaningful.
"""
from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from splineskin.core.geometry import bezier
from splineskin.core.geometry.affine import fit


def sample(P: np.ndarray, samples: int = 200) -> np.ndarray:
    """Points along curves ``P`` (s,4,2), ``samples`` per curve → (s·samples, 2)."""
    return bezier.evaluate(np.asarray(P, dtype=np.float64), np.linspace(0, 1, samples)).reshape(-1, 2)


def hausdorff(A: np.ndarray, B: np.ndarray, samples: int = 200) -> float:
    """Symmetric Hausdorff distance between the curves of ``A`` (s,4,2) and ``B`` (t,4,2).

    Densely sampled (``samples`` per curve); exact up to the sample spacing.
    """
    a, b = sample(A, samples), sample(B, samples)
    return float(max(cKDTree(b).query(a)[0].max(), cKDTree(a).query(b)[0].max()))


def parametric_l2(X: np.ndarray, target: np.ndarray) -> float:
    """RMS distance between curves ``X`` (S,4,2) sampled like ``target`` (S,n,2) and the target."""
    n = target.shape[1]
    pts = bezier.evaluate(X, np.linspace(0, 1, n))
    return float(np.sqrt(np.mean(np.sum((pts - target) ** 2, axis=-1))))


def region_distortion(rest: np.ndarray, deformed: np.ndarray, box, samples: int = 64
                      ) -> tuple[float, float]:
    """(distortion, rotation in degrees) of the part of a drawing inside a rest box.

    The outline samples of the rest curves ``rest`` (S,4,2) that lie inside ``box``
    ``(xmin, ymin, xmax, ymax)`` and their places on ``deformed`` (S,4,2), the same curves
    deformed: ``A`` the least-squares affine map between them (its linear part), ``R`` the
    rotation nearest ``A`` (polar decomposition); distortion ``‖A − R‖_F / ‖R‖_F`` (0 for a
    rigid motion), rotation the angle of ``R`` (counter-clockwise in the y-down SVG frame is
    negative). Raises ValueError when fewer than three samples lie in the box.

    >>> P = np.array([[[0.0, 0], [1, 0], [2, 1], [3, 3]]])
    >>> d, a = region_distortion(P, P @ np.array([[0.0, 1], [-1, 0]]), (-1, -1, 4, 4))
    >>> round(d, 12), round(a, 6)
    (0.0, 90.0)
    """
    a, b = sample(rest, samples), sample(deformed, samples)
    x0, y0, x1, y1 = box
    inside = (a[:, 0] >= x0) & (a[:, 0] <= x1) & (a[:, 1] >= y0) & (a[:, 1] <= y1)
    if inside.sum() < 3:
        raise ValueError(f"fewer than three outline samples inside the box {tuple(box)}")
    A = fit(a[inside], b[inside])[:, :2]
    u, _s, vt = np.linalg.svd(A)
    R = u @ vt
    if np.linalg.det(R) < 0:            # a reflection: the nearest proper rotation
        u[:, -1] *= -1
        R = u @ vt
    return (float(np.linalg.norm(A - R) / np.linalg.norm(R)),
            float(np.degrees(np.arctan2(R[1, 0], R[0, 0]))))
