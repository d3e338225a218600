"""Sub-paths as cubics: the value types of parsed path data and the builder that closes them.

Owns the closing rules of path data (SVG 1.1 §8.3 plus the project's conventions, listed in
:mod:`splineskin.core.svg.pathdata`): :class:`SubPathBuilder` collects a path's segments (lines,
quadratics, cubics) and, at the end, converts them to cubics in one numpy step, snaps ends,
drops zero-length segments and decides which sub-paths are closed. :class:`SubPath` (one
sub-path, points (s,4,2)) and :class:`ParsedPath` (all of them and what the source was made of)
are what :func:`~splineskin.core.svg.pathdata.parse_path` and the shapes
(:mod:`splineskin.core.svg.shapes`) return.

Example
-------
>>> b = SubPathBuilder()
>>> b.line(0, 0, 3, 0); b.line(3, 0, 0, 0); b.finish(closepath=False)
>>> result = ParsedPath([]); b.build(result)
>>> result.subpaths[0].points.shape, result.subpaths[0].closed   # it ends where it starts
((2, 4, 2), True)
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from splineskin.core.geometry import bezier

SEGMENT_KINDS = ("line", "quad", "cubic", "arc")


@dataclass(frozen=True)
class SubPath:
    """One sub-path as cubics: ``points`` (s,4,2) float64 in the element's local coordinates."""

    points: np.ndarray
    closed: bool
    closepath: bool = False  # the source ended this sub-path with Z


@dataclass
class ParsedPath:
    """Result of :func:`~splineskin.core.svg.pathdata.parse_path`: the sub-paths and what the source was made of."""

    subpaths: list[SubPath]
    segments: dict[str, int] = field(default_factory=lambda: dict.fromkeys(SEGMENT_KINDS, 0))
    zero_length: int = 0  # zero-length segments dropped


_CUBIC, _LINE, _QUAD = 0, 1, 2


class SubPathBuilder:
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
