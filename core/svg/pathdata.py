"""SVG path data (``d``) → cubic Bézier sub-paths, and cubics → path data.

Everything becomes cubics: a line A→B is ``(A, A+(B−A)/3, A+2(B−A)/3, B)`` (never zero-length
handles, :func:`splineskin.core.geometry.bezier.line_to_cubic`), quadratics are raised exactly,
elliptical arcs are split into pieces of at most 90° (more when the radius is large, so that
the cubic stays within ``tolerance`` of the true arc, see
:func:`splineskin.core.svg.arcs.arc_to_cubics`). Numbers and separators follow
:mod:`splineskin.core.svg.numbers`.

This module owns what each command means (:func:`parse_path`, one method per command letter)
and the writing of cubics as path data (:func:`format_path`); the tokenizer and its errors are
:mod:`splineskin.core.svg.pathtokens`, the sub-path types and the closing rules below
:mod:`splineskin.core.svg.subpaths`, the arcs :mod:`splineskin.core.svg.arcs`.

Rules (SVG 1.1 §8.3 plus the project's conventions):

- relative commands, H/V/S/T and repeated implicit commands work; the pairs after ``M``/``m``
  are implicit line-tos;
- a ``Z`` whose current point equals the sub-path start (within 1e-9 relative) adds nothing — the
  last point is snapped onto the start — otherwise it adds a closing line;
- a sub-path is *closed* when it ends with ``Z`` or when its last point equals its first point
  exactly (the reference implementation's rule: Illustrator writes closed outlines without
  ``Z``); :attr:`~splineskin.core.svg.subpaths.SubPath.closepath` records whether the source
  had the ``Z``;
- zero-length segments (all four control points equal) are dropped unless the sub-path has
  nothing else, then one degenerate curve is kept so the element still round-trips;
- a sub-path of a lone ``M`` (or ``M … Z`` without segments) draws nothing and is dropped.

Errors are :class:`splineskin.core.errors.SvgError` naming the element and quoting the bad
token. Every regular expression of the parser matches without backtracking blow-up, so bad
data of any length is rejected in linear time.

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

import numpy as np

from splineskin.core.errors import SvgError
from splineskin.core.svg.arcs import ARC_TOLERANCE, ArcBudget, arc_to_cubics
from splineskin.core.svg.numbers import NUMBER_RE, format_numbers
from splineskin.core.svg.pathtokens import (ARGS, LONG_ARGS, RUN_RE, SEPARATORS_RE, SPLIT_RE,
                                            PathReader, long_run_numbers)
from splineskin.core.svg.subpaths import ParsedPath, SubPathBuilder

#: ``L`` runs of at least this many numbers are converted in one numpy step.
_VECTOR_RUN = 64


class _PathParser:
    """One run of :func:`parse_path`: the cursor, the builder, the current point and the
    control point that ``S`` / ``T`` reflect. Each command letter has one method."""

    def __init__(self, d: str, element: str, tolerance: float, budget: ArcBudget | None):
        self.rd = PathReader(d, element)
        self.budget = budget
        self.result = ParsedPath([])
        self.b = SubPathBuilder()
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
        parts = SPLIT_RE.split(rd.d)
        if SEPARATORS_RE.fullmatch(parts[0]) is None or len(parts) < 2 \
                or parts[1] not in ("M", "m"):
            if SEPARATORS_RE.fullmatch(rd.d):
                return self.result
            raise rd.error("a moveto 'M' or 'm' first")
        pos = len(parts[0])
        for i in range(1, len(parts), 2):
            cmd, args = parts[i], parts[i + 1]
            pos += 1
            upper = cmd.upper()
            if upper == "Z":
                self.closepath()
                if SEPARATORS_RE.fullmatch(args) is None:
                    rd.pos = pos
                    rd.skip()
                    raise rd.error("a command after 'Z'")
            elif upper == "A":
                rd.pos = pos
                self.arcto(cmd)
                if SEPARATORS_RE.fullmatch(rd.d, rd.pos, pos + len(args)) is None:
                    raise self._bad_arguments(cmd, rd.pos, reread=False)
            else:
                self.steps[upper](upper, cmd.islower(), self._numbers(cmd, args, pos))
            pos += len(args)
        self.b.finish(closepath=False)
        self.b.build(self.result)
        return self.result

    def _numbers(self, cmd: str, args: str, pos: int) -> list[float]:
        """The numbers of command ``cmd`` from its argument text at ``pos`` (fast path)."""
        arity = ARGS[cmd.upper()]
        if len(args) > LONG_ARGS:
            values = long_run_numbers(args)
            if values is not None and values and len(values) % arity == 0 \
                    and all(map(math.isfinite, values)):
                return values
            raise self._bad_arguments(cmd, pos)
        run = RUN_RE.match(args)  # greedy and never backtracks: linear on any input
        if run is not None and SEPARATORS_RE.fullmatch(args, run.end()) is not None:
            values = [float(t) for t in NUMBER_RE.findall(args, 0, run.end())]
            if values and len(values) % arity == 0 and all(map(math.isfinite, values)):
                return values
        raise self._bad_arguments(cmd, pos)

    def _bad_arguments(self, cmd: str, pos: int, reread: bool = True) -> SvgError:
        """The error for bad text at ``pos`` after ``cmd``; ``reread`` reads the numbers from
        there again one run at a time (raising for a short or non-finite run)."""
        rd = self.rd
        rd.pos = pos
        if reread:
            rd.numbers(cmd, ARGS[cmd.upper()])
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
                                        self.tolerance, self.budget))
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
               tolerance: float = ARC_TOLERANCE, budget: ArcBudget | None = None) -> ParsedPath:
    """Parse SVG path data into cubic sub-paths (local coordinates).

    Parameters
    ----------
    d : str or None
        The ``d`` attribute; ``None`` or blank gives no sub-paths (SVG: rendering disabled).
    element : str
        How errors name the element, e.g. ``"<path id='leaf'>"``.
    tolerance : float
        Largest allowed distance between an arc and its cubics, in local units.
    budget : ArcBudget, optional
        The drawing's budget of arc cubics (:class:`~splineskin.core.svg.arcs.ArcBudget`).

    Returns
    -------
    ParsedPath
        ``subpaths`` with ``points`` (s,4,2) float64; ``segments`` counts line/quad/cubic/arc
        commands as written (before conversion; closing lines count as lines).

    Cost: linear in the length of ``d``, about 3 µs per command (see the module docstring).
    """
    if d is None or not d.strip():
        return ParsedPath([])
    result = _PathParser(d, element, tolerance, budget).parse()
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
    for P, closepath in _checked(subpaths):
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


def format_path_compact(subpaths, relative: float = 1e-7) -> str:
    """Short path data for the same cubic sub-paths as :func:`format_path`, for elements
    whose data would be long: every point on a grid of ``relative`` times the sub-paths'
    extent (a power of ten, ``q``), so that each number has only the digits that grid needs;
    relative commands (``c``, ``l``) between points of that grid, so that rounding never
    accumulates; a cubic whose control points lie on its chord, in order, written as ``l``
    (the same points drawn, the same length dashed). Every point moves by at most ``q/√2``.

    >>> P = np.array([[[0, 0], [1, 0], [2, 0], [3, 0]], [[3, 0], [3, 1], [4, 2], [5, 5]]])
    >>> format_path_compact([(P, True)])
    'M0 0l3 0c0 1 1 2 2 5z'
    """
    return "".join(_compact_subpath(P, closepath, relative)
                   for P, closepath in _checked(subpaths))


def _checked(subpaths):
    """(points (s,4,2) float64, closepath) of each sub-path; ValueError for another shape, an
    empty sub-path or a non-finite point."""
    for points, closepath in subpaths:
        P = np.asarray(points, dtype=np.float64)
        if P.ndim != 3 or P.shape[1:] != (4, 2) or len(P) == 0:
            raise ValueError(f"sub-path points must be (s,4,2) with s >= 1, got {P.shape}")
        if not np.isfinite(P).all():
            raise ValueError("sub-path points must be finite, got NaN or infinity")
        yield P, closepath


def _compact_subpath(P: np.ndarray, closepath: bool, relative: float) -> str:
    extent = float(np.ptp(P.reshape(-1, 2), axis=0).max())
    big = float(np.abs(P).max())
    # the grid: relative to the extent, never finer than float64 resolves at this offset
    step = max(relative * extent, 1e-15 * big, 1e-300)
    p = -math.floor(math.log10(step))
    q = 10.0 ** -p
    K = np.rint(P / q).astype(np.int64)                                    # (s,4,2)
    straight = _straight(P, q)
    gap = np.zeros(len(P), dtype=bool)
    gap[1:] = (K[1:, 0] != K[:-1, 3]).any(axis=-1)
    parts = ["M" + " ".join(_decimals(K[0, 0], p))]
    rel_c = (K[:, 1:] - K[:, :1]).reshape(-1, 6)
    rel_l = K[:, 3] - K[:, 0]
    bridge = K[:, 0] - np.roll(K[:, 3], 1, axis=0)
    cs = _decimals(rel_c, p)
    ls = _decimals(rel_l, p)
    bs = _decimals(bridge, p)
    for i in range(len(P)):
        if gap[i]:
            parts.append("l" + " ".join(bs[2 * i:2 * i + 2]))
        if straight[i]:
            parts.append("l" + " ".join(ls[2 * i:2 * i + 2]))
        else:
            parts.append("c" + " ".join(cs[6 * i:6 * i + 6]))
    if closepath:
        parts.append("z")
    return "".join(parts).replace(" -", "-")


def _straight(P: np.ndarray, q: float) -> np.ndarray:
    """(s,) cubics whose control points lie within ``q/2`` of their chord, at chord parameters
    0 ≤ t₁ ≤ t₂ ≤ 1 (so the curve runs along the chord, forwards only)."""
    chord = P[:, 3] - P[:, 0]
    length2 = (chord ** 2).sum(axis=-1)
    ok = length2 > 0
    safe = np.where(ok, length2, 1.0)
    rel = P[:, 1:3] - P[:, :1]                                             # (s,2,2)
    t = (rel * chord[:, None]).sum(axis=-1) / safe[:, None]               # (s,2)
    off = np.abs(rel[..., 0] * chord[:, None, 1] - rel[..., 1] * chord[:, None, 0])
    near = (off <= 0.5 * q * np.sqrt(safe)[:, None]).all(axis=-1)
    return ok & near & (t[:, 0] >= 0) & (t[:, 0] <= t[:, 1]) & (t[:, 1] <= 1)


def _decimals(k: np.ndarray, p: int) -> list[str]:
    """The integers ``k`` (any shape, flattened) times 10⁻ᵖ as short decimals (``.5``, ``-12``)."""
    vals = np.asarray(k).ravel().tolist()
    if p <= 0:
        zeros = "0" * -p
        return [str(v) + zeros if v else "0" for v in vals]
    out = []
    for v in vals:
        if not v:
            out.append("0")
            continue
        s = str(abs(v)).rjust(p + 1, "0")
        whole, frac = s[:-p].lstrip("0"), s[-p:].rstrip("0")
        text = whole + "." + frac if frac else whole
        out.append("-" + text if v < 0 else text)
    return out
