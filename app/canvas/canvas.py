"""The canvas: a QGraphicsView over the drawing, with the handle and joint tools.

The scene is in viewport pixels; one root item carries the document's viewBox transform, and
everything under it (art, handles, overlays) is in SVG user coordinates. The view mirrors
:class:`app.model.document.EditorDocument` through its signals and turns mouse gestures into undo
commands (a whole drag is one command, pushed on release).

The canvas owns the scene and its items (page, root, art items and their paints, the static
backdrop, handles, ring, rubber band), the tool and the selection, and it applies hit testing
and zoom / fit to its view (:mod:`app.canvas.framing` says what a fit frames). It is built
from four objects it owns, each with the state it names:

* ``gestures`` — :class:`app.canvas.gestures.GestureController`: the drag state machine,
  press / move / release and key handling, the joint menu (the Qt event handlers here forward
  to it);
* ``drag`` — :class:`app.drag.frames.DragRenderer`: what the art shows during a drag (affine
  frames, clusters, layers, sprites);
* ``exact`` — :class:`app.canvas.exact.ExactView`: the settled view drawn by resvg;
* ``overlays`` — :class:`app.canvas.overlays.Overlays`: control polygons, LBS target, weights,
  mesh, curve errors and joint badges.

They read the canvas through its public methods and report back through its methods
(``show_art``, ``drag_ended``, ``show_rest_move``) or their signals, which the canvas
forwards as its own. Thread: UI thread.

The gestures (handle, select and joint tools, selection, Inkscape's zoom keys) are listed in
``app/help.py``, which Help ▸ Gestures shows. Selection: ``selection`` is the ordered list of
selected handles, ``selected`` the primary one (the last clicked: the inspector's, the ring's
when one is selected); a drag moves, rotates or scales the whole selection about its centre.
"""
from __future__ import annotations

import time

import numpy as np
from PySide6.QtCore import QPointF, QRectF, Qt, Signal
from PySide6.QtGui import QBrush, QColor, QPainter, QTransform
from PySide6.QtWidgets import QGraphicsRectItem, QGraphicsScene, QGraphicsView

from splineskin.app.model.document import EditorDocument
from splineskin.app.help import RING_TOOLTIP
from splineskin.app.model.values import decompose
from splineskin.app.drag.frames import DragRenderer
from splineskin.app.canvas import framing
from splineskin.app.canvas.exact import ExactView
from splineskin.app.canvas.gestures import NEAR_PX, ROTATE_RAD_PER_PX, SCALE_LOG_PER_PX, \
    GestureController
from splineskin.app.canvas.items import HANDLE_RADIUS, KNOB_RADIUS, HandleItem, RingItem, \
    RootItem, make_art_item
from splineskin.app.canvas.backdrop import Backdrop
from splineskin.app.canvas.overlays import OVERLAYS, Overlays
from splineskin.app.graphics.paths import ART_Z_STEP, PathBuilder, cosmetic_pen
from splineskin.app.graphics.paint import make_paint, qtransform
from splineskin.core.svg.paint import GradientResolver

TOOLS = ("handle", "select", "joint")
ZOOM_STEP = 1.25
# NEAR_PX, ROTATE_RAD_PER_PX, SCALE_LOG_PER_PX now live in app/canvas/gestures.py; re-exported here.
__all__ = ["OVERLAYS", "NEAR_PX", "ROTATE_RAD_PER_PX", "SCALE_LOG_PER_PX", "Canvas"]


class Canvas(QGraphicsView):
    """The drawing view (module docstring). Signals: selectionChanged(int or -1),
    toolChanged(str), framePainted(float seconds since the previous frame),
    jointMenuShown(QMenu), errorRaised(str), exactShown(), spaceTapped()."""

    selectionChanged = Signal(int)
    toolChanged = Signal(str)
    framePainted = Signal(float)
    jointMenuShown = Signal(object)
    errorRaised = Signal(str)
    exactShown = Signal()
    #: Space pressed and released without a pan (the timeline's play / pause)
    spaceTapped = Signal()
    kindChosen = Signal(str)   # the handle menu: the selection becomes this kind

    def __init__(self, doc: EditorDocument, undo_stack, parent=None):
        super().__init__(parent)
        self.doc = doc
        self.undo = undo_stack
        self.tool = "handle"
        self.selected = -1
        self.selection: list[int] = []
        self._builder: PathBuilder | None = None
        #: the art items, one per element in paint order (read by the drag renderer)
        self.art: list = []
        #: the paint each art item was made with (read by the drag sprites)
        self.paints: list = []
        self._handles: list[HandleItem] = []
        self._last_frame = None
        self.gestures = GestureController(self)
        self.drag = DragRenderer(self)
        self.exact = ExactView(self)

        scene = QGraphicsScene(self)
        scene.setItemIndexMethod(QGraphicsScene.NoIndex)  # items move on every drag step
        scene.setBackgroundBrush(QBrush(QColor("#d9dadc")))
        self.setScene(scene)
        self.backdrop = Backdrop(scene)
        self.page = QGraphicsRectItem()
        self.page.setBrush(QBrush(QColor("white")))
        # the page's edge stays visible: the export (and the exact view) cut art beyond it
        self.page.setPen(cosmetic_pen(QColor("#9a9ca0"), 1.0))
        self.page.setZValue(-10)
        scene.addItem(self.page)
        self.root = RootItem()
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
        self.overlays = Overlays(self)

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
        doc.settingsChanged.connect(self.update_handles)   # rotations: the handles' kinds show
        doc.deformerChanged.connect(self.overlays.refresh)
        doc.operatorReady.connect(self.drag.prepare_moments)   # drag steps from the transforms
        doc.jointsChanged.connect(self.overlays.update_badges)
        doc.handlesPermuted.connect(self._on_handles_permuted)
        # what the owned objects report, as the canvas's own signals
        self.gestures.pressed.connect(self.exact.make_way)
        for source in (self.gestures, self.exact, self.overlays):
            source.errorRaised.connect(self.errorRaised)
        self.gestures.jointMenuShown.connect(self.jointMenuShown)
        self.gestures.spaceTapped.connect(self.spaceTapped)
        self.gestures.kindChosen.connect(self.kindChosen)
        self.exact.shown.connect(self.exactShown)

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
        self.art, self._builder = [], None   # (removed with their cluster items)
        self.drag.reset()
        self.exact.hide()
        src = doc.source
        if src is None:
            return
        self.root.setTransform(qtransform(src.viewbox_transform))
        self.page.setRect(QRectF(0, 0, src.width, src.height))
        gradients = GradientResolver(getattr(src, "root", None))
        self.paints = []
        parents = self.drag.prepare_clusters(len(src.elements))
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
            self.paints.append(paint)
            self.art.append(item)
        self.backdrop.rebuild(src, self.drag.pictures.nodes)
        self._update_scene_rect()
        self.update_paths()
        self.drag.prepare_affines()
        self.drag.prepare_moments()

    def ensure_builder(self) -> PathBuilder:
        """The path builder of the current topology (rebuilt when the curves changed)."""
        doc = self.doc
        b = self._builder
        if b is None or b.curve_count != doc.curve_count or \
                not np.array_equal(self._builder_offsets, doc.offsets):
            evenodd = [p.evenodd for p in self.paints]
            self._builder = PathBuilder(doc.offsets, doc.closed, doc.element_of_spline,
                                        len(self.art), evenodd)
            self._builder_offsets = doc.offsets.copy()
        return self._builder

    def update_paths(self) -> None:
        """Deformed points changed: new paths on the art items (the drag hot path; during a
        drag most elements of a big drawing only get a new affine map: app/drag/frames.py)."""
        if not self.art:
            return
        dragging = self.gestures.dragging
        self.drag.update_art_paths(dragging)
        self.exact.points_changed()
        if dragging:
            self.overlays.refresh_cheap()
        else:
            self.overlays.refresh()

    def show_art(self, visible: bool) -> None:
        """Show the fast art items and the static backdrop, or hide them (the exact view's
        render replaces them; the drag layers, never shown at rest, are dropped first)."""
        if not visible:
            self.drag.drop_layers()
        for item in self.art:
            item.setVisible(visible)
        self.backdrop.set_visible(visible)
        self.drag.pictures.set_visible(visible)

    def art_transform(self, e: int) -> QTransform:
        """Element ``e``'s item → user coordinates (the drag renderer's maps)."""
        return self.drag.art_transform(e)

    def rebuild_handles(self) -> None:
        for h in self._handles:
            self.scene().removeItem(h)
        self._handles = [HandleItem(i, self.root) for i in range(self.doc.handle_count)]
        kept = [i for i in self.selection if i < self.doc.handle_count]
        if kept != self.selection:
            self.set_selection(kept)
        self.update_handles()
        self.overlays.refresh()

    def update_handles(self) -> None:
        doc = self.doc
        pos = doc.handle_positions()
        chosen = set(self.selection)
        kinds = doc.kinds if doc.puppet.auto else ()   # manual: every handle is posed by hand
        for h, (x, y) in zip(self._handles, pos.tolist()):
            h.setPos(x, y)
            h.selected = h.index in chosen
            h.kind = kinds[h.index] if h.index < len(kinds) else "pin"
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

    def show_rest_move(self, index: int, pos) -> None:
        """A rest move in progress: handle ``index`` (and the ring) drawn at ``pos`` (2,)."""
        self._handles[index].setPos(*pos)
        self.ring.setPos(pos[0], pos[1])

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
        if self.overlays.on["weights"]:
            self.overlays.refresh()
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
        self.overlays.tool_changed(tool)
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
        """Switch overlay ``name`` (one of :data:`app.canvas.overlays.OVERLAYS`) on or off."""
        self.overlays.set(name, on)

    def joint_positions(self) -> tuple[np.ndarray, list[str], np.ndarray, list[tuple[int, int]]]:
        """Joint badge data: positions (J,2), kinds, pinned (J,), (spline, joint) ids."""
        return self.overlays.joint_positions()

    # ------------------------------------------------------------------ view (framing.py)
    def _update_scene_rect(self) -> None:
        framing.update_scene_rect(self)

    def drawn_splines(self) -> np.ndarray:
        """(S,) bool: the splines that paint something (:func:`app.canvas.framing.drawn_splines`)."""
        return framing.drawn_splines(self.doc)

    def fit(self) -> None:
        """Inkscape's 4: what is drawn (painted art and handles) in the window."""
        framing.fit(self)

    def zoom_page(self) -> None:
        """Inkscape's 5: the page (width × height) in the window."""
        framing.zoom_page(self)

    def zoom_selection(self) -> None:
        """Inkscape's 3: the selected handles (all handles when none is selected)."""
        framing.zoom_selection(self)

    def zoom_1to1(self) -> None:
        """Inkscape's 1: one CSS pixel of the page on one screen pixel, about the centre."""
        framing.zoom_1to1(self)

    def zoom_in(self) -> None:
        self.zoom(ZOOM_STEP)

    def zoom_out(self) -> None:
        self.zoom(1 / ZOOM_STEP)

    @property
    def zoom_factor(self) -> float:
        """Screen pixels per page pixel (1.0 at 1:1)."""
        return float(self.transform().m11())

    def zoom(self, factor: float) -> None:
        """Zoom by ``factor`` about the mouse (kept in a sane range)."""
        framing.zoom(self, factor)

    def wheelEvent(self, event) -> None:
        delta = event.angleDelta().y() or event.angleDelta().x()
        if delta:
            self.zoom(1.0015 ** delta)
        event.accept()

    def paintEvent(self, event) -> None:
        t0 = time.perf_counter()
        super().paintEvent(event)
        now = time.perf_counter()
        self.drag.painted((now - t0) * 1e3, self.gestures.dragging)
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
        """(spline, joint) of the joint badge under ``view_pos`` (viewport px), or None."""
        return self.overlays.joint_at(view_pos)

    # ------------------------------------------------------------------ view changes
    def view_changed(self) -> None:
        """Zoom, pan or resize: the drag layers and sprites, painted for the old view, are
        dropped; the exact render is redone for the new view once it settles."""
        self.drag.view_changed()
        self.exact.view_changed()

    def scrollContentsBy(self, dx: int, dy: int) -> None:
        super().scrollContentsBy(dx, dy)
        self.view_changed()

    def resizeEvent(self, event) -> None:
        super().resizeEvent(event)
        self.view_changed()

    # ------------------------------------------------------------------ input (gestures.py)
    def mousePressEvent(self, event) -> None:
        self.gestures.press(event)

    def mouseMoveEvent(self, event) -> None:
        if not self.gestures.move(event):
            super().mouseMoveEvent(event)

    def mouseReleaseEvent(self, event) -> None:
        self.gestures.release(event)

    def keyPressEvent(self, event) -> None:
        if not self.gestures.key_press(event):
            super().keyPressEvent(event)

    def keyReleaseEvent(self, event) -> None:
        if not self.gestures.key_release(event):
            super().keyReleaseEvent(event)

    @property
    def dragging(self) -> bool:
        """Whether a gesture is in progress."""
        return self.gestures.dragging

    def drag_ended(self) -> None:
        """The gesture controller ended a drag: the drag frames end, the overlays refresh."""
        self.drag.end_drag()
        self.overlays.refresh()

    def delete_selected(self) -> None:
        """Remove every selected handle (one undo step; a drag in progress ends first)."""
        self.gestures.delete_selected()

    def show_joint_menu(self, spline: int, joint: int, global_pos=None):
        """Popup (non-blocking) to change one joint's kind or pin it (returns the QMenu)."""
        return self.gestures.show_joint_menu(spline, joint, global_pos)

    # ------------------------------------------------------------------ exact view (exact.py)
    def show_exact(self) -> bool:
        """Start the exact render of the visible page now (:meth:`ExactView.show`)."""
        return self.exact.show()

    @property
    def export_options(self) -> dict:
        """The export's paint options (``scale_strokes``, ``expand_clones``)."""
        return self.exact.export_options

    def set_export_options(self, **options) -> None:
        """New paint options of the export: the exact view is redrawn with them."""
        self.exact.set_export_options(**options)
