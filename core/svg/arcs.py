"""Elliptical arcs as cubic Béziers (SVG 1.1 Appendix F.6), within a distance tolerance.

Owns the one arc rule of the project: :func:`arc_to_cubics` turns an SVG ``A`` command (end
points, radii, rotation, flags) into cubics (n,4,2) with exact end points, and
:func:`ellipse_arc_cubics` draws an arc of an ellipse given by its centre (the ``<circle>`` /
``<ellipse>`` / rounded ``<rect>`` shapes use it, :mod:`splineskin.core.svg.shapes`). Pieces are
at most 90°, more when the radius is large, so that every cubic stays within ``tolerance`` of
the true arc (:func:`_arc_piece_count`); radii beyond float arithmetic's reach draw the chord
(:func:`_extreme_radii`). A drawing's arcs share one :class:`ArcBudget` of cubics
(:data:`~splineskin.core.limits.MAX_ARC_CUBICS`), taken before each arc is drawn, so that a
small file of huge arcs is refused at once instead of filling memory. Path data itself is parsed in :mod:`splineskin.core.svg.pathdata`.

Example
-------
>>> cub = arc_to_cubics((0, 0), 1, 1, 0, False, True, (2, 0))    # a half circle, 1e-4 close
>>> cub.shape, cub[0, 0].tolist(), cub[-1, 3].tolist()
((3, 4, 2), [0.0, 0.0], [2.0, 0.0])
"""
from __future__ import annotations

import math

import numpy as np

from splineskin.core import limits
from splineskin.core.errors import SvgError
from splineskin.core.geometry import bezier

#: Default largest distance (local units) between an arc and its cubic approximation.
ARC_TOLERANCE = 1e-4


def _arc_piece_count(sweep: float, radius: float, tolerance: float) -> int:
    """How many pieces keep a cubic arc approximation within ``tolerance``.

    The standard cubic (handle length 4/3·tan(θ/4)·r) deviates from a circle of radius r by at
    most about r·θ⁶/55296 for an arc of θ radians (2.7e-4·r at 90°), so pieces are at most
    90° and small enough that r·θ⁶/55296 ≤ tolerance.
    """
    sweep = abs(sweep)
    n = max(1, math.ceil(sweep / (math.pi / 2) - 1e-9))
    if radius > 0 and tolerance > 0:
        theta_max = (55296.0 * tolerance / radius) ** (1.0 / 6.0)
        n = max(n, math.ceil(sweep / theta_max - 1e-9))
    return min(n, 4096)


class ArcBudget:
    """How many more cubics the arcs of one drawing may become (one per :func:`load
    <splineskin.core.svg.document.load>`): :meth:`take` refuses an arc, before it is drawn,
    when the drawing's arcs together would pass ``limit``.

    >>> budget = ArcBudget("art.svg", limit=10)
    >>> budget.element = "<circle id='c'>"
    >>> budget.take(8); budget.left
    2
    >>> budget.take(4)
    Traceback (most recent call last):
    splineskin.core.errors.SvgError: art.svg: <circle id='c'>: the drawing's arcs need more than 10 cubics to stay within the arc tolerance (the reader's limit; huge radii need many pieces)
    """

    def __init__(self, label: str, limit: int = limits.MAX_ARC_CUBICS):
        self.label, self.limit, self.left = label, int(limit), int(limit)
        self.element = "an element"   # how the refusal names the element being read

    def take(self, n: int) -> None:
        if n > self.left:
            raise SvgError(f"{self.label}: {self.element}: the drawing's arcs need more than "
                           f"{self.limit} cubics to stay within the arc tolerance (the reader's "
                           "limit; huge radii need many pieces)")
        self.left -= n


def ellipse_arc_cubics(center, rx: float, ry: float, phi: float, theta0: float, dtheta: float,
                       tolerance: float = ARC_TOLERANCE,
                       budget: ArcBudget | None = None) -> np.ndarray:
    """Cubics (n,4,2) of the arc of ellipse (center, rx, ry, rotation ``phi`` radians) from
    parameter angle ``theta0`` over ``dtheta`` radians (signed); ``budget`` pays for them."""
    cx, cy = float(center[0]), float(center[1])
    n = _arc_piece_count(dtheta, max(abs(rx), abs(ry)), tolerance)
    if budget is not None:
        budget.take(n)
    step = dtheta / n
    k = 4.0 / 3.0 * math.tan(step / 4.0)
    thetas = theta0 + step * np.arange(n + 1)
    cos_t, sin_t = np.cos(thetas), np.sin(thetas)
    # Unit-circle points and tangents, then the ellipse's affine map (scale, rotate, move).
    p = np.stack([cos_t, sin_t], axis=-1)
    d = np.stack([-sin_t, cos_t], axis=-1)
    unit = np.empty((n, 4, 2))
    unit[:, 0] = p[:-1]
    unit[:, 1] = p[:-1] + k * d[:-1]
    unit[:, 2] = p[1:] - k * d[1:]
    unit[:, 3] = p[1:]
    cphi, sphi = math.cos(phi), math.sin(phi)
    L = np.array([[cphi * rx, -sphi * ry], [sphi * rx, cphi * ry]])
    return unit @ L.T + np.array([cx, cy])


#: Arc radii more than this many times the half chord (or less than its inverse, or with an
#: ``rx/ry`` ratio beyond it) are outside float arithmetic's reach: see :func:`_extreme_radii`.
ARC_RATIO_LIMIT = 1e50
#: A small arc (large-arc flag 0) whose radii exceed this many half chords is drawn as its
#: chord: it bulges less than 5e-7 of the chord, and the centre-angle arithmetic would lose
#: more than that to rounding.
ARC_FLAT_RATIO = 1e6


def _extreme_radii(rx: float, ry: float, half_chord: float,
                   large_arc: bool) -> tuple[float, float] | None:
    """Radii that keep :func:`arc_to_cubics`' arithmetic finite and accurate, or None to draw
    the chord.

    Radii beyond :data:`ARC_FLAT_RATIO` half chords on the small arc, or beyond
    :data:`ARC_RATIO_LIMIT` on either (the large arc would run beyond any coordinate limit),
    and an extreme ``rx/ry`` ratio (a flat ellipse) draw the chord. Radii far below the chord
    are scaled up uniformly first, which F.6.6's own scaling then completes as the spec says.
    """
    big = ARC_RATIO_LIMIT
    small, large = min(rx, ry), max(rx, ry)
    if not math.isfinite(large) or large > big * small or large > big * half_chord \
            or (not large_arc and small > ARC_FLAT_RATIO * half_chord):
        return None
    if small < half_chord / big:
        scale = half_chord * 1e-10     # still far below the chord: F.6.6 scales up from there
        rx, ry = rx / small * scale, ry / small * scale
    return rx, ry


def arc_to_cubics(p0, rx: float, ry: float, rotation_deg: float, large_arc: bool, sweep: bool,
                  p1, tolerance: float = ARC_TOLERANCE,
                  budget: ArcBudget | None = None) -> np.ndarray:
    """SVG ``A`` from ``p0`` to ``p1`` as cubics (n,4,2), endpoints exact.

    Follows SVG 1.1 Appendix F.6: zero radii give a line, radii too small are scaled up
    (F.6.6), the centre and angles come from F.6.5. ``tolerance`` bounds the distance to the
    true arc in the same units as the points; ``budget`` (:class:`ArcBudget`), when given,
    pays for the pieces before they are drawn.
    """
    p0 = np.asarray(p0, dtype=np.float64)
    p1 = np.asarray(p1, dtype=np.float64)
    if np.array_equal(p0, p1):
        return np.empty((0, 4, 2))  # F.6.2: identical endpoints draw nothing
    rx, ry = abs(rx), abs(ry)
    if rx == 0.0 or ry == 0.0:
        return bezier.line_to_cubic(p0, p1)[None]
    phi = math.radians(rotation_deg % 360.0)
    cphi, sphi = math.cos(phi), math.sin(phi)
    dx2, dy2 = (p0 - p1) / 2.0
    x1p = cphi * dx2 + sphi * dy2
    y1p = -sphi * dx2 + cphi * dy2
    radii = _extreme_radii(rx, ry, math.hypot(x1p, y1p), large_arc)
    if radii is None:
        return bezier.line_to_cubic(p0, p1)[None]
    rx, ry = radii
    lam = (x1p / rx) ** 2 + (y1p / ry) ** 2
    if lam > 1.0:
        s = math.sqrt(lam)
        rx, ry = rx * s, ry * s
    num = rx * rx * ry * ry - rx * rx * y1p * y1p - ry * ry * x1p * x1p
    den = rx * rx * y1p * y1p + ry * ry * x1p * x1p
    coef = math.sqrt(max(num, 0.0) / den) if den > 0 else 0.0
    if large_arc == sweep:
        coef = -coef
    cxp = coef * rx * y1p / ry
    cyp = -coef * ry * x1p / rx
    mid = (p0 + p1) / 2.0
    center = (cphi * cxp - sphi * cyp + mid[0], sphi * cxp + cphi * cyp + mid[1])

    def angle(ux, uy, vx, vy):
        return math.atan2(ux * vy - uy * vx, ux * vx + uy * vy)

    ux, uy = (x1p - cxp) / rx, (y1p - cyp) / ry
    vx, vy = (-x1p - cxp) / rx, (-y1p - cyp) / ry
    theta0 = math.atan2(uy, ux)
    dtheta = angle(ux, uy, vx, vy)
    if not sweep and dtheta > 0:
        dtheta -= 2 * math.pi
    elif sweep and dtheta < 0:
        dtheta += 2 * math.pi
    cubics = ellipse_arc_cubics(center, rx, ry, phi, theta0, dtheta, tolerance, budget)
    cubics[0, 0] = p0  # exact endpoints (the trigonometry is off by rounding)
    cubics[-1, 3] = p1
    return cubics

