"""Cubic Bézier math on numpy arrays.

Control points of many curves are stored as ``(S,4,2)`` float64 arrays (``S`` curves, four
control points, x/y). Nothing here loops over curves in Python.

Example
-------
>>> import numpy as np
>>> P = np.array([[[0, 0], [1, 2], [3, 2], [4, 0]]], float)
>>> evaluate(P, np.array([0.0, 1.0]))[0].tolist()
[[0.0, 0.0], [4.0, 0.0]]
"""
from __future__ import annotations

import numpy as np

#: ∫₀¹ b(t) b(t)ᵀ dt for the cubic Bernstein basis b (exact).
GRAM = np.array(
    [[20, 10, 4, 1],
     [10, 12, 9, 4],
     [4, 9, 12, 10],
     [1, 4, 10, 20]], dtype=np.float64) / 140.0

#: Inverse of :data:`GRAM` (the paper's closed form).
GRAM_INV = np.array(
    [[16, -24, 16, -4],
     [-24, 208 / 3, -172 / 3, 16],
     [16, -172 / 3, 208 / 3, -24],
     [-4, 16, -24, 16]], dtype=np.float64)


def bernstein(t: np.ndarray) -> np.ndarray:
    """Cubic Bernstein basis at parameters ``t`` (q,) → (q,4)."""
    t = np.asarray(t, dtype=np.float64)
    u = 1.0 - t
    return np.stack([u * u * u, 3 * u * u * t, 3 * u * t * t, t * t * t], axis=-1)


def bernstein_derivative(t: np.ndarray) -> np.ndarray:
    """d/dt of the cubic Bernstein basis at ``t`` (q,) → (q,4)."""
    t = np.asarray(t, dtype=np.float64)
    u = 1.0 - t
    return np.stack([-3 * u * u, 3 * u * u - 6 * u * t, 6 * u * t - 3 * t * t, 3 * t * t], axis=-1)


def evaluate(P: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Points of curves ``P`` (S,4,2) at parameters ``t`` (q,) → (S,q,2)."""
    return np.einsum("qi,sid->sqd", bernstein(t), np.asarray(P, dtype=np.float64))


def derivative(P: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Tangents dP/dt of curves ``P`` (S,4,2) at ``t`` (q,) → (S,q,2)."""
    return np.einsum("qi,sid->sqd", bernstein_derivative(t), np.asarray(P, dtype=np.float64))


def gauss_legendre(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss–Legendre nodes and weights on [0,1]: (n,), (n,); exact for degree 2n−1."""
    x, w = np.polynomial.legendre.leggauss(int(n))
    return 0.5 * (x + 1.0), 0.5 * w


def arc_lengths(P: np.ndarray, n: int = 16) -> np.ndarray:
    """Arc length of each curve ``P`` (S,4,2) → (S,), by ``n``-point Gauss–Legendre."""
    t, w = gauss_legendre(n)
    speed = np.linalg.norm(derivative(P, t), axis=-1)
    return speed @ w


def split(P: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
    """de Casteljau split of one cubic ``P`` (4,2) at ``t`` → (left (4,2), right (4,2)).

    Exact: the two halves trace the same points as ``P`` (the rest shape never changes).
    """
    P = np.asarray(P, dtype=np.float64)
    a = (1 - t) * P[:-1] + t * P[1:]
    b = (1 - t) * a[:-1] + t * a[1:]
    c = (1 - t) * b[0] + t * b[1]
    left = np.array([P[0], a[0], b[0], c])
    right = np.array([c, b[1], a[2], P[3]])
    return left, right


def line_to_cubic(a, b) -> np.ndarray:
    """Lines A→B (...,2) as the cubics (A, A+(B−A)/3, A+2(B−A)/3, B) → (...,4,2).

    Never zero-length handles; one line (2,) each gives (4,2), s lines (s,2) give (s,4,2).
    """
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    d = b - a
    # filled in place (np.stack would build the four rows, then copy them: twice the memory
    # traffic on a path of millions of lines); the same arithmetic as (A, A+d/3, A+2d/3, B)
    out = np.empty(np.broadcast_shapes(a.shape, b.shape)[:-1] + (4, 2))
    out[..., 0, :] = a
    np.divide(d, 3.0, out=out[..., 1, :])
    out[..., 1, :] += a
    np.multiply(d, 2.0, out=out[..., 2, :])
    out[..., 2, :] /= 3.0
    out[..., 2, :] += a
    out[..., 3, :] = b
    return out


def quad_to_cubic(p0, p1, p2) -> np.ndarray:
    """Exact degree elevation of quadratics (p0, p1, p2), each (...,2) → cubics (...,4,2)."""
    p0, p1, p2 = (np.asarray(p, dtype=np.float64) for p in (p0, p1, p2))
    return np.stack([p0, p0 + 2.0 / 3.0 * (p1 - p0), p2 + 2.0 / 3.0 * (p1 - p2), p2], axis=-2)


def bbox(P: np.ndarray) -> np.ndarray:
    """Bounding box of the control points of ``P`` (...,2) → [xmin, ymin, xmax, ymax]."""
    pts = np.asarray(P, dtype=np.float64).reshape(-1, 2)
    if len(pts) == 0:
        return np.zeros(4)
    return np.concatenate([pts.min(axis=0), pts.max(axis=0)])


def tight_bbox(P: np.ndarray) -> np.ndarray:
    """Exact bounding box [x0, y0, x1, y1] of the curves ``P`` (s,4,2) (curve extrema, not
    control points: what a renderer means by an element's ``objectBoundingBox``)."""
    P = np.asarray(P, dtype=np.float64)
    a = -P[:, 0] + 3 * P[:, 1] - 3 * P[:, 2] + P[:, 3]     # derivative/3 = a t² + b t + c
    b = 2 * (P[:, 0] - 2 * P[:, 1] + P[:, 2])
    c = P[:, 1] - P[:, 0]
    ts = [np.zeros_like(a), np.ones_like(a)]
    with np.errstate(divide="ignore", invalid="ignore"):
        disc = np.sqrt(np.maximum(b * b - 4 * a * c, 0.0))
        quad = np.abs(a) > 1e-12 * (np.abs(b) + np.abs(c) + 1e-300)
        for sign in (1.0, -1.0):
            t = np.where(quad, (-b + sign * disc) / (2 * a), -c / b)
            ts.append(np.where(np.isfinite(t) & (t > 0) & (t < 1), t, 0.0))
    T = np.stack(ts, axis=-1)                                  # (s,2,4): per axis, 4 params
    B = bernstein(T.reshape(-1)).reshape(*T.shape, 4)   # (s,2,4,4)
    vals = np.einsum("sdtk,skd->sdt", B, P)                    # (s,2,4)
    return np.array([vals[:, 0].min(), vals[:, 1].min(), vals[:, 0].max(), vals[:, 1].max()])
