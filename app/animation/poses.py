"""The poses list of the timeline dock: named poses saved with the rig.

A pose is the handles' transforms (k,2,3) under a name, kept in the animation's ``poses``
(so File ▸ Save Rig writes them). Save stores the current transforms, Apply sets them on the
handles (one undo step, :class:`splineskin.app.model.commands.SetAllTransformsCommand`), Rename and
Delete edit the list (:class:`splineskin.app.model.commands.SetAnimationCommand`). Names come from
:meth:`PosesPanel.ask_name`, which tests replace so nothing blocks.

Thread: UI thread only.
"""
from __future__ import annotations

from PySide6.QtWidgets import (QHBoxLayout, QInputDialog, QListWidget, QToolButton, QVBoxLayout,
                               QWidget)

from splineskin.app.model import commands
from splineskin.core.anim.keys import MAX_NAME_LENGTH
from splineskin.core.errors import SplineSkinError


class PosesPanel(QWidget):
    """List + Save / Apply / Rename / Delete (module docstring)."""

    def __init__(self, window, parent=None):
        super().__init__(parent)
        self.win = window
        self.doc = window.doc
        self.list = QListWidget(self)
        self.list.setToolTip("Saved poses (double-click applies one)")
        self.list.setMinimumHeight(24)      # the dock must not make the window taller
        self.list.itemDoubleClicked.connect(lambda item: self.apply_pose(item.text()))
        lay = QVBoxLayout(self)
        lay.setContentsMargins(0, 0, 0, 0)
        lay.setSpacing(2)
        lay.addWidget(self.list, 1)
        row = QHBoxLayout()
        row.setSpacing(2)
        for text, slot, tip in (
                ("Save Pose", self.save_pose, "Save the handles' transforms under a name"),
                ("Apply", self.apply_selected, "Give the handles the selected pose (undoable)"),
                ("Rename", self.rename_selected, "Rename the selected pose"),
                ("Delete", self.delete_selected, "Delete the selected pose")):
            b = QToolButton(self)
            b.setText(text)
            b.setToolTip(tip)
            b.clicked.connect(lambda _=False, f=slot: f())
            row.addWidget(b)
        lay.addLayout(row)
        self.doc.keysChanged.connect(self.refresh)
        self.refresh()

    def ask_name(self, title: str, default: str) -> str:
        """A modal text question ("" when cancelled; tests replace this method)."""
        text, ok = QInputDialog.getText(self, title, "Pose name:", text=default)
        return text if ok else ""

    def names(self) -> list[str]:
        a = self.doc.animation
        return list(a.poses) if a is not None else []

    def refresh(self) -> None:
        current = self.selected_name()
        self.list.clear()
        self.list.addItems(self.names())
        if current in self.names():
            self.list.setCurrentRow(self.names().index(current))

    def selected_name(self) -> str | None:
        item = self.list.currentItem()
        return item.text() if item is not None else None

    def _check_name(self, name: str) -> str | None:
        name = name.strip()
        if not name:
            return None
        if len(name) > MAX_NAME_LENGTH:
            self.win.report("error", f"a pose name has at most {MAX_NAME_LENGTH} characters")
            return None
        return name

    def _push(self, anim, text: str) -> None:
        try:
            self.win.undo.push(commands.SetAnimationCommand(self.doc, anim, text, repose=False))
        except SplineSkinError as err:
            self.win.report("error", str(err))

    def save_pose(self, name: str | None = None) -> None:
        d = self.doc
        if d.handle_count == 0:
            self.win.report("error", "add handles before saving a pose: a pose is their "
                                     "transforms")
            return
        if name is None:
            name = self.ask_name("Save Pose", f"pose {len(self.names()) + 1}")
        name = self._check_name(name)
        if name is None:
            return
        anim = d.edited_animation()
        anim.poses[name] = d.transforms.copy()
        self._push(anim, f"Save Pose '{name}'")
        self.win.report("info", f"saved the pose '{name}'")

    def apply_pose(self, name: str) -> None:
        d = self.doc
        pose = d.animation.poses.get(name) if d.animation is not None else None
        if pose is None:
            return
        try:
            self.win.undo.push(commands.SetAllTransformsCommand(d, pose, f"Apply Pose '{name}'"))
        except SplineSkinError as err:
            self.win.report("error", str(err))

    def apply_selected(self) -> None:
        name = self.selected_name()
        if name is not None:
            self.apply_pose(name)

    def rename_selected(self, new: str | None = None) -> None:
        old = self.selected_name()
        if old is None:
            return
        new = self._check_name(self.ask_name("Rename Pose", old) if new is None else new)
        if new is None or new == old:
            return
        if new in self.names():
            self.win.report("error", f"a pose named '{new}' exists already")
            return
        anim = self.doc.edited_animation()
        anim.poses = {(new if n == old else n): p for n, p in anim.poses.items()}
        self._push(anim, f"Rename Pose '{old}'")

    def delete_selected(self) -> None:
        name = self.selected_name()
        if name is None:
            return
        anim = self.doc.edited_animation()
        anim.poses.pop(name, None)
        self._push(anim, f"Delete Pose '{name}'")
