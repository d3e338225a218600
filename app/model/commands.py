"""Undo commands: one small symmetric QUndoCommand per edit (orange-canvas-core style).

Each command only calls :class:`app.model.document.EditorDocument` methods. Transform edits store the
old and new (2,3) matrices; edits that change the rest state (add/remove/move a handle, joints,
settings) store whole document snapshots, because they may bake the deformed pose into a new rest
drawing and undo must bring back exactly the previous control points.

A whole drag is one step: the canvas previews transforms while dragging and pushes one
:class:`TransformHandleCommand` on release (its first ``redo`` just re-applies the final value).
"""
from __future__ import annotations

import numpy as np
from PySide6.QtGui import QUndoCommand

from splineskin.app.model.document import EditorDocument
from splineskin.core.errors import SplineSkinError
from splineskin.app.model.values import EditorSettings


def _pair(old, new, shape: tuple) -> tuple[np.ndarray, np.ndarray]:
    """``old`` and ``new`` transforms as float64 copies, each checked to have ``shape``."""
    out = []
    for name, T in (("old", old), ("new", new)):
        T = np.array(T, dtype=np.float64)
        if T.shape != shape:
            raise ValueError(f"{name} transforms must be {shape}, got {T.shape}")
        out.append(T)
    return out[0], out[1]


class _SnapshotCommand(QUndoCommand):
    """Runs an edit once, then flips between the before/after snapshots."""

    def __init__(self, doc: EditorDocument, text: str):
        super().__init__(text)
        self._doc = doc
        self._before = doc.snapshot()
        self._after = None

    def apply(self) -> None:  # the edit itself, run on the first redo
        raise NotImplementedError

    def redo(self) -> None:
        if self._after is None:
            try:
                self.apply()
            except SplineSkinError as err:
                # Qt swallows what redo raises: put the document back, drop this step
                # (obsolete: the stack deletes it) and say why
                self._doc.restore(self._before)
                self.setObsolete(True)
                self._doc.message.emit("error", str(err))
                return
            self._after = self._doc.snapshot()
        else:
            self._doc.restore(self._after)

    def undo(self) -> None:
        # Remember the operator that arrived meanwhile, so that redo is instant.
        if self._after is not None and self._after.deformer is None and self._doc.operator_ready:
            self._after = self._doc.snapshot()
        self._doc.restore(self._before)


class AddHandleCommand(_SnapshotCommand):
    def __init__(self, doc: EditorDocument, position):
        super().__init__(doc, "Add Handle")
        self._position = np.asarray(position, dtype=np.float64).copy()
        self.index: int | None = None

    def apply(self) -> None:
        self.index = self._doc.add_handle(self._position)


class RemoveHandleCommand(_SnapshotCommand):
    def __init__(self, doc: EditorDocument, index: int):
        super().__init__(doc, "Remove Handle")
        self._index = int(index)

    def apply(self) -> None:
        self._doc.remove_handle(self._index)


class MoveHandleRestCommand(_SnapshotCommand):
    def __init__(self, doc: EditorDocument, index: int, position):
        super().__init__(doc, "Move Handle (rest)")
        self._index = int(index)
        self._position = np.asarray(position, dtype=np.float64).copy()

    def apply(self) -> None:
        self._doc.move_handle_rest(self._index, self._position)


class SetJointCommand(_SnapshotCommand):
    def __init__(self, doc: EditorDocument, spline: int, joint: int, kind: str, pinned: bool):
        super().__init__(doc, f"Set Joint {kind}{' (pinned)' if pinned else ''}")
        self._args = (int(spline), int(joint), str(kind), bool(pinned))

    def apply(self) -> None:
        self._doc.set_joint(*self._args)


class SetSettingsCommand(_SnapshotCommand):
    def __init__(self, doc: EditorDocument, settings: EditorSettings):
        super().__init__(doc, "Change Settings")
        self._settings = settings

    def apply(self) -> None:
        self._doc.set_settings(self._settings)


class TransformHandleCommand(QUndoCommand):
    """Handle ``index`` goes from transform ``old`` to ``new`` (both (2,3))."""

    def __init__(self, doc: EditorDocument, index: int, old, new, text: str = "Move Handle"):
        super().__init__(text)
        self._doc = doc
        self._index = int(index)
        self._old, self._new = _pair(old, new, (2, 3))

    def redo(self) -> None:
        self._doc.set_transform(self._index, self._new)

    def undo(self) -> None:
        self._doc.set_transform(self._index, self._old)


class SetAllTransformsCommand(QUndoCommand):
    """All transforms at once (e.g. Reset Pose)."""

    def __init__(self, doc: EditorDocument, new, text: str = "Reset Pose"):
        super().__init__(text)
        self._doc = doc
        self._old = doc.transforms.copy()
        self._new = np.array(new, dtype=np.float64)

    def redo(self) -> None:
        self._doc.set_transforms(self._new)

    def undo(self) -> None:
        self._doc.set_transforms(self._old)


class RemoveHandlesCommand(_SnapshotCommand):
    """Delete several handles at once (Delete with a multi-selection)."""

    def __init__(self, doc: EditorDocument, indices):
        idx = sorted({int(i) for i in indices})
        super().__init__(doc, "Remove Handle" if len(idx) == 1 else f"Remove {len(idx)} Handles")
        self._indices = idx

    def apply(self) -> None:
        self._doc.remove_handles(self._indices)


class RevertToOriginalCommand(_SnapshotCommand):
    """File ▸ Revert to Original: the drawing as in its file, handles kept at their places."""

    def __init__(self, doc: EditorDocument):
        super().__init__(doc, "Revert to Original")

    def apply(self) -> None:
        self._doc.revert_to_original()


class TransformHandlesCommand(QUndoCommand):
    """Handles ``indices`` (n,) go from transforms ``old`` to ``new`` (both (n,2,3)): a drag of
    a selection, one undo step."""

    def __init__(self, doc: EditorDocument, indices, old, new, text: str = "Move Handles"):
        super().__init__(text)
        self._doc = doc
        self._indices = [int(i) for i in indices]
        self._old, self._new = _pair(old, new, (len(self._indices), 2, 3))

    def redo(self) -> None:
        self._doc.set_transforms_of(self._indices, self._new)

    def undo(self) -> None:
        self._doc.set_transforms_of(self._indices, self._old)


class SetPoseCommand(QUndoCommand):
    """The whole pose and the handles' kinds go from ``old`` (k,2,3) / ``old_kinds`` (default:
    the document's now) to ``new`` / ``kinds``: a drag under automatic rotations (every
    transform is solved), a handle made posed, starch or a pin again (Auto-rotate)."""

    def __init__(self, doc: EditorDocument, new, kinds, text: str, old=None, old_kinds=None):
        super().__init__(text)
        self._doc = doc
        self._old, self._new = _pair(doc.transforms if old is None else old, new,
                                     (doc.handle_count, 2, 3))
        self._old_kinds = tuple(doc.kinds if old_kinds is None else old_kinds)
        self._kinds = tuple(kinds)

    def redo(self) -> None:
        self._doc.set_pose(self._new, self._kinds)

    def undo(self) -> None:
        self._doc.set_pose(self._old, self._old_kinds)


class SetAnimationCommand(QUndoCommand):
    """The animation goes from the document's current one to ``new`` (a key set or deleted, an
    ease, the timing, a saved / renamed / deleted pose). Both are private copies; undo and redo
    give the handles the pose of the current frame (unless ``repose`` is False: the saved poses
    do not move the handles). Commands with the same ``merge`` id merge
    (a spin box's steps are one undo step)."""

    def __init__(self, doc: EditorDocument, new, text: str, merge: int = -1, *,
                 repose: bool = True):
        super().__init__(text)
        self._doc = doc
        self._repose = bool(repose)
        self._old = None if doc.animation is None else doc.animation.copy()
        self._new = None if new is None else new.copy()
        self._merge = int(merge)

    def id(self) -> int:
        return self._merge

    def mergeWith(self, other) -> bool:
        if other.id() != self._merge or self._merge < 0:
            return False
        self._new = other._new
        return True

    def redo(self) -> None:
        self._doc.set_animation(self._new, repose=self._repose)

    def undo(self) -> None:
        self._doc.set_animation(self._old, repose=self._repose)
