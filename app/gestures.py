"""Mouse and keyboard gestures of the canvas: the drag state machine and its transform math.

:class:`GestureMixin` is the input half of :class:`app.canvas.Canvas` (which lists the gestures
in its docstring, shown as the editor's help): press / move / release and key handlers, the drag
state (:class:`Drag`), cancelling a drag, deleting a handle and the joint tool's menu. It turns
input into document previews while a drag runs and into undo commands (``app/commands.py``) when
it ends; a whole drag is one command, pushed on release. :func:`drag_transform` is the pure numpy
gesture math (translate / rotate / scale about the handle), testable without a view.

The mixin has no state of its own until :meth:`GestureMixin._init_gestures` runs, and it relies
on the canvas for everything else: ``doc``, ``undo``, ``tool``, ``selected``, ``ring``,
``_handles``, ``select``, ``set_tool``, ``to_user``, ``map_to_view``, ``handle_at``, ``knob_at``,
``joint_at``, ``update_handles``, ``refresh_overlays``, ``fit`` and the ``errorRaised`` /
``jointMenuShown`` signals. Kept a mixin (not a helper object) so the drag hot path, one
:meth:`~GestureMixin.mouseMoveEvent` per mouse move, costs exactly what it did inside the canvas.

Thread: UI thread only.
"""
from __future__ import annotations

import math

import numpy as np
from PySide6.QtCore import QPointF, Qt
from PySide6.QtGui import QActionGroup
from PySide6.QtWidgets import QMenu

from splineskin.app import commands
from splineskin.core.errors import SplineSkinError

#: A modifier-drag that starts this close to the handle (px) maps horizontal motion to
#: rotation / scale (the pointer's angle about the handle is meaningless there).
NEAR_PX = 15.0
ROTATE_RAD_PER_PX = math.radians(0.5)
SCALE_LOG_PER_PX = 0.005


class Drag:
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


def drag_transform(drag: Drag, user: np.ndarray) -> np.ndarray:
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


class GestureMixin:
    """Input handling of :class:`app.canvas.Canvas` (see the module docstring for what it needs
    from the canvas). Put it before ``QGraphicsView`` in the bases so its handlers override."""

    #: ``Canvas.drag_transform(drag, user)``, as before the split.
    drag_transform = staticmethod(drag_transform)

    def _init_gestures(self) -> None:
        """The gesture state; call once from the canvas's ``__init__``."""
        self._drag: Drag | None = None
        self._pan_last = None
        self._space = False
        self.joint_menu: QMenu | None = None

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
        self._drag = Drag(mode, i, T0, center, user)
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
                drag.T = drag_transform(drag, user)
                self.doc.preview_transform(drag.index, drag.T)
        except SplineSkinError as err:
            self.errorRaised.emit(str(err))
        event.accept()

    def _update_ring_at(self, p) -> None:
        self.ring.setPos(p[0], p[1])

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
