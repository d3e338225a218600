"""The editor's document: the single source of truth of an editing session.

It holds the drawing in its rest pose (a :class:`splineskin.core.svg.document.Document`), the
handles (rest positions ``(k,2)`` and affine transforms ``(k,2,3)``), joint overrides (a
:data:`splineskin.core.rig.JointMap`, the form the rig file and the solver use too), the
settings, the current skinning operator (a :class:`splineskin.core.pipeline.Deformer`) and the
deformed control points
``(S,4,2)`` that the canvas draws. Canvas items mirror it through signals and send edits back
through its methods; undo commands (``app/model/commands.py``) only call :meth:`EditorDocument.snapshot`,
:meth:`EditorDocument.restore` and the edit methods.

Adding or removing a handle never makes the art jump. The rule: when every transform is the
identity the handle is simply added (the rest pose *is* what is on screen); otherwise the current
deformed result is first **baked** as the new rest pose (the deformed splines are written into a
copy of the SVG and re-read, joint kinds are carried over as overrides, every handle's rest
position becomes its current position, transforms reset to identity) and then the handle is
added. After a bake the rest drawing differs from the file on disk (``baked`` is true); saving a
rig then also writes that rest drawing beside it (see ``app/shell/files.py``).

Rest and pose: **Reset Pose** sets every transform to the identity, which shows the *rest*
drawing (the file's, or the one the last bake adopted). **Revert to Original**
(:meth:`EditorDocument.revert_to_original`) goes back to the drawing *as in its file*: the
document keeps that drawing (``original``), each handle's position on it (``origins`` (k,2)) and
the bakes since (each bake's operator and transforms), so a handle added on a bent drawing is
pulled back through the bakes (:func:`pull_back`) to where it sits on the original.

Harmonic weights need the handles to form a simple cage: below 3 handles nothing is computed and
``note`` says what is missing (no error); a click order whose cage crosses itself is replaced by
the handles' angular order around their centroid (``handlesPermuted`` tells the canvas).

The flexible solve runs live during a drag when ``settings.flexible_live`` says so ("live"), or
in "auto" while recent flexible solves took at most :data:`~splineskin.app.model.values.FRAME_MS`;
otherwise the drag shows the regular solve and the flexible one refines after release.

Threading: every method runs on the UI thread. The precompute, flexible solve and adaptive
refinement run on :class:`splineskin.app.model.workers.Worker` from requests that capture copies; results are
applied only when they still match the current state ("latest request wins").

Companions: the immutable values (:class:`EditorSettings`, :class:`Snapshot`, :data:`IDENTITY`,
:func:`similarity_transform`, :func:`decompose`) live in ``app/model/values.py`` and the worker
requests are built in ``app/model/jobs.py``.
"""
from __future__ import annotations

import time
import warnings
from collections import OrderedDict, deque
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
from PySide6.QtCore import QObject, Signal

from splineskin.app.model.animation import AnimationMixin
from splineskin.app.model.rest import cage_order, pull_back
from splineskin.app.model.solving import SolveMixin
from splineskin.app.model.values import IDENTITY, EditorSettings, Snapshot
from splineskin.app.model.workers import Request, Worker
from splineskin.core import pipeline
from splineskin.core import rig as crig
from splineskin.core.errors import SolverError, SplineSkinError
from splineskin.core.skin2d.joints import Joint
from splineskin.core.skin2d.operator import per_spline
from splineskin.core.svg import document as svgdoc
from splineskin.core.svg import writer as svgwriter


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=np.float64, copy=True)
    a.setflags(write=False)
    return a


class EditorDocument(AnimationMixin, SolveMixin, QObject):
    """Model of one editing session (see module docstring).

    Signals
    -------
    sourceChanged : a new rest drawing (file opened, bake, undo across a bake) → rebuild items
    handlesChanged : handles added/removed/moved in the rest pose
    transformsChanged : one or more transforms changed (a drag step, undo, typed values)
    pointsChanged : the deformed control points changed → update path items
    deformerChanged : a new operator is in use (overlays, joint badges)
    jointsChanged : joint overrides changed
    settingsChanged : the settings changed
    busyChanged(bool, str) : background work started/stopped, with its label
    progress(float, str) : background progress
    message(str level, str text) : "info" | "warning" | "error" for the window to show
    noteChanged(str) : what keeps the weights from being computed ("" when nothing)
    handlesPermuted(object) : handles were reordered; new index i was old index perm[i]
    frameChanged(int) : the current frame changed (scrub, playback, a shorter animation)
    keysChanged : the animation changed (keys, eases, timing, poses; app/model/animation.py)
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

    CACHE_SIZE = 6

    def __init__(self, parent: QObject | None = None, *, synchronous: bool = False):
        super().__init__(parent)
        self.worker = Worker(synchronous=synchronous, parent=self)
        self.worker.finished.connect(self._on_job_finished)
        self.worker.failed.connect(self._on_job_failed)
        self.worker.cancelled.connect(self._on_job_cancelled)
        self.worker.progress.connect(lambda req, f, label: self.progress.emit(f, label))
        self.source = None
        self.path: Path | None = None
        self.baked = False
        self._serial = 0
        self.handles = np.zeros((0, 2))
        self.transforms = np.zeros((0, 2, 3))
        self.overrides: crig.JointMap = {}
        self.settings = EditorSettings()
        self.deformer = None
        self.deformer_key: tuple | None = None
        self._deferred: tuple | None = None   # (deformer, T): a drag step's solve, not run yet
        self.points = np.zeros((0, 4, 2))
        self.offsets = np.zeros(1, dtype=np.int64)
        self.closed = np.zeros(0, dtype=bool)
        self.element_of_spline = np.zeros(0, dtype=np.int64)
        self.last_solve_ms = float("nan")
        self.last_precompute_s = float("nan")
        self._cache: OrderedDict[tuple, Any] = OrderedDict()
        self._default_joints: list | None = None
        self._job: Request | None = None
        self.original = None                   # the drawing as in its file
        self.origins = np.zeros((0, 2))        # (k,2) handle positions on ``original``
        self._bakes: tuple = ()                # ((deformer, T (k,2,3)), ...) since ``original``
        self.note = ""
        self._flexible_ms: deque[float] = deque(maxlen=3)
        self._art_splines: tuple | None = None   # (source, (nsplines,) bool art mask)
        #: drag steps (preview_transforms calls) so far, and those the flexible solve ran live
        #: for (a benchmark's and the status's figures; never reset)
        self.preview_steps = 0
        self.live_flexible_steps = 0
        self._flexible_T: np.ndarray | None = None  # transforms the points are flexible for
        self.preview = None                    # PreviewDeformer while the final weights compute
        self._preview_key: tuple | None = None
        self.last_preview_ms = float("nan")
        self._regions: dict = {}               # {(serial, expand): ShapeRegion}
        self._init_animation()                 # animation, frame (app/model/animation.py)

    # ------------------------------------------------------------------ queries
    @property
    def handle_count(self) -> int:
        return int(self.handles.shape[0])

    @property
    def points(self) -> np.ndarray:
        """The deformed control points (S,4,2). A drag step's regular solve is run on the first
        read (``solve_regular(defer=True)``): the drag frames of a big drawing draw most of a
        step from the transforms alone (``app/drag/frames.py``) and read only a few curves
        through :meth:`deferred`; whatever reads the points gets them exact."""
        if self._deferred is not None:
            self._points = np.asarray(self.solve_deferred(lambda d, T: d.solve(T)),
                                      dtype=np.float64)
            self._deferred = None
        return self._points

    @points.setter
    def points(self, X: np.ndarray) -> None:
        self._deferred = None
        self._points = X

    def deferred(self):
        """(deformer, T (k,2,3)) of the drag step whose regular solve has not run yet (the
        points are that solve of T), or None."""
        return self._deferred

    def solve_deferred(self, part):
        """``part(deformer, T)`` for the deferred drag step (:meth:`deferred`), its time added
        to the step's :attr:`last_solve_ms` (a deferred step is solved piecewise: the points
        of a few curves, the drag frames' sums, or all of it on a read of :attr:`points`)."""
        t0 = time.perf_counter()
        out = part(*self._deferred)
        ms = (time.perf_counter() - t0) * 1e3
        self.last_solve_ms = ms if not np.isfinite(self.last_solve_ms) else self.last_solve_ms + ms
        return out

    @property
    def curve_count(self) -> int:
        """Curves the solver fits: the art and its companions (clip, mask, clone, text boxes)."""
        if self._deferred is not None:
            return int(self._deferred[0].n_curves)
        return int(self._points.shape[0])

    @property
    def art_curve_count(self) -> int:
        """Curves of the art itself (what the status bar reports)."""
        if self.source is None:
            return 0
        # the status bar asks on every drag step: the art mask is kept per drawing
        cached = self._art_splines
        if cached is None or cached[0] is not self.source:
            art = np.array([r == "art" for r in self.source.spline_roles()], dtype=bool)
            cached = self._art_splines = (self.source, art)
        art = cached[1]
        if len(self.offsets) != len(art) + 1:
            return self.curve_count
        return int(np.diff(self.offsets)[art].sum())

    def rest_key(self) -> tuple:
        """Identifies what the precompute depends on (drawing, handles, joints, settings)."""
        return (self._serial, self.handles.tobytes(), tuple(sorted(self.overrides.items())),
                self.settings.build_key())

    @property
    def operator_ready(self) -> bool:
        """True when the operator in use was built for exactly the current rest state."""
        return self.deformer is not None and self.deformer_key == self.rest_key()

    @property
    def busy(self) -> bool:
        """True from a job's submission until its result (or failure) reached the UI thread."""
        return self._job is not None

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
        if self._default_joints is None:
            rest, o = self.source.rest_points(), self.source.spline_offsets()
            self._default_joints = pipeline.default_joints(rest, o, self.source.closed_flags(),
                                                           flexible=self.settings.flexible)
        return self._default_joints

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
        """Start a session on ``source`` (a loaded svgdoc.Document): no handles, rest pose."""
        self.worker.cancel()
        self._new_source(source, baked)
        self.path = Path(path) if path is not None else None
        self.handles = np.zeros((0, 2))
        self.transforms = np.zeros((0, 2, 3))
        self.overrides = {}
        self.original, self.origins, self._bakes = source, np.zeros((0, 2)), ()
        self._init_animation()
        self.deformer, self.deformer_key = None, None
        self._cache.clear()
        self._reset_points()
        self._set_note("")
        self.sourceChanged.emit()
        self.handlesChanged.emit()
        self.transformsChanged.emit()
        self.deformerChanged.emit()
        self.pointsChanged.emit()
        self.keysChanged.emit()
        self.frameChanged.emit(0)

    def load_svg(self, path: str | Path):
        """Load an SVG file (raises SvgError) and start a session on it; the loader's notes and
        Python warnings become ``message("warning", ...)`` (never the terminal)."""
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            doc = svgdoc.load(str(path))
        self.set_source(doc, path)
        for w in list(getattr(doc, "warnings", []) or []) + [c.message for c in caught]:
            self.message.emit("warning", str(w))
        return doc

    def _new_source(self, source, baked: bool) -> None:
        self._serial += 1
        self.source = source
        self.baked = bool(baked)
        self._default_joints = None
        self.element_of_spline = np.array([sp.element for sp in source.splines], dtype=np.int64)
        self.closed = np.asarray(source.closed_flags(), dtype=bool)

    def _reset_points(self) -> None:
        self.points = np.array(self.source.rest_points(), dtype=np.float64)
        self.offsets = np.asarray(self.source.spline_offsets(), dtype=np.int64)

    def apply_rig(self, rig) -> None:
        """Take handles, transforms, joints and settings from a :class:`splineskin.core.rig.Rig`."""
        rig = crig.native_rig(self.source, rig)
        w = dict(rig.weights or {})
        adaptive = dict(getattr(rig, "adaptive", None) or {})
        kind = w.get("kind", "bbw")
        budget = int(w.get("vertex_budget", self.settings.vertex_budget))
        self.settings = replace(self.settings, weights=kind, vertex_budget=budget,
                                region=w.get("region", "shape"),
                                expand=float(w.get("expand", self.settings.expand)),
                                flexible=(rig.solve == "flexible"), measure=rig.measure)
        if adaptive.get("max_error") is not None:
            self.settings = replace(self.settings, adaptive=True,
                                    max_error=float(adaptive["max_error"]),
                                    max_curves=int(adaptive.get("max_curves")
                                                   or self.settings.max_curves))
        self._default_joints = None
        self.handles = rig.rest_handles()
        self.transforms = rig.transforms()
        self.overrides = dict(rig.joints)
        self.origins, self._bakes = self.handles.copy(), ()
        anim = getattr(rig, "animation", None)
        self.animation, self.frame = (None if anim is None else anim.copy()), 0
        self.deformer, self.deformer_key = None, None
        self._reset_points()
        self.keysChanged.emit()
        self.frameChanged.emit(0)
        self.settingsChanged.emit()
        self.jointsChanged.emit()
        self.handlesChanged.emit()
        self.transformsChanged.emit()
        self.pointsChanged.emit()
        self.request_precompute()

    def to_rig(self, source_info: dict | None = None):
        """The session as a :class:`splineskin.core.rig.Rig` (handles, transforms, joints,
        settings, source)."""
        src = source_info
        if src is None and self.source is not None:
            src = {"name": Path(self.source.name or "drawing.svg").name,
                   "sha256": self.source.sha256}
        return crig.Rig(
            handles=[crig.Handle(position=self.handles[j].copy(),
                                 transform=self.transforms[j].copy())
                     for j in range(self.handle_count)],
            weights={"kind": self.settings.weights,
                     "vertex_budget": int(self.settings.vertex_budget),
                     "region": self.settings.region, "expand": float(self.settings.expand)},
            solve="flexible" if self.settings.flexible else "regular",
            joints=dict(self.overrides),
            measure=self.settings.measure,
            source=src,
            adaptive=({"max_error": float(self.settings.max_error),
                       "max_curves": int(self.settings.max_curves)}
                      if self.settings.adaptive else None),
            animation=None if self.animation is None else self.animation.copy())

    # ------------------------------------------------------------------ undo support
    def snapshot(self) -> Snapshot:
        return Snapshot(self.source, self._serial, self.baked, _frozen(self.handles),
                        _frozen(self.transforms), tuple(sorted(self.overrides.items())),
                        self.settings, self.deformer, self.deformer_key,
                        _frozen(self.points), self.offsets.copy(),
                        self.original, _frozen(self.origins), self._bakes,
                        None if self.animation is None else self.animation.copy(), self.frame)

    def restore(self, snap: Snapshot) -> None:
        """Put the document back exactly as in ``snap`` (control points included)."""
        source_changed = snap.serial != self._serial
        handles_changed = (snap.handles.shape != self.handles.shape
                           or not np.array_equal(snap.handles, self.handles))
        joints_changed = dict(snap.overrides) != self.overrides
        settings_changed = snap.settings != self.settings
        if source_changed:
            self.source, self._serial, self.baked = snap.source, snap.serial, snap.baked
            self.element_of_spline = np.array([sp.element for sp in self.source.splines],
                                              dtype=np.int64)
            self.closed = np.asarray(self.source.closed_flags(), dtype=bool)
            self._default_joints = None
        if settings_changed and snap.settings.flexible != self.settings.flexible:
            self._default_joints = None
        self.handles = np.array(snap.handles)
        self.transforms = np.array(snap.transforms)
        self.overrides = dict(snap.overrides)
        self.settings = snap.settings
        self.points = np.array(snap.points)
        self.offsets = snap.offsets.copy()
        self.original, self._bakes = snap.original, snap.bakes
        self.origins = np.array(snap.origins) if snap.origins is not None else self.handles.copy()
        self._flexible_T = None
        self.animation = None if snap.animation is None else snap.animation.copy()
        self.frame = snap.frame
        key = self.rest_key()
        if snap.deformer is not None and snap.deformer_key == key:
            self.deformer, self.deformer_key = snap.deformer, snap.deformer_key
        elif key in self._cache:
            self.deformer, self.deformer_key = self._cache[key], key
        else:
            self.deformer, self.deformer_key = None, None
        self._cancel_refinements()
        if source_changed:
            self.sourceChanged.emit()
        if settings_changed:
            self.settingsChanged.emit()
        if joints_changed:
            self.jointsChanged.emit()
        if handles_changed or source_changed:
            self.handlesChanged.emit()
        self.transformsChanged.emit()
        self.deformerChanged.emit()
        self.pointsChanged.emit()
        self.keysChanged.emit()
        self.frameChanged.emit(self.frame)
        if not self.operator_ready and self.handle_count > 0:
            self.request_precompute()
        elif self.handle_count == 0:
            self._set_note("")

    # ------------------------------------------------------------------ edits
    def bake(self) -> bool:
        """Adopt the deformed drawing as the new rest pose (transforms → identity).

        Returns True when something was baked (False if the transforms were already identity).
        """
        if self.source is None or self.is_identity():
            return False
        joints = self.current_joints()
        data = svgwriter.save(self.source, self.per_spline())
        new = svgdoc.load(data, name=self.source.name)
        new_o = np.asarray(new.spline_offsets())
        if len(new_o) != len(self.offsets) or not np.array_equal(new_o, self.offsets):
            raise SplineSkinError("baking the deformed drawing changed its structure; "
                                  "reset the handles' transforms before adding or removing one")
        positions = self.handle_positions()
        overrides = crig.joint_map(joints)
        self._bakes = self._bakes + ((self._usable_deformer(), self.transforms.copy(),
                                      dict(self.overrides)),)
        self._rebase_animation(self.transforms)
        self._new_source(new, baked=True)
        self.handles = positions
        # the caller (add or remove a handle) announces the new structure itself
        self._rest_pose(overrides, structure=False)
        return True

    def adopt_file(self, path: str | Path) -> None:
        """The deformed drawing was written to ``path``: that file becomes the document (rest
        drawing and original), the handles stay where they are with identity transforms."""
        new = svgdoc.load(str(path))
        new_o = np.asarray(new.spline_offsets())
        if len(new_o) != len(self.offsets) or not np.array_equal(new_o, self.offsets):
            raise SplineSkinError(f"{Path(path).name} was written but reads back with another "
                                  "structure; it was not made the document")
        joints = self.current_joints()
        positions = self.handle_positions()
        self._rebase_animation(self.transforms)
        self._new_source(new, baked=False)
        self.path = Path(path)
        self.original, self._bakes = new, ()
        self.handles, self.origins = positions, positions.copy()
        self._rest_pose(crig.joint_map(joints))

    def add_handle(self, position) -> int:
        """Add a handle at ``position`` (2,) user coordinates; returns its index."""
        return self.add_handles(np.asarray(position, dtype=np.float64).reshape(1, -1))[0]

    def add_handles(self, positions) -> list[int]:
        """Add handles at ``positions`` (k,2) user coordinates as one edit (one bake, one
        precompute); returns their indices. The handle tool's click is ``add_handle``."""
        P = np.asarray(positions, dtype=np.float64)
        if P.ndim != 2 or P.shape[1] != 2 or not np.all(np.isfinite(P)):
            raise SolverError(f"handle positions must be (k,2) finite numbers, got {positions!r}")
        self.bake()
        first = self.handle_count
        self.handles = np.vstack([self.handles, P])
        self.origins = np.vstack([self.origins, self._pull_back(P)])
        self.transforms = np.concatenate([self.transforms, np.repeat(IDENTITY[None], len(P), 0)])
        self._animation_handles_added(len(P))
        perm = self._structure_changed()
        new = list(range(first, self.handle_count))
        if perm is not None:   # the cage was reordered: where did the new handles go?
            where = np.argsort(perm)
            new = [int(where[i]) for i in new]
        return new

    def remove_handle(self, index: int) -> None:
        """Remove handle ``index`` (bakes first so the art stays where it is)."""
        self.remove_handles([index])

    def remove_handles(self, indices) -> None:
        """Remove the handles ``indices`` as one edit (one bake, one precompute)."""
        idx = sorted({int(i) for i in indices})
        for i in idx:
            if not 0 <= i < self.handle_count:
                raise IndexError(f"handle index must be in [0, {self.handle_count}), got {i}")
        if not idx:
            return
        self.bake()
        self.handles = np.delete(self.handles, idx, axis=0)
        self.origins = np.delete(self.origins, idx, axis=0)
        self.transforms = np.delete(self.transforms, idx, axis=0)
        self._animation_handles_removed(idx)
        self._structure_changed()

    def _pull_back(self, P: np.ndarray) -> np.ndarray:
        return pull_back([(d, T) for d, T, _ in self._bakes], P)

    def revert_to_original(self) -> bool:
        """The drawing as in its file, every handle at its place on it with the identity (one
        edit; handles added since stay). False when there is nothing to revert."""
        if self.original is None or (self.source is self.original and self.is_identity()):
            return False
        overrides = self._bakes[0][2] if self._bakes else dict(self.overrides)
        self._animation_reverted(self._bakes)
        self._new_source(self.original, baked=False)
        self._bakes = ()
        self.handles = self.origins.copy()
        self._rest_pose(dict(overrides))
        return True

    def _rest_pose(self, overrides: dict, *, structure: bool = True) -> None:
        """Handles at identity on a new rest drawing with joint ``overrides``; tell the views
        (and, with ``structure``, the points and the precompute too)."""
        self.transforms = np.repeat(IDENTITY[None], self.handle_count, axis=0)
        self.overrides = overrides
        self.deformer, self.deformer_key = None, None
        self._reset_points()
        self.sourceChanged.emit()
        self.jointsChanged.emit()
        if structure:
            self.pointsChanged.emit()
            self._structure_changed()

    def move_handle_rest(self, index: int, position) -> None:
        """Move handle ``index``'s rest position (the art does not move; weights change)."""
        if not 0 <= index < self.handle_count:
            raise IndexError(f"handle index must be in [0, {self.handle_count}), got {index}")
        self.bake()
        self.handles = self.handles.copy()
        self.handles[index] = np.asarray(position, dtype=np.float64).reshape(2)
        self.origins = self.origins.copy()
        self.origins[index] = self._pull_back(self.handles[index:index + 1])[0]
        self._structure_changed()

    def _structure_changed(self) -> np.ndarray | None:
        """After handles were added/removed/moved: reorder a harmonic cage if needed, tell the
        views, rebuild. Returns the cage permutation applied (or None)."""
        perm = self._order_cage()
        if self.deformer is not None and (
                self.deformer.handles.shape[0] != self.handle_count):
            self.deformer, self.deformer_key = None, None
        self.handlesChanged.emit()
        self.transformsChanged.emit()
        if self.handle_count == 0:
            self.deformer, self.deformer_key = None, None
            self.worker.cancel()
            self._set_note("")
            self.deformerChanged.emit()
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
        self.handles, self.origins = self.handles[perm], self.origins[perm]
        self.transforms = self.transforms[perm]
        self._animation_permuted(perm)
        self.handlesPermuted.emit(perm)
        self.message.emit("info", "harmonic cage: the handles were reordered to follow their "
                                  "angular order (the click order crossed itself)")
        return perm

    def _set_note(self, text: str) -> None:
        if text != self.note:
            self.note = text
            self.noteChanged.emit(text)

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
            self._default_joints = None
        self.settings = settings
        self.settingsChanged.emit()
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
        self._cancel_refinements()
        self.transformsChanged.emit()
        self.preview_steps += 1
        if self.live_flexible() and self.solve_flexible_now():
            self.live_flexible_steps += 1
        else:
            self.solve_regular(defer=True)

    def set_transform(self, index: int, T) -> None:
        """Set a transform as a finished edit (undo/redo, typed values): solve and refine."""
        self.preview_transform(index, T)
        self.drag_finished()

    def set_transforms(self, T) -> None:
        T = np.asarray(T, dtype=np.float64)
        if T.shape != (self.handle_count, 2, 3):
            raise SolverError(f"transforms must be ({self.handle_count},2,3), got {T.shape}")
        self.transforms = T.copy()
        self._cancel_refinements()
        self.transformsChanged.emit()
        self.solve_regular()
        self.drag_finished()

    def set_transforms_of(self, indices, T) -> None:
        """A finished edit of the transforms ``T`` (n,2,3) of handles ``indices``."""
        self.preview_transforms(indices, T)
        self.drag_finished()
