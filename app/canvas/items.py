"""Canvas items: the art paths, handles, the rotate/scale ring, joint badges and overlays.

All items live under one root item whose transform is the document's viewBox transform, so
their coordinates are SVG *user* coordinates — the same as the control points and the handles.
Handles, the ring and the badges are drawn at a fixed size on screen at any zoom
(``ItemIgnoresTransformations``, or painting in device space).

Paths are built from control points by :class:`splineskin.app.graphics.paths.PathBuilder`.
"""
from __future__ import annotations

import math

import numpy as np
from PySide6.QtCore import QLineF, QPointF, QRectF, Qt
from PySide6.QtGui import QBrush, QColor, QFont, QPainter, QPainterPath, QPen, QPolygonF, QTransform
from PySide6.QtWidgets import QGraphicsItem, QGraphicsPathItem

from splineskin.app.graphics.paths import cosmetic_pen, polyline_path


#: Badge colours by joint kind (pinned joints get a dark square outline on top).
JOINT_COLORS = {"C0": QColor("#f39c12"), "C1": QColor("#27ae60"), "G1": QColor("#2e86de"),
                "A": QColor("#8e44ad"), "free": QColor("#95a5a6")}
HANDLE_RADIUS = 7.0
RING_RADIUS = 46.0
KNOB_RADIUS = 6.0


class RootItem(QGraphicsItem):
    """Invisible parent carrying the viewBox transform."""

    def __init__(self):
        super().__init__()
        self.setFlag(QGraphicsItem.ItemHasNoContents, True)

    def boundingRect(self) -> QRectF:
        return QRectF()

    def paint(self, painter, option, widget=None) -> None:  # pragma: no cover - no contents
        pass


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
    """A handle at a fixed on-screen size, drawn by its ``kind``: a *pin* is a white disc with an
    accent outline and a centre dot, a *posed* handle (its whole affine given) a square, a
    *starch* handle (stiffens the art, constrains nothing) a dashed diamond; filled if
    selected."""

    def __init__(self, index: int, parent: QGraphicsItem | None = None):
        super().__init__(parent)
        self.index = index
        self.selected = False
        self.kind = "pin"
        self.setFlag(QGraphicsItem.ItemIgnoresTransformations, True)
        self.setAcceptedMouseButtons(Qt.NoButton)  # the view does the hit testing
        self.setZValue(100)

    def boundingRect(self) -> QRectF:
        r = HANDLE_RADIUS * 1.5 + 3
        return QRectF(-r, -r, 2 * r, 2 * r)

    def _outline(self, painter: QPainter, r: float) -> None:
        if self.kind == "posed":
            painter.drawRect(QRectF(-r, -r, 2 * r, 2 * r))
        elif self.kind == "starch":
            painter.drawPolygon(QPolygonF([QPointF(0, -r), QPointF(r, 0), QPointF(0, r),
                                           QPointF(-r, 0)]))
        else:
            painter.drawEllipse(QPointF(0, 0), r, r)

    def paint(self, painter: QPainter, option, widget=None) -> None:
        painter.setRenderHint(QPainter.Antialiasing, True)
        accent = QColor("#e67e22") if self.selected else QColor(
            "#2e8b57" if self.kind == "starch" else "#1f5fbf")
        r = HANDLE_RADIUS * (1.4 if self.kind == "starch" else 1.0)
        painter.setPen(QPen(QColor(255, 255, 255, 220), 4.0))
        painter.setBrush(Qt.NoBrush)
        self._outline(painter, r)
        pen = QPen(accent, 2.0)
        if self.kind == "starch":
            pen.setStyle(Qt.DashLine)
        painter.setPen(pen)
        painter.setBrush(QBrush(accent if self.selected else QColor(255, 255, 255)))
        self._outline(painter, r)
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
