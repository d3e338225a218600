"""The document's animation track: keys, the current frame and named poses.

:class:`AnimationTrack` is owned by :class:`splineskin.app.model.document.EditorDocument`
(``doc.track``) and owns the :class:`splineskin.core.anim.keys.Animation` (``animation``; None until
the user sets a key or saves a pose) and the current frame (``frame``). It reads the handles
through the document's public interface (``handles``, ``transforms``, ``handle_count``), reports
through its signals ``keysChanged`` and ``frameChanged(int)`` (the document forwards them as its
own), and gives a frame's pose to the document through the ``pose(T, final)`` callback it was
built with. Scrubbing (:meth:`AnimationTrack.set_frame`) interpolates the keys and hands the
pose over: the handles take it with the regular solve — the same path as a drag step, so the
canvas follows through ``transformsChanged`` / ``pointsChanged``. Key edits go through
:meth:`AnimationTrack.set_animation` with a whole new animation (undo commands store the old
and the new one, ``app/model/commands.py``).

Keys store poses relative to the rest drawing. When the rest drawing changes under them (a
handle added, removed or re-placed on a bent drawing bakes the pose, ``Save Drawing As`` adopts
it) every key and saved pose is re-expressed about the new rest: ``T_key ∘ T_now⁻¹`` per handle,
so each handle keeps its path through every key exactly (the art in between follows the new
weights); a new handle gets the identity in every key (it stays where it was placed); a removed
handle leaves every key. Revert to Original composes the keys back with the bakes' transforms
(for the handles that existed at each bake).

Thread: UI thread only; a scrub step is one interpolation and one regular solve (microseconds
to a millisecond).
"""
from __future__ import annotations

import numpy as np
from PySide6.QtCore import QObject, Signal

from splineskin.core.anim.keys import Animation
from splineskin.core.errors import SplineSkinError
from splineskin.core.geometry import affine

#: A new animation's frame rate and length.
DEFAULT_FPS = 24.0
DEFAULT_FRAMES = 48


def _rebase(T: np.ndarray, now: np.ndarray) -> np.ndarray:
    """(k,2,3) each ``T[j] ∘ now[j]⁻¹``: a pose about a rest that ``now`` (k,2,3) bent."""
    return np.array([affine.compose(t, affine.invert(n)) for t, n in zip(T, now)]).reshape(-1, 2, 3)


class AnimationTrack(QObject):
    """Keys, frame and poses of the editor's document (module docstring).

    Signals
    -------
    keysChanged : the animation changed (keys, eases, timing, poses)
    frameChanged(int) : the current frame changed (scrub, playback, a shorter animation)
    """

    keysChanged = Signal()
    frameChanged = Signal(int)

    def __init__(self, doc, pose) -> None:
        super().__init__(doc)
        self._doc = doc
        self._pose = pose            # pose(T (k,2,3), final): the handles take a frame's pose
        self.animation: Animation | None = None
        self.frame = 0

    def reset(self, anim: Animation | None = None, frame: int = 0) -> None:
        """A copy of ``anim`` (or none) at ``frame``: a new drawing, a rig, an undo."""
        self.animation = None if anim is None else anim.copy()
        self.frame = int(frame)

    def copy(self) -> Animation | None:
        """A private copy of the animation (None when there is none): a snapshot, a rig."""
        return None if self.animation is None else self.animation.copy()

    # ------------------------------------------------------------------ queries
    @property
    def frames(self) -> int:
        return self.animation.frames if self.animation is not None else DEFAULT_FRAMES

    @property
    def fps(self) -> float:
        return self.animation.fps if self.animation is not None else DEFAULT_FPS

    @property
    def has_keys(self) -> bool:
        return self.animation is not None and bool(self.animation.keys)

    def key_frames(self) -> list[int]:
        return [k.frame for k in self.animation.keys] if self.animation is not None else []

    def poses_of(self, frames) -> np.ndarray:
        """(F,k,2,3) the poses of ``frames``: interpolated keys, or the current pose when there
        are none."""
        doc = self._doc
        if not self.has_keys:
            return np.repeat(doc.transforms[None], len(list(frames)), axis=0)
        return self.animation.poses_at(frames, doc.handles, doc.transforms)

    def edited_animation(self) -> Animation:
        """A copy of the animation to edit (a new, empty one when there is none)."""
        if self.animation is None:
            return Animation(fps=DEFAULT_FPS, frames=DEFAULT_FRAMES)
        return self.animation.copy()

    # ------------------------------------------------------------------ edits
    def set_animation(self, anim: Animation | None, *, repose: bool = True) -> None:
        """Make ``anim`` (copied) the animation; with ``repose`` and keys, the handles take the
        pose of the current frame (what undo of a key edit shows)."""
        handle_count = self._doc.handle_count
        if anim is not None:
            for key in anim.keys:
                if key.transforms.shape != (handle_count, 2, 3):
                    raise SplineSkinError(f"the key at frame {key.frame} has "
                                          f"{len(key.transforms)} transforms for "
                                          f"{handle_count} handles")
        self.animation = None if anim is None else anim.copy()
        if self.frame >= self.frames:
            self.frame = self.frames - 1
        self.keysChanged.emit()
        if repose and self.has_keys:
            self.set_frame(self.frame, final=True)
        else:
            self.frameChanged.emit(self.frame)

    def keyed(self, frame: int | None = None, ease=None) -> Animation:
        """The animation with a key at ``frame`` (default: the current one) holding the current
        transforms (``ease``: None keeps a replaced key's)."""
        anim = self.edited_animation()
        if self._doc.handle_count == 0:
            raise SplineSkinError("add handles before setting a key: a key stores their pose")
        anim.set_key(self.frame if frame is None else frame, self._doc.transforms.copy(), ease)
        return anim

    def set_frame(self, frame: int, *, final: bool = False) -> None:
        """Go to ``frame`` (clamped to the animation): the handles take its pose and the art
        follows (regular solve; with ``final`` also the flexible / adaptive refinement)."""
        f = int(max(0, min(int(frame), self.frames - 1)))
        self.frame = f
        doc = self._doc
        if self.has_keys and doc.handle_count:
            self._pose(self.animation.poses_at([f], doc.handles, doc.transforms)[0], final)
        self.frameChanged.emit(f)

    # ------------------------------------------------------------------ rest changes
    def rebase(self, now: np.ndarray) -> None:
        """The rest drawing became the current pose ``now`` (k,2,3): keys and poses follow."""
        if self.animation is not None:
            turn = np.degrees(affine.decompose(now)[0])
            self.animation.map_poses(lambda P: _rebase(P, now), lambda a: a - turn)

    def handles_added(self, count: int) -> None:
        """``count`` handles were appended: the identity in every key."""
        if self.animation is not None:
            for _ in range(count):
                self.animation.add_handle(affine.IDENTITY)

    def handles_removed(self, indices) -> None:
        """The handles ``indices`` were removed: they leave every key."""
        if self.animation is not None:
            for i in sorted(indices, reverse=True):
                self.animation.remove_handle(i)

    def permuted(self, perm: np.ndarray) -> None:
        """The handles were reordered (new index i was old index ``perm[i]``)."""
        if self.animation is not None:
            self.animation.map_poses(lambda P: P[perm], lambda a: a[perm])

    def reverted(self, bakes) -> None:
        """Revert to Original: compose the keys back with each bake's transforms (newest
        first) for the handles that existed at that bake."""
        anim = self.animation
        if anim is None:
            return

        def back(P):
            P = P.copy()
            for T in reversed([b[1] for b in bakes]):
                n = min(len(T), len(P))
                P[:n] = np.array([affine.compose(p, t) for p, t in zip(P[:n], T[:n])])
            return P

        anim.map_poses(back, lambda a: None)
