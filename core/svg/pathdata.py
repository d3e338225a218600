"""SVG path data (``d``) → cubic Bézier sub-paths, and cubics → path data.

Everything becomes cubics: a line A→B is ``(A, A+(B−A)/3, A+2(B−A)/3, B)`` (never zero-length
handles, :func:`splineskin.core.geometry.bezier.line_to_cubic`), quadratics are raised exactly,
elliptical arcs are split into pieces of at most 90° (more when the radius is large, so that
the cubic stays within ``tolerance`` of the true arc, see :func:`arc_to_cubics`). Numbers and
separators follow :mod:`splineskin.core.svg.numbers`.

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

Errors are :class:`splineskin.core.errors.SvgError` naming the element and quoting the bad
token. Every regular expression here matches without backtracking blow-up, so bad data of any
length is rejected in linear time.

Why our own parser and not svgpathtools
---------------------------------------
Measured on 2026-12-15 (tools/make_glyph_page.py page and the paper's octopus, best of 7,
interleaved in one process on the shared CPU; svgpathtools 1.8.0 timed with the conversion of
its segments to cubic arrays, arcs excluded as it cannot convert them)::

    drawing (curves)            ours before   ours now   svgpathtools
    glyph page (10,026)            111 ms       82 ms        36 ms
    octopus (1,706)                 17 ms       12 ms         6 ms
    turtles-seven (1,322)           15 ms       12 ms         5 ms

    bad data        ours                                      svgpathtools
    M0 0 L1 2 X5 5  "expected a path command or number         accepted, X dropped
                    after 'L', got 'X5' at character 10"
    L1 1            "expected a moveto 'M' or 'm' first"       accepted (starts at 0,0)
    A1 1 0 2 0 3 3  "expected an arc flag 0 or 1 ... '2'"      accepted as flag 1
    M0 0 L1e 2      "expected a number after 'L', got 'e'"     accepted as L1 2
    M0 0 L1         names the element, the command, the        ValueError without element
                    position                                   or position

    exactness       arcs: within the tolerance (1e-4 measured on 50 random arcs) as cubics;
                    svgpathtools keeps Arc objects, a cubic converter is needed anyway.
                    quadratics: exact in both (4e-14 on 50 random ones).

svgpathtools parses about twice as fast, but accepts invalid data silently (a browser would
stop drawing there), its errors name neither element nor position, and it leaves arcs,
closing rules and zero-length segments to us; parsing is well under the load time of a
drawing. So svgpathtools is only a test dependency (the independent arc reference).

Example
-------
>>> sub = parse_path("M0 0 H3 V3 Z", element="<path id='tri'>").subpaths[0]
>>> sub.points.shape, sub.closed          # two lines and the closing line
((3, 4, 2), True)
>>> parse_path("M0 0 L1").subpaths
Traceback (most recent call last):
  ...
splineskin.core.errors.SvgError: bad path data in <path>: expected a number after 'L', got the end of the data at character 7
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import numpy as np

from splineskin.core.geometry import bezier
from splineskin.core.errors import SvgError
from splineskin.core.svg.numbers import (COMMA_WSP, COMMA_WSP_RE, NUMBER, NUMBER_RE,
                                         format_numbers)

#: Default largest distance (local units) between an arc and its cubic approximation.
ARC_TOLERANCE = 1e-4

SEGMENT_KINDS = ("line", "quad", "cubic", "arc")

_SPLIT_RE = re.compile(r"([MmZzLlHhVvCcSsQqTtAa])")
_SEPARATORS_RE = re.compile(COMMA_WSP)
#: str.translate table deleting the ASCII separators, and two commas within one separator
_ASCII_SEPARATORS = str.maketrans("", "", " \t\n\r\f\v,")
_TWO_COMMAS_RE = re.compile(r",\s*,")
_NUMBER_AT_RE = re.compile(COMMA_WSP + "(" + NUMBER + ")")
_RUN_RE = re.compile("(?:" + COMMA_WSP + NUMBER + ")+")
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
        token = re.match(r",?[^\s,]*", rest).group()[:20] if rest else ""
        where = f" after {after!r}" if after else ""
        got = repr(token) if token else "the end of the data"
        return SvgError(f"bad path data in {self.element}: expected {expected}{where}, got {got} "
                        f"at character {self.pos}")

    def skip(self) -> None:
        self.pos = COMMA_WSP_RE.match(self.d, self.pos).end()

    def starts_number(self) -> bool:
        return _NUMBER_AT_RE.match(self.d, self.pos) is not None

    def _finite(self, text: str, at: int) -> float:
        v = float(text)
        if not math.isfinite(v):
            raise SvgError(f"bad path data in {self.element}: non-finite number {text!r} "
                           f"at character {at}")
        return v

    def number(self, after: str) -> float:
        m = _NUMBER_AT_RE.match(self.d, self.pos)
        if not m:
            self.skip()
            raise self.error("a number", after)
        self.pos = m.end()
        return self._finite(m.group(1), m.start(1))

    def numbers(self, cmd: str, arity: int) -> list[float]:
        """All numbers after command ``cmd`` (its implicit repeats too): a non-empty list whose
        length is a multiple of ``arity``. One regular-expression match for the whole run."""
        m = _RUN_RE.match(self.d, self.pos)
        if m is None:
            self.skip()
            raise self.error("a number", cmd)
        tokens = NUMBER_RE.findall(m.group())
        try:
            values = [float(t) for t in tokens]
        except ValueError:  # pragma: no cover - the grammar only lets float literals through
            raise self.error("a number", cmd) from None
        if not all(map(math.isfinite, values)):
            for t in NUMBER_RE.finditer(self.d, m.start(), m.end()):
                self._finite(t.group(), t.start())
        self.pos = m.end()
        if len(values) % arity:
            self.skip()
            raise self.error("a number", cmd if len(values) < arity else f"{cmd} (repeated)")
        return values

    def flag(self, after: str) -> bool:
        self.skip()
        if self.pos < len(self.d) and self.d[self.pos] in "01":
            self.pos += 1
            return self.d[self.pos - 1] == "1"
        raise self.error("an arc flag 0 or 1", after)


# --- path data → cubics -----------------------------------------------------------------

_CUBIC, _LINE, _QUAD = 0, 1, 2


class _Builder:
    """Collects segments into sub-paths, then applies the closing rules to all at once.

    Segments are kept as 8 floats (four control points; a line keeps its ends, a quadratic
    its three points) and converted to cubics in one numpy step per path
    (:func:`bezier.line_to_cubic`, :func:`bezier.quad_to_cubic`); sub-paths are spans of
    that array.
    """

    def __init__(self):
        self.segs: list[tuple[float, ...]] = []
        self.kinds: list[int] = []
        self.blocks: list[tuple[np.ndarray, np.ndarray]] = []  # (m,8) segments, (m,) kinds
        self.flushed = 0  # segments already moved from ``segs`` into ``blocks``
        self.begin = 0  # first segment of the open sub-path
        self.spans: list[tuple[int, int, bool, tuple[float, float] | None]] = []
        self.start = (0.0, 0.0)

    def __len__(self) -> int:
        return self.flushed + len(self.segs)

    def drawing(self) -> bool:
        """True when the open sub-path has segments."""
        return len(self) > self.begin

    def _flush(self) -> None:
        if self.segs:
            self.blocks.append((np.array(self.segs, dtype=np.float64).reshape(-1, 8),
                                np.array(self.kinds, dtype=np.int64)))
            self.flushed += len(self.segs)
            self.segs, self.kinds = [], []

    def lines(self, xy: np.ndarray) -> None:
        """Lines through the points ``xy`` (m+1,2) in order (a long ``L`` run in one step)."""
        self._flush()
        seg = np.empty((len(xy) - 1, 8))
        seg[:, 0:2] = seg[:, 2:4] = xy[:-1]
        seg[:, 4:6] = seg[:, 6:8] = xy[1:]
        self.blocks.append((seg, np.full(len(seg), _LINE, dtype=np.int64)))
        self.flushed += len(seg)

    def line(self, x0: float, y0: float, x1: float, y1: float) -> None:
        self.segs.append((x0, y0, x0, y0, x1, y1, x1, y1))
        self.kinds.append(_LINE)

    def quad(self, x0: float, y0: float, qx: float, qy: float, x1: float, y1: float) -> None:
        self.segs.append((x0, y0, qx, qy, qx, qy, x1, y1))
        self.kinds.append(_QUAD)

    def cubic(self, *xy: float) -> None:
        self.segs.append(xy)
        self.kinds.append(_CUBIC)

    def cubics(self, pts: np.ndarray) -> None:
        self.segs.extend(map(tuple, pts.reshape(-1, 8).tolist()))
        self.kinds.extend([_CUBIC] * len(pts))

    def finish(self, closepath: bool, snap: bool = False) -> None:
        """End the open sub-path; ``snap`` moves its last point exactly onto its start."""
        if self.drawing():
            self.spans.append((self.begin, len(self), closepath,
                               self.start if snap else None))
        self.begin = len(self)

    def _points(self) -> np.ndarray:
        """All segments as cubics (S,4,2), sub-path ends snapped."""
        self._flush()
        if len(self.blocks) == 1:
            pts, kinds = self.blocks[0]
        else:
            pts = np.concatenate([b[0] for b in self.blocks])
            kinds = np.concatenate([b[1] for b in self.blocks])
        self.blocks = [(pts, kinds)]
        pts = pts.reshape(-1, 4, 2)
        lines, quads = kinds == _LINE, kinds == _QUAD
        if lines.any():
            pts[lines] = bezier.line_to_cubic(pts[lines, 0], pts[lines, 3])
        if quads.any():
            pts[quads] = bezier.quad_to_cubic(pts[quads, 0], pts[quads, 1], pts[quads, 3])
        for _, end, _, start in self.spans:
            if start is not None:
                pts[end - 1, 3] = start
        return pts

    def build(self, result: ParsedPath) -> None:
        """The sub-paths into ``result``: zero-length segments dropped (one kept when the
        sub-path has nothing else), closed when Z or when the end meets the start exactly."""
        if not self.spans:
            return
        pts = self._points()
        degenerate = np.all(pts == pts[:, :1], axis=(1, 2))
        for begin, end, closepath, _ in self.spans:
            keep = np.flatnonzero(~degenerate[begin:end]) + begin
            if not len(keep):
                result.zero_length += end - begin - 1
                result.subpaths.append(SubPath(pts[begin:begin + 1].copy(), closepath, closepath))
                continue
            result.zero_length += end - begin - len(keep)
            sub = pts[begin:end].copy() if len(keep) == end - begin else pts[keep]
            closed = closepath or bool((pts[keep[0], 0] == pts[keep[-1], 3]).all())
            result.subpaths.append(SubPath(sub, closed, closepath))


#: Argument texts longer than this are checked by :meth:`_PathParser._long_run`.
_LONG_ARGS = 4096
#: ``L`` runs of at least this many numbers are converted in one numpy step.
_VECTOR_RUN = 64


class _PathParser:
    """One run of :func:`parse_path`: the cursor, the builder, the current point and the
    control point that ``S`` / ``T`` reflect. Each command letter has one method."""

    def __init__(self, d: str, element: str, tolerance: float):
        self.rd = _Reader(d, element)
        self.result = ParsedPath([])
        self.b = _Builder()
        self.tolerance = tolerance
        self.cur = (0.0, 0.0)
        self.last_ctrl = (0.0, 0.0)
        self.last_kind = ""  # "C" or "Q" when the previous segment was one (S / T reflect)
        self.steps = {"M": self.moveto, "L": self.lineto, "H": self.lineto, "V": self.lineto,
                      "C": self.curveto, "S": self.curveto, "Q": self.quadto, "T": self.quadto}

    def parse(self) -> ParsedPath:
        """Split the data at command letters (one regular-expression call), then run each
        command on its numbers; text that is neither is reported by :meth:`_bad_arguments`."""
        rd = self.rd
        parts = _SPLIT_RE.split(rd.d)
        if _SEPARATORS_RE.fullmatch(parts[0]) is None or len(parts) < 2 \
                or parts[1] not in ("M", "m"):
            if _SEPARATORS_RE.fullmatch(rd.d):
                return self.result
            raise rd.error("a moveto 'M' or 'm' first")
        pos = len(parts[0])
        for i in range(1, len(parts), 2):
            cmd, args = parts[i], parts[i + 1]
            pos += 1
            upper = cmd.upper()
            if upper == "Z":
                self.closepath()
                if _SEPARATORS_RE.fullmatch(args) is None:
                    rd.pos = pos
                    rd.skip()
                    raise rd.error("a command after 'Z'")
            elif upper == "A":
                rd.pos = pos
                self.arcto(cmd)
                if _SEPARATORS_RE.fullmatch(rd.d, rd.pos, pos + len(args)) is None:
                    raise self._bad_arguments(cmd, rd.pos, reread=False)
            else:
                self.steps[upper](upper, cmd.islower(), self._numbers(cmd, args, pos))
            pos += len(args)
        self.b.finish(closepath=False)
        self.b.build(self.result)
        return self.result

    def _numbers(self, cmd: str, args: str, pos: int) -> list[float]:
        """The numbers of command ``cmd`` from its argument text at ``pos`` (fast path)."""
        arity = _ARGS[cmd.upper()]
        if len(args) > _LONG_ARGS:
            values = self._long_run(args)
            if values is not None and values and len(values) % arity == 0 \
                    and all(map(math.isfinite, values)):
                return values
            raise self._bad_arguments(cmd, pos)
        run = _RUN_RE.match(args)  # greedy and never backtracks: linear on any input
        if run is not None and _SEPARATORS_RE.fullmatch(args, run.end()) is not None:
            values = [float(t) for t in NUMBER_RE.findall(args, 0, run.end())]
            if values and len(values) % arity == 0 and all(map(math.isfinite, values)):
                return values
        raise self._bad_arguments(cmd, pos)

    @staticmethod
    def _long_run(args: str) -> list[float] | None:
        """The numbers of a long argument text, or None when it is not numbers and
        separators only: the same language as ``_RUN_RE`` (a separator cannot start a
        number, so both read the same tokens), checked on the distinct separators only."""
        tokens = NUMBER_RE.findall(args)
        # Fast check: every character outside the numbers is ASCII white space or a comma, and
        # no separator holds two commas — then every separator matches COMMA_WSP. Anything else
        # (Unicode spaces, stray text) takes the exact check on the distinct separators.
        outside = len(args) - sum(map(len, tokens))
        if outside != len(args) - len(args.translate(_ASCII_SEPARATORS)) \
                or _TWO_COMMAS_RE.search(args) is not None:
            seps = set(NUMBER_RE.split(args))
            if not all(_SEPARATORS_RE.fullmatch(sep) for sep in seps):
                return None
        return [float(t) for t in tokens]

    def _bad_arguments(self, cmd: str, pos: int, reread: bool = True) -> SvgError:
        """The error for bad text at ``pos`` after ``cmd``; ``reread`` reads the numbers from
        there again one run at a time (raising for a short or non-finite run)."""
        rd = self.rd
        rd.pos = pos
        if reread:
            rd.numbers(cmd, _ARGS[cmd.upper()])
        rd.skip()
        return rd.error("a path command or number", cmd)

    def moveto(self, _upper: str, rel: bool, v: list[float]) -> None:
        """``M x y`` starts a sub-path; further pairs are implicit line-tos."""
        x, y = (v[0] + self.cur[0], v[1] + self.cur[1]) if rel else (v[0], v[1])
        self.b.finish(closepath=False)
        self.b.start = self.cur = (x, y)
        self.lineto("L", rel, v[2:])

    def lineto(self, upper: str, rel: bool, v: list[float]) -> None:
        """``L x y``, ``H x``, ``V y`` (and their repeats) as lines."""
        x, y = self.cur
        step = 2 if upper == "L" else 1
        if upper == "L" and len(v) >= _VECTOR_RUN:
            self._line_run(rel, v)
            return
        for i in range(0, len(v), step):
            if upper == "L":
                nx, ny = (v[i] + x, v[i + 1] + y) if rel else (v[i], v[i + 1])
            elif upper == "H":
                nx, ny = (v[i] + x if rel else v[i]), y
            else:
                nx, ny = x, (v[i] + y if rel else v[i])
            self.b.line(x, y, nx, ny)
            x, y = nx, ny
        self.result.segments["line"] += len(v) // step
        self.cur = (x, y)
        self.last_kind = ""

    def _line_run(self, rel: bool, v: list[float]) -> None:
        """A long ``L``/``l`` run in numpy: the same points as the loop of :meth:`lineto`
        (``np.add.accumulate`` adds in order, like the loop)."""
        xy = np.empty((len(v) // 2 + 1, 2))
        xy[0] = self.cur
        xy[1:] = np.asarray(v, dtype=np.float64).reshape(-1, 2)
        if rel:
            np.add.accumulate(xy, axis=0, out=xy)
        self.b.lines(xy)
        self.result.segments["line"] += len(v) // 2
        self.cur = (float(xy[-1, 0]), float(xy[-1, 1]))
        self.last_kind = ""

    def _reflected(self, kind: str) -> tuple[float, float]:
        """The control point ``S`` (kind ``"C"``) or ``T`` (``"Q"``) implies: the previous one
        reflected about the current point when the previous segment was of that kind, else
        the current point (SVG 1.1 §8.3.6, §8.3.7)."""
        x, y = self.cur
        if self.last_kind != kind:
            return x, y
        return 2 * x - self.last_ctrl[0], 2 * y - self.last_ctrl[1]

    def curveto(self, upper: str, rel: bool, v: list[float]) -> None:
        """``C x1 y1 x2 y2 x y``; ``S x2 y2 x y`` reflects the previous second control point."""
        n = 6 if upper == "C" else 4
        for i in range(0, len(v), n):
            x, y = self.cur
            ox, oy = (x, y) if rel else (0.0, 0.0)
            g = v[i:i + n]
            if upper == "C":
                c1 = (g[0] + ox, g[1] + oy)
                g = g[2:]
            else:
                c1 = self._reflected("C")
            c2, p = (g[0] + ox, g[1] + oy), (g[2] + ox, g[3] + oy)
            self.b.cubic(x, y, *c1, *c2, *p)
            self.cur, self.last_ctrl, self.last_kind = p, c2, "C"
        self.result.segments["cubic"] += len(v) // n

    def quadto(self, upper: str, rel: bool, v: list[float]) -> None:
        """``Q x1 y1 x y``; ``T x y`` reflects the previous quadratic control point."""
        n = 4 if upper == "Q" else 2
        for i in range(0, len(v), n):
            x, y = self.cur
            ox, oy = (x, y) if rel else (0.0, 0.0)
            if upper == "Q":
                q, p = (v[i] + ox, v[i + 1] + oy), (v[i + 2] + ox, v[i + 3] + oy)
            else:
                q = self._reflected("Q")
                p = (v[i] + ox, v[i + 1] + oy)
            self.b.quad(x, y, *q, *p)
            self.cur, self.last_ctrl, self.last_kind = p, q, "Q"
        self.result.segments["quad"] += len(v) // n

    def arcto(self, cmd: str) -> None:
        """``A rx ry rotation large-arc sweep x y`` (and repeats; flags may be packed)."""
        rd, rel = self.rd, cmd.islower()
        tag = cmd
        while True:
            rx, ry, rot = rd.number(tag), rd.number(tag), rd.number(tag)
            large, sweep = rd.flag(tag), rd.flag(tag)
            x, y = rd.number(tag), rd.number(tag)
            if rel:
                x, y = x + self.cur[0], y + self.cur[1]
            self.b.cubics(arc_to_cubics(self.cur, rx, ry, rot, large, sweep, (x, y),
                                        self.tolerance))
            self.result.segments["arc"] += 1
            self.cur = (x, y)
            self.last_kind = ""
            if not rd.starts_number():
                return
            tag = f"{cmd} (repeated)"

    def closepath(self) -> None:
        """``Z``: snap onto the start when already there (within 1e-9), else a closing line."""
        b = self.b
        if b.drawing():
            (x, y), (sx, sy) = self.cur, b.start
            near = max(abs(x - sx), abs(y - sy)) <= 1e-9 * max(1.0, abs(sx), abs(sy))
            if not near:
                b.line(x, y, sx, sy)
                self.result.segments["line"] += 1
            b.finish(closepath=True, snap=near)
        self.cur = b.start
        self.last_kind = ""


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

    Cost: linear in the length of ``d``, about 3 µs per command (see the module docstring).
    """
    if d is None or not d.strip():
        return ParsedPath([])
    result = _PathParser(d, element, tolerance).parse()
    for sub in result.subpaths:
        if not np.isfinite(sub.points).all():
            raise SvgError(f"bad path data in {element}: coordinates overflow to infinity")
    return result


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
        f = format_numbers(P, digits)
        parts = [f"M{f[0]},{f[1]}"]
        # A curve that does not start where the previous one ended (free joints can let the
        # solver open a gap) is bridged by a line so that fills stay one region.
        gap = np.abs(P[1:, 0] - P[:-1, 3]).max(axis=-1) > 1e-9 * max(1.0, float(np.abs(P).max()))
        if not gap.any():
            parts.extend(["C%s,%s %s,%s %s,%s" % tuple(f[j + 2:j + 8])
                          for j in range(0, 8 * len(P), 8)])
        else:
            for i in range(len(P)):
                j = 8 * i
                if i > 0 and gap[i - 1]:
                    parts.append(f"L{f[j]},{f[j + 1]}")
                parts.append("C%s,%s %s,%s %s,%s" % tuple(f[j + 2:j + 8]))
        if closepath:
            parts.append("Z")
        out.append(" ".join(parts))
    return " ".join(out)
