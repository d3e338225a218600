"""The editor's document: the single source of truth of an editing session.

It owns the file ``path``, the handles (rest positions ``handles`` (k,2), affine ``transforms``
(k,2,3), ``kinds`` pin | posed | starch), the joint ``overrides`` (a
:data:`splineskin.core.rig.JointMap`) and the ``settings``, and the parts that hold the rest,
each the single owner of its state (the document calls their methods, forwards their signals):

* ``solver`` — :class:`~splineskin.app.model.solving.DocumentSolver`: the operator and its
  cache, the deformed control points (S,4,2), the regular / flexible / preview solves, the
  deferred drag step, the background worker and its jobs;
* ``track`` — :class:`~splineskin.app.model.animation.AnimationTrack`: keys, poses, the frame;
* ``rest`` — :class:`~splineskin.app.model.rest.RestDrawing`: the rest drawing (``source``;
  ``baked``), what is derived from it, the drawing as in its file, the handles' places on it
  and the bakes since;
* ``edits`` — :class:`~splineskin.app.model.rest_edits.RestEditor` (no state): adding, removing
  or moving a handle (the art never jumps), Revert to Original, adopting a saved drawing;
* ``puppet`` — :class:`~splineskin.app.model.puppet.PuppetPose`: automatic rotations, the pose
  solved around the pins (:meth:`EditorDocument.preview_pinned`).

Canvas items, panels and the shell mirror the document through its signals and send edits back
through its methods (``points``, ``frame``, ``add_handles`` ... are thin delegates to the
owning part: the document is the one object other rooms talk to); undo commands
(``app/model/commands.py``) only call ``snapshot``, ``restore`` and the edit methods.

Harmonic weights need a simple cage: below 3 handles nothing is computed and ``note`` says
what is missing; a click order whose cage crosses itself is replaced by the angular order
(``handlesPermuted`` tells the canvas).

Threading: every method runs on the UI thread; the precompute, flexible solve and adaptive
refinement run on :class:`splineskin.app.model.workers.Worker` from requests that capture
copies, applied only while they still match ("latest request wins"). Companions: values
(``values.py``), worker requests (``jobs.py``), rig conversions (``rigs.py``).
"""
from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
from PySide6.QtCore import QObject, Signal

from splineskin.app.model import rigs
from splineskin.app.model.parts import forward as _forward, frozen as _frozen, view as _view
from splineskin.app.model.animation import AnimationTrack
from splineskin.app.model.puppet import KINDS, PuppetPose
from splineskin.app.model.rest import RestDrawing, cage_order
from splineskin.app.model.rest_edits import RestEditor
from splineskin.app.model.solving import DocumentSolver
from splineskin.app.model.values import IDENTITY, EditorSettings, Snapshot
from splineskin.core import resume
from splineskin.core import rig as crig
from splineskin.core.errors import SolverError
from splineskin.core.skin2d.joints import Joint
from splineskin.core.skin2d.operator import per_spline


class EditorDocument(QObject):
    """Model of one editing session (see module docstring).

    Signals
    -------
    sourceChanged : a new rest drawing (file opened, bake, undo across a bake) → rebuild items
    handlesChanged : handles added/removed/moved in the rest pose, or their kinds changed
    transformsChanged : one or more transforms changed (a drag step, undo, typed values)
    pointsChanged : the deformed control points changed → update path items
    deformerChanged : a new operator is in use (overlays, joint badges)
    operatorReady : the operator for the current rest state was adopted
    jointsChanged, settingsChanged : the joint overrides, the settings changed
    busyChanged(bool, str) : background work started/stopped, with its label
    progress(float, str) : background progress
    message(str level, str text) : "info" | "warning" | "error" for the window to show
    notice(str) : an edit was changed to keep the drawing usable (a handle stopped short)
    noteChanged(str) : what keeps the weights from being computed ("" when nothing)
    handlesPermuted(object) : handles were reordered; new index i was old index perm[i]
    frameChanged(int) : the current frame changed (scrub, playback, a shorter animation)
    keysChanged : the animation changed (keys, eases, timing, poses; app/model/animation.py)
    The solver's signals (points, operator, jobs, note) and the track's are forwarded as such.
    """

    sourceChanged = Signal()
    handlesChanged = Signal()
    transformsChanged = Signal()
    pointsChanged = Signal()
    deformerChanged = Signal()
    jointsChanged = Signal()
    settingsChanged = Signal()
    busyChanged = Signal(bool, str)
    progress = Signal(float, str)
    message = Signal(str, str)
    operatorReady = Signal()
    noteChanged = Signal(str)
    handlesPermuted = Signal(object)
    frameChanged = Signal(int)
    keysChanged = Signal()
    notice = Signal(str)

    def __init__(self, parent: QObject | None = None, *, synchronous: bool = False):
        super().__init__(parent)
        self.path: Path | None = None
        self.handles = np.zeros((0, 2))
        self.transforms = np.zeros((0, 2, 3))
        #: each handle's kind: pin | posed | starch (app/model/puppet.py)
        self.kinds: tuple[str, ...] = ()
        self.overrides: crig.JointMap = {}
        self.settings = EditorSettings()
        #: the operator, the points, the solves and the jobs (app/model/solving.py)
        self.solver = DocumentSolver(self, synchronous=synchronous)
        for name in ("pointsChanged", "deformerChanged", "operatorReady", "busyChanged",
                     "progress", "message", "noteChanged"):
            getattr(self.solver, name).connect(getattr(self, name))
        #: keys, poses and the current frame (app/model/animation.py)
        self.track = AnimationTrack(self, self._take_pose)
        self.track.keysChanged.connect(self.keysChanged)
        self.track.frameChanged.connect(self.frameChanged)
        #: the rest drawing, the file's drawing, the handles' places on it, the bakes (rest.py)
        self.rest = RestDrawing()
        #: add, remove, move handles, bake, revert, adopt (app/model/rest_edits.py; no state)
        self.edits = RestEditor(self, self.rest, self.track, self.solver)
        #: automatic rotations: the pose solved around the pins (app/model/puppet.py)
        self.puppet = PuppetPose(self)
        self.solver.operatorReady.connect(self.puppet.prepare)

    # ------------------------------------------------------------------ the solver's state
    deformer = _view("solver", "deformer", "The operator in use (a core Deformer) or None.")
    points = _view("solver", "points", "The deformed control points (S,4,2) (solver.points).")
    offsets = _view("solver", "offsets", "The points' spline offsets (S+1,).")
    curve_count = _view("solver", "curve_count", "Curves the solver fits.")
    operator_ready = _view("solver", "operator_ready", "The operator fits the rest state.")
    busy = _view("solver", "busy", "A background job is in flight.")
    preview = _view("solver", "preview", "The preview operator of a new handle, or None.")
    preview_active = _view("solver", "preview_active", "Drags use a preview operator.")
    flexible_ms = _view("solver", "flexible_ms", "The fastest recent flexible solve (ms).")
    last_solve_ms = _view("solver", "last_solve_ms", "The last drag step's solve (ms).")
    live_flexible_steps = _view("solver", "live_flexible_steps",
                                           "Drag steps the flexible solve ran live for.")
    note = _view("solver", "note", "What keeps the weights from being computed.")
    worker = _view("solver", "worker", "The background worker (the solver's).")

    deferred = _forward("solver", DocumentSolver.deferred)
    solve_deferred = _forward("solver", DocumentSolver.solve_deferred)

    live_flexible = _forward("solver", DocumentSolver.live_flexible)
    require_final = _forward("solver", DocumentSolver.require_final)
    drag_finished = _forward("solver", DocumentSolver.drag_finished)
    request_precompute = _forward("solver", DocumentSolver.request_precompute)
    cancel_work = _forward("solver", DocumentSolver.cancel_work)
    shutdown = _forward("solver", DocumentSolver.shutdown)

    # ------------------------------------------------------------------ the track's state
    animation = _view("track", "animation", "The animation (core Animation) or None.")
    frames = _view("track", "frames", "The animation's frame count.")
    fps = _view("track", "fps", "The animation's frame rate.")
    has_keys = _view("track", "has_keys", "True when the animation has keys.")

    @property
    def frame(self) -> int:
        """The current frame (the track's)."""
        return self.track.frame

    @frame.setter
    def frame(self, f: int) -> None:
        # the timeline moves the cursor with a retimed key before pushing the edit
        self.track.frame = int(f)

    key_frames = _forward("track", AnimationTrack.key_frames)
    edited_animation = _forward("track", AnimationTrack.edited_animation)

    poses_of = _forward("track", AnimationTrack.poses_of)
    keyed = _forward("track", AnimationTrack.keyed)
    set_animation = _forward("track", AnimationTrack.set_animation)
    set_frame = _forward("track", AnimationTrack.set_frame)

    def _take_pose(self, T: np.ndarray, final: bool) -> None:
        """The track's callback: the handles take a frame's pose ``T`` (k,2,3) (regular solve;
        with ``final`` also the flexible / adaptive refinement)."""
        if not np.array_equal(T, self.transforms):
            self._pose(T)
        if final:
            self.solver.drag_finished()

    # ------------------------------------------------------------------ queries
    @property
    def handle_count(self) -> int:
        return int(self.handles.shape[0])

    source = _view("rest", "source", "The rest drawing (a core svg Document) or None.")
    baked = _view("rest", "baked", "The rest drawing is a bake, not the file on disk.")
    closed = _view("rest", "closed", "(S,) bool per spline: closed.")
    element_of_spline = _view("rest", "element_of_spline", "(S,) int64 each spline's element.")
    serial = _view("rest", "serial", "Counts the rest drawings (open, bake, revert).")
    original = _view("rest", "original", "The drawing as in its file.")

    @property
    def art_curve_count(self) -> int:
        """Curves of the art itself (what the status bar reports)."""
        if self.source is None:
            return 0
        art = self.rest.art_mask()   # (the status bar asks on every drag step: kept per drawing)
        if len(self.offsets) != len(art) + 1:
            return self.curve_count
        return int(np.diff(self.offsets)[art].sum())

    def rest_key(self) -> tuple:
        """Identifies what the precompute depends on (drawing, handles, joints, settings)."""
        return (self.rest.serial, self.handles.tobytes(), tuple(sorted(self.overrides.items())),
                self.settings.build_key())

    def is_identity(self) -> bool:
        return bool(np.allclose(self.transforms, IDENTITY, rtol=0, atol=1e-12))

    def handle_positions(self) -> np.ndarray:
        """Current (deformed) handle positions (k,2): T_j applied to rest h_j."""
        if self.handle_count == 0:
            return np.zeros((0, 2))
        A = self.transforms[:, :, :2]
        return np.einsum("kij,kj->ki", A, self.handles) + self.transforms[:, :, 2]

    def per_spline(self, X: np.ndarray | None = None) -> list[np.ndarray]:
        """Deformed control points split per spline, for ``svgwriter.save`` / export."""
        return per_spline(self.points if X is None else X, self.offsets)

    def default_joints(self) -> list:
        """Joint kinds inferred from the rest drawing (cached per drawing and flexible flag).

        Uses the loader's closed flags (as the operator does), so joint indices match."""
        return self.rest.default_joints(self.settings.flexible)

    def current_joints(self) -> list:
        """The joints in effect, per spline: the operator's when it is current, else the
        defaults with overrides applied."""
        if self.operator_ready:
            return self.deformer.joints
        if self.source is None:
            return []
        return crig.apply_joint_overrides(self.default_joints(), self.overrides)

    # ------------------------------------------------------------------ loading
    def set_source(self, source, path: str | Path | None = None, *, baked: bool = False) -> None:
        """Start a session on ``source`` (a loaded core svg Document): no handles, rest pose."""
        self.rest.new_source(source, baked)
        self.path = Path(path) if path is not None else None
        self.handles = np.zeros((0, 2))
        self.transforms = np.zeros((0, 2, 3))
        self.kinds = ()
        self.overrides = {}
        self.rest.start(source, np.zeros((0, 2)))
        self.track.reset()
        self.solver.reset()
        self._announce("sourceChanged", "handlesChanged", "transformsChanged", "deformerChanged",
                       "pointsChanged", "keysChanged")
        self.frameChanged.emit(0)

    def load_svg(self, path: str | Path):
        """Load an SVG file (raises SvgError, RigError) and start a session on its rest drawing;
        returns the :class:`splineskin.core.resume.Resumed` (its embedded rig and notes are
        the caller's to apply); loader notes and warnings become ``message("warning", ...)``."""
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            resumed = resume.load(str(path))   # a deformed export: its rest drawing and rig
        doc = resumed.doc
        self.set_source(doc, path)
        for w in list(getattr(doc, "warnings", []) or []) + [c.message for c in caught]:
            self.message.emit("warning", str(w))
        return resumed

    def apply_rig(self, rig) -> None:
        """Take handles, transforms, joints and settings from a :class:`splineskin.core.rig.Rig`."""
        rig = crig.native_rig(self.source, rig)
        self.settings = rigs.settings_of_rig(self.settings, rig)
        self.rest.forget_joints()
        self.handles = rig.rest_handles()
        self.transforms = rig.transforms()
        self.kinds = rig.kinds()
        self.overrides = dict(rig.joints)
        self.rest.start(self.rest.original, self.handles)   # the rig's handles: no bakes
        self.track.reset(getattr(rig, "animation", None))
        self.solver.drop_operator()
        self.solver.reset_points()
        self.keysChanged.emit()
        self.frameChanged.emit(0)
        self._announce("settingsChanged", "jointsChanged", "handlesChanged", "transformsChanged",
                       "pointsChanged")
        self.request_precompute()

    def to_rig(self, source_info: dict | None = None):
        """The session as a :class:`splineskin.core.rig.Rig` (handles, transforms, joints,
        settings, source)."""
        return rigs.rig_of(self.handles, self.transforms, self.settings, self.overrides,
                           self.source, source_info, self.animation, self.kinds)

    # ------------------------------------------------------------------ undo support
    def snapshot(self) -> Snapshot:
        h = self.rest
        return Snapshot(self.source, h.serial, self.baked, _frozen(self.handles),
                        _frozen(self.transforms), tuple(sorted(self.overrides.items())),
                        self.settings, self.deformer, self.solver.deformer_key,
                        _frozen(self.points), self.offsets.copy(),
                        h.original, _frozen(h.origins), h.bakes, self.track.copy(), self.frame,
                        tuple(self.kinds))

    def restore(self, snap: Snapshot) -> None:
        """Put the document back exactly as in ``snap`` (control points included)."""
        source_changed = snap.serial != self.rest.serial
        handles_changed = (snap.handles.shape != self.handles.shape
                           or not np.array_equal(snap.handles, self.handles))
        joints_changed = dict(snap.overrides) != self.overrides
        settings_changed = snap.settings != self.settings
        if source_changed:
            self.rest.new_source(snap.source, snap.baked, serial=snap.serial)
        if settings_changed and snap.settings.flexible != self.settings.flexible:
            self.rest.forget_joints()
        self.handles = np.array(snap.handles)
        self.transforms = np.array(snap.transforms)
        self.kinds = tuple(snap.kinds) if len(snap.kinds) == len(self.handles) \
            else ("pin",) * len(self.handles)
        self.overrides = dict(snap.overrides)
        self.settings = snap.settings
        self.rest.restore(snap.original, snap.origins if snap.origins is not None else self.handles,
                          snap.bakes)
        self.track.reset(snap.animation, snap.frame)
        self.solver.restore(snap.points, snap.offsets, snap.deformer, snap.deformer_key)
        changed = (("sourceChanged", source_changed), ("settingsChanged", settings_changed),
                   ("jointsChanged", joints_changed),
                   ("handlesChanged", handles_changed or source_changed))
        self._announce(*[name for name, yes in changed if yes], "transformsChanged",
                       "deformerChanged", "pointsChanged", "keysChanged")
        self.frameChanged.emit(self.frame)
        if not self.operator_ready and self.handle_count > 0:
            self.request_precompute()
        elif self.handle_count == 0:
            self.solver.set_note("")
        self.puppet.prepare()

    def _announce(self, *signals: str) -> None:
        """Emit the document's signals named ``signals`` (without arguments), in that order."""
        for name in signals:
            getattr(self, name).emit()

    # ------------------------------------------------------------------ rest edits
    bake = _forward("edits", RestEditor.bake)
    clear_of_others = _forward("edits", RestEditor.clear_of_others)
    adopt_file = _forward("edits", RestEditor.adopt_file)
    add_handle = _forward("edits", RestEditor.add_handle)
    add_handles = _forward("edits", RestEditor.add_handles)
    remove_handle = _forward("edits", RestEditor.remove_handle)
    remove_handles = _forward("edits", RestEditor.remove_handles)
    move_handle_rest = _forward("edits", RestEditor.move_handle_rest)
    revert_to_original = _forward("edits", RestEditor.revert_to_original)

    def set_handles(self, handles: np.ndarray, transforms: np.ndarray,
                    kinds: tuple) -> np.ndarray | None:
        """A rest edit's step (``app/model/rest_edits.py``): the handles are now ``handles``
        (k,2) with ``transforms`` (k,2,3) and ``kinds`` (k,) (the rest drawing's places and the
        keys already follow); reorder a harmonic cage if needed, tell the views, rebuild.
        Returns the cage permutation applied (or None)."""
        self.handles, self.transforms, self.kinds = handles, transforms, tuple(kinds)
        return self._structure_changed()

    def set_rest_pose(self, handles: np.ndarray, overrides: dict, *, structure: bool = True,
                      path: Path | None = None) -> None:
        """A rest edit's step on a new rest drawing (``app/model/rest_edits.py``): the handles
        at ``handles`` (k,2) with the identity and joint ``overrides`` (and the file ``path``);
        tell the views (and, with ``structure``, the points and the precompute too)."""
        if path is not None:
            self.path = path
        self.handles = handles
        self.transforms = np.repeat(IDENTITY[None], self.handle_count, axis=0)
        self.overrides = overrides
        self.solver.drop_operator()
        self.solver.reset_points()
        self.sourceChanged.emit()
        self.jointsChanged.emit()
        if structure:
            self.pointsChanged.emit()
            self._structure_changed()

    def _structure_changed(self) -> np.ndarray | None:
        """After handles were added/removed/moved: reorder a harmonic cage if needed, tell the
        views, rebuild. Returns the cage permutation applied (or None)."""
        perm = self._order_cage()
        d = self.solver.deformer
        if d is not None and d.handles.shape[0] != self.handle_count:
            self.solver.drop_operator()
        self.handlesChanged.emit()
        self.transformsChanged.emit()
        if self.handle_count == 0:
            self.solver.no_handles()
            return perm
        self.request_precompute()
        return perm

    def _order_cage(self) -> np.ndarray | None:
        """Harmonic weights with a self-crossing click order: handles into angular order."""
        if self.settings.weights != "harmonic" or self.handle_count < 3:
            return None
        perm, _ = cage_order(self.handles)
        if perm is None:
            return None
        self.handles, self.transforms = self.handles[perm], self.transforms[perm]
        self.kinds = tuple(self.kinds[i] for i in perm)
        self.rest.permute(perm)
        self.track.permuted(perm)
        self.handlesPermuted.emit(perm)
        self.message.emit("info", "harmonic cage: the handles were reordered to follow their "
                                  "angular order (the click order crossed itself)")
        return perm

    # ------------------------------------------------------------------ joints, settings, pose
    def set_joint(self, spline: int, joint: int, kind: str, pinned: bool) -> None:
        """Override the kind / pin of one joint (removes the override when it is the default)."""
        joint_value = Joint(kind, bool(pinned))      # SolverError for an unknown kind
        if self.default_joints()[spline][joint] == joint_value:
            self.overrides.pop((spline, joint), None)
        else:
            self.overrides[(spline, joint)] = joint_value
        self.jointsChanged.emit()
        self.request_precompute()

    def set_settings(self, settings: EditorSettings) -> None:
        if settings == self.settings:
            return
        rebuild = settings.build_key() != self.settings.build_key()
        if settings.flexible != self.settings.flexible:
            self.rest.forget_joints()
        self.settings = settings
        self.settingsChanged.emit()
        self.puppet.prepare()
        if rebuild:
            if self._order_cage() is not None:
                self.handlesChanged.emit()
                self.transformsChanged.emit()
            self.request_precompute()
        else:
            self.drag_finished()

    def preview_transform(self, index: int, T) -> None:
        """Set handle ``index``'s transform during a drag: regular solve on this thread."""
        self.preview_transforms([index], np.asarray(T, dtype=np.float64)[None])

    def preview_transforms(self, indices, T) -> None:
        """Set the transforms ``T`` (n,2,3) of handles ``indices`` (n,) during a drag: the
        regular solve on this thread, or the flexible one when it runs live (module docstring)."""
        T = np.asarray(T, dtype=np.float64)
        idx = np.asarray(indices, dtype=np.int64).reshape(-1)
        if T.shape != (len(idx), 2, 3) or not np.all(np.isfinite(T)):
            raise SolverError(f"transforms must be finite ({len(idx)},2,3), got shape {T.shape}")
        self.transforms = self.transforms.copy()
        self.transforms[idx] = T
        self.solver.cancel_refinements()
        self.transformsChanged.emit()
        self.solver.drag_step()

    def preview_pinned(self, indices, T, *, settle: bool = False) -> None:
        """A drag step under automatic rotations (``puppet.ready()``): handles ``indices`` (n,)
        are given ``T`` (n,2,3) — a pin its position, a posed handle its affine — and the whole
        pose is solved around them (``settle``: until converged, on release)."""
        want = self.transforms.copy()
        want[np.asarray(indices, dtype=np.int64).reshape(-1)] = T
        self.preview_transforms(np.arange(self.handle_count),
                                self.puppet.solve(want, self.transforms, settle=settle))

    def set_pose(self, T, kinds: tuple) -> None:
        """A finished edit of the whole pose ``T`` (k,2,3) and the handles' ``kinds`` (k,) of
        pin | posed | starch (undo, redo, Auto-rotate); the puppet of new kinds is rebuilt in
        the background."""
        kinds = tuple(kinds)
        if len(kinds) != self.handle_count or not set(kinds) <= set(KINDS):
            raise SolverError(f"kinds must be {self.handle_count} of {', '.join(KINDS)}, "
                              f"got {kinds!r}")
        if kinds != self.kinds:
            self.kinds = kinds
            self.handlesChanged.emit()
            self.puppet.prepare()
        if not np.array_equal(T, self.transforms):
            self._pose(np.array(T, dtype=np.float64))
        self.drag_finished()

    def set_transform(self, index: int, T) -> None:
        """Set a transform as a finished edit (undo/redo, typed values): solve and refine."""
        self.preview_transform(index, T)
        self.drag_finished()

    def set_transforms(self, T) -> None:
        T = np.asarray(T, dtype=np.float64)
        if T.shape != (self.handle_count, 2, 3):
            raise SolverError(f"transforms must be ({self.handle_count},2,3), got {T.shape}")
        self._pose(T.copy())
        self.drag_finished()

    def _pose(self, T: np.ndarray) -> None:
        """The handles take the pose ``T`` (k,2,3) as one step: the regular solve follows."""
        self.transforms = T
        self.solver.cancel_refinements()
        self.transformsChanged.emit()
        self.solver.solve_regular()

    def set_transforms_of(self, indices, T) -> None:
        """A finished edit of the transforms ``T`` (n,2,3) of handles ``indices``."""
        self.preview_transforms(indices, T)
        self.drag_finished()
