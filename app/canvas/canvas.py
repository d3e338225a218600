"""The canvas: a QGraphicsView over the drawing, with the handle and joint tools.

The scene is in viewport pixels; one root item carries the document's viewBox transform, and
everything under it (art, handles, overlays) is in SVG user coordinates. The view mirrors
:class:`app.model.document.EditorDocument` through its signals and turns mouse gestures into undo
commands (a whole drag is one command, pushed on release). This module holds the scene, the
mirroring, the overlays, hit testing and zoom / fit; the input handling (drag state machine,
press / move / release and key handlers, the joint menu) is :class:`app.canvas.gestures.GestureMixin`.

The gestures (handle, select and joint tools, selection, Inkscape's zoom keys) are listed in
``app/help.py``, which Help ▸ Gestures shows. Selection: ``selection`` is the ordered list of
selected handles, ``selected`` the primary one (the last clicked: the inspector's, the ring's
when one is selected); a drag moves, rotates or scales the whole selection about its centre.
"""
from __future__ import annotations

import time

import numpy as np
from PySide6.QtCore import QByteArray, QPointF, QRectF, Qt, Signal
from PySide6.QtGui import QBrush, QColor, QPainter, QTransform
from PySide6.QtWidgets import (QGraphicsItem, QGraphicsRectItem,
                               QGraphicsScene, QGraphicsView)
from PySide6.QtSvg import QSvgRenderer
from PySide6.QtSvgWidgets import QGraphicsSvgItem

from splineskin.app.model.document import EditorDocument
from splineskin.app.help import RING_TOOLTIP
from splineskin.app.model.values import decompose
from splineskin.app.drag.frames import DragFramesMixin
from splineskin.app.canvas.exact import ExactViewMixin
from splineskin.app.canvas.gestures import NEAR_PX, ROTATE_RAD_PER_PX, SCALE_LOG_PER_PX, GestureMixin
from splineskin.app.canvas.items import (HANDLE_RADIUS, KNOB_RADIUS, ControlPolygonItem, CurveErrorItem,
                                         HandleItem, JointBadgesItem, MeshFieldItem, RingItem,
                                         make_art_item, static_backdrop_svg)
from splineskin.app.graphics.paths import ART_Z_STEP, PathBuilder, cosmetic_pen, polyline_path
from splineskin.app.graphics.paint import make_paint, qtransform
from splineskin.core.svg.paint import GradientResolver, resolve_paint
from splineskin.core.errors import SplineSkinError

OVERLAYS = ("control", "lbs", "weights", "mesh", "errors")
TOOLS = ("handle", "select", "joint")
ZOOM_STEP = 1.25
# NEAR_PX, ROTATE_RAD_PER_PX, SCALE_LOG_PER_PX now live in app/canvas/gestures.py; re-exported here.
__all__ = ["OVERLAYS", "NEAR_PX", "ROTATE_RAD_PER_PX", "SCALE_LOG_PER_PX", "Canvas"]


class _Root(QGraphicsItem):
    """Invisible parent carrying the viewBox transform."""

    def __init__(self):
        super().__init__()
        self.setFlag(QGraphicsItem.ItemHasNoContents, True)

    def boundingRect(self) -> QRectF:
        return QRectF()

    def paint(self, painter, option, widget=None) -> None:  # pragma: no cover - no contents
        pass


class Canvas(GestureMixin, DragFramesMixin, ExactViewMixin, QGraphicsView):
    """The drawing view. Signals: selectionChanged(int or -1), toolChanged(str),
    framePainted(float seconds since the previous frame), jointMenuShown(QMenu)."""

    selectionChanged = Signal(int)
    toolChanged = Signal(str)
    framePainted = Signal(float)
    jointMenuShown = Signal(object)
    errorRaised = Signal(str)
    exactShown = Signal()
    #: Space pressed and released without a pan (the timeline's play / pause)
    spaceTapped = Signal()

    def __init__(self, doc: EditorDocument, undo_stack, parent=None):
        super().__init__(parent)
        self.doc = doc
        self.undo = undo_stack
        self.tool = "handle"
        self.selected = -1
        self.selection: list[int] = []
        self.overlays = {name: False for name in OVERLAYS}
        self._init_gestures()  # _drag, _pan_last, _space, joint_menu
        self._init_drag_frames()
        self._builder: PathBuilder | None = None
        self._art: list = []
        self._backdrop, self._backdrop_renderer = None, None
        self._handles: list[HandleItem] = []
        self._last_frame = None
        self._init_exact_view()

        scene = QGraphicsScene(self)
        scene.setItemIndexMethod(QGraphicsScene.NoIndex)  # items move on every drag step
        scene.setBackgroundBrush(QBrush(QColor("#d9dadc")))
        self.setScene(scene)
        self.page = QGraphicsRectItem()
        self.page.setBrush(QBrush(QColor("white")))
        # the page's edge stays visible: the export (and the exact view) cut art beyond it
        self.page.setPen(cosmetic_pen(QColor("#9a9ca0"), 1.0))
        self.page.setZValue(-10)
        scene.addItem(self.page)
        self.root = _Root()
        scene.addItem(self.root)
        self.ring = RingItem(self.root)
        self.ring.setVisible(False)
        self.ring.setToolTip(RING_TOOLTIP)
        self.band = QGraphicsRectItem()
        self.band.setPen(cosmetic_pen(QColor(30, 90, 200), 1.0, Qt.DashLine))
        self.band.setBrush(QBrush(QColor(30, 90, 200, 40)))
        self.band.setZValue(200)
        self.band.setVisible(False)
        scene.addItem(self.band)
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
        doc.operatorReady.connect(self._prepare_moments)   # drag steps from the transforms
        doc.jointsChanged.connect(self.update_badges)
        doc.handlesPermuted.connect(self._on_handles_permuted)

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
        self._art, self._builder = [], None   # (removed with their cluster items)
        self._init_drag_frames()
        if self._exact is not None:
            self._exact.setVisible(False)
        src = doc.source
        if src is None:
            return
        self.root.setTransform(qtransform(src.viewbox_transform))
        self.page.setRect(QRectF(0, 0, src.width, src.height))
        gradients = GradientResolver(getattr(src, "root", None))
        self._paints = []
        parents = self._prepare_clusters(len(src.elements))
        for i, ref in enumerate(src.elements):
            try:
                paint = make_paint(src.element_style(i), ref.ctm, gradients)
            except (ValueError, TypeError) as err:  # odd style values: draw it plain, say so
                self.errorRaised.emit(f"element {i}: style not understood ({err})")
                paint = make_paint({}, ref.ctm, None)
            if getattr(ref, "hidden", False) or ref.role in ("clip", "mask", "proxy"):
                paint.opacity = 0.0  # companions lend their shape to other paint: not drawn
            item = make_art_item(paint, parents[i])
            item.setZValue(i * ART_Z_STEP)  # document order (inside its cluster: dragclusters)
            self._paints.append(paint)
            self._art.append(item)
        self._rebuild_backdrop(src)
        self._update_scene_rect()
        self.update_paths()
        self._prepare_affines()
        self._prepare_moments()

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
        """Deformed points changed: new paths on the art items (the drag hot path; during a
        drag most elements of a big drawing only get a new affine map: app/drag/frames.py)."""
        if not self._art:
            return
        self._update_art_paths()
        self._points_changed_exact()
        if self._drag is None:
            self.refresh_overlays()
        else:
            self._refresh_cheap_overlays()

    def rebuild_handles(self) -> None:
        for h in self._handles:
            self.scene().removeItem(h)
        self._handles = [HandleItem(i, self.root) for i in range(self.doc.handle_count)]
        kept = [i for i in self.selection if i < self.doc.handle_count]
        if kept != self.selection:
            self.set_selection(kept)
        self.update_handles()
        self.refresh_overlays()

    def update_handles(self) -> None:
        pos = self.doc.handle_positions()
        chosen = set(self.selection)
        for h, (x, y) in zip(self._handles, pos.tolist()):
            h.setPos(x, y)
            h.selected = h.index in chosen
            h.update()
        self._update_ring()

    def ring_center(self) -> np.ndarray:
        """Where the ring sits: the selected handle, or the selection's centre (2,)."""
        P = self.doc.handle_positions()[self.selection]
        return P[0] if len(P) == 1 else P.mean(axis=0)

    def _update_ring(self) -> None:
        i = self.selected
        if i < 0 or i >= self.doc.handle_count or self.tool == "joint":
            self.ring.setVisible(False)
            return
        _, angle, scale = decompose(self.doc.transforms[i], self.doc.handles[i])
        pos = self.ring_center()
        self.ring.setPos(pos[0], pos[1])
        self.ring.angle, self.ring.scale_value = angle, scale
        self.ring.setVisible(True)
        self.ring.update()

    def select(self, index: int) -> None:
        """Select handle ``index`` alone (-1: nothing)."""
        self.set_selection([index] if index >= 0 else [])

    def set_selection(self, indices, primary: int | None = None) -> None:
        """Select the handles ``indices`` (in order); ``primary`` (default: the last) is the
        one the inspector shows. Emits ``selectionChanged(primary or -1)`` on a change."""
        chosen = list(dict.fromkeys(int(i) for i in indices
                                    if 0 <= int(i) < self.doc.handle_count))
        first = primary if primary in chosen else (chosen[-1] if chosen else -1)
        if chosen == self.selection and first == self.selected:
            return
        self.selection, self.selected = chosen, first
        self.update_handles()
        if self.overlays["weights"]:
            self.refresh_overlays()
        self.selectionChanged.emit(first)

    def select_all(self) -> None:
        self.set_selection(range(self.doc.handle_count))

    def _on_handles_permuted(self, perm) -> None:
        """The document reordered its handles (harmonic cage): follow them."""
        where = np.argsort(np.asarray(perm))
        self.selection = [int(where[i]) for i in self.selection if i < len(where)]
        self.selected = int(where[self.selected]) if 0 <= self.selected < len(where) else -1

    def set_tool(self, tool: str) -> None:
        if tool not in TOOLS:
            raise ValueError(f"tool must be one of {TOOLS}, got {tool!r}")
        self.tool = tool
        self.badges.setVisible(tool == "joint")
        self.update_badges()
        self._update_ring()
        cursor = {"handle": Qt.CrossCursor, "select": Qt.ArrowCursor}
        self.viewport().setCursor(cursor.get(tool, Qt.PointingHandCursor))
        self.toolChanged.emit(tool)

    # ------------------------------------------------------------------ rubber band
    def show_band(self, a, b) -> None:
        """Show the rubber band between viewport points ``a`` and ``b`` (2,)."""
        pa, pb = self.mapToScene(int(a[0]), int(a[1])), self.mapToScene(int(b[0]), int(b[1]))
        self.band.setRect(QRectF(pa, pb).normalized())
        self.band.setVisible(True)

    def hide_band(self) -> None:
        self.band.setVisible(False)

    def handles_in_view_rect(self, a, b) -> list[int]:
        """Handles whose centre lies in the viewport rectangle with corners ``a``, ``b``."""
        if self.doc.handle_count == 0:
            return []
        P = self.map_to_view(self.doc.handle_positions())
        lo, hi = np.minimum(a, b), np.maximum(a, b)
        inside = np.all((P >= lo) & (P <= hi), axis=1)
        return [int(i) for i in np.flatnonzero(inside)]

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

    def _lbs_vertices(self, V: np.ndarray, W: np.ndarray) -> np.ndarray:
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
        Vd = self._lbs_vertices(V, W)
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

    def drawn_splines(self) -> np.ndarray:
        """(S,) bool: splines whose element paints something (a fill or a stroke, not hidden,
        not a clip/mask/proxy companion) — what the initial fit frames."""
        src = self.doc.source
        drawn = []
        for i, ref in enumerate(src.elements):
            try:
                p = resolve_paint(src.element_style(i))
                visible = (p.fill is not None or p.stroke is not None) and p.opacity > 0
            except (ValueError, TypeError):
                visible = True
            drawn.append(visible and not getattr(ref, "hidden", False)
                         and ref.role not in ("clip", "mask", "proxy"))
        drawn = np.asarray(drawn, dtype=bool)
        e = self.doc.element_of_spline
        return drawn[e] if len(e) and len(drawn) else np.zeros(len(e), dtype=bool)

    def _art_rect(self, drawn_only: bool = False) -> QRectF:
        pts = self.doc.points
        if drawn_only and len(pts):
            per_curve = np.repeat(self.drawn_splines(), np.diff(self.doc.offsets))
            if per_curve.shape[0] == len(pts) and per_curve.any():
                pts = pts[per_curve]
        pts = pts.reshape(-1, 2)
        if len(pts) == 0:
            return QRectF()
        pts = np.vstack([pts, self.doc.handle_positions()])
        return self._rect_of(pts)

    @staticmethod
    def _rect_of(pts: np.ndarray) -> QRectF:
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        return QRectF(lo[0], lo[1], max(hi[0] - lo[0], 1e-9), max(hi[1] - lo[1], 1e-9))

    def fit(self) -> None:
        """Fit what is drawn (painted art and handles) in the window with a small margin
        (Inkscape's 4)."""
        if self.doc.source is None:
            return
        self._update_scene_rect()
        self._fit_user_rect(self._art_rect(drawn_only=True))

    def _fit_user_rect(self, rect: QRectF, margin: float = 0.06) -> None:
        rect = self.root.mapRectToScene(rect)
        m = margin * max(rect.width(), rect.height())
        self.fitInView(rect.adjusted(-m, -m, m, m), Qt.KeepAspectRatio)
        self._view_changed()

    def zoom_page(self) -> None:
        """Inkscape's 5: the page (width × height) in the window."""
        src = self.doc.source
        if src is not None:
            self._update_scene_rect()
            self.fitInView(QRectF(0, 0, src.width, src.height).adjusted(-4, -4, 4, 4),
                           Qt.KeepAspectRatio)
            self._view_changed()

    def zoom_selection(self) -> None:
        """Inkscape's 3: the selected handles (all handles when none is selected)."""
        P = self.doc.handle_positions()
        if len(self.selection):
            P = P[self.selection]
        if len(P) == 0:
            return
        rect = self._rect_of(P)
        d = max(rect.width(), rect.height())
        if d < 1e-6:   # one handle: a neighbourhood a tenth of the drawing wide
            box = self.doc.source.bbox()
            d = 0.1 * max(box[2] - box[0], box[3] - box[1], 1e-9)
            rect = rect.adjusted(-d, -d, d, d)
        self._update_scene_rect()
        self._fit_user_rect(rect, margin=0.15)

    def zoom_1to1(self) -> None:
        """Inkscape's 1: one CSS pixel of the page on one screen pixel, about the centre."""
        centre = self.mapToScene(self.viewport().rect().center())
        self.setTransform(QTransform())
        self.centerOn(centre)
        self.viewport().update()
        self._view_changed()

    def zoom_in(self) -> None:
        self.zoom(ZOOM_STEP)

    def zoom_out(self) -> None:
        self.zoom(1 / ZOOM_STEP)

    @property
    def zoom_factor(self) -> float:
        """Screen pixels per page pixel (1.0 at 1:1)."""
        return float(self.transform().m11())

    def zoom(self, factor: float) -> None:
        s = self.transform().m11()
        factor = min(max(factor, 1e-3 / s), 1e4 / s)  # keep the zoom in a sane range
        self.scale(factor, factor)
        self.viewport().update()
        self._view_changed()

    def wheelEvent(self, event) -> None:
        delta = event.angleDelta().y() or event.angleDelta().x()
        if delta:
            self.zoom(1.0015 ** delta)
        event.accept()

    def paintEvent(self, event) -> None:
        t0 = time.perf_counter()
        super().paintEvent(event)
        now = time.perf_counter()
        self._painted_drag_frame((now - t0) * 1e3)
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
        c = self.map_to_view(self.ring_center())[0]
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
