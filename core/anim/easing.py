"""Per-key easing: how the progress between two keys is spent over the frames between them.

An ease belongs to the key a segment *leaves* (as in CSS ``animation-timing-function`` on a
keyframe and Lottie's keyframe ``o``/``i`` handles). The rig file writes it as one of
:data:`NAMES` or a CSS ``cubic-bezier(x1, y1, x2, y2)`` as a list ``[x1, y1, x2, y2]``
(``x1``, ``x2`` in [0, 1]; ``y`` may leave [0, 1] for overshoot, as CSS allows).

>>> round(float(ease_progress("ease-in-out", 0.5)), 12)
0.5
>>> float(ease_progress("hold", 0.99)), float(ease_progress("hold", 1.0))
(0.0, 1.0)
>>> round(float(ease_progress([0, 0, 1, 1], 0.3)), 12)    # the identity curve
0.3
"""
from __future__ import annotations

import numpy as np

from splineskin.core.errors import RigError

#: CSS's named timing functions as cubic-Bézier control points (CSS Easing Functions 1, § 2.2).
CSS_CURVES = {
    "ease": (0.25, 0.1, 0.25, 1.0),
    "ease-in": (0.42, 0.0, 1.0, 1.0),
    "ease-out": (0.0, 0.0, 0.58, 1.0),
    "ease-in-out": (0.42, 0.0, 0.58, 1.0),
}
#: Every named ease a key may give (the issue's four and CSS's other three names).
NAMES = ("linear", "hold", *CSS_CURVES)


def check_ease(value, what: str = "ease"):
    """``value`` as stored in a key: a name of :data:`NAMES` or a tuple (x1, y1, x2, y2).

    Raises RigError naming ``what`` when it is neither.
    """
    if isinstance(value, str):
        if value not in NAMES:
            raise RigError(f"{what} must be one of {', '.join(NAMES)} or [x1, y1, x2, y2], got {value!r}")
        return value
    if isinstance(value, (list, tuple)) and len(value) == 4 and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
        x1, y1, x2, y2 = (float(v) for v in value)
        if not all(np.isfinite([x1, y1, x2, y2])):
            raise RigError(f"{what} must hold finite numbers, got {value!r}")
        if not (0.0 <= x1 <= 1.0 and 0.0 <= x2 <= 1.0):
            # outside [0, 1] the curve's x would not be a function of time (CSS rejects it too)
            raise RigError(f"{what}: cubic-bezier x1 and x2 must be in [0, 1], got {value!r}")
        if max(abs(y1), abs(y2)) > 100:
            raise RigError(f"{what}: cubic-bezier y1 and y2 must be within ±100, got {value!r}")
        return (x1, y1, x2, y2)
    raise RigError(f"{what} must be one of {', '.join(NAMES)} or [x1, y1, x2, y2], got {value!r}")


def ease_json(value):
    """The JSON form of a checked ease (a name, or a list of four numbers)."""
    return value if isinstance(value, str) else [float(v) for v in value]


def bezier_points(value) -> tuple[float, float, float, float] | None:
    """The cubic-Bézier control points of ``value`` (None for ``linear`` and ``hold``)."""
    if isinstance(value, str):
        return CSS_CURVES.get(value)
    return tuple(value)


def ease_progress(value, u) -> np.ndarray:
    """Eased progress for raw progress ``u`` (array-like in [0, 1]) under ease ``value``.

    ``hold`` keeps 0 until the segment's end (1 only at ``u = 1``, the next key itself).
    """
    u = np.clip(np.asarray(u, dtype=np.float64), 0.0, 1.0)
    if value == "linear":
        return u
    if value == "hold":
        return np.where(u >= 1.0, 1.0, 0.0)
    x1, y1, x2, y2 = bezier_points(value)
    t = _solve_x(x1, x2, u)
    return _cubic(y1, y2, t)


def _cubic(p1: float, p2: float, t: np.ndarray) -> np.ndarray:
    """One coordinate of the CSS curve from (0,0) over p1, p2 to (1,1) at parameter ``t``."""
    s = 1.0 - t
    return 3.0 * s * s * t * p1 + 3.0 * s * t * t * p2 + t ** 3


def _solve_x(x1: float, x2: float, u: np.ndarray) -> np.ndarray:
    """The parameter t with x(t) = u (x is monotone for x1, x2 in [0, 1]): bisection to a
    bracket, then Newton steps (where the slope allows) to machine precision."""
    lo, hi = np.zeros_like(u), np.ones_like(u)
    for _ in range(30):              # 2⁻³⁰ bracket; Newton below finishes the job
        mid = 0.5 * (lo + hi)
        below = _cubic(x1, x2, mid) < u
        lo, hi = np.where(below, mid, lo), np.where(below, hi, mid)
    t = 0.5 * (lo + hi)
    for _ in range(3):
        s = 1.0 - t
        slope = 3.0 * s * s * x1 + 6.0 * s * t * (x2 - x1) + 3.0 * t * t * (1.0 - x2)
        step = np.where(np.abs(slope) > 1e-9, (_cubic(x1, x2, t) - u) / np.where(slope == 0, 1, slope), 0.0)
        t = np.clip(t - step, lo, hi)
    return t
