"""The document's solver: the operator in use, its solves and the background jobs that build it.

:class:`DocumentSolver` is owned by :class:`splineskin.app.model.document.EditorDocument`
(``doc.solver``) and owns

* the operator in use (``deformer``, ``deformer_key``: the rest key it was built for), the last
  few operators built (``CACHE_SIZE``, by rest key) and the drawing's shape region;
* the deformed control points ``points`` (S,4,2) and their spline ``offsets`` (S+1,), with a
  drag step's *deferred* regular solve (:meth:`DocumentSolver.deferred`);
* the preview operator of a new handle, the flexible solve's recent times, the figures the
  status bar and the benchmark read (``last_solve_ms``, ``last_precompute_s``,
  ``last_preview_ms``, ``preview_steps``, ``live_flexible_steps``) and the ``note`` saying
  what keeps the weights from being computed;
* the background :class:`~splineskin.app.model.workers.Worker` and the job in flight.

It reads the document's rest state through the document's public interface (``source``,
``handles``, ``transforms``, ``settings``, ``overrides``, ``serial``, ``handle_count``,
``rest_key()``, ``is_identity()``) and never writes it; it reports back through its own signals,
which the document forwards as its signals of the same names (``pointsChanged``,
``deformerChanged``, ``operatorReady``, ``busyChanged``, ``progress``, ``message``,
``noteChanged``).

Solves: the regular one on the UI thread on every drag step; the flexible one live during a drag
when ``settings.flexible_live`` says "live", or in "auto" while recent flexible solves took at most
:data:`~splineskin.app.model.values.FRAME_MS`, else in the worker after release. Jobs (precompute,
flexible, adaptive refinement) are requests built in ``app/model/jobs.py``; their results are
applied here only when they still match the current state ("latest request wins").

A click that adds a handle makes it draggable at once: while the worker computes the final weights,
drags solve with a *preview* operator built on the UI thread in milliseconds from the largest
cached operator whose handles are a prefix of the current ones
(:mod:`splineskin.core.skin2d.preview`; its weights reproduce the rest exactly, so the swap to the
final operator at rest shows no jump). A preview is never final: ``operator_ready`` stays False (no
flexible solve, no overlays from it) and :meth:`DocumentSolver.require_final` makes export wait.
The drawing's shape region does not depend on the handles and is reused by later precomputes.

Thread: UI thread only (the jobs' functions run on the worker).
"""
from __future__ import annotations

import threading
import time
from collections import OrderedDict, deque
from typing import Any

import numpy as np
from PySide6.QtCore import QCoreApplication, QEventLoop, QObject, Signal

from splineskin.app.model import jobs
from splineskin.app.model.rest import cage_order
from splineskin.app.model.values import FRAME_MS
from splineskin.app.model.workers import Request, Worker
from splineskin.core.errors import SolverError
from splineskin.core.skin2d import preview


class DocumentSolver(QObject):
    """The operator, the deformed points, the solves and the background jobs of one document
    (module docstring).

    Signals
    -------
    pointsChanged : the deformed control points changed
    deformerChanged : a new operator is in use (or none)
    operatorReady : the operator for the current rest state was adopted
    busyChanged(bool, str) : background work started/stopped, with its label
    progress(float, str) : background progress
    message(str level, str text) : what the weights or a failed job want the user to know
    noteChanged(str) : what keeps the weights from being computed ("" when nothing)
    """

    pointsChanged = Signal()
    deformerChanged = Signal()
    operatorReady = Signal()
    busyChanged = Signal(bool, str)
    progress = Signal(float, str)
    message = Signal(str, str)
    noteChanged = Signal(str)

    #: Operators kept by rest key (undo, and the base of a new handle's preview).
    CACHE_SIZE = 6
    #: Seconds an export waits for the final weights while a preview is in use.
    FINAL_WAIT_S = 30.0
    #: Build previews of new handles (False: a new handle drags once its weights are final).
    PREVIEWS = True

    def __init__(self, doc, *, synchronous: bool = False):
        super().__init__(doc)
        self._doc = doc
        self.worker = Worker(synchronous=synchronous, parent=self)
        self.worker.finished.connect(self._on_job_finished)
        self.worker.failed.connect(self._on_job_failed)
        self.worker.cancelled.connect(self._on_job_cancelled)
        self.worker.progress.connect(lambda req, f, label: self.progress.emit(f, label))
        self._job: Request | None = None
        self.deformer = None
        self.deformer_key: tuple | None = None
        self._cache: OrderedDict[tuple, Any] = OrderedDict()
        self._regions: dict = {}               # {(serial, expand): ShapeRegion}
        self._points = np.zeros((0, 4, 2))
        self._deferred: tuple | None = None   # (deformer, T): a drag step's solve, not run yet
        self.offsets = np.zeros(1, dtype=np.int64)
        self.note = self._failed = ""   # the note; the last failure said (once per cause)
        self.last_solve_ms = float("nan")
        self.last_precompute_s = float("nan")
        self.last_preview_ms = float("nan")
        #: drag steps (:meth:`drag_step` calls) so far, and those the flexible solve ran live
        #: for (a benchmark's and the status's figures; never reset)
        self.preview_steps = 0
        self.live_flexible_steps = 0
        self._flexible_ms: deque[float] = deque(maxlen=3)
        self._flexible_T: np.ndarray | None = None  # transforms the points are flexible for
        self.preview = None                    # PreviewDeformer while the final weights compute
        self._preview_key: tuple | None = None

    # ------------------------------------------------------------------ the points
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

    def _set_points(self, X: np.ndarray, offsets=None) -> None:
        self._deferred = None
        self._points = X
        if offsets is not None:
            self.offsets = np.asarray(offsets, dtype=np.int64)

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

    def reset_points(self) -> None:
        """The points of the rest drawing (no signal)."""
        source = self._doc.source
        self._set_points(np.array(source.rest_points(), dtype=np.float64),
                         source.spline_offsets())

    def restore(self, points: np.ndarray, offsets: np.ndarray, deformer, key) -> None:
        """Undo: these points, and the operator ``deformer`` when ``key`` is the current rest
        key, else the cached one for it, else none (no signal; the document announces it)."""
        self._set_points(np.array(points), offsets.copy())
        self._flexible_T = None
        rest = self._doc.rest_key()
        if deformer is not None and key == rest:
            self.deformer, self.deformer_key = deformer, key
        elif rest in self._cache:
            self.deformer, self.deformer_key = self._cache[rest], rest
        else:
            self.drop_operator()
        self.cancel_refinements()

    # ------------------------------------------------------------------ the operator
    @property
    def operator_ready(self) -> bool:
        """True when the operator in use was built for exactly the current rest state."""
        return self.deformer is not None and self.deformer_key == self._doc.rest_key()

    @property
    def busy(self) -> bool:
        """True from a job's submission until its result (or failure) reached the UI thread."""
        return self._job is not None

    def drop_operator(self) -> None:
        """No operator in use (a new rest state; no signal)."""
        self.deformer, self.deformer_key = None, None

    def reset(self) -> None:
        """A new drawing: no job, no operator, no cache, the rest points, no note."""
        self.worker.cancel()
        self.drop_operator()
        self._cache.clear()
        self.reset_points()
        self.set_note("")

    def no_handles(self) -> None:
        """The last handle went: no operator, no job, no note (``deformerChanged``)."""
        self.drop_operator()
        self.worker.cancel()
        self.set_note("")
        self.deformerChanged.emit()

    def set_note(self, text: str) -> None:
        """What keeps the weights from being computed ("" when nothing)."""
        if text != self.note:
            self.note = text
            self.noteChanged.emit(text)

    def usable_deformer(self):
        """The operator to solve with now: the current one, or a stale one for the same drawing
        and handle count (keeps the art following the drag while a new one is built)."""
        d, doc = self.deformer, self._doc
        if d is None or self.deformer_key is None or self.deformer_key[0] != doc.serial:
            return None
        if d.handles.shape[0] != doc.handle_count:
            return None
        return d

    def usable(self):
        """What a drag solves with: the operator in use, else the preview of a new handle."""
        d = self.usable_deformer()
        if d is not None and (self.operator_ready or self.preview is None):
            return d
        return self.preview if self.preview_active else d

    # ------------------------------------------------------------------ solving
    def live_flexible(self) -> bool:
        """True when a drag step should run the flexible solve itself (module docstring)."""
        s = self._doc.settings
        if not s.flexible or s.adaptive or s.flexible_live == "release" or not self.operator_ready:
            return False
        if s.flexible_live == "live":
            return True
        if not self._flexible_ms:
            # unmeasured: try it live once its structure is ready (built on a background
            # thread, see _prepare_flexible; a drag step must not wait for that build)
            return self.deformer.flexible_ready
        return min(self._flexible_ms) <= FRAME_MS

    def drag_step(self) -> None:
        """The transforms changed by a drag step: the flexible solve when it runs live, else
        the regular one, deferred (:attr:`points`)."""
        self.preview_steps += 1
        if self.live_flexible() and self.solve_flexible_now():
            self.live_flexible_steps += 1
        else:
            self.solve_regular(defer=True)

    def solve_flexible_now(self) -> bool:
        """Flexible solve for the current transforms on this thread (timed); False on failure."""
        d, T = self.deformer, self._doc.transforms
        t0 = time.perf_counter()
        try:
            X = d.solve(T, mode="flexible")
        except SolverError:
            return False
        ms = (time.perf_counter() - t0) * 1e3
        self._flexible_ms.append(ms)
        self.last_solve_ms = ms
        self._set_points(np.asarray(X, dtype=np.float64), d.offsets)
        self._flexible_T = T.copy()
        self.pointsChanged.emit()
        return True

    @property
    def flexible_ms(self) -> float:
        """The fastest of the last few flexible solves (ms; NaN before the first)."""
        return min(self._flexible_ms) if self._flexible_ms else float("nan")

    @property
    def preview_active(self) -> bool:
        """True while drags use a preview operator (the final weights are being computed)."""
        p = self.preview
        return (p is not None and not self.operator_ready and self._preview_key == self._key_of_preview())

    def _key_of_preview(self) -> tuple:
        return (self._doc.serial, self._doc.handles.tobytes())

    def _make_preview(self) -> None:
        """Build the preview for the current handles (UI thread: milliseconds) from the
        largest cached operator of this drawing and settings whose handles are a prefix of the
        current ones (:mod:`splineskin.core.skin2d.preview`); none for harmonic weights."""
        doc = self._doc
        self.preview, self._preview_key = None, None
        if not self.PREVIEWS or doc.settings.weights == "harmonic" or doc.source is None:
            return
        key, base, H = doc.rest_key(), None, doc.handles
        for k2, d in self._cache.items():
            if k2[0] == key[0] and k2[2:] == key[2:] and len(d.handles) < len(H) and \
                    np.array_equal(d.handles, H[:len(d.handles)]) and \
                    (base is None or len(d.handles) > len(base.handles)):
                base = d
        rest, offsets = doc.source.rest_points(), doc.source.spline_offsets()
        t0 = time.perf_counter()
        self.preview = preview.preview(base, H, rest, offsets)
        self.last_preview_ms = (time.perf_counter() - t0) * 1e3
        if self.preview is not None:
            self._preview_key = self._key_of_preview()

    def require_final(self, timeout_s: float | None = None) -> None:
        """Before an export: wait (processing events) for the final weights when a preview is in
        use; raise SolverError if they do not come in ``timeout_s`` (default
        :attr:`FINAL_WAIT_S`). A preview is never exported."""
        deadline = time.monotonic() + (self.FINAL_WAIT_S if timeout_s is None else timeout_s)
        while self.preview_active and self.busy and time.monotonic() < deadline:
            QCoreApplication.processEvents(QEventLoop.AllEvents, 50)
        if self.preview_active:
            raise SolverError("the final weights are still being computed; export again when "
                              "the status bar no longer says 'weights pending'")

    def solve_regular(self, defer: bool = False) -> bool:
        """Regular solve for the current transforms; updates points. False if no operator.
        ``defer`` (a drag step): the solve runs when the points are first read
        (:attr:`points`), or piecewise by the drag frames (:meth:`deferred`)."""
        d = self.usable()
        if d is None:
            return False
        doc = self._doc
        self._flexible_T = None
        if doc.is_identity() and d.n_curves == len(doc.source.rest_points()):
            X, o = doc.source.rest_points(), doc.source.spline_offsets()   # the rest, exactly
            self._set_points(np.array(X, dtype=np.float64))   # (no solve: last_solve_ms stays)
        elif defer:
            o = d.offsets
            self.last_solve_ms = 0.0
            self._deferred = (d, doc.transforms.copy())
        else:
            o = d.offsets
            t0 = time.perf_counter()
            # the solve's result is a new array: kept without a copy (6 MB at 100k curves)
            self._set_points(np.asarray(d.solve(doc.transforms), dtype=np.float64))
            self.last_solve_ms = (time.perf_counter() - t0) * 1e3
        self.offsets = np.asarray(o, dtype=np.int64)
        self.pointsChanged.emit()
        return True

    def drag_finished(self) -> None:
        """After a drag (or a finished edit): flexible solve and/or adaptive refinement."""
        if not self.operator_ready:
            return
        s, doc = self._doc.settings, self._doc
        if s.adaptive and not doc.is_identity():
            self._submit_refine()
        elif s.flexible and not doc.is_identity():
            if self._flexible_T is not None and np.array_equal(self._flexible_T, doc.transforms):
                return   # the live flexible solve already shows these transforms
            self._submit_flexible()

    def cancel_refinements(self) -> None:
        """The transforms changed: a running flexible solve or refinement is moot."""
        if self._job is not None and self._job.kind in ("flexible", "refine"):
            self.worker.cancel()
            self._job = None
            self.busyChanged.emit(False, "")

    # ------------------------------------------------------------------ background jobs
    def request_precompute(self) -> None:
        """Build the operator for the current rest state in the worker (latest wins)."""
        doc = self._doc
        if doc.source is None or doc.handle_count == 0:
            return
        if doc.settings.weights == "harmonic":
            perm, problem = cage_order(doc.handles)
            if problem or perm is not None:   # (a permutation here: restored out of order)
                self.set_note(problem or "harmonic weights: the cage crosses itself")
                self.drop_operator()
                self.deformerChanged.emit()
                return
        self.set_note("")
        key = doc.rest_key()
        if key in self._cache:
            self._cache.move_to_end(key)
            self._adopt(self._cache[key], key)
            return
        self._make_preview()
        shape = self._regions.get((doc.serial, float(key[3][-1])))
        # the last operator built for this drawing (the one in use is dropped when the handle
        # count changes): what does not depend on the handles is taken over from it
        previous = next((d for k, d in reversed(self._cache.items()) if k[0] == doc.serial),
                        None)
        self._submit(jobs.precompute_request(doc.source, doc.handles, doc.settings,
                                             dict(doc.overrides), key, shape=shape,
                                             previous=previous))

    def _submit_flexible(self) -> None:
        self._submit(jobs.flexible_request(self.deformer, self._doc.transforms, self.deformer_key))

    def _submit_refine(self) -> None:
        self._submit(jobs.refine_request(self.deformer, self._doc.transforms, self.deformer_key,
                                         self._doc.settings))

    def _submit(self, req: Request) -> None:
        self._job = req
        self.busyChanged.emit(True, req.label)
        self.worker.submit(req)

    def _adopt(self, deformer, key) -> None:
        if deformer is not self.deformer:
            self._flexible_ms.clear()
        self.preview, self._preview_key = None, None
        self.deformer, self.deformer_key = deformer, key
        if self._doc.settings.flexible:
            _prepare_flexible(deformer)
        self.deformerChanged.emit()
        if not self.solve_regular():
            self.reset_points()
            self.pointsChanged.emit()
        self.operatorReady.emit()
        self.drag_finished()

    def _keep(self, key, deformer) -> None:
        """Cache an operator (and its drawing's shape region) for ``key``, a rest key."""
        self._cache[key] = deformer
        while len(self._cache) > self.CACHE_SIZE:
            self._cache.popitem(last=False)
        shape = getattr(deformer.field, "shape", None)
        if shape is not None:
            self._regions = {(key[0], float(key[3][-1])): shape.region}   # build_key ends in expand

    def _on_job_finished(self, req: Request, result) -> None:
        if req.id != self.worker.latest_id:
            if req.kind == "precompute" and req.context[0] == self._doc.serial:
                self._keep(req.context, result)   # stale but exact: a later preview's base
            return  # stale
        self._job = None
        self.busyChanged.emit(False, "")
        if req.kind == "precompute":
            self._precompute_finished(req, result)
        elif req.kind == "flexible":
            key, T = req.context
            points, solve_ms = result
            self._flexible_ms.append(solve_ms)
            if key == self.deformer_key and np.array_equal(T, self._doc.transforms):
                self._set_points(points)
                self._flexible_T = T
                self.pointsChanged.emit()
        elif req.kind == "refine":
            self._refine_finished(req, result)

    def _precompute_finished(self, req: Request, result) -> None:
        if req.context != self._doc.rest_key():
            return
        self.last_precompute_s, self._failed = req.seconds, ""
        self._keep(req.context, result)
        self._adopt(result, req.context)
        # what the weights want the user to know: a fallback to the rectangle, a handle
        # that joined the nearest part of the drawing
        for text in getattr(result.field, "messages", ()) or ():
            self.message.emit("warning" if "rectangle" in text else "info", text)

    def _refine_finished(self, req: Request, result) -> None:
        key, T = req.context
        if key == self.deformer_key and np.array_equal(T, self._doc.transforms):
            self.deformer = result.deformer
            self._set_points(np.asarray(result.points, dtype=np.float64), result.deformer.offsets)
            self.deformerChanged.emit()
            self.pointsChanged.emit()
            if result.curves_after != result.curves_before:
                self.message.emit("info", f"adaptive refinement: {result.curves_before} → "
                                          f"{result.curves_after} curves")

    def _on_job_failed(self, req: Request, text: str) -> None:
        if req.id != self.worker.latest_id:
            return
        self._job = None
        self.busyChanged.emit(False, "")
        if req.kind == "precompute":   # the note stays; the Problems dock: once per cause
            note = f"weights not computed: {text.splitlines()[0] if text else ''}"
            self.set_note(note)
            if note == self._failed and not req.bug:
                return
            self._failed = note
        level = "error" if req.bug or req.kind != "precompute" else "warning"   # box: bugs
        self.message.emit(level, f"{req.label} failed: {text}")

    def _on_job_cancelled(self, req: Request) -> None:
        if req is self._job:   # a superseded job says nothing: its successor owns the bar
            self._job = None
            self.busyChanged.emit(False, "")

    def cancel_work(self) -> None:
        """User pressed Cancel: stop the running job (the operator stays as it was)."""
        self.worker.cancel()
        self._job = None
        self.busyChanged.emit(False, "")
        self.message.emit("info", "background computation cancelled")

    def shutdown(self) -> None:
        self.worker.shutdown()   # the window closes: stop the worker thread


def _prepare_flexible(deformer) -> None:
    """Build the flexible solve's structure and load its compiled kernels on a daemon thread
    (~0.35 s for 10k curves, more the first time the kernels compile), so neither the drag nor
    the precompute (whose end is the click-to-drag time) waits for it."""
    threading.Thread(target=deformer.prepare_flexible, name="prepare-flexible", daemon=True).start()
