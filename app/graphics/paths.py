"""Qt path primitives shared by the canvas, the drag renderer and the onion skin.

Path items are rebuilt from the control points on every drag step, so building a
``QPainterPath`` is the hot loop: :class:`PathBuilder` writes every element's path in Qt's
``QDataStream`` format from numpy in one vectorised pass and deserialises it (about 3× faster
than calling ``moveTo``/``cubicTo`` per curve from Python). ``ART_Z_STEP`` is the z order of the
art that the canvas items, drag clusters and drag layers share.
"""
from __future__ import annotations

import numpy as np
from PySide6.QtCore import QByteArray, QDataStream, Qt
from PySide6.QtGui import QColor, QPainterPath, QPen

_REC = np.dtype([("t", ">i4"), ("x", ">f8"), ("y", ">f8")])
MOVE, LINE, CURVE, CURVE_DATA = 0, 1, 2, 3


class PathBuilder:
    """Builds one QPainterPath per element from control points (S,4,2) in one numpy pass.

    Parameters
    ----------
    offsets : (nsplines+1,) int array — curves of spline i are offsets[i]:offsets[i+1]
    closed : (nsplines,) bool
    element_of_spline : (nsplines,) int — splines of one element are contiguous
    n_elements : int
    evenodd : (n_elements,) bool — fill rule per element
    """

    def __init__(self, offsets, closed, element_of_spline, n_elements: int, evenodd):
        o = np.asarray(offsets, dtype=np.int64)
        closed = np.asarray(closed, dtype=bool)
        eos = np.asarray(element_of_spline, dtype=np.int64)
        self.n_elements = int(n_elements)
        idx, types, spline_start = [], [], []
        pos = 0
        starts = np.zeros(self.n_elements + 1, dtype=np.int64)
        counts = np.zeros(self.n_elements, dtype=np.int64)
        last_sub = np.zeros(self.n_elements, dtype=np.int64)
        for i in range(len(o) - 1):
            a, b = int(o[i]), int(o[i + 1])
            if b <= a:
                continue
            e = int(eos[i])
            c = np.arange(a, b)
            rec = [np.array([a * 4])]
            t = [np.array([MOVE])]
            rec.append((c[:, None] * 4 + np.array([1, 2, 3])[None]).ravel())
            t.append(np.tile([CURVE, CURVE_DATA, CURVE_DATA], b - a))
            if closed[i]:
                rec.append(np.array([a * 4]))
                t.append(np.array([LINE]))
            r = np.concatenate(rec)
            last_sub[e] = counts[e]
            counts[e] += len(r)
            idx.append(r)
            types.append(np.concatenate(t))
            spline_start.append(pos)
            pos += len(r)
        self.index = np.concatenate(idx) if idx else np.zeros(0, dtype=np.int64)
        self.records = np.empty(len(self.index), dtype=_REC)
        self.records["t"] = np.concatenate(types) if types else []
        starts[1:] = np.cumsum(counts)
        self.starts = starts
        self._evenodd = np.asarray(evenodd, dtype=bool)
        self._last_sub = last_sub
        self._frame(counts)
        self.curve_count = int(o[-1])

    def _frame(self, counts: np.ndarray) -> None:
        """Each element's stream head (its record count) and tail (where its last sub-path
        starts, its fill rule)."""
        self._heads = [np.array([counts[e]], ">i4").tobytes() for e in range(self.n_elements)]
        self._tails = [np.array([self._last_sub[e], 0 if self._evenodd[e] else 1],
                                ">i4").tobytes() for e in range(self.n_elements)]

    def coarsened(self, flat: np.ndarray) -> "PathBuilder":
        """A builder of the same paths with each curve where ``flat`` (S,) bool is True drawn
        as the line between its end points (a drag frame's level of detail: a curve whose
        inner control points lie within d of that line lies within d of it)."""
        flat = np.asarray(flat, dtype=bool)
        if flat.shape != (self.curve_count,):
            raise ValueError(f"flat must be ({self.curve_count},), got {flat.shape}")
        t = self.records["t"]
        curve_row = (t == CURVE) | (t == CURVE_DATA)
        c = self.index // 4
        on_flat = curve_row & flat[np.minimum(c, max(self.curve_count - 1, 0))] \
            if self.curve_count else curve_row
        last = self.index % 4 == 3
        keep = ~on_flat | last
        out = object.__new__(PathBuilder)
        out.n_elements, out.curve_count = self.n_elements, self.curve_count
        out.index = self.index[keep]
        out.records = self.records[keep]
        out.records["t"][(on_flat & last)[keep]] = LINE
        kept = np.r_[0, np.cumsum(keep)]
        out.starts = kept[self.starts]
        out._evenodd = self._evenodd
        out._last_sub = kept[self.starts[:-1] + self._last_sub] - out.starts[:-1]
        out._frame(np.diff(out.starts))
        return out

    def build(self, points: np.ndarray, elements=None) -> list[QPainterPath]:
        """Paths for all elements, or for the element indices ``elements`` (in that order);
        an empty path for elements without curves. Cost ~5 µs/element + ~0.15 µs/curve."""
        P = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        st, sz = self.starts, _REC.itemsize
        if elements is None:
            xy = P[self.index]
            self.records["x"] = xy[:, 0]
            self.records["y"] = xy[:, 1]
            raw, base = self.records.tobytes(), np.zeros(self.n_elements + 1, dtype=np.int64)
        else:   # a few elements (a drag frame): fill only their records
            elements = [int(e) for e in elements]
            rows = np.concatenate([np.arange(st[e], st[e + 1]) for e in elements]) \
                if elements else np.zeros(0, dtype=np.int64)
            rec = self.records[rows]
            xy = P[self.index[rows]]
            rec["x"], rec["y"] = xy[:, 0], xy[:, 1]
            raw = rec.tobytes()
            base = np.zeros(self.n_elements + 1, dtype=np.int64)   # record e starts at row 0 …
            at = 0
            for e in elements:                                    # … of its slice in ``rec``
                base[e] = st[e] - at
                at += st[e + 1] - st[e]
        out = []
        for e in (range(self.n_elements) if elements is None else elements):
            path = QPainterPath()
            a, b = st[e] - base[e], st[e + 1] - base[e]
            if b > a:
                ds = QDataStream(QByteArray(self._heads[e] + raw[a * sz:b * sz] + self._tails[e]))
                ds >> path
            out.append(path)
        return out


#: z of element i's item is ``i · ART_Z_STEP`` (document order; its drag cluster item and a drag
#: layer standing in for a run from element a sit at ``a`` and ``a − ½`` steps).
ART_Z_STEP = 1e-6


def polyline_path(curves: np.ndarray) -> QPainterPath:
    """One path of many polylines (c,q,2) (e.g. the sampled LBS target)."""
    path = QPainterPath()
    c, q = curves.shape[:2]
    if c == 0:
        return path
    rec = np.empty((c, q), dtype=_REC)
    rec["t"] = LINE
    rec["t"][:, 0] = MOVE
    rec["x"], rec["y"] = curves[..., 0], curves[..., 1]
    data = np.array([c * q], ">i4").tobytes() + rec.tobytes() + \
        np.array([(c - 1) * q, 1], ">i4").tobytes()
    QDataStream(QByteArray(data)) >> path
    return path


def cosmetic_pen(color: QColor, width: float = 1.0, style=Qt.SolidLine) -> QPen:
    pen = QPen(color, width, style)
    pen.setCosmetic(True)
    return pen
