"""The naive baselines the paper compares against (the reference's ``engineType`` values).

``fourcontrols``  LBS applied to all four control points.
``twoendpoints``  LBS applied to the end points; each tangent handle keeps its offset from its
                  end point mapped by the blended linear part ``Σ_j w_j A_j`` there.
``jacobian``      as ``twoendpoints`` but the handle offsets are mapped by the Jacobian of the
                  LBS map at the end point (central differences of the weight field).

They exist to measure the paper's claim — the fitted curves are closer to the LBS target —
and to replay the reference's baseline rigs. All cost O(S k) per call.
"""
from __future__ import annotations

import numpy as np

from splineskin.core.errors import SolverError

ENGINES = ("fourcontrols", "twoendpoints", "jacobian")


def lbs(field, T: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """LBS of points (q,2) → (q,2): Σ_j w_j(p) T_j [p;1]."""
    w = field.evaluate(pts)
    moved = np.einsum("jab,qb->qja", T[:, :, :2], pts) + T[None, :, :, 2]
    return np.einsum("qj,qja->qa", w, moved)


def _linear_part(field, T, pts, jacobian: bool) -> np.ndarray:
    if not jacobian:
        return np.einsum("qj,jab->qab", field.evaluate(pts), T[:, :, :2])
    h = 1e-4 * max(1.0, float(np.ptp(pts, axis=0).max()))
    cols = []
    for axis in (0, 1):
        e = np.zeros(2)
        e[axis] = h
        cols.append((lbs(field, T, pts + e) - lbs(field, T, pts - e)) / (2 * h))
    return np.stack(cols, axis=-1)  # (q,2,2): column = d/dx_axis


def run(engine: str, rest: np.ndarray, field, T: np.ndarray) -> np.ndarray:
    """Deformed control points (S,4,2) by baseline ``engine``."""
    if engine not in ENGINES:
        raise SolverError(f"engine must be one of {', '.join(ENGINES)}, got {engine!r}")
    T = np.asarray(T, dtype=np.float64)
    S = len(rest)
    if engine == "fourcontrols":
        return lbs(field, T, rest.reshape(-1, 2)).reshape(S, 4, 2)
    ends = rest[:, [0, 3]].reshape(-1, 2)
    new_ends = lbs(field, T, ends).reshape(S, 2, 2)
    L = _linear_part(field, T, ends, engine == "jacobian").reshape(S, 2, 2, 2)
    out = np.empty_like(rest)
    out[:, 0], out[:, 3] = new_ends[:, 0], new_ends[:, 1]
    out[:, 1] = new_ends[:, 0] + np.einsum("sab,sb->sa", L[:, 0], rest[:, 1] - rest[:, 0])
    out[:, 2] = new_ends[:, 1] + np.einsum("sab,sb->sa", L[:, 1], rest[:, 2] - rest[:, 3])
    return out
