"""SVG path data (``d``) and basic shapes → cubic Bézier sub-paths, and cubics → path data.

Everything becomes cubics: a line A→B is ``(A, A+(B−A)/3, A+2(B−A)/3, B)`` (never zero-length
handles, :func:`core.bezier.line_to_cubic`), quadratics are raised exactly, elliptical arcs are
split into pieces of at most 90° (more when the radius is large, so that the cubic stays within
``tolerance`` of the true arc, see :func:`arc_to_cubics`).

Rules (SVG 1.1 §8.3 plus the project's conventions):

- relative commands, H/V/S/T and repeated implicit commands work; the pairs after ``M``/``m``
  are implicit line-tos;
- a ``Z`` whose current point equals the sub-path start (within 1e-9 relative) adds nothing — the
  last point is snapped onto the start — otherwise it adds a closing line;
- a sub-path is *closed* when it ends with ``Z`` or when its last point equals its first point
  exactly (the reference implementation's rule: Illustrator writes closed outlines without
  ``Z``); :attr:`SubPath.closepath` records whether the source had the ``Z``;
- zero-length segments (all four control points equal) are dropped unless the sub-path has
  nothing else, then one degenerate curve is kept so the element still round-trips;
- a sub-path of a lone ``M`` (or ``M … Z`` without segments) draws nothing and is dropped.

Errors are :class:`core.errors.SvgError` naming the element and quoting the bad token.

Example
-------
>>> sub = parse_path("M0 0 H3 V3 Z", element="<path id='sq'>").subpaths[0]
>>> sub.points.shape, sub.closed
((4, 4, 2), True)
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import numpy as np

from splineskin.core.geometry import bezier
from splineskin.core.errors import SvgError
from splineskin.core.svg.numbers import format_number

#: Default largest distance (local units) between an arc and its cubic approximation.
ARC_TOLERANCE = 1e-4

SEGMENT_KINDS = ("line", "quad", "cubic", "arc")

_COMMANDS = set("MmZzLlHhVvCcSsQqTtAa")
_NUMBER_RE = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")
_SEP_RE = re.compile(r"[\s,]*")
_WS_RE = re.compile(r"\s*")
_ARGS = {"M": 2, "L": 2, "H": 1, "V": 1, "C": 6, "S": 4, "Q": 4, "T": 2, "A": 7, "Z": 0}


@dataclass(frozen=True)
class SubPath:
    """One sub-path as cubics: ``points`` (s,4,2) float64 in the element's local coordinates."""

    points: np.ndarray
    closed: bool
    closepath: bool = False  # the source ended this sub-path with Z


@dataclass
class ParsedPath:
    """Result of :func:`parse_path`: the sub-paths and what the source was made of."""

    subpaths: list[SubPath]
    segments: dict[str, int] = field(default_factory=lambda: dict.fromkeys(SEGMENT_KINDS, 0))
    zero_length: int = 0  # zero-length segments dropped


# --- arcs -------------------------------------------------------------------------------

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


def ellipse_arc_cubics(center, rx: float, ry: float, phi: float, theta0: float, dtheta: float,
                       tolerance: float = ARC_TOLERANCE) -> np.ndarray:
    """Cubics (n,4,2) of the arc of ellipse (center, rx, ry, rotation ``phi`` radians) from
    parameter angle ``theta0`` over ``dtheta`` radians (signed)."""
    cx, cy = float(center[0]), float(center[1])
    n = _arc_piece_count(dtheta, max(abs(rx), abs(ry)), tolerance)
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


def arc_to_cubics(p0, rx: float, ry: float, rotation_deg: float, large_arc: bool, sweep: bool,
                  p1, tolerance: float = ARC_TOLERANCE) -> np.ndarray:
    """SVG ``A`` from ``p0`` to ``p1`` as cubics (n,4,2), endpoints exact.

    Follows SVG 1.1 Appendix F.6: zero radii give a line, radii too small are scaled up
    (F.6.6), the centre and angles come from F.6.5. ``tolerance`` bounds the distance to the
    true arc in the same units as the points.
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
    cubics = ellipse_arc_cubics(center, rx, ry, phi, theta0, dtheta, tolerance)
    cubics[0, 0] = p0  # exact endpoints (the trigonometry is off by rounding)
    cubics[-1, 3] = p1
    return cubics


# --- path data tokenizer ----------------------------------------------------------------

class _Reader:
    """Cursor over path data that reports errors with the element and the bad token."""

    def __init__(self, d: str, element: str):
        self.d = d
        self.pos = 0
        self.element = element

    def error(self, expected: str, after: str | None = None) -> SvgError:
        rest = self.d[self.pos:].strip()
        token = re.match(r"[^\s,]*", rest).group()[:20] if rest else ""
        where = f" after {after!r}" if after else ""
        got = repr(token) if token else "the end of the data"
        return SvgError(f"bad path data in {self.element}: expected {expected}{where}, got {got} "
                        f"at character {self.pos}")

    def skip(self) -> None:
        self.pos = _SEP_RE.match(self.d, self.pos).end()

    def at_end(self) -> bool:
        self.pos = _WS_RE.match(self.d, self.pos).end()
        return self.pos >= len(self.d)

    def command(self) -> str | None:
        """The next command letter, or None when a number follows (an implicit repeat)."""
        self.skip()
        if self.pos < len(self.d) and self.d[self.pos] in _COMMANDS:
            c = self.d[self.pos]
            self.pos += 1
            return c
        return None

    def starts_number(self) -> bool:
        self.skip()
        return bool(self.pos < len(self.d) and _NUMBER_RE.match(self.d, self.pos))

    def number(self, after: str) -> float:
        self.skip()
        m = _NUMBER_RE.match(self.d, self.pos)
        if not m:
            raise self.error("a number", after)
        v = float(m.group())
        if not math.isfinite(v):
            raise SvgError(f"bad path data in {self.element}: non-finite number {m.group()!r} "
                           f"at character {self.pos}")
        self.pos = m.end()
        return v

    def flag(self, after: str) -> bool:
        self.skip()
        if self.pos < len(self.d) and self.d[self.pos] in "01":
            self.pos += 1
            return self.d[self.pos - 1] == "1"
        raise self.error("an arc flag 0 or 1", after)


# --- path data → cubics -----------------------------------------------------------------

class _Builder:
    """Collects cubic segments into sub-paths, applying the closing rules."""

    def __init__(self, result: ParsedPath):
        self.result = result
        self.segs: list[np.ndarray] = []
        self.start = np.zeros(2)

    def add(self, cubics: np.ndarray) -> None:
        if cubics.ndim == 2:
            cubics = cubics[None]
        self.segs.extend(cubics)

    def finish(self, closepath: bool) -> None:
        segs = self.segs
        self.segs = []
        if not segs:
            return
        pts = np.array(segs, dtype=np.float64)
        degenerate = np.all(pts == pts[:, :1], axis=(1, 2))
        if degenerate.all():
            self.result.zero_length += len(pts) - 1
            pts = pts[:1]
        elif degenerate.any():
            self.result.zero_length += int(degenerate.sum())
            pts = pts[~degenerate]
        closed = closepath or (not degenerate.all() and np.array_equal(pts[0, 0], pts[-1, 3]))
        self.result.subpaths.append(SubPath(pts, bool(closed), closepath))


def parse_path(d: str | None, *, element: str = "<path>",
               tolerance: float = ARC_TOLERANCE) -> ParsedPath:
    """Parse SVG path data into cubic sub-paths (local coordinates).

    Parameters
    ----------
    d : str or None
        The ``d`` attribute; ``None`` or blank gives no sub-paths (SVG: rendering disabled).
    element : str
        How errors name the element, e.g. ``"<path id='leaf'>"``.
    tolerance : float
        Largest allowed distance between an arc and its cubics, in local units.

    Returns
    -------
    ParsedPath
        ``subpaths`` with ``points`` (s,4,2) float64; ``segments`` counts line/quad/cubic/arc
        commands as written (before conversion; closing lines count as lines).

    Cost: linear in the length of ``d``, a few µs per command.
    """
    result = ParsedPath([])
    if d is None or not d.strip():
        return result
    rd = _Reader(d, element)
    b = _Builder(result)
    seg = result.segments
    cur = np.zeros(2)
    last_ctrl: np.ndarray | None = None  # reflected by S (cubic) / T (quadratic)
    last_kind = ""
    cmd = rd.command()
    if cmd not in ("M", "m"):
        if rd.at_end():
            return result
        rd.pos = 0
        raise rd.error("a moveto 'M' or 'm' first")
    first = True
    while True:
        upper = cmd.upper()
        rel = cmd.islower()
        if upper == "Z":
            if b.segs:
                if np.array_equal(cur, b.start) or (
                        np.abs(cur - b.start).max() <= 1e-9 * max(1.0, np.abs(b.start).max())):
                    b.segs[-1] = b.segs[-1].copy()
                    b.segs[-1][3] = b.start  # snap: the spline closes exactly
                else:
                    b.add(bezier.line_to_cubic(cur, b.start))
                    seg["line"] += 1
            b.finish(closepath=True)
            cur = b.start.copy()
            last_ctrl, last_kind = None, ""
        else:
            repeat = False
            while True:
                tag = cmd if not repeat else f"{cmd} (repeated)"
                if upper == "M":
                    x, y = rd.number(tag), rd.number(tag)
                    p = np.array([x, y]) + (cur if rel and not first else 0.0)
                    if not repeat:
                        b.finish(closepath=False)
                        b.start = p.copy()
                    else:  # pairs after a moveto are implicit line-tos
                        b.add(bezier.line_to_cubic(cur, p))
                        seg["line"] += 1
                    cur = p
                    last_kind = ""
                elif upper in ("L", "H", "V"):
                    if upper == "L":
                        p = np.array([rd.number(tag), rd.number(tag)]) + (cur if rel else 0.0)
                    elif upper == "H":
                        v = rd.number(tag)
                        p = np.array([v + cur[0] if rel else v, cur[1]])
                    else:
                        v = rd.number(tag)
                        p = np.array([cur[0], v + cur[1] if rel else v])
                    b.add(bezier.line_to_cubic(cur, p))
                    seg["line"] += 1
                    cur = p
                    last_kind = ""
                elif upper in ("C", "S"):
                    if upper == "C":
                        c1 = np.array([rd.number(tag), rd.number(tag)]) + (cur if rel else 0.0)
                    else:
                        c1 = 2 * cur - last_ctrl if last_kind == "C" else cur.copy()
                    c2 = np.array([rd.number(tag), rd.number(tag)]) + (cur if rel else 0.0)
                    p = np.array([rd.number(tag), rd.number(tag)]) + (cur if rel else 0.0)
                    b.add(np.array([cur, c1, c2, p]))
                    seg["cubic"] += 1
                    cur, last_ctrl, last_kind = p, c2, "C"
                elif upper in ("Q", "T"):
                    if upper == "Q":
                        q = np.array([rd.number(tag), rd.number(tag)]) + (cur if rel else 0.0)
                    else:
                        q = 2 * cur - last_ctrl if last_kind == "Q" else cur.copy()
                    p = np.array([rd.number(tag), rd.number(tag)]) + (cur if rel else 0.0)
                    b.add(bezier.quad_to_cubic(cur, q, p))
                    seg["quad"] += 1
                    cur, last_ctrl, last_kind = p, q, "Q"
                else:  # A
                    rx, ry = rd.number(tag), rd.number(tag)
                    rot = rd.number(tag)
                    large, sweep = rd.flag(tag), rd.flag(tag)
                    p = np.array([rd.number(tag), rd.number(tag)]) + (cur if rel else 0.0)
                    b.add(arc_to_cubics(cur, rx, ry, rot, large, sweep, p, tolerance))
                    seg["arc"] += 1
                    cur = p
                    last_kind = ""
                first = False
                if not rd.starts_number():
                    break
                repeat = True
        if rd.at_end():
            break
        nxt = rd.command()
        if nxt is None:
            if upper == "Z":
                raise rd.error("a command after 'Z'")
            raise rd.error("a path command or number", cmd)
        if upper == "Z" and nxt not in ("M", "m"):
            b.start = cur.copy()  # drawing after Z starts a new sub-path at the closed start
        cmd = nxt
    b.finish(closepath=False)
    for sub in result.subpaths:
        if not np.isfinite(sub.points).all():
            raise SvgError(f"bad path data in {element}: coordinates overflow to infinity")
    return result


# --- basic shapes -----------------------------------------------------------------------

def rect_subpaths(x: float, y: float, w: float, h: float, rx: float | None, ry: float | None,
                  tolerance: float = ARC_TOLERANCE) -> tuple[list[SubPath], dict[str, int]]:
    """``<rect>`` as one closed sub-path; rx/ry follow SVG's auto rules (a missing one copies
    the other, both are clamped to half the width/height). Zero width or height draws nothing."""
    counts = dict.fromkeys(SEGMENT_KINDS, 0)
    if w <= 0 or h <= 0:
        return [], counts
    if rx is None and ry is None:
        rx = ry = 0.0
    elif rx is None:
        rx = ry
    elif ry is None:
        ry = rx
    rx = min(max(rx, 0.0), w / 2.0)
    ry = min(max(ry, 0.0), h / 2.0)
    if rx == 0.0 or ry == 0.0:
        corners = np.array([[x, y], [x + w, y], [x + w, y + h], [x, y + h], [x, y]])
        segs = [bezier.line_to_cubic(corners[i], corners[i + 1]) for i in range(4)]
        counts["line"] = 4
        return [SubPath(np.array(segs), True, True)], counts
    segs: list[np.ndarray] = []
    half_pi = math.pi / 2

    def edge(a, b_):
        if not np.array_equal(a, b_):  # rx = w/2 leaves no straight edge
            segs.append(bezier.line_to_cubic(a, b_))
            counts["line"] += 1

    def corner(cx, cy, theta0):
        segs.extend(ellipse_arc_cubics((cx, cy), rx, ry, 0.0, theta0, half_pi, tolerance))
        counts["arc"] += 1

    # Clockwise on screen (y down) from the top edge, like Inkscape's rect→path.
    edge(np.array([x + rx, y]), np.array([x + w - rx, y]))
    corner(x + w - rx, y + ry, -half_pi)
    edge(np.array([x + w, y + ry]), np.array([x + w, y + h - ry]))
    corner(x + w - rx, y + h - ry, 0.0)
    edge(np.array([x + w - rx, y + h]), np.array([x + rx, y + h]))
    corner(x + rx, y + h - ry, half_pi)
    edge(np.array([x, y + h - ry]), np.array([x, y + ry]))
    corner(x + rx, y + ry, math.pi)
    pts = np.array(segs)
    pts[1:, 0] = pts[:-1, 3]  # join pieces exactly
    pts[-1, 3] = pts[0, 0]
    return [SubPath(pts, True, True)], counts


def ellipse_subpaths(cx: float, cy: float, rx: float, ry: float,
                     tolerance: float = ARC_TOLERANCE) -> tuple[list[SubPath], dict[str, int]]:
    """``<circle>``/``<ellipse>`` as one closed sub-path starting at (cx+rx, cy), clockwise on
    screen (SVG 2's direction). A zero or negative radius draws nothing."""
    counts = dict.fromkeys(SEGMENT_KINDS, 0)
    if rx <= 0 or ry <= 0:
        return [], counts
    pts = ellipse_arc_cubics((cx, cy), rx, ry, 0.0, 0.0, 2 * math.pi, tolerance)
    pts[-1, 3] = pts[0, 0]
    counts["arc"] = 1
    return [SubPath(pts, True, True)], counts


def poly_subpaths(coords: np.ndarray, closed: bool) -> tuple[list[SubPath], dict[str, int]]:
    """``<polyline>`` / ``<polygon>`` / ``<line>`` from vertices (p,2) as one sub-path of lines."""
    counts = dict.fromkeys(SEGMENT_KINDS, 0)
    coords = np.asarray(coords, dtype=np.float64).reshape(-1, 2)
    if len(coords) < 2:
        return [], counts
    if closed and not np.array_equal(coords[0], coords[-1]):
        coords = np.concatenate([coords, coords[:1]])
    a, b_ = coords[:-1], coords[1:]
    d = b_ - a
    pts = np.stack([a, a + d / 3.0, a + 2.0 * d / 3.0, b_], axis=1)
    counts["line"] = len(pts)
    keep = ~np.all(pts == pts[:, :1], axis=(1, 2))
    if not keep.any():
        keep[0] = True
    pts = pts[keep]
    is_closed = closed or (len(pts) > 1 and np.array_equal(pts[0, 0], pts[-1, 3]))
    return [SubPath(pts, bool(is_closed), closed)], counts


# --- cubics → path data -----------------------------------------------------------------

def format_path(subpaths, digits: int = 10) -> str:
    """Path data for cubic sub-paths: ``[(points (s,4,2), closepath: bool), ...]``.

    Each sub-path is ``M x y C ...`` with ``Z`` appended when ``closepath``; numbers have up
    to ``digits`` significant digits with trailing zeros stripped.
    """
    out = []
    for points, closepath in subpaths:
        P = np.asarray(points, dtype=np.float64)
        if P.ndim != 3 or P.shape[1:] != (4, 2) or len(P) == 0:
            raise ValueError(f"sub-path points must be (s,4,2) with s >= 1, got {P.shape}")
        if not np.isfinite(P).all():
            raise ValueError("sub-path points must be finite, got NaN or infinity")
        f = [format_number(float(v), digits) for v in P.reshape(-1)]
        parts = [f"M{f[0]},{f[1]}"]
        # A curve that does not start where the previous one ended (free joints can let the
        # solver open a gap) is bridged by a line so that fills stay one region.
        gap = np.abs(P[1:, 0] - P[:-1, 3]).max(axis=-1) > 1e-9 * max(1.0, float(np.abs(P).max()))
        for i in range(len(P)):
            j = 8 * i
            if i > 0 and gap[i - 1]:
                parts.append(f"L{f[j]},{f[j + 1]}")
            parts.append(f"C{f[j + 2]},{f[j + 3]} {f[j + 4]},{f[j + 5]} {f[j + 6]},{f[j + 7]}")
        if closepath:
            parts.append("Z")
        out.append(" ".join(parts))
    return " ".join(out)
