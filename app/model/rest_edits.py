"""Rest edits of the editor's document: add, remove and move handles, bake, revert, adopt.

Adding or removing a handle never makes the art jump. The rule: when every transform is the
identity the handle is simply added (the rest pose *is* what is on screen); otherwise the current
deformed result is first **baked** as the new rest pose (the deformed splines are written into a
copy of the SVG and re-read, joint kinds are carried over as overrides, every handle's rest
position becomes its current position, transforms reset to identity) and then the handle is
added. After a bake the rest drawing differs from the file on disk (``baked`` is true); saving a
rig then also writes that rest drawing beside it (see ``app/shell/files.py``).

Rest and pose: **Reset Pose** sets every transform to the identity, which shows the *rest*
drawing (the file's, or the one the last bake adopted). **Revert to Original**
(:meth:`RestEditor.revert_to_original`) goes back to the drawing *as in its file*: the
document's :class:`~splineskin.app.model.rest.RestDrawing` keeps that drawing (``original``),
each handle's position on it (``origins`` (k,2)) and the bakes since (each bake's operator and
transforms), so a handle added on a bent drawing is pulled back through the bakes
(:func:`~splineskin.app.model.rest.pull_back`) to where it sits on the original.

:class:`RestEditor` is owned by :class:`splineskin.app.model.document.EditorDocument`
(``doc.edits``; the document's methods of the same names call it) and owns no state: each edit
is a sequence of calls to the owners — the rest drawing and its history
(:class:`~splineskin.app.model.rest.RestDrawing`), the keys
(:class:`~splineskin.app.model.animation.AnimationTrack`), the operator in use
(:class:`~splineskin.app.model.solving.DocumentSolver`) and the document's handles and joints
(:meth:`EditorDocument.set_handles`, :meth:`EditorDocument.set_rest_pose`, which tell the views)
— in the order that keeps every per-handle array (rest positions, transforms, places on the
original, keys) about the same handles.

Thread: UI thread.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from splineskin.app.model.values import IDENTITY
from splineskin.core import rig as crig
from splineskin.core.errors import SolverError
from splineskin.core.weights.fields import min_handle_distance

#: How far a moved handle stops from another, in units of the weights' minimum distance
#: (:func:`splineskin.core.weights.fields.min_handle_distance`; the margin keeps the pair
#: apart when the move itself changes the drawing's extent a little).
CLEARANCE = 2.0


class RestEditor:
    """The edits that change the handles' rest state or the rest drawing (module docstring)."""

    def __init__(self, doc, rest, track, solver) -> None:
        self._doc, self._rest, self._track, self._solver = doc, rest, track, solver

    def bake(self) -> bool:
        """Adopt the deformed drawing as the new rest pose (transforms → identity).

        Returns True when something was baked (False if the transforms were already identity).
        """
        doc = self._doc
        if doc.source is None or doc.is_identity():
            return False
        overrides = crig.joint_map(doc.current_joints())
        positions = doc.handle_positions()
        self._rest.bake(doc.per_spline(), doc.offsets, self._solver.usable_deformer(),
                        doc.transforms, doc.overrides)
        self._track.rebase(doc.transforms)
        # the caller (add or remove a handle) announces the new structure itself
        doc.set_rest_pose(positions, overrides, structure=False)
        return True

    def adopt_file(self, path: str | Path) -> None:
        """The deformed drawing was written to ``path``: that file becomes the document (rest
        drawing and original), the handles stay where they are with identity transforms."""
        doc = self._doc
        overrides = crig.joint_map(doc.current_joints())
        positions = doc.handle_positions()
        self._rest.adopt(path, doc.offsets, positions)
        self._track.rebase(doc.transforms)
        doc.set_rest_pose(positions, overrides, path=Path(path))

    def add_handle(self, position) -> int:
        """Add a handle at ``position`` (2,) user coordinates; returns its index."""
        return self.add_handles(np.asarray(position, dtype=np.float64).reshape(1, -1))[0]

    def add_handles(self, positions) -> list[int]:
        """Add handles at ``positions`` (k,2) user coordinates as one edit (one bake, one
        precompute); returns their indices. The handle tool's click is ``add_handle``."""
        P = np.asarray(positions, dtype=np.float64)
        if P.ndim != 2 or P.shape[1] != 2 or not np.all(np.isfinite(P)):
            raise SolverError(f"handle positions must be (k,2) finite numbers, got {positions!r}")
        doc = self._doc
        # automatic rotations on a posed drawing: the rest drawing stays (Puppet Warp), the
        # clicks map back to it and each new pin starts with the pose's own map there
        rest = doc.puppet.pull_back(P)
        if rest is None:
            self.bake()
            rest, new_T = P, np.repeat(IDENTITY[None], len(P), axis=0)
        else:
            new_T = np.einsum("qk,kij->qij", doc.deformer.field.evaluate(rest), doc.transforms)
        first = doc.handle_count
        self._rest.add(rest)
        self._track.handles_added(len(P))
        perm = doc.set_handles(np.vstack([doc.handles, rest]),
                               np.concatenate([doc.transforms, new_T]),
                               doc.kinds + ("pin",) * len(P))
        new = list(range(first, doc.handle_count))
        if perm is not None:   # the cage was reordered: where did the new handles go?
            where = np.argsort(perm)
            new = [int(where[i]) for i in new]
        return new

    def remove_handle(self, index: int) -> None:
        """Remove handle ``index`` (bakes first so the art stays where it is)."""
        self.remove_handles([index])

    def remove_handles(self, indices) -> None:
        """Remove the handles ``indices`` as one edit (one bake, one precompute)."""
        doc = self._doc
        idx = sorted({int(i) for i in indices})
        for i in idx:
            if not 0 <= i < doc.handle_count:
                raise IndexError(f"handle index must be in [0, {doc.handle_count}), got {i}")
        if not idx:
            return
        self.bake()
        self._rest.delete(idx)
        self._track.handles_removed(idx)
        doc.set_handles(np.delete(doc.handles, idx, axis=0), np.delete(doc.transforms, idx, axis=0),
                        tuple(k for i, k in enumerate(doc.kinds) if i not in set(idx)))

    def clear_of_others(self, index: int, position) -> tuple[np.ndarray, int | None]:
        """Where a rest move of handle ``index`` to ``position`` (2,) stops: ``position``, or
        the point :data:`CLEARANCE` minimum distances from the nearest other handle on the
        way out from it towards the handle's own rest (as a Puppet Warp pin cannot be
        dropped onto another). Returns (position (2,), the handle it stopped at or None).
        Cost O(k + curves)."""
        doc = self._doc
        P = np.asarray(position, dtype=np.float64).reshape(2).copy()
        others = np.delete(doc.handles, index, axis=0)
        if len(others) == 0 or doc.source is None:
            return P, None
        r = CLEARANCE * min_handle_distance(np.vstack([others, P]),
                                            doc.source.rest_points().reshape(-1, 2))
        home = doc.handles[index]
        stopped = None
        for _ in range(4):   # a few handles in a cluster: step out of each in turn
            d = np.hypot(*(others - P).T)
            j = int(np.argmin(d))
            if d[j] >= r:
                break
            away = P - others[j] if d[j] > 0 else home - others[j]
            n = float(np.hypot(*away))
            away = away / n if n > 0 else np.array([1.0, 0.0])
            P = others[j] + away * r
            stopped = j + (j >= index) if stopped is None else stopped
        return P, stopped

    def move_handle_rest(self, index: int, position) -> None:
        """Move handle ``index``'s rest position (the art does not move; weights change). The
        move stops short of another handle (:meth:`clear_of_others`; ``notice`` says so)."""
        doc = self._doc
        if not 0 <= index < doc.handle_count:
            raise IndexError(f"handle index must be in [0, {doc.handle_count}), got {index}")
        P, near = self.clear_of_others(index, position)
        if near is not None:
            doc.notice.emit(f"handle {index + 1} stopped next to handle {near + 1}: two handles "
                            "cannot share a place (the weights need them apart)")
        self.bake()
        H = doc.handles.copy()
        H[index] = P
        self._rest.move(index, H[index])
        doc.set_handles(H, doc.transforms, doc.kinds)

    def revert_to_original(self) -> bool:
        """The drawing as in its file, every handle at its place on it with the identity (one
        edit; handles added since stay). False when there is nothing to revert."""
        doc, original = self._doc, self._rest.original
        if original is None or (doc.source is original and doc.is_identity()):
            return False
        self._track.reverted(self._rest.bakes)
        origins, overrides = self._rest.revert(doc.overrides)
        doc.set_rest_pose(origins, overrides)
        return True
