"""Solving and background work of :class:`splineskin.app.model.document.EditorDocument`.

:class:`SolveMixin` holds the document's solves (regular on the UI thread on every drag step; the
flexible one live during a drag when ``settings.flexible_live`` allows, else in the worker after
release) and its background jobs (precompute, flexible, adaptive refinement: requests built in
``app/model/jobs.py``, results applied here only when they still match the current state, "latest
request wins"). A mixin, not a helper object, because it reads and writes the document's state
directly, exactly as it did inside the document (split out to keep the document under ~600
lines); it has no state of its own and relies on the document's attributes (``deformer``,
``deformer_key``, ``transforms``, ``points``, ``settings``, ``worker``, ``_job``, ``_cache``,
``_flexible_ms``, ``_flexible_T``, ``preview``, ``_preview_key``, ``_regions``) and signals.

A click that adds a handle makes it draggable at once: while the worker computes the final
weights, drags solve with a *preview* operator built on the UI thread in milliseconds from the
largest cached operator whose handles are a prefix of the current ones
(:mod:`splineskin.core.skin2d.preview`; its weights reproduce the rest exactly, so the swap to the
final operator at rest shows no jump). A preview is never final: ``operator_ready`` stays False
(no flexible solve, no overlays from it) and :meth:`SolveMixin.require_final` makes export wait.
The drawing's shape region does not depend on the handles and is reused by later precomputes.

Thread: UI thread only (the jobs' functions run on the worker).
"""
from __future__ import annotations

import threading
import time

import numpy as np

from PySide6.QtCore import QCoreApplication, QEventLoop

from splineskin.app.model import jobs
from splineskin.app.model.rest import cage_order
from splineskin.app.model.values import FRAME_MS
from splineskin.app.model.workers import Request
from splineskin.core.errors import SolverError
from splineskin.core.skin2d import preview


class SolveMixin:
    """Solves and background jobs of the editor's document (module docstring)."""

    #: Seconds an export waits for the final weights while a preview is in use.
    FINAL_WAIT_S = 30.0
    #: Build previews of new handles (False: a new handle drags once its weights are final).
    PREVIEWS = True

    # ------------------------------------------------------------------ solving
    def live_flexible(self) -> bool:
        """True when a drag step should run the flexible solve itself (module docstring)."""
        s = self.settings
        if not s.flexible or s.adaptive or s.flexible_live == "release" or not self.operator_ready:
            return False
        if s.flexible_live == "live":
            return True
        if not self._flexible_ms:
            # unmeasured: try it live once its structure is ready (built on a background
            # thread, see _prepare_flexible; a drag step must not wait for that build)
            return self.deformer.flexible_ready
        return min(self._flexible_ms) <= FRAME_MS

    def solve_flexible_now(self) -> bool:
        """Flexible solve for the current transforms on this thread (timed); False on failure."""
        d = self.deformer
        t0 = time.perf_counter()
        try:
            X = d.solve(self.transforms, mode="flexible")
        except SolverError:
            return False
        ms = (time.perf_counter() - t0) * 1e3
        self._flexible_ms.append(ms)
        self.last_solve_ms = ms
        self.points = np.asarray(X, dtype=np.float64)
        self.offsets = np.asarray(d.offsets, dtype=np.int64)
        self._flexible_T = self.transforms.copy()
        self.pointsChanged.emit()
        return True

    @property
    def flexible_ms(self) -> float:
        """The fastest of the last few flexible solves (ms; NaN before the first)."""
        return min(self._flexible_ms) if self._flexible_ms else float("nan")

    def _usable_deformer(self):
        """The operator to solve with now: the current one, or a stale one for the same drawing
        and handle count (keeps the art following the drag while a new one is built)."""
        d = self.deformer
        if d is None or self.deformer_key is None or self.deformer_key[0] != self._serial:
            return None
        if d.handles.shape[0] != self.handle_count:
            return None
        return d

    def _usable(self):
        """What a drag solves with: the operator in use, else the preview of a new handle."""
        d = self._usable_deformer()
        if d is not None and (self.operator_ready or self.preview is None):
            return d
        return self.preview if self.preview_active else d

    @property
    def preview_active(self) -> bool:
        """True while drags use a preview operator (the final weights are being computed)."""
        p = self.preview
        return (p is not None and not self.operator_ready and self._preview_key == self._key_of_preview())

    def _key_of_preview(self) -> tuple:
        return (self._serial, self.handles.tobytes())

    def _make_preview(self) -> None:
        """Build the preview for the current handles (UI thread: milliseconds) from the
        largest cached operator of this drawing and settings whose handles are a prefix of the
        current ones (:mod:`splineskin.core.skin2d.preview`); none for harmonic weights."""
        self.preview, self._preview_key = None, None
        if not self.PREVIEWS or self.settings.weights == "harmonic" or self.source is None:
            return
        key, base = self.rest_key(), None
        for k2, d in self._cache.items():
            if k2[0] == key[0] and k2[2:] == key[2:] and len(d.handles) < self.handle_count and \
                    np.array_equal(d.handles, self.handles[:len(d.handles)]) and \
                    (base is None or len(d.handles) > len(base.handles)):
                base = d
        rest, offsets = self.source.rest_points(), self.source.spline_offsets()
        t0 = time.perf_counter()
        self.preview = preview.preview(base, self.handles, rest, offsets)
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
        d = self._usable()
        if d is None:
            return False
        self._flexible_T = None
        if self.is_identity() and d.n_curves == len(self.source.rest_points()):
            X, o = self.source.rest_points(), self.source.spline_offsets()   # the rest, exactly
            self.points = np.array(X, dtype=np.float64)   # (no solve: last_solve_ms stays)
        elif defer:
            o = d.offsets
            self.last_solve_ms = 0.0
            self._deferred = (d, self.transforms.copy())
        else:
            o = d.offsets
            t0 = time.perf_counter()
            # the solve's result is a new array: kept without a copy (6 MB at 100k curves)
            self.points = np.asarray(d.solve(self.transforms), dtype=np.float64)
            self.last_solve_ms = (time.perf_counter() - t0) * 1e3
        self.offsets = np.asarray(o, dtype=np.int64)
        self.pointsChanged.emit()
        return True

    def drag_finished(self) -> None:
        """After a drag (or a finished edit): flexible solve and/or adaptive refinement."""
        if not self.operator_ready:
            return
        s = self.settings
        if s.adaptive and not self.is_identity():
            self._submit_refine()
        elif s.flexible and not self.is_identity():
            if self._flexible_T is not None and np.array_equal(self._flexible_T, self.transforms):
                return   # the live flexible solve already shows these transforms
            self._submit_flexible()

    def _cancel_refinements(self) -> None:
        if self._job is not None and self._job.kind in ("flexible", "refine"):
            self.worker.cancel()
            self._job = None
            self.busyChanged.emit(False, "")

    # ------------------------------------------------------------------ background jobs
    def request_precompute(self) -> None:
        """Build the operator for the current rest state in the worker (latest wins)."""
        if self.source is None or self.handle_count == 0:
            return
        if self.settings.weights == "harmonic":
            perm, problem = cage_order(self.handles)
            if problem or perm is not None:   # (a permutation here: restored out of order)
                self._set_note(problem or "harmonic weights: the cage crosses itself")
                self.deformer, self.deformer_key = None, None
                self.deformerChanged.emit()
                return
        self._set_note("")
        key = self.rest_key()
        if key in self._cache:
            self._cache.move_to_end(key)
            self._adopt(self._cache[key], key)
            return
        self._make_preview()
        shape = self._regions.get((self._serial, float(key[3][-1])))
        # the last operator built for this drawing (the one in use is dropped when the handle
        # count changes): what does not depend on the handles is taken over from it
        previous = next((d for k, d in reversed(self._cache.items()) if k[0] == self._serial),
                        None)
        self._submit(jobs.precompute_request(self.source, self.handles, self.settings,
                                             dict(self.overrides), key, shape=shape,
                                             previous=previous))

    def _submit_flexible(self) -> None:
        self._submit(jobs.flexible_request(self.deformer, self.transforms, self.deformer_key))

    def _submit_refine(self) -> None:
        self._submit(jobs.refine_request(self.deformer, self.transforms, self.deformer_key,
                                         self.settings))

    def _submit(self, req: Request) -> None:
        self._job = req
        self.busyChanged.emit(True, req.label)
        self.worker.submit(req)

    def _adopt(self, deformer, key) -> None:
        if deformer is not self.deformer:
            self._flexible_ms.clear()
        self.preview, self._preview_key = None, None
        self.deformer, self.deformer_key = deformer, key
        if self.settings.flexible:
            _prepare_flexible(deformer)
        self.deformerChanged.emit()
        if not self.solve_regular():
            self._reset_points()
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
            if req.kind == "precompute" and req.context[0] == self._serial:
                self._keep(req.context, result)   # stale but exact: a later preview's base
            return  # stale
        self._job = None
        self.busyChanged.emit(False, "")
        if req.kind == "precompute":
            if req.context != self.rest_key():
                return
            self.last_precompute_s = req.seconds
            self._keep(req.context, result)
            self._adopt(result, req.context)
            # what the weights want the user to know: a fallback to the rectangle, a handle
            # that joined the nearest part of the drawing
            for text in getattr(result.field, "messages", ()) or ():
                self.message.emit("warning" if "rectangle" in text else "info", text)
        elif req.kind == "flexible":
            key, T = req.context
            points, solve_ms = result
            self._flexible_ms.append(solve_ms)
            if key == self.deformer_key and np.array_equal(T, self.transforms):
                self.points = points
                self._flexible_T = T
                self.pointsChanged.emit()
        elif req.kind == "refine":
            key, T = req.context
            if key == self.deformer_key and np.array_equal(T, self.transforms):
                self.deformer = result.deformer
                self.points = np.asarray(result.points, dtype=np.float64)
                self.offsets = np.asarray(result.deformer.offsets, dtype=np.int64)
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
        if req.kind == "precompute":
            self._set_note(f"weights not computed: {text.splitlines()[0] if text else ''}")
        self.message.emit("error", f"{req.label} failed: {text}")

    def _on_job_cancelled(self, req: Request) -> None:
        # A superseded job says nothing: its successor owns the progress bar.
        if req is self._job:
            self._job = None
            self.busyChanged.emit(False, "")

    def cancel_work(self) -> None:
        """User pressed Cancel: stop the running job (the operator stays as it was)."""
        self.worker.cancel()
        self._job = None
        self.busyChanged.emit(False, "")
        self.message.emit("info", "background computation cancelled")

    def shutdown(self) -> None:
        self.worker.shutdown()


def _prepare_flexible(deformer) -> None:
    """Build the flexible solve's structure and load its compiled kernels on a daemon thread
    (~0.35 s for 10k curves, more the first time the kernels compile), so neither the drag nor
    the precompute (whose end is the click-to-drag time) waits for it."""
    threading.Thread(target=deformer.prepare_flexible, name="prepare-flexible", daemon=True).start()
