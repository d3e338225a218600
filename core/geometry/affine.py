"""2D affine maps as (2,3) arrays: construction, composition, inversion, application.

A map ``T`` (2,3) float64 is the SVG matrix ``[a c e; b d f]``, acting as
``x' = a x + c y + e``, ``y' = b x + d y + f`` — the layout of SVG's ``transform``, of the
rig's handle transforms and of the solver's ``(k,2,3)`` stacks. ``compose(A, B)`` applies ``B``
first. The solver works with the same maps as complex coefficients, ``A z + e = α z + β z̄ + e``
(:func:`complex_coefficients`).

Example
-------
>>> apply(compose(translate(10, 0), scale(2)), [[1.0, 1.0]]).tolist()
[[12.0, 2.0]]
>>> to_abcdef(from_abcdef([1, 2, 3, 4, 5, 6]))
[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
"""
from __future__ import annotations

import math

import numpy as np

IDENTITY = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])


def matrix(a: float, b: float, c: float, d: float, e: float, f: float) -> np.ndarray:
    """The (2,3) transform of SVG ``matrix(a b c d e f)``."""
    return np.array([[a, c, e], [b, d, f]], dtype=np.float64)


def translate(tx: float, ty: float = 0.0) -> np.ndarray:
    """(2,3) translation by (tx, ty)."""
    return matrix(1.0, 0.0, 0.0, 1.0, tx, ty)


def scale(sx: float, sy: float | None = None) -> np.ndarray:
    """(2,3) scaling; ``sy`` defaults to ``sx`` as in SVG."""
    return matrix(sx, 0.0, 0.0, sx if sy is None else sy, 0.0, 0.0)


def rotate(degrees: float, cx: float = 0.0, cy: float = 0.0) -> np.ndarray:
    """(2,3) rotation by ``degrees`` (clockwise on screen, SVG's y-down sense) about (cx, cy)."""
    r = math.radians(degrees)
    c, s = math.cos(r), math.sin(r)
    R = matrix(c, s, -s, c, 0.0, 0.0)
    if cx == 0.0 and cy == 0.0:
        return R
    return compose(translate(cx, cy), compose(R, translate(-cx, -cy)))


def skew_x(degrees: float) -> np.ndarray:
    """(2,3) SVG ``skewX(degrees)``."""
    return matrix(1.0, 0.0, math.tan(math.radians(degrees)), 1.0, 0.0, 0.0)


def skew_y(degrees: float) -> np.ndarray:
    """(2,3) SVG ``skewY(degrees)``."""
    return matrix(1.0, math.tan(math.radians(degrees)), 0.0, 1.0, 0.0, 0.0)


def compose(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """``A ∘ B`` (2,3): apply ``B`` first, then ``A``."""
    A = np.asarray(A, dtype=np.float64)
    B = np.asarray(B, dtype=np.float64)
    if A.shape != (2, 3) or B.shape != (2, 3):
        raise ValueError(f"transforms must be (2,3), got {A.shape} and {B.shape}")
    out = np.empty((2, 3))
    out[:, :2] = A[:, :2] @ B[:, :2]
    out[:, 2] = A[:, :2] @ B[:, 2] + A[:, 2]
    return out


def determinant(T: np.ndarray) -> float:
    """Determinant of the linear part of ``T`` (2,3)."""
    T = np.asarray(T, dtype=np.float64)
    with np.errstate(over="ignore"):
        return float(T[0, 0] * T[1, 1] - T[0, 1] * T[1, 0])


def is_singular(T: np.ndarray) -> bool:
    """True when ``T`` (2,3) cannot be inverted reliably (|det| tiny relative to its entries)."""
    T = np.asarray(T, dtype=np.float64)
    size = float(np.abs(T[:, :2]).max())
    if size == 0.0 or not math.isfinite(size):
        return size == 0.0
    return abs(determinant(T[:, :2] / size)) <= 1e-12  # scale-free: no overflow


def invert(T: np.ndarray) -> np.ndarray:
    """Inverse of ``T`` (2,3) → (2,3); ``ValueError`` when it is singular."""
    T = np.asarray(T, dtype=np.float64)
    if T.shape != (2, 3):
        raise ValueError(f"transform must be (2,3), got {T.shape}")
    if is_singular(T):
        raise ValueError(f"transform {T.tolist()} is singular (det={determinant(T):g})")
    L = np.linalg.inv(T[:, :2])
    return np.concatenate([L, -(L @ T[:, 2])[:, None]], axis=1)


def apply(T: np.ndarray, pts) -> np.ndarray:
    """Apply ``T`` (2,3) to points (...,2) → (...,2)."""
    T = np.asarray(T, dtype=np.float64)
    pts = np.asarray(pts, dtype=np.float64)
    return pts @ T[:, :2].T + T[:, 2]


def apply_each(T: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """(k,2): each map of ``T`` (k,2,3) applied to its own point of ``pts`` (k,2)."""
    T = np.asarray(T, dtype=np.float64)
    return np.einsum("kij,kj->ki", T[:, :, :2], np.asarray(pts, dtype=np.float64)) + T[:, :, 2]


def decompose(T: np.ndarray):
    """The parts (θ radians, sx, sy, κ) — arrays of shape (…) — of maps ``T`` (…,2,3) whose
    linear part is ``R(θ) · skewX(atan κ) · scale(sx, sy)`` (``sy < 0``: a mirror).

    >>> th, sx, sy, ka = decompose(compose(rotate(30), compose(skew_x(10), scale(2, 3))))
    >>> [round(float(v), 9) for v in (np.degrees(th), sx, sy, np.degrees(np.arctan(ka)))]
    [30.0, 2.0, 3.0, 10.0]
    """
    T = np.asarray(T, dtype=np.float64)
    a, b, c, d = T[..., 0, 0], T[..., 1, 0], T[..., 0, 1], T[..., 1, 1]
    sx = np.hypot(a, b)
    sy = (a * d - b * c) / sx
    return np.arctan2(b, a), sx, sy, (a * c + b * d) / (sx * sy)


def linear_from_parts(theta, sx, sy, kappa) -> np.ndarray:
    """(…,2,2) ``R(θ) · skewX(atan κ) · scale(sx, sy)`` for arrays of one shape (…) (the
    inverse of :func:`decompose`)."""
    cos, sin = np.cos(theta), np.sin(theta)
    out = np.empty(np.shape(theta) + (2, 2))
    out[..., 0, 0] = cos * sx
    out[..., 1, 0] = sin * sx
    out[..., 0, 1] = (cos * kappa - sin) * sy
    out[..., 1, 1] = (sin * kappa + cos) * sy
    return out


def max_scale(T: np.ndarray) -> float:
    """Largest singular value of the linear part of ``T`` (how much it can stretch a length)."""
    return float(max_scales(np.asarray(T, dtype=np.float64)[None, :, :2])[0])


def min_scale(T: np.ndarray) -> float:
    """Smallest singular value of the linear part of ``T`` (how much it can shrink a length),
    computed scale-free so that subnormal entries (``scale(1e-310)``) give their true size
    instead of 0 or an overflowing inverse; 0 for a zero or non-finite matrix."""
    L = np.asarray(T, dtype=np.float64)[:, :2]
    size = float(np.abs(L).max())
    if size == 0.0 or not math.isfinite(size):
        return 0.0
    Ln = L / size
    big = float(max_scales(Ln[None])[0])
    return size * abs(float(Ln[0, 0] * Ln[1, 1] - Ln[0, 1] * Ln[1, 0])) / big


def max_scales(L: np.ndarray) -> np.ndarray:
    """(e,) the largest singular value of each 2×2 matrix of ``L`` (e,2,2) in closed form,
    √((s + √(s² − 4 det²)) / 2) with s the sum of the squared entries (at most the Frobenius
    norm; an SVD per matrix costs 0.1 ms)."""
    a, c, b, d = L[:, 0, 0], L[:, 0, 1], L[:, 1, 0], L[:, 1, 1]
    s = a * a + b * b + c * c + d * d
    det = a * d - b * c
    return np.sqrt(np.maximum(0.5 * (s + np.sqrt(np.maximum(s * s - 4.0 * det * det, 0.0))), 0.0))


def mean_scale(T: np.ndarray) -> float:
    """Mean linear scale √|det| of ``T`` (2,3) (how much it grows a length on average);
    1 for a singular map, so that a stroke width never collapses to zero."""
    return math.sqrt(abs(determinant(T))) or 1.0


def from_abcdef(m) -> np.ndarray:
    """SVG/rig order ``(a, b, c, d, e, f)`` → (2,3) ``[[a, c, e], [b, d, f]]``."""
    a, b, c, d, e, f = (float(v) for v in m)
    return matrix(a, b, c, d, e, f)


def to_abcdef(T) -> list[float]:
    """(2,3) ``[[a, c, e], [b, d, f]]`` → ``[a, b, c, d, e, f]`` (the inverse of :func:`from_abcdef`)."""
    T = np.asarray(T, dtype=np.float64)
    return [float(T[0, 0]), float(T[1, 0]), float(T[0, 1]), float(T[1, 1]), float(T[0, 2]),
            float(T[1, 2])]


def complex_coefficients(T: np.ndarray) -> np.ndarray:
    """Complex coefficients (3k,) = (α_1..α_k, β_1..β_k, e_1..e_k) of maps ``T`` (k,2,3).

    ``T_j z = α_j z + β_j z̄ + e_j`` for a point ``z = x + iy``; the solver's targets are linear
    in these (see :mod:`splineskin.core.skin2d.operator`).
    """
    a, c, e = T[:, 0, 0], T[:, 0, 1], T[:, 0, 2]
    b, d, f = T[:, 1, 0], T[:, 1, 1], T[:, 1, 2]
    return np.concatenate([0.5 * ((a + d) + 1j * (b - c)), 0.5 * ((a - d) + 1j * (b + c)),
                           e + 1j * f])


def fit(P: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """Least-squares affine map (2,3) taking points ``P`` (n,2) to ``Q`` (n,2).

    ``argmin_A Σ |A p_i − q_i|²``. Degenerate samples (all on a line or a point) get the
    minimum-norm solution of the linear part about their centroid, so a straight segment still
    gets its translation, rotation and length change along itself.

    >>> P = np.array([[0.0, 0], [1, 0], [0, 1]])
    >>> bool(np.allclose(fit(P, apply(rotate(90), P)), rotate(90)))
    True
    """
    P, Q = _point_pairs(P, Q)
    cp, cq = P.mean(axis=0), Q.mean(axis=0)
    X, Y = P - cp, Q - cq
    # lstsq's minimum-norm solution leaves the directions the samples do not span unchanged
    # only if we solve for the deviation from the identity
    D, *_ = np.linalg.lstsq(X, Y - X, rcond=1e-10)
    Lin = np.eye(2) + D.T
    return np.concatenate([Lin, (cq - Lin @ cp)[:, None]], axis=1)


def fit_similarity(P: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """Least-squares similarity (rotation, uniform scale, translation) taking ``P`` (n,2) to
    ``Q`` (n,2) → (2,3); a reflection is never chosen.

    >>> P = np.array([[0.0, 0], [2, 0]])
    >>> bool(np.allclose(fit_similarity(P, 3 * P + 1), [[3, 0, 1], [0, 3, 1]]))
    True
    """
    P, Q = _point_pairs(P, Q)
    p = P[:, 0] + 1j * P[:, 1]
    q = Q[:, 0] + 1j * Q[:, 1]
    cp, cq = p.mean(), q.mean()
    x, y = p - cp, q - cq
    norm = float(np.vdot(x, x).real)
    a = complex(np.vdot(x, y) / norm) if norm > 0 else 1.0   # q ≈ a p + b in complex numbers
    b = cq - a * cp
    return np.array([[a.real, -a.imag, b.real], [a.imag, a.real, b.imag]])


def _point_pairs(P, Q) -> tuple[np.ndarray, np.ndarray]:
    """``P``, ``Q`` as two (n,2) float64 arrays of one size, n ≥ 1 (the fits' input)."""
    P = np.asarray(P, dtype=np.float64).reshape(-1, 2)
    Q = np.asarray(Q, dtype=np.float64).reshape(-1, 2)
    if P.shape != Q.shape or len(P) == 0:
        raise ValueError(f"fit needs two (n,2) point sets of one size, got {P.shape} and {Q.shape}")
    return P, Q
