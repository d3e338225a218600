"""Junctions between consecutive cubics of a spline: kinds, inference, tangent slots.

Kinds (``../shared/DESIGN.md`` § Junctions):

========  ==========================================================================
free      no coupling (open ends; an interior ``free`` joint lets the spline tear)
C0        position continuity
C1        C0 + the end tangent of the next curve is the rest similarity of the previous
          curve's end tangent (direction and length ratio kept; linear)
G1        C0 + the rest angle between the tangents is kept, lengths free (nonlinear)
A         fixed angle: as G1, for corners (typically 90°)
========  ==========================================================================

``pinned`` combines with any kind: the joint point stays at its rest position.

Index convention (the reference implementation's): a closed spline of ``n`` curves has ``n``
joints, joint ``i`` at the *start* of curve ``i`` (between curve ``i-1`` and ``i``; for ``n = 1``
the curve meets itself); an open spline has ``n + 1``, joint ``0`` its start, joint ``n`` its end.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from splineskin.core.errors import SolverError

JOINT_KINDS = ("free", "C0", "C1", "G1", "A")
#: Kinds whose tangent relation is fixed at rest (regular solve handles G1/A as C1).
TANGENT_KINDS = ("C1", "G1", "A")

#: Below this angle (degrees) between the rest tangents a joint is inferred smooth.
SMOOTH_DEG = 8.0
#: Within this many degrees of ±90° a joint is inferred a fixed-angle corner.
RIGHT_ANGLE_TOL_DEG = 0.5


@dataclass(frozen=True)
class Joint:
    """One junction: ``kind`` in :data:`JOINT_KINDS` and whether it is ``pinned``."""

    kind: str = "C0"
    pinned: bool = False

    def __post_init__(self):
        if self.kind not in JOINT_KINDS:
            raise SolverError(f"joint kind must be one of {', '.join(JOINT_KINDS)}, got {self.kind!r}")


def joint_count(n_curves: int, closed: bool) -> int:
    """Number of joints of a spline of ``n_curves`` curves."""
    return int(n_curves) if closed else int(n_curves) + 1


def joint_curves(j: int, n_curves: int, closed: bool) -> tuple[int | None, int | None]:
    """Curves meeting at joint ``j``: (previous curve ending there, next curve starting there).

    ``None`` on an open end.
    """
    if closed:
        return (j - 1) % n_curves, j
    prev = j - 1 if j > 0 else None
    nxt = j if j < n_curves else None
    return prev, nxt


def _scale(points: np.ndarray) -> float:
    span = np.ptp(points.reshape(-1, 2), axis=0).max() if points.size else 0.0
    return max(float(span), 1.0)


def degenerate_tolerance(points: np.ndarray) -> float:
    """Distance below which two control points count as equal (relative to the drawing)."""
    return 1e-9 * _scale(points)


def tangent_slots(P: np.ndarray, tol) -> tuple[np.ndarray, np.ndarray]:
    """The tangent slots of every curve of ``P`` (n,4,2) → two (n,) int arrays: ``end``, the
    first control point going back from ``P[3]`` that differs from it by more than ``tol``
    (the end tangent is ``P[3] − P[end]``), and ``start``, the first after ``P[0]`` that
    differs from it (the start tangent is ``P[start] − P[0]``); −1 when all four coincide.
    ``tol``: a number or one per curve (n,)."""
    d_end = np.hypot(*(P[:, 3:4] - P[:, :3]).transpose(2, 0, 1))      # (n,3): to P0, P1, P2
    d_start = np.hypot(*(P[:, 1:] - P[:, :1]).transpose(2, 0, 1))     # (n,3): to P1, P2, P3
    # the first differing point going back from P3 (2, 1, 0) and forward from P0 (1, 2, 3)
    end = np.where(d_end[:, 2] > tol, 2,
                   np.where(d_end[:, 1] > tol, 1, np.where(d_end[:, 0] > tol, 0, -1)))
    start = np.where(d_start[:, 0] > tol, 1,
                     np.where(d_start[:, 1] > tol, 2, np.where(d_start[:, 2] > tol, 3, -1)))
    return end, start


def rest_angles_deg(P: np.ndarray, closed: bool, tol: float) -> np.ndarray:
    """(joints,) signed angle (degrees) at every joint of one spline, from the end tangent of the
    curve ending there to the start tangent of the next (:func:`tangent_slots`); NaN at an open
    end or where a tangent is degenerate."""
    return _joint_angles(P, np.array([0, len(P)]), np.array([closed]), np.full(len(P), tol))[0]


def _joint_angles(rest, offsets, closed, tol) -> tuple[np.ndarray, np.ndarray]:
    """:func:`rest_angles_deg` of every spline at once, flat over the joints (J,) spline after
    spline, with ``tol`` (S,) per curve → (angles (J,), open end (J,) bool)."""
    counts = np.diff(offsets)
    nj = np.where(closed, counts, counts + 1)
    spline = np.repeat(np.arange(len(counts)), nj)
    j = np.arange(int(nj.sum())) - (np.cumsum(nj) - nj)[spline]
    n, cl, a = counts[spline], closed[spline], offsets[:-1][spline]
    k, m = tangent_slots(rest, tol)
    prev = np.where(cl, (j - 1) % np.maximum(n, 1), j - 1)    # as joint_curves, −1 / n on open ends
    nxt = np.where(cl, j, np.minimum(j, n - 1))
    open_end = ~cl & ((j == 0) | (j == n))
    prev, nxt = a + np.maximum(prev, 0), a + nxt
    ok = ~open_end & (k[prev] >= 0) & (m[nxt] >= 0)
    u = rest[prev, 3] - rest[prev, np.maximum(k[prev], 0)]
    v = rest[nxt, np.maximum(m[nxt], 0)] - rest[nxt, 0]
    ang = np.degrees(np.arctan2(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0], (u * v).sum(axis=1)))
    return np.where(ok, ang, np.nan), open_end


def infer_joints(points: np.ndarray, closed: bool, *, flexible: bool = False) -> list[Joint]:
    """Default junction kinds of one spline from its rest shape.

    Parameters
    ----------
    points : (s,4,2) numpy array
        Rest control points of the spline's curves.
    closed : bool
    flexible : bool
        Smooth joints become ``G1`` (lengths free) instead of ``C1``.

    Returns
    -------
    list of Joint, :func:`joint_count` long. Angle below :data:`SMOOTH_DEG` → C1/G1; within
    :data:`RIGHT_ANGLE_TOL_DEG` of ±90° → A; other corners and degenerate tangents → C0; open
    ends → free.

    Example
    -------
    >>> import numpy as np
    >>> from splineskin.core.geometry.bezier import line_to_cubic
    >>> sq = np.array([line_to_cubic(a, b) for a, b in [((0,0),(1,0)), ((1,0),(1,1)),
    ...                                                 ((1,1),(0,1)), ((0,1),(0,0))]])
    >>> [j.kind for j in infer_joints(sq, True)]
    ['A', 'A', 'A', 'A']
    """
    P = np.asarray(points, dtype=np.float64)
    if P.ndim != 3 or P.shape[1:] != (4, 2):
        raise SolverError(f"points must be (s,4,2), got {P.shape}")
    return infer_all_joints(P, np.array([0, len(P)]), np.array([bool(closed)]),
                            flexible=flexible)[0]


def infer_all_joints(rest: np.ndarray, offsets: np.ndarray, closed: np.ndarray, *,
                     flexible: bool = False) -> list[list[Joint]]:
    """:func:`infer_joints` of every spline (curves ``offsets[i]:offsets[i+1]`` of ``rest``
    (S,4,2)) at once — each spline with its own degenerate tolerance — → per spline lists."""
    rest = np.asarray(rest, dtype=np.float64)
    offsets = np.asarray(offsets, dtype=np.int64)
    closed = np.asarray(closed, dtype=bool)
    counts = np.diff(offsets)
    if (counts < 1).any():
        raise SolverError(f"spline {int(np.argmax(counts < 1))} has no curves")
    # degenerate_tolerance per spline: 1e-9 of the larger side of its control points' box
    starts = offsets[:-1]
    lo = np.minimum.reduceat(rest.min(axis=1), starts)
    hi = np.maximum.reduceat(rest.max(axis=1), starts)
    tol = 1e-9 * np.maximum((hi - lo).max(axis=1), 1.0)
    ang, open_end = _joint_angles(rest, offsets, closed, np.repeat(tol, counts))
    ang = np.abs(ang)
    with np.errstate(invalid="ignore"):
        code = np.where(open_end, 0, np.where(np.isnan(ang), 1, np.where(
            ang < SMOOTH_DEG, 2, np.where(np.abs(ang - 90.0) <= RIGHT_ANGLE_TOL_DEG, 3, 1))))
    kinds = (Joint("free"), Joint("C0"), Joint("G1" if flexible else "C1"), Joint("A"))
    flat = [kinds[c] for c in code.tolist()]        # (Joint is frozen: shared instances)
    nj = np.where(closed, counts, counts + 1)
    return [flat[b - n:b] for b, n in zip(np.cumsum(nj).tolist(), nj.tolist())]
