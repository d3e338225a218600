"""Mouse and keyboard gestures of the canvas: the drag state machine and its transform math.

:class:`GestureController` is the canvas's input handling, an object the canvas owns (its Qt
event handlers forward to it): press / move / release and key handlers, selection clicks and
the rubber band, cancelling a drag, deleting the selected handles, Inkscape's zoom keys and
the joint tool's menu. It owns the gesture state: the drag in progress (:class:`Drag`), the
pan, the Space key and the last joint menu. The gestures themselves are listed in
``app/help.py``. It turns input into document previews while a drag runs and into undo
commands (``app/model/commands.py``) when it ends; a whole drag is one command, pushed on
release. :func:`drag_transform` is the pure numpy gesture math (translate / rotate / scale
about the handle), testable without a view.

It reaches the canvas (``view``) only through the canvas's public methods: ``doc``, ``undo``,
``tool``, ``selected``, ``selection``, ``select``, ``set_selection``, ``show_band``,
``hide_band``, ``handles_in_view_rect``, ``show_rest_move``, the zoom methods of
:data:`ZOOM_KEYS`, ``set_tool``, ``to_user``, ``map_to_view``, ``handle_at``, ``knob_at``,
``joint_at``, ``update_handles``, ``drag_ended`` and ``fit``. Signals: ``pressed`` (a press
arrives: the exact view makes way), ``errorRaised``, ``jointMenuShown``, ``spaceTapped``.

Thread: UI thread only.
"""
from __future__ import annotations

import math

import numpy as np
from PySide6.QtCore import QObject, QPointF, Qt, Signal
from PySide6.QtGui import QActionGroup
from PySide6.QtWidgets import QMenu

from splineskin.app.model import commands
from splineskin.core.errors import SplineSkinError

#: Inkscape's zoom keys → the canvas method each runs.
ZOOM_KEYS = {Qt.Key_1: "zoom_1to1", Qt.Key_3: "zoom_selection", Qt.Key_4: "fit",
             Qt.Key_5: "zoom_page", Qt.Key_Plus: "zoom_in", Qt.Key_Equal: "zoom_in",
             Qt.Key_Minus: "zoom_out", Qt.Key_Underscore: "zoom_out"}
#: A modifier-drag that starts this close to the handle (px) maps horizontal motion to
#: rotation / scale (the pointer's angle about the handle is meaningless there).
NEAR_PX = 15.0
ROTATE_RAD_PER_PX = math.radians(0.5)
SCALE_LOG_PER_PX = 0.005


class Drag:
    """State of one gesture in progress on the handles ``indices`` (the selection); ``index``
    is the handle pressed (the only one a rest move changes)."""

    def __init__(self, mode: str, index: int, T0: np.ndarray, center: np.ndarray,
                 start: np.ndarray, indices=None):
        self.mode = mode          # translate | rotate | scale | rest | band
        self.index = index
        self.indices = [index] if indices is None else [int(i) for i in indices]
        self.T0 = np.array(T0, dtype=np.float64)  # (2,3) one handle, or (n,2,3) the selection
        self.center = center.copy()
        self.start = start.copy()
        self.T = self.T0.copy()
        self.moved = False
        self.rest_pos = None
        self.start_view = np.zeros(2)   # press position in viewport pixels
        self.view = np.zeros(2)         # current position in viewport pixels
        self.center_view = np.zeros(2)  # the centre in viewport pixels at the press
        self.click = None               # on release without motion: ("toggle", i) | ("clear",)
        self.add = False                # rubber band adds to the selection
        #: automatic rotations for this whole drag (the puppet was ready at the press: a drag
        #: keeps its mode, so nothing jumps when the puppet arrives mid-drag)
        self.auto = False
        self.pose0 = None               # (k,2,3) every transform and the kinds at the press


def drag_transform(drag: Drag, user: np.ndarray) -> np.ndarray:
    """The new transforms for the mouse at ``user`` (user coordinates): (2,3) when ``drag.T0``
    is one transform, (n,2,3) for a selection; all about ``drag.center``."""
    T0, c = drag.T0, drag.center
    if drag.mode == "translate":
        T = T0.copy()
        T[..., 2] += user - drag.start
        return T
    a, b = drag.start - c, user - c
    near = np.hypot(*(drag.start_view - drag.center_view)) < NEAR_PX
    dx_px = float(drag.view[0] - drag.start_view[0])
    if drag.mode == "rotate":
        if near:  # rotate-drag from the handle itself: horizontal motion turns it
            ang = dx_px * ROTATE_RAD_PER_PX
        elif np.hypot(*a) < 1e-12 or np.hypot(*b) < 1e-12:
            return T0.copy()
        else:    # from the ring's knob or another handle: follow the pointer's angle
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
    # about the centre c: x ↦ M (T0 x − c) + c
    A = np.einsum("ij,...jk->...ik", M, T0[..., :2])
    t = np.einsum("ij,...j->...i", M, T0[..., 2] - c) + c
    return np.concatenate([A, t[..., None]], axis=-1)


def press_mode(mods) -> str:
    """The gesture a press on a handle starts, from the keyboard modifiers (help.py says why
    Ctrl+Shift rotates)."""
    ctrl, shift = bool(mods & Qt.ControlModifier), bool(mods & Qt.ShiftModifier)
    if ctrl and shift or mods & Qt.AltModifier:
        return "rotate"
    if shift:
        return "scale"
    if ctrl:
        return "rest"
    return "translate"


class GestureController(QObject):
    """Input handling of one canvas (module docstring); ``view`` is the canvas, whose event
    handlers call :meth:`press`, :meth:`move`, :meth:`release`, :meth:`key_press` and
    :meth:`key_release`."""

    #: a press arrived (before it is handled): an exact render in flight stops
    pressed = Signal()
    errorRaised = Signal(str)
    #: the joint menu (QMenu) was shown
    jointMenuShown = Signal(object)
    #: Space pressed and released without a pan
    spaceTapped = Signal()
    #: the handle menu chose a kind for the selection (pin | posed | starch)
    kindChosen = Signal(str)

    def __init__(self, view):
        super().__init__(view)
        self.view = view
        self.drag: Drag | None = None   # the gesture in progress
        self._pan_last = None
        self._space = False
        self._space_panned = True
        self.joint_menu: QMenu | None = None   # the last joint menu shown
        self.handle_menu: QMenu | None = None  # the last handle menu shown

    @property
    def dragging(self) -> bool:
        return self.drag is not None

    # ------------------------------------------------------------------ gestures
    def press(self, event) -> None:
        """A mouse press on the canvas's viewport (``mousePressEvent``)."""
        pos = event.position()
        button = event.button()
        self.pressed.emit()   # a gesture starts: an exact render in flight stops (exact.py)
        if self.drag is not None:
            if button == Qt.RightButton:
                self.cancel_drag()
            event.accept()
            return
        if button == Qt.MiddleButton or (button == Qt.LeftButton and self._space):
            self._pan_last = pos
            self._space_panned = self._space
            self.view.viewport().setCursor(Qt.ClosedHandCursor)
            event.accept()
            return
        if button == Qt.RightButton and self.view.tool != "joint":
            self._handle_menu(pos, event.globalPosition().toPoint())
        if button != Qt.LeftButton:
            event.accept()
            return
        try:
            if self.view.tool == "joint":
                self._joint_click(pos, event.globalPosition().toPoint())
            else:
                self._handle_press(pos, event.modifiers())
        except SplineSkinError as err:
            self.drag = None
            self.errorRaised.emit(str(err))
        event.accept()

    def _handle_press(self, pos: QPointF, mods) -> None:
        view = self.view
        doc = view.doc
        user = view.to_user(pos)
        click = None
        knob = view.knob_at(pos)
        if knob is not None:
            i, mode = view.selected, knob
        else:
            i = view.handle_at(pos)
            if i < 0:
                if doc.source is None:
                    return
                if view.tool == "select" or mods & Qt.ShiftModifier:
                    self._start_band(pos, user, add=bool(mods & Qt.ShiftModifier))
                    return
                cmd = commands.AddHandleCommand(doc, user)
                view.undo.push(cmd)
                i = cmd.index if cmd.index is not None else doc.handle_count - 1
                view.select(i)
                mode = "translate"
            else:
                mode = press_mode(mods)
                if mods & Qt.ShiftModifier and not mods & Qt.ControlModifier:
                    # Shift-click toggles; Shift-drag scales the selection with it in
                    click = ("toggle", i) if i in view.selection else None
                    if i not in view.selection:
                        view.set_selection(view.selection + [i], primary=i)
                elif i not in view.selection:
                    view.select(i)
                else:
                    view.set_selection(view.selection, primary=i)
        indices = [i] if mode == "rest" else list(view.selection or [i])
        P = doc.handle_positions()
        center = P[i] if len(indices) == 1 else P[indices].mean(axis=0)
        drag = Drag(mode, i, doc.transforms[indices], center, user, indices)
        drag.pose0 = (doc.transforms.copy(), doc.kinds)
        if mode in ("rotate", "scale") and doc.puppet.auto:
            # a rotated or scaled handle gives its whole affine: it becomes posed
            kinds = list(doc.kinds)
            for j in indices:
                kinds[j] = "posed"
            doc.set_pose(doc.transforms, tuple(kinds))
        drag.auto = mode != "rest" and doc.puppet.ready()
        drag.click = click
        drag.start_view = np.array([pos.x(), pos.y()])
        drag.view = drag.start_view.copy()
        drag.center_view = view.map_to_view(center)[0]
        self.drag = drag

    def _start_band(self, pos: QPointF, user: np.ndarray, add: bool) -> None:
        """Rubber band from ``pos``: select the handles inside on release."""
        drag = Drag("band", -1, np.zeros((0, 2, 3)), user, user, [])
        drag.start_view = np.array([pos.x(), pos.y()])
        drag.view = drag.start_view.copy()
        drag.add = add
        drag.click = None if add else ("clear",)
        self.drag = drag
        self.view.show_band(drag.start_view, drag.view)

    def move(self, event) -> bool:
        """A mouse move (``mouseMoveEvent``): False when no pan or drag runs (the view's own
        handling then takes it: hover, tool tips)."""
        pos = event.position()
        view = self.view
        if self._pan_last is not None:
            d = pos - self._pan_last
            self._pan_last = pos
            view.horizontalScrollBar().setValue(view.horizontalScrollBar().value() - int(d.x()))
            view.verticalScrollBar().setValue(view.verticalScrollBar().value() - int(d.y()))
            event.accept()
            return True
        drag = self.drag
        if drag is None:
            return False
        user = view.to_user(pos)
        drag.view = np.array([pos.x(), pos.y()])
        drag.moved = drag.moved or bool(np.hypot(*(user - drag.start)) > 0)
        try:
            if drag.mode == "band":
                view.show_band(drag.start_view, drag.view)
            elif drag.mode == "rest":
                drag.rest_pos = view.doc.clear_of_others(drag.index,
                                                         drag.center + (user - drag.start))[0]
                view.show_rest_move(drag.index, drag.rest_pos)
            else:
                drag.T = drag_transform(drag, user)
                if drag.auto:
                    view.doc.preview_pinned(drag.indices, drag.T)
                else:
                    view.doc.preview_transforms(drag.indices, drag.T)
        except SplineSkinError as err:
            self.errorRaised.emit(str(err))
        event.accept()
        return True

    def release(self, event) -> None:
        """A mouse release (``mouseReleaseEvent``)."""
        if self._pan_last is not None and event.button() in (Qt.MiddleButton, Qt.LeftButton):
            self._pan_last = None
            self.view.set_tool(self.view.tool)  # restores the tool cursor
            event.accept()
            return
        if self.drag is not None and event.button() == Qt.LeftButton:
            self.finish_drag()
        event.accept()

    def finish_drag(self) -> None:
        """The drag ends where it is: one undo command (none for a click without motion)."""
        view = self.view
        drag, self.drag = self.drag, None
        if drag is None:
            return
        try:
            if drag.mode == "band":
                self._finish_band(drag)
                return
            if not drag.moved and drag.click is not None:
                self._click_without_motion(drag)
            if drag.mode == "rest":
                if drag.moved and drag.rest_pos is not None:
                    view.undo.push(commands.MoveHandleRestCommand(view.doc, drag.index,
                                                                  drag.rest_pos))
                else:
                    view.update_handles()
                return
            if drag.moved and not np.array_equal(drag.T, drag.T0):
                n = len(drag.indices)
                what = {"translate": "Move", "rotate": "Rotate", "scale": "Scale"}[drag.mode]
                text = f"{what} Handle" if n == 1 else f"{what} {n} Handles"
                self._push_drag(drag, text)
            elif drag.pose0[1] != view.doc.kinds:   # a rotate press without motion
                view.doc.set_pose(*drag.pose0)
        except SplineSkinError as err:
            self.errorRaised.emit(str(err))
        view.drag_ended()

    def _push_drag(self, drag: Drag, text: str) -> None:
        """The drag's undo command: the selection's transforms, or under automatic rotations
        (or with kinds changed at the press) the whole pose, settled, and the kinds."""
        doc = self.view.doc
        if not drag.auto and drag.pose0[1] == doc.kinds:
            self.view.undo.push(commands.TransformHandlesCommand(doc, drag.indices, drag.T0,
                                                                 drag.T, text))
            return
        if drag.auto:
            doc.preview_pinned(drag.indices, drag.T, settle=True)
        else:
            doc.preview_transforms(drag.indices, drag.T)
        T0, kinds0 = drag.pose0
        self.view.undo.push(commands.SetPoseCommand(doc, doc.transforms.copy(), doc.kinds, text,
                                                    old=T0, old_kinds=kinds0))

    def _finish_band(self, drag: Drag) -> None:
        view = self.view
        view.hide_band()
        if not drag.moved and drag.click is not None:
            self._click_without_motion(drag)
            return
        inside = view.handles_in_view_rect(drag.start_view, drag.view)
        chosen = list(dict.fromkeys((view.selection if drag.add else []) + inside))
        view.set_selection(chosen)

    def _click_without_motion(self, drag: Drag) -> None:
        view = self.view
        if drag.click[0] == "clear":
            view.set_selection([])
        elif drag.click[0] == "toggle":
            view.set_selection([j for j in view.selection if j != drag.click[1]])

    def cancel_drag(self) -> None:
        """Esc / right-click during a drag: put the handles back where the drag started."""
        view = self.view
        drag, self.drag = self.drag, None
        if drag is None:
            return
        if drag.mode == "band":
            view.hide_band()
        elif drag.mode == "rest":
            view.update_handles()
        elif drag.auto or drag.pose0[1] != view.doc.kinds:
            view.doc.set_pose(*drag.pose0)
        else:
            view.doc.preview_transforms(drag.indices, drag.T0)
            view.doc.drag_finished()
        view.drag_ended()

    def key_press(self, event) -> bool:
        """A key press (``keyPressEvent``): False when it is not a canvas key (the view's own
        handling then takes it)."""
        view = self.view
        key, mods = event.key(), event.modifiers()
        plain = not mods & (Qt.ControlModifier | Qt.AltModifier | Qt.MetaModifier)
        if key == Qt.Key_Escape:
            if self.drag is not None:
                self.cancel_drag()
            else:
                view.set_selection([])
        elif key == Qt.Key_Space and not event.isAutoRepeat():
            self._space = True
            self._space_panned = False
            view.viewport().setCursor(Qt.OpenHandCursor)
        elif key in (Qt.Key_Delete, Qt.Key_Backspace):
            self.delete_selected()
        elif key == Qt.Key_F and not mods:
            view.fit()
        elif plain and key in ZOOM_KEYS:
            getattr(view, ZOOM_KEYS[key])()
        else:
            return False
        event.accept()
        return True

    def key_release(self, event) -> bool:
        """A key release (``keyReleaseEvent``): False when it is not the Space key."""
        if event.key() == Qt.Key_Space and not event.isAutoRepeat():
            self._space = False
            self.view.set_tool(self.view.tool)
            event.accept()
            if not self._space_panned:
                self.spaceTapped.emit()     # Space without a pan: play / pause
            return True
        return False

    def delete_selected(self) -> None:
        """Remove every selected handle (one undo step). During a drag the drag ends first:
        its motion is dropped and the handles it moved are removed."""
        view = self.view
        if self.drag is not None:
            self.cancel_drag()
        chosen = [i for i in view.selection if 0 <= i < view.doc.handle_count]
        if not chosen:
            return
        view.set_selection([])
        try:
            view.undo.push(commands.RemoveHandlesCommand(view.doc, chosen))
        except SplineSkinError as err:
            self.errorRaised.emit(str(err))

    def _handle_menu(self, pos: QPointF, global_pos) -> QMenu | None:
        """Right-click on a handle: its kind (under automatic rotations) and Delete."""
        view = self.view
        i = view.handle_at(pos)
        if i < 0:
            return None
        if i not in view.selection:
            view.select(i)
        menu = QMenu(view)
        auto = view.doc.puppet.auto
        kind = view.doc.kinds[i] if i < len(view.doc.kinds) else "pin"
        for k, label in (("pin", "Auto-rotate (pin)"), ("posed", "Posed (keep its rotation)"),
                         ("starch", "Starch (stiffen, not pinned)")):
            act = menu.addAction(label)
            act.setCheckable(True)
            act.setChecked(auto and kind == k)
            act.setEnabled(auto)
            act.setData(k)
            act.triggered.connect(lambda _=False, k=k: self.kindChosen.emit(k))
        menu.addSeparator()
        menu.addAction("Delete").triggered.connect(self.delete_selected)
        self.handle_menu = menu
        menu.popup(global_pos)
        return menu

    # ------------------------------------------------------------------ joints
    def _joint_click(self, pos: QPointF, global_pos) -> None:
        hit = self.view.joint_at(pos)
        if hit is None:
            return
        self.show_joint_menu(*hit, global_pos)

    def show_joint_menu(self, spline: int, joint: int, global_pos=None) -> QMenu:
        """Popup (non-blocking) to change one joint's kind or pin it."""
        doc = self.view.doc
        current = doc.current_joints()[spline][joint]
        o = doc.offsets
        n = int(o[spline + 1] - o[spline])
        closed = len(doc.current_joints()[spline]) == n
        open_end = not closed and joint in (0, n)
        menu = QMenu(self.view)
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
            self.view.undo.push(commands.SetJointCommand(self.view.doc, spline, joint, kind,
                                                         pinned))
        except SplineSkinError as err:
            self.errorRaised.emit(str(err))
