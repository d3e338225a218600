"""Canvas items: the art paths, handles, the rotate/scale ring, joint badges and overlays.

All items live under one root item whose transform is the document's viewBox transform, so
their coordinates are SVG *user* coordinates — the same as the control points and the handles.
Handles, the ring and the badges are drawn at a fixed size on screen at any zoom
(``ItemIgnoresTransformations``, or painting in device space).

Path items are rebuilt from the control points on every drag step, so building a
``QPainterPath`` is the hot loop: :class:`PathBuilder` writes every element's path in Qt's
``QDataStream`` format from numpy in one vectorised pass and deserialises it (about 3× faster
than calling ``moveTo``/``cubicTo`` per curve from Python).
"""
from __future__ import annotations

import math

import numpy as np
from PySide6.QtCore import QByteArray, QDataStream, QLineF, QPointF, QRectF, Qt
from PySide6.QtGui import QBrush, QColor, QFont, QPainter, QPainterPath, QPen, QPolygonF
from PySide6.QtWidgets import QGraphicsItem, QGraphicsPathItem

_REC = np.dtype([("t", ">i4"), ("x", ">f8"), ("y", ">f8")])
MOVE, LINE, CURVE, CURVE_DATA = 0, 1, 2, 3

#: Badge colours by joint kind (pinned joints get a dark square outline on top).
JOINT_COLORS = {"C0": QColor("#f39c12"), "C1": QColor("#27ae60"), "G1": QColor("#2e86de"),
                "A": QColor("#8e44ad"), "free": QColor("#95a5a6")}
HANDLE_RADIUS = 7.0
RING_RADIUS = 46.0
KNOB_RADIUS = 6.0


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


def make_art_item(paint, parent: QGraphicsItem) -> QGraphicsPathItem:
    """A path item styled by an :class:`app.style.Paint`."""
    item = QGraphicsPathItem(parent)
    item.setBrush(paint.brush if paint.brush is not None else QBrush(Qt.NoBrush))
    item.setPen(paint.pen if paint.pen is not None else QPen(Qt.NoPen))
    item.setOpacity(paint.opacity)
    item.setFlag(QGraphicsItem.ItemIsSelectable, False)
    item.setAcceptedMouseButtons(Qt.NoButton)
    return item


class HandleItem(QGraphicsItem):
    """A handle (pin) at a fixed on-screen size: white disc, accent outline; filled if selected."""

    def __init__(self, index: int, parent: QGraphicsItem | None = None):
        super().__init__(parent)
        self.index = index
        self.selected = False
        self.setFlag(QGraphicsItem.ItemIgnoresTransformations, True)
        self.setAcceptedMouseButtons(Qt.NoButton)  # the view does the hit testing
        self.setZValue(100)

    def boundingRect(self) -> QRectF:
        r = HANDLE_RADIUS + 3
        return QRectF(-r, -r, 2 * r, 2 * r)

    def paint(self, painter: QPainter, option, widget=None) -> None:
        painter.setRenderHint(QPainter.Antialiasing, True)
        accent = QColor("#e67e22") if self.selected else QColor("#1f5fbf")
        painter.setPen(QPen(QColor(255, 255, 255, 220), 4.0))
        painter.setBrush(Qt.NoBrush)
        painter.drawEllipse(QPointF(0, 0), HANDLE_RADIUS, HANDLE_RADIUS)
        painter.setPen(QPen(accent, 2.0))
        painter.setBrush(QBrush(accent if self.selected else QColor(255, 255, 255)))
        painter.drawEllipse(QPointF(0, 0), HANDLE_RADIUS, HANDLE_RADIUS)
        painter.setBrush(QBrush(QColor(255, 255, 255) if self.selected else accent))
        painter.setPen(Qt.NoPen)
        painter.drawEllipse(QPointF(0, 0), 2.0, 2.0)


class RingItem(QGraphicsItem):
    """Rotate/scale control around the selected handle: a ring, a round rotate knob on it
    (at the handle's current angle) and a square scale knob (a quarter turn further)."""

    def __init__(self, parent: QGraphicsItem | None = None):
        super().__init__(parent)
        self.angle = 0.0  # radians, the handle's rotation
        self.scale_value = 1.0
        self.setFlag(QGraphicsItem.ItemIgnoresTransformations, True)
        self.setAcceptedMouseButtons(Qt.NoButton)
        self.setZValue(99)

    @staticmethod
    def knob_offsets(angle: float) -> tuple[np.ndarray, np.ndarray]:
        """Screen-pixel offsets (2,) of the rotate and scale knobs from the handle centre."""
        rot = RING_RADIUS * np.array([math.sin(angle), -math.cos(angle)])  # "up" at angle 0
        sca = RING_RADIUS * np.array([math.cos(angle), math.sin(angle)])   # "right"
        return rot, sca

    def boundingRect(self) -> QRectF:
        r = RING_RADIUS + KNOB_RADIUS + 4
        return QRectF(-r, -r, 2 * r, 2 * r)

    def paint(self, painter: QPainter, option, widget=None) -> None:
        painter.setRenderHint(QPainter.Antialiasing, True)
        pen = QPen(QColor(30, 30, 30, 150), 1.0, Qt.DashLine)
        painter.setPen(pen)
        painter.setBrush(Qt.NoBrush)
        painter.drawEllipse(QPointF(0, 0), RING_RADIUS, RING_RADIUS)
        rot, sca = self.knob_offsets(self.angle)
        painter.setPen(QPen(QColor(30, 30, 30, 150), 1.0))
        painter.drawLine(QPointF(0, 0), QPointF(*rot))
        painter.setPen(QPen(QColor("#1f5fbf"), 1.5))
        painter.setBrush(QBrush(QColor(255, 255, 255)))
        painter.drawEllipse(QPointF(*rot), KNOB_RADIUS, KNOB_RADIUS)
        painter.setBrush(QBrush(QColor("#1f5fbf")))
        painter.drawRect(QRectF(sca[0] - KNOB_RADIUS + 1, sca[1] - KNOB_RADIUS + 1,
                                2 * KNOB_RADIUS - 2, 2 * KNOB_RADIUS - 2))
        painter.setPen(QPen(QColor(20, 20, 20)))
        painter.setFont(QFont("Sans", 8))
        painter.drawText(QPointF(sca[0] + 9, sca[1] + 4), f"×{self.scale_value:.2f}")


class DeviceSpaceItem(QGraphicsItem):
    """Base for overlays that draw many fixed-size marks: points (q,2) in user coordinates are
    mapped to device pixels with numpy inside ``paint`` (one transform, no per-point items)."""

    PAD_PX = 12.0

    def __init__(self, parent: QGraphicsItem | None = None):
        super().__init__(parent)
        self._rect = QRectF()
        self.setAcceptedMouseButtons(Qt.NoButton)

    def _set_extent(self, pts: np.ndarray) -> None:
        self.prepareGeometryChange()
        if len(pts) == 0:
            self._rect = QRectF()
            return
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        pad = max(float((hi - lo).max()) * 0.05, 1e-3)
        self._rect = QRectF(lo[0] - pad, lo[1] - pad, hi[0] - lo[0] + 2 * pad,
                            hi[1] - lo[1] + 2 * pad)

    def boundingRect(self) -> QRectF:
        return self._rect

    @staticmethod
    def to_device(painter: QPainter, pts: np.ndarray) -> np.ndarray:
        t = painter.worldTransform()
        x, y = pts[:, 0], pts[:, 1]
        return np.column_stack([t.m11() * x + t.m21() * y + t.dx(),
                                t.m12() * x + t.m22() * y + t.dy()])


class JointBadgesItem(DeviceSpaceItem):
    """Joint badges coloured by kind; pinned joints get a dark square frame."""

    SIZE = 5.0

    def __init__(self, parent: QGraphicsItem | None = None):
        super().__init__(parent)
        self.positions = np.zeros((0, 2))
        self.kinds: list[str] = []
        self.pinned = np.zeros(0, dtype=bool)
        self.setZValue(90)

    def set_joints(self, positions: np.ndarray, kinds: list[str], pinned) -> None:
        self.positions = np.asarray(positions, dtype=np.float64).reshape(-1, 2)
        self.kinds = list(kinds)
        self.pinned = np.asarray(pinned, dtype=bool)
        self._set_extent(self.positions)
        self.update()

    def paint(self, painter: QPainter, option, widget=None) -> None:
        if len(self.positions) == 0:
            return
        d = self.to_device(painter, self.positions)
        painter.save()
        painter.resetTransform()
        painter.setRenderHint(QPainter.Antialiasing, True)
        r = self.SIZE
        kinds = np.asarray(self.kinds)
        for kind, color in JOINT_COLORS.items():
            sel = np.nonzero(kinds == kind)[0]
            if len(sel) == 0:
                continue
            painter.setPen(QPen(QColor(255, 255, 255), 1.5))
            painter.setBrush(QBrush(color))
            for x, y in d[sel].tolist():
                painter.drawEllipse(QPointF(x, y), r, r)
        pins = np.nonzero(self.pinned)[0]
        if len(pins):
            painter.setPen(QPen(QColor(20, 20, 20), 2.0))
            painter.setBrush(Qt.NoBrush)
            for x, y in d[pins].tolist():
                painter.drawRect(QRectF(x - r - 2, y - r - 2, 2 * r + 4, 2 * r + 4))
        painter.restore()


class ControlPolygonItem(DeviceSpaceItem):
    """Control polygons (P0–P1, P2–P3 handles) and control points of every curve."""

    def __init__(self, parent: QGraphicsItem | None = None):
        super().__init__(parent)
        self.points = np.zeros((0, 4, 2))
        self.setZValue(80)

    def set_points(self, points: np.ndarray) -> None:
        self.points = np.asarray(points, dtype=np.float64)
        self._set_extent(self.points.reshape(-1, 2))
        self.update()

    def paint(self, painter: QPainter, option, widget=None) -> None:
        if len(self.points) == 0:
            return
        d = self.to_device(painter, self.points.reshape(-1, 2)).reshape(-1, 4, 2)
        painter.save()
        painter.resetTransform()
        painter.setPen(QPen(QColor(90, 90, 200, 170), 1.0))
        segs = np.concatenate([d[:, [0, 1]], d[:, [3, 2]]], axis=0).reshape(-1, 4).tolist()
        painter.drawLines([QLineF(a, b, c, e) for a, b, c, e in segs])
        painter.setPen(Qt.NoPen)
        painter.setBrush(QBrush(QColor(90, 90, 200)))
        for x, y in d[:, [1, 2]].reshape(-1, 2).tolist():
            painter.drawEllipse(QPointF(x, y), 2.2, 2.2)
        painter.setBrush(QBrush(QColor(30, 30, 30)))
        for x, y in d[:, 0].tolist():
            painter.drawRect(QRectF(x - 2.5, y - 2.5, 5, 5))
        painter.restore()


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


def colormap(values: np.ndarray) -> np.ndarray:
    """Values in [0,1] (q,) → RGB (q,3) uint8 on a perceptual blue→yellow ramp (viridis-like)."""
    stops = np.array([[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98],
                      [253, 231, 37]], dtype=np.float64)
    v = np.clip(np.nan_to_num(values), 0, 1) * (len(stops) - 1)
    i = np.minimum(v.astype(int), len(stops) - 2)
    f = (v - i)[:, None]
    return (stops[i] * (1 - f) + stops[i + 1] * f).astype(np.uint8)


class MeshFieldItem(QGraphicsItem):
    """A triangle mesh drawn as a colour map of per-vertex values and/or as a wireframe.

    Triangles are flat-shaded with the mean of their vertex values (a few thousand polygons;
    redrawn only when the mesh moves or the values change).
    """

    def __init__(self, parent: QGraphicsItem | None = None, *, wireframe: bool = False):
        super().__init__(parent)
        self.wireframe = wireframe
        self._polys: list[QPolygonF] = []
        self._brushes: list[QBrush] = []
        self._edges = QPainterPath()
        self._rect = QRectF()
        self.setAcceptedMouseButtons(Qt.NoButton)
        self.setOpacity(0.55 if not wireframe else 0.6)
        self.setZValue(50 if not wireframe else 60)

    def set_mesh(self, V: np.ndarray, F: np.ndarray, values: np.ndarray | None = None) -> None:
        self.prepareGeometryChange()
        V = np.asarray(V, dtype=np.float64)
        F = np.asarray(F, dtype=np.int64)
        if len(V) == 0 or len(F) == 0:
            self._polys, self._brushes, self._edges, self._rect = [], [], QPainterPath(), QRectF()
            self.update()
            return
        lo, hi = V.min(axis=0), V.max(axis=0)
        self._rect = QRectF(lo[0], lo[1], hi[0] - lo[0], hi[1] - lo[1])
        tri = V[F]
        if self.wireframe:
            E = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
            E = np.unique(np.sort(E, axis=1), axis=0)
            self._edges = polyline_path(V[E])
            self._polys, self._brushes = [], []
        else:
            vals = np.asarray(values, dtype=np.float64)[F].mean(axis=1)
            rgb = colormap(vals)
            cache: dict[tuple, QBrush] = {}
            self._brushes = []
            for c in map(tuple, (rgb // 8 * 8).tolist()):  # quantised: few distinct brushes
                b = cache.get(c)
                if b is None:
                    b = cache[c] = QBrush(QColor(*c))
                self._brushes.append(b)
            self._polys = [QPolygonF([QPointF(a, b), QPointF(c, d), QPointF(e, f)])
                           for a, b, c, d, e, f in tri.reshape(-1, 6).tolist()]
        self.update()

    def boundingRect(self) -> QRectF:
        return self._rect

    def paint(self, painter: QPainter, option, widget=None) -> None:
        if self.wireframe:
            painter.setPen(cosmetic_pen(QColor(40, 40, 40), 0.6))
            painter.setBrush(Qt.NoBrush)
            painter.drawPath(self._edges)
            return
        painter.setRenderHint(QPainter.Antialiasing, False)  # no seams between triangles
        for poly, brush in zip(self._polys, self._brushes):
            painter.setPen(QPen(brush.color(), 0))
            painter.setBrush(brush)
            painter.drawPolygon(poly)


class CurveErrorItem(QGraphicsItem):
    """Each curve stroked in a colour for its fit error (green = 0 → red ≥ scale)."""

    BINS = 8

    def __init__(self, parent: QGraphicsItem | None = None):
        super().__init__(parent)
        self._paths: list[tuple[QPen, QPainterPath]] = []
        self._rect = QRectF()
        self.max_error = 0.0
        self.setAcceptedMouseButtons(Qt.NoButton)
        self.setZValue(70)

    def set_errors(self, points: np.ndarray, errors: np.ndarray, scale: float) -> None:
        self.prepareGeometryChange()
        points = np.asarray(points, dtype=np.float64)
        errors = np.asarray(errors, dtype=np.float64)
        self.max_error = float(errors.max()) if len(errors) else 0.0
        t = np.linspace(0, 1, 12)
        from splineskin.core.geometry import bezier
        samples = bezier.evaluate(points, t)
        b = np.minimum((np.clip(errors / max(scale, 1e-12), 0, 1) * self.BINS).astype(int),
                       self.BINS - 1)
        self._paths = []
        for k in range(self.BINS):
            sel = np.nonzero(b == k)[0]
            if len(sel) == 0:
                continue
            f = k / (self.BINS - 1)
            color = QColor.fromHsvF((1 - f) * 0.33, 0.9, 0.85)
            self._paths.append((cosmetic_pen(color, 2.5), polyline_path(samples[sel])))
        if len(points):
            flat = points.reshape(-1, 2)
            lo, hi = flat.min(axis=0), flat.max(axis=0)
            self._rect = QRectF(lo[0], lo[1], hi[0] - lo[0], hi[1] - lo[1])
        self.update()

    def boundingRect(self) -> QRectF:
        return self._rect

    def paint(self, painter: QPainter, option, widget=None) -> None:
        painter.setBrush(Qt.NoBrush)
        for pen, path in self._paths:
            painter.setPen(pen)
            painter.drawPath(path)


#: Drawable SVG content the solver does not deform (drawn as a static backdrop).
STATIC_TAGS = frozenset({"text", "image", "use", "foreignObject"})


def static_backdrop_svg(source) -> bytes | None:
    """The drawing with every deformable element hidden, or None if nothing else is drawn.

    Text, images and ``<use>`` copies are not deformed (they survive the export untouched);
    the editor shows them as they render, from this variant of the file. ``source`` is a
    loaded :class:`core.svgdoc.Document`; its tree is restored before returning.
    """
    from xml.etree import ElementTree as ET

    root = getattr(source, "root", None)
    if root is None:
        return None
    if not any(el.tag.rsplit("}", 1)[-1] in STATIC_TAGS for el in root.iter()
               if isinstance(el.tag, str)):
        return None
    # hide the art (and what clones draw); text and images stay, their boxes are only proxies
    saved = [(ref.node, ref.node.get("display")) for ref in source.elements
             if ref.role in ("art", "clone")]
    try:
        for node, _ in saved:
            node.set("display", "none")
        ET.register_namespace("", "http://www.w3.org/2000/svg")
        ET.register_namespace("xlink", "http://www.w3.org/1999/xlink")
        return ET.tostring(root, encoding="utf-8")
    finally:
        for node, old in saved:
            if old is None:
                node.attrib.pop("display", None)
            else:
                node.set("display", old)
