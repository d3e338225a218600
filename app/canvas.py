"""The canvas: a QGraphicsView over the drawing, with the handle and joint tools.

The scene is in viewport pixels; one root item carries the document's viewBox transform, and
everything under it (art, handles, overlays) is in SVG user coordinates. The view mirrors
:class:`app.document.EditorDocument` through its signals and turns mouse gestures into undo
commands (a whole drag is one command, pushed on release).

Gestures (handle tool, the default):
  click on empty canvas   add a handle (and keep dragging it)
  drag a handle           translate;  Alt-drag rotates, Shift-drag scales about the handle,
                          Ctrl-drag moves its rest position (re-rigs, the art stays)
  ring knobs              round knob rotates, square knob scales the selected handle
  Delete / Backspace      remove the selected handle
  Esc or right-click      during a drag: cancel it (back to where it started)
Joint tool: click a badge for a menu of joint kinds and "Pinned".
View: wheel zooms about the cursor, middle-drag or Space+drag pans, F / Ctrl+0 fit.
"""
from __future__ import annotations

import math
import time

import numpy as np
from PySide6.QtCore import QByteArray, QPointF, QRectF, Qt, Signal
from PySide6.QtGui import QActionGroup, QBrush, QColor, QPainter, QPen, QTransform
from PySide6.QtWidgets import (QGraphicsItem, QGraphicsRectItem, QGraphicsScene, QGraphicsView,
                               QMenu)
from PySide6.QtSvg import QSvgRenderer
from PySide6.QtSvgWidgets import QGraphicsSvgItem

from app import commands
from app.document import EditorDocument, decompose
from app.items import (HANDLE_RADIUS, KNOB_RADIUS, ControlPolygonItem, CurveErrorItem,
                       HandleItem, JointBadgesItem, MeshFieldItem, PathBuilder, RingItem,
                       cosmetic_pen, make_art_item, polyline_path, static_backdrop_svg)
from app.style import GradientResolver, make_paint, qtransform
from core.errors import SplineSkinError

OVERLAYS = ("control", "lbs", "weights", "mesh", "errors")
#: A modifier-drag that starts this close to the handle (px) maps horizontal motion to
#: rotation / scale (the pointer's angle about the handle is meaningless there).
NEAR_PX = 15.0
ROTATE_RAD_PER_PX = math.radians(0.5)
SCALE_LOG_PER_PX = 0.005


class _Root(QGraphicsItem):
    """Invisible parent carrying the viewBox transform."""

    def __init__(self):
        super().__init__()
        self.setFlag(QGraphicsItem.ItemHasNoContents, True)

    def boundingRect(self) -> QRectF:
        return QRectF()

    def paint(self, painter, option, widget=None) -> None:  # pragma: no cover - no contents
        pass


class _Drag:
    """State of one gesture in progress."""

    def __init__(self, mode: str, index: int, T0: np.ndarray, center: np.ndarray,
                 start: np.ndarray):
        self.mode = mode          # translate | rotate | scale | rest | pan
        self.index = index
        self.T0 = T0.copy()
        self.center = center.copy()
        self.start = start.copy()
        self.T = T0.copy()
        self.moved = False
        self.rest_pos = None
        self.start_view = np.zeros(2)   # press position in viewport pixels
        self.view = np.zeros(2)         # current position in viewport pixels
        self.center_view = np.zeros(2)  # the handle in viewport pixels at the press


class Canvas(QGraphicsView):
    """The drawing view. Signals: selectionChanged(int or -1), toolChanged(str),
    framePainted(float seconds since the previous frame), jointMenuShown(QMenu)."""

    selectionChanged = Signal(int)
    toolChanged = Signal(str)
    framePainted = Signal(float)
    jointMenuShown = Signal(object)
    errorRaised = Signal(str)

    def __init__(self, doc: EditorDocument, undo_stack, parent=None):
        super().__init__(parent)
        self.doc = doc
        self.undo = undo_stack
        self.tool = "handle"
        self.selected = -1
        self.overlays = {name: False for name in OVERLAYS}
        self._drag: _Drag | None = None
        self._pan_last = None
        self._space = False
        self._builder: PathBuilder | None = None
        self._art: list = []
        self._backdrop, self._backdrop_renderer = None, None
        self._handles: list[HandleItem] = []
        self._last_frame = None
        self.joint_menu: QMenu | None = None

        scene = QGraphicsScene(self)
        scene.setItemIndexMethod(QGraphicsScene.NoIndex)  # items move on every drag step
        scene.setBackgroundBrush(QBrush(QColor("#d9dadc")))
        self.setScene(scene)
        self.page = QGraphicsRectItem()
        self.page.setBrush(QBrush(QColor("white")))
        self.page.setPen(QPen(Qt.NoPen))
        self.page.setZValue(-10)
        scene.addItem(self.page)
        self.root = _Root()
        scene.addItem(self.root)
        self.ring = RingItem(self.root)
        self.ring.setVisible(False)
        self.badges = JointBadgesItem(self.root)
        self.badges.setVisible(False)
        self.control = ControlPolygonItem(self.root)
        self.control.setVisible(False)
        self.lbs = self._make_line_item(cosmetic_pen(QColor(200, 30, 30), 1.2, Qt.DashLine), 75)
        self.field_item = MeshFieldItem(self.root)
        self.field_item.setVisible(False)
        self.mesh_item = MeshFieldItem(self.root, wireframe=True)
        self.mesh_item.setVisible(False)
        self.errors_item = CurveErrorItem(self.root)
        self.errors_item.setVisible(False)

        self.setRenderHints(QPainter.Antialiasing | QPainter.SmoothPixmapTransform)
        self.setViewportUpdateMode(QGraphicsView.FullViewportUpdate)
        self.setOptimizationFlags(QGraphicsView.DontSavePainterState)
        self.setTransformationAnchor(QGraphicsView.AnchorUnderMouse)
        self.setResizeAnchor(QGraphicsView.AnchorViewCenter)
        self.setDragMode(QGraphicsView.NoDrag)
        # Panning is middle-drag / Space+drag (as in Inkscape); scroll bars only take room.
        self.setHorizontalScrollBarPolicy(Qt.ScrollBarAlwaysOff)
        self.setVerticalScrollBarPolicy(Qt.ScrollBarAlwaysOff)
        self.setMouseTracking(True)
        self.setFocusPolicy(Qt.StrongFocus)
        self.setAcceptDrops(False)  # the main window takes dropped files

        doc.sourceChanged.connect(self.rebuild_art)
        doc.pointsChanged.connect(self.update_paths)
        doc.handlesChanged.connect(self.rebuild_handles)
        doc.transformsChanged.connect(self.update_handles)
        doc.deformerChanged.connect(self.refresh_overlays)
        doc.jointsChanged.connect(self.update_badges)

    def _make_line_item(self, pen, z):
        from PySide6.QtWidgets import QGraphicsPathItem
        item = QGraphicsPathItem(self.root)
        item.setPen(pen)
        item.setBrush(QBrush(Qt.NoBrush))
        item.setZValue(z)
        item.setVisible(False)
        return item

    # ------------------------------------------------------------------ coordinates
    def user_to_view(self) -> QTransform:
        """user coordinates → viewport pixels."""
        return self.root.sceneTransform() * self.viewportTransform()

    def to_user(self, view_pos: QPointF) -> np.ndarray:
        inv, ok = self.user_to_view().inverted()
        p = inv.map(QPointF(view_pos))
        return np.array([p.x(), p.y()])

    def map_to_view(self, pts: np.ndarray) -> np.ndarray:
        """(q,2) user coordinates → (q,2) viewport pixels."""
        t = self.user_to_view()
        pts = np.asarray(pts, dtype=np.float64).reshape(-1, 2)
        x, y = pts[:, 0], pts[:, 1]
        return np.column_stack([t.m11() * x + t.m21() * y + t.dx(),
                                t.m12() * x + t.m22() * y + t.dy()])

    # ------------------------------------------------------------------ mirroring the document
    def rebuild_art(self) -> None:
        """New drawing: one styled path item per element, page rectangle, viewBox transform."""
        doc = self.doc
        for item in self._art:
            self.scene().removeItem(item)
        self._art, self._builder = [], None
        src = doc.source
        if src is None:
            return
        self.root.setTransform(qtransform(src.viewbox_transform))
        self.page.setRect(QRectF(0, 0, src.width, src.height))
        gradients = GradientResolver(getattr(src, "root", None))
        self._paints = []
        for i, ref in enumerate(src.elements):
            try:
                paint = make_paint(src.element_style(i), ref.ctm, gradients)
            except (ValueError, TypeError) as err:  # odd style values: draw it plain, say so
                self.errorRaised.emit(f"element {i}: style not understood ({err})")
                paint = make_paint({}, ref.ctm, None)
            if getattr(ref, "hidden", False):
                paint.opacity = 0.0
            item = make_art_item(paint, self.root)
            item.setZValue(i * 1e-6)  # document order
            self._paints.append(paint)
            self._art.append(item)
        self._rebuild_backdrop(src)
        self._update_scene_rect()
        self.update_paths()

    def _rebuild_backdrop(self, src) -> None:
        """Text, images, <use>: not deformed, drawn as they render, behind the art."""
        if self._backdrop is not None:
            self.scene().removeItem(self._backdrop)
            self._backdrop, self._backdrop_renderer = None, None
        data = static_backdrop_svg(src)
        if data is None:
            return
        renderer = QSvgRenderer(QByteArray(data))
        if not renderer.isValid():
            return
        item = QGraphicsSvgItem()
        item.setSharedRenderer(renderer)
        size = renderer.defaultSize()
        if size.width() > 0 and size.height() > 0:
            item.setTransform(QTransform.fromScale(src.width / size.width(),
                                                   src.height / size.height()))
        item.setZValue(-5)  # above the page, below the art (the art always stays visible)
        self.scene().addItem(item)
        self._backdrop, self._backdrop_renderer = item, renderer

    def _ensure_builder(self) -> PathBuilder:
        doc = self.doc
        b = self._builder
        if b is None or b.curve_count != doc.curve_count or \
                not np.array_equal(self._builder_offsets, doc.offsets):
            evenodd = [p.evenodd for p in self._paints]
            self._builder = PathBuilder(doc.offsets, doc.closed, doc.element_of_spline,
                                        len(self._art), evenodd)
            self._builder_offsets = doc.offsets.copy()
        return self._builder

    def update_paths(self) -> None:
        """Deformed points changed: setPath on every art item (the drag hot path)."""
        if not self._art:
            return
        paths = self._ensure_builder().build(self.doc.points)
        for item, path in zip(self._art, paths):
            item.setPath(path)
        if self._drag is None:
            self.refresh_overlays()
        else:
            self._refresh_cheap_overlays()

    def rebuild_handles(self) -> None:
        for h in self._handles:
            self.scene().removeItem(h)
        self._handles = [HandleItem(i, self.root) for i in range(self.doc.handle_count)]
        if self.selected >= self.doc.handle_count:
            self.select(-1)
        self.update_handles()
        self.refresh_overlays()

    def update_handles(self) -> None:
        pos = self.doc.handle_positions()
        for h, (x, y) in zip(self._handles, pos.tolist()):
            h.setPos(x, y)
            h.selected = h.index == self.selected
            h.update()
        self._update_ring()

    def _update_ring(self) -> None:
        i = self.selected
        if i < 0 or i >= self.doc.handle_count or self.tool != "handle":
            self.ring.setVisible(False)
            return
        pos, angle, scale = decompose(self.doc.transforms[i], self.doc.handles[i])
        self.ring.setPos(pos[0], pos[1])
        self.ring.angle, self.ring.scale_value = angle, scale
        self.ring.setVisible(True)
        self.ring.update()

    def select(self, index: int) -> None:
        if index != self.selected:
            self.selected = index
            self.update_handles()
            if self.overlays["weights"]:
                self.refresh_overlays()
            self.selectionChanged.emit(index)

    def set_tool(self, tool: str) -> None:
        if tool not in ("handle", "joint"):
            raise ValueError(f"tool must be 'handle' or 'joint', got {tool!r}")
        self.tool = tool
        self.badges.setVisible(tool == "joint")
        self.update_badges()
        self._update_ring()
        self.viewport().setCursor(Qt.CrossCursor if tool == "handle" else Qt.PointingHandCursor)
        self.toolChanged.emit(tool)

    def set_overlay(self, name: str, on: bool) -> None:
        if name not in self.overlays:
            raise ValueError(f"overlay must be one of {OVERLAYS}, got {name!r}")
        self.overlays[name] = bool(on)
        self.refresh_overlays()

    # ------------------------------------------------------------------ overlays
    def joint_positions(self) -> tuple[np.ndarray, list[str], np.ndarray, list[tuple[int, int]]]:
        """Joint badge data: positions (J,2), kinds, pinned (J,), (spline, joint) ids."""
        doc = self.doc
        joints = doc.current_joints()
        X, o = doc.points, doc.offsets
        pos, kinds, pins, ids = [], [], [], []
        for s, row in enumerate(joints):
            a, b = int(o[s]), int(o[s + 1])
            n = b - a
            for j, jt in enumerate(row):
                if j < n:
                    pos.append(X[a + j, 0])
                elif n > 0:
                    pos.append(X[b - 1, 3])
                else:
                    continue
                kinds.append(jt.kind)
                pins.append(jt.pinned)
                ids.append((s, j))
        P = np.array(pos).reshape(-1, 2)
        return P, kinds, np.array(pins, dtype=bool), ids

    def update_badges(self) -> None:
        if self.tool != "joint" or self.doc.source is None:
            return
        try:
            P, kinds, pins, ids = self.joint_positions()
        except (IndexError, ValueError):  # joints not matching the points during a rebuild
            return
        self._joint_ids = ids
        self.badges.set_joints(P, kinds, pins)

    def _refresh_cheap_overlays(self) -> None:
        if self.overlays["control"]:
            self.control.set_points(self.doc.points)
        if self.tool == "joint":
            self.update_badges()

    def refresh_overlays(self) -> None:
        """Recompute the visible overlays from the document (not run per drag step except for
        the cheap ones: control polygons and joint badges)."""
        doc = self.doc
        self.control.setVisible(self.overlays["control"])
        self._refresh_cheap_overlays()
        d = doc.deformer if doc.operator_ready else None
        T = doc.transforms
        show_lbs = self.overlays["lbs"] and d is not None
        self.lbs.setVisible(show_lbs)
        if show_lbs:
            try:
                self.lbs.setPath(polyline_path(np.asarray(d.operator.lbs_target(T))))
            except SplineSkinError as err:
                self.errorRaised.emit(str(err))
        show_err = self.overlays["errors"] and d is not None and \
            d.n_curves == doc.curve_count
        self.errors_item.setVisible(show_err)
        if show_err:
            errors = np.asarray(d.curve_errors(doc.points, T))
            box = doc.source.bbox()
            scale = 0.01 * float(max(box[2] - box[0], box[3] - box[1]))  # 1% of the drawing
            self.errors_item.set_errors(doc.points, errors, scale)
        self._refresh_field(d)

    def _lbs_vertices(self, d, V: np.ndarray, W: np.ndarray) -> np.ndarray:
        """Mesh vertices moved by LBS with the current transforms (so overlays follow the art)."""
        T = self.doc.transforms
        Vh = np.column_stack([V, np.ones(len(V))])
        return np.einsum("nk,kij,nj->ni", W, T, Vh)

    def _refresh_field(self, d) -> None:
        show_w = self.overlays["weights"] and d is not None and 0 <= self.selected < d.handles.shape[0]
        show_m = self.overlays["mesh"] and d is not None
        self.field_item.setVisible(show_w)
        self.mesh_item.setVisible(show_m and d.field.mesh is not None if d is not None else False)
        if not (show_w or show_m):
            return
        field = d.field
        mesh = field.mesh
        if mesh is not None:
            V, F = np.asarray(mesh.V, dtype=np.float64), np.asarray(mesh.F, dtype=np.int64)
            W = np.asarray(field.vertex_weights, dtype=np.float64)
        else:  # Shepard has no mesh: evaluate on a grid over the drawing
            box = self.doc.source.bbox()
            pad = 0.1 * max(box[2] - box[0], box[3] - box[1], 1e-9)
            g = 48
            xs = np.linspace(box[0] - pad, box[2] + pad, g)
            ys = np.linspace(box[1] - pad, box[3] + pad, g)
            gx, gy = np.meshgrid(xs, ys)
            V = np.column_stack([gx.ravel(), gy.ravel()])
            a = (np.arange(g - 1)[:, None] * g + np.arange(g - 1)[None]).ravel()
            F = np.concatenate([np.column_stack([a, a + 1, a + g + 1]),
                                np.column_stack([a, a + g + 1, a + g])])
            W = np.asarray(field.evaluate(V), dtype=np.float64)
        Vd = self._lbs_vertices(d, V, W)
        if show_w:
            self.field_item.set_mesh(Vd, F, W[:, self.selected])
        if show_m and mesh is not None:
            self.mesh_item.set_mesh(Vd, F)

    # ------------------------------------------------------------------ view
    def _update_scene_rect(self) -> None:
        src = self.doc.source
        if src is None:
            return
        box = self.root.mapRectToScene(self._art_rect())
        box = box.united(QRectF(0, 0, src.width, src.height))
        m = max(box.width(), box.height(), 1.0) * 4
        self.setSceneRect(box.adjusted(-m, -m, m, m))

    def _art_rect(self) -> QRectF:
        pts = self.doc.points.reshape(-1, 2)
        if len(pts) == 0:
            return QRectF()
        pts = np.vstack([pts, self.doc.handle_positions()])
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        return QRectF(lo[0], lo[1], max(hi[0] - lo[0], 1e-9), max(hi[1] - lo[1], 1e-9))

    def fit(self) -> None:
        """Fit the drawing (art and handles) in the window with a small margin."""
        if self.doc.source is None:
            return
        self._update_scene_rect()
        rect = self.root.mapRectToScene(self._art_rect())
        m = 0.06 * max(rect.width(), rect.height())
        self.fitInView(rect.adjusted(-m, -m, m, m), Qt.KeepAspectRatio)

    def zoom(self, factor: float) -> None:
        s = self.transform().m11()
        factor = min(max(factor, 1e-3 / s), 1e4 / s)  # keep the zoom in a sane range
        self.scale(factor, factor)
        self.viewport().update()

    def wheelEvent(self, event) -> None:
        delta = event.angleDelta().y() or event.angleDelta().x()
        if delta:
            self.zoom(1.0015 ** delta)
        event.accept()

    def paintEvent(self, event) -> None:
        super().paintEvent(event)
        now = time.perf_counter()
        if self._last_frame is not None:
            self.framePainted.emit(now - self._last_frame)
        self._last_frame = now

    # ------------------------------------------------------------------ hit testing
    def handle_at(self, view_pos: QPointF) -> int:
        """Index of the handle under ``view_pos`` (viewport px), or -1."""
        if self.doc.handle_count == 0:
            return -1
        P = self.map_to_view(self.doc.handle_positions())
        d = np.hypot(P[:, 0] - view_pos.x(), P[:, 1] - view_pos.y())
        i = int(np.argmin(d))
        return i if d[i] <= HANDLE_RADIUS + 3 else -1

    def knob_at(self, view_pos: QPointF) -> str | None:
        """'rotate' / 'scale' when ``view_pos`` is on a knob of the selected handle's ring."""
        if not self.ring.isVisible():
            return None
        c = self.map_to_view(self.doc.handle_positions()[self.selected])[0]
        rot, sca = RingItem.knob_offsets(self.ring.angle)
        p = np.array([view_pos.x(), view_pos.y()])
        if np.hypot(*(p - (c + rot))) <= KNOB_RADIUS + 3:
            return "rotate"
        if np.hypot(*(p - (c + sca))) <= KNOB_RADIUS + 3:
            return "scale"
        return None

    def joint_at(self, view_pos: QPointF) -> tuple[int, int] | None:
        if self.tool != "joint" or len(self.badges.positions) == 0:
            return None
        P = self.map_to_view(self.badges.positions)
        d = np.hypot(P[:, 0] - view_pos.x(), P[:, 1] - view_pos.y())
        i = int(np.argmin(d))
        return self._joint_ids[i] if d[i] <= JointBadgesItem.SIZE + 3 else None

    # ------------------------------------------------------------------ gestures
    def mousePressEvent(self, event) -> None:
        pos = event.position()
        button = event.button()
        if self._drag is not None:
            if button == Qt.RightButton:
                self.cancel_drag()
            event.accept()
            return
        if button == Qt.MiddleButton or (button == Qt.LeftButton and self._space):
            self._pan_last = pos
            self.viewport().setCursor(Qt.ClosedHandCursor)
            event.accept()
            return
        if button != Qt.LeftButton:
            event.accept()
            return
        try:
            if self.tool == "joint":
                self._joint_click(pos, event.globalPosition().toPoint())
            else:
                self._handle_press(pos, event.modifiers())
        except SplineSkinError as err:
            self._drag = None
            self.errorRaised.emit(str(err))
        event.accept()

    def _handle_press(self, pos: QPointF, mods) -> None:
        doc = self.doc
        user = self.to_user(pos)
        knob = self.knob_at(pos)
        if knob is not None:
            i = self.selected
            mode = knob
        else:
            i = self.handle_at(pos)
            if i < 0:
                if doc.source is None:
                    return
                cmd = commands.AddHandleCommand(doc, user)
                self.undo.push(cmd)
                i = cmd.index if cmd.index is not None else doc.handle_count - 1
                self.select(i)
                mode = "translate"
            else:
                self.select(i)
                if mods & Qt.AltModifier:
                    mode = "rotate"
                elif mods & Qt.ShiftModifier:
                    mode = "scale"
                elif mods & Qt.ControlModifier:
                    mode = "rest"
                else:
                    mode = "translate"
        T0 = doc.transforms[i]
        center = doc.handle_positions()[i]
        self._drag = _Drag(mode, i, T0, center, user)
        self._drag.start_view = np.array([pos.x(), pos.y()])
        self._drag.view = self._drag.start_view.copy()
        self._drag.center_view = self.map_to_view(center)[0]

    def mouseMoveEvent(self, event) -> None:
        pos = event.position()
        if self._pan_last is not None:
            d = pos - self._pan_last
            self._pan_last = pos
            self.horizontalScrollBar().setValue(self.horizontalScrollBar().value() - int(d.x()))
            self.verticalScrollBar().setValue(self.verticalScrollBar().value() - int(d.y()))
            event.accept()
            return
        drag = self._drag
        if drag is None:
            super().mouseMoveEvent(event)
            return
        user = self.to_user(pos)
        drag.view = np.array([pos.x(), pos.y()])
        drag.moved = drag.moved or bool(np.hypot(*(user - drag.start)) > 0)
        try:
            if drag.mode == "rest":
                drag.rest_pos = drag.center + (user - drag.start)
                self._handles[drag.index].setPos(*drag.rest_pos)
                self._update_ring_at(drag.rest_pos)
            else:
                drag.T = self.drag_transform(drag, user)
                self.doc.preview_transform(drag.index, drag.T)
        except SplineSkinError as err:
            self.errorRaised.emit(str(err))
        event.accept()

    def _update_ring_at(self, p) -> None:
        self.ring.setPos(p[0], p[1])

    @staticmethod
    def drag_transform(drag: _Drag, user: np.ndarray) -> np.ndarray:
        """The handle's new (2,3) transform for the mouse at ``user`` (user coordinates)."""
        T0, c = drag.T0, drag.center
        if drag.mode == "translate":
            T = T0.copy()
            T[:, 2] += user - drag.start
            return T
        a, b = drag.start - c, user - c
        near = np.hypot(*(drag.start_view - drag.center_view)) < NEAR_PX
        dx_px = float(drag.view[0] - drag.start_view[0])
        if drag.mode == "rotate":
            if near:  # Alt-drag from the handle itself: horizontal motion turns it
                ang = dx_px * ROTATE_RAD_PER_PX
            elif np.hypot(*a) < 1e-12 or np.hypot(*b) < 1e-12:
                return T0.copy()
            else:    # from the ring's knob: follow the pointer's angle about the handle
                ang = math.atan2(b[1], b[0]) - math.atan2(a[1], a[0])
            M = np.array([[math.cos(ang), -math.sin(ang)], [math.sin(ang), math.cos(ang)]])
        elif drag.mode == "scale":
            if near:  # Shift-drag from the handle: right grows, left shrinks
                f = math.exp(dx_px * SCALE_LOG_PER_PX)
            else:
                ra = np.hypot(*a)
                if ra < 1e-12:
                    return T0.copy()
                f = max(np.hypot(*b) / ra, 1e-3)
            M = np.eye(2) * f
        else:
            raise ValueError(f"unknown drag mode {drag.mode!r}")
        # about the handle's current position c: x ↦ M (T0 x − c) + c
        A = M @ T0[:, :2]
        t = M @ (T0[:, 2] - c) + c
        return np.column_stack([A, t])

    def mouseReleaseEvent(self, event) -> None:
        if self._pan_last is not None and event.button() in (Qt.MiddleButton, Qt.LeftButton):
            self._pan_last = None
            self.set_tool(self.tool)  # restores the tool cursor
            event.accept()
            return
        if self._drag is not None and event.button() == Qt.LeftButton:
            self.finish_drag()
        event.accept()

    def finish_drag(self) -> None:
        drag, self._drag = self._drag, None
        if drag is None:
            return
        try:
            if drag.mode == "rest":
                if drag.moved and drag.rest_pos is not None:
                    self.undo.push(commands.MoveHandleRestCommand(self.doc, drag.index,
                                                                  drag.rest_pos))
                else:
                    self.update_handles()
                return
            if drag.moved and not np.array_equal(drag.T, drag.T0):
                text = {"translate": "Move Handle", "rotate": "Rotate Handle",
                        "scale": "Scale Handle"}[drag.mode]
                self.undo.push(commands.TransformHandleCommand(self.doc, drag.index, drag.T0,
                                                               drag.T, text))
        except SplineSkinError as err:
            self.errorRaised.emit(str(err))
        self.refresh_overlays()

    def cancel_drag(self) -> None:
        """Esc / right-click during a drag: put the handle back where the drag started."""
        drag, self._drag = self._drag, None
        if drag is None:
            return
        if drag.mode == "rest":
            self.update_handles()
        else:
            self.doc.preview_transform(drag.index, drag.T0)
            self.doc.drag_finished()
        self.refresh_overlays()

    @property
    def dragging(self) -> bool:
        return self._drag is not None

    def keyPressEvent(self, event) -> None:
        key = event.key()
        if key == Qt.Key_Escape and self._drag is not None:
            self.cancel_drag()
        elif key == Qt.Key_Space and not event.isAutoRepeat():
            self._space = True
            self.viewport().setCursor(Qt.OpenHandCursor)
        elif key in (Qt.Key_Delete, Qt.Key_Backspace) and self._drag is None:
            self.delete_selected()
        elif key == Qt.Key_F and not event.modifiers():
            self.fit()
        else:
            super().keyPressEvent(event)
            return
        event.accept()

    def keyReleaseEvent(self, event) -> None:
        if event.key() == Qt.Key_Space and not event.isAutoRepeat():
            self._space = False
            self.set_tool(self.tool)
            event.accept()
            return
        super().keyReleaseEvent(event)

    def delete_selected(self) -> None:
        i = self.selected
        if 0 <= i < self.doc.handle_count:
            self.select(-1)
            try:
                self.undo.push(commands.RemoveHandleCommand(self.doc, i))
            except SplineSkinError as err:
                self.errorRaised.emit(str(err))

    # ------------------------------------------------------------------ joints
    def _joint_click(self, pos: QPointF, global_pos) -> None:
        hit = self.joint_at(pos)
        if hit is None:
            return
        self.show_joint_menu(*hit, global_pos)

    def show_joint_menu(self, spline: int, joint: int, global_pos=None) -> QMenu:
        """Popup (non-blocking) to change one joint's kind or pin it."""
        doc = self.doc
        current = doc.current_joints()[spline][joint]
        o = doc.offsets
        n = int(o[spline + 1] - o[spline])
        closed = len(doc.current_joints()[spline]) == n
        open_end = not closed and joint in (0, n)
        menu = QMenu(self)
        menu.setTitle(f"Joint {joint} of spline {spline}")
        group = QActionGroup(menu)
        labels = {"free": "Free (no coupling)", "C0": "C0 — position", "C1": "C1 — tangent",
                  "G1": "G1 — tangent direction", "A": "A — fixed angle"}
        for kind, label in labels.items():
            act = menu.addAction(label)
            act.setCheckable(True)
            act.setChecked(current.kind == kind)
            act.setData(kind)
            act.setEnabled(not open_end or kind == "free")
            group.addAction(act)
            act.triggered.connect(lambda _=False, k=kind: self._set_joint(spline, joint, k,
                                                                          current.pinned))
        menu.addSeparator()
        pin = menu.addAction("Pinned")
        pin.setCheckable(True)
        pin.setChecked(current.pinned)
        pin.setData("pinned")
        pin.triggered.connect(lambda checked: self._set_joint(spline, joint, current.kind,
                                                              bool(checked)))
        self.joint_menu = menu
        if global_pos is not None:
            menu.popup(global_pos)
        self.jointMenuShown.emit(menu)
        return menu

    def _set_joint(self, spline: int, joint: int, kind: str, pinned: bool) -> None:
        try:
            self.undo.push(commands.SetJointCommand(self.doc, spline, joint, kind, pinned))
        except SplineSkinError as err:
            self.errorRaised.emit(str(err))
