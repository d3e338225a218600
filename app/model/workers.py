"""Background work for the editor: one worker thread, latest request wins.

The slow parts of SplineSkin (meshing, weights, the skinning precompute, the flexible G1 solve,
adaptive refinement) never run on the UI thread. The pattern is napari's layer slicer:

* the UI thread builds a :class:`Request` from *copies* of what the job needs (the job function
  closes over immutable values only, never over the live document);
* :class:`Worker` runs one request at a time on a single background thread; submitting a new
  request supersedes the pending one and asks the running one to stop (its ``cancelled()``
  callback turns true, core raises :class:`core.errors.Cancelled`);
* results come back as Qt signals, queued onto the UI thread; the receiver checks
  ``request.id == worker.latest_id`` and drops anything stale;
* ``Worker(synchronous=True)`` runs each request inside :meth:`Worker.submit`, in the caller's
  thread, which is what the tests and the offscreen benchmark use when they want determinism.

Threading contract: :meth:`Worker.submit`, :meth:`Worker.cancel` and :meth:`Worker.shutdown` are
called from the UI thread only; the job function runs on the worker thread and must not touch Qt
objects; every signal is delivered on the UI thread.

Caveat: libigl's Python bindings hold the GIL during a call. BBW no longer runs in one long
``igl.bbw`` call (about a second on 8k mesh vertices, the UI thread stalled meanwhile): it is our
numpy/scipy active-set loop (:mod:`splineskin.core.weights.bbwqp`) of millisecond steps, half of
it in a helper process; ``igl.bbw`` runs only for a handle whose loop does not settle. The rest of
the precompute is numpy/scipy too and shares the interpreter fairly.
"""
from __future__ import annotations

import itertools
import threading
import time
import traceback
from dataclasses import dataclass, field
from typing import Any, Callable

from PySide6.QtCore import QObject, QThread, Signal

from splineskin.core.errors import Cancelled, SplineSkinError

#: A job: ``fn(progress, cancelled) -> result``; progress(fraction 0..1, label).
JobFn = Callable[[Callable[[float, str], None], Callable[[], bool]], Any]

_ids = itertools.count(1)


@dataclass
class Request:
    """One unit of background work.

    Attributes
    ----------
    kind : str
        What it is ("precompute", "flexible", "refine"); the receiver dispatches on it.
    fn : JobFn
        The job; runs on the worker thread; must only use values captured at creation.
    label : str
        Shown in the status bar while it runs.
    context : object
        Anything the UI needs to apply the result (e.g. the rest-state key it was built for).
    id : int
        Unique, increasing; assigned on creation.
    bug : bool
        Set when the job failed with an unexpected exception (not a SplineSkinError).
    """

    kind: str
    fn: JobFn
    label: str = ""
    context: Any = None
    id: int = field(default_factory=lambda: next(_ids))
    seconds: float = 0.0
    bug: bool = False


class _Thread(QThread):
    """The single background thread; waits for the next pending request and runs it."""

    def __init__(self, worker: "Worker"):
        super().__init__()
        self._worker = worker

    def run(self) -> None:  # runs on the worker thread
        w = self._worker
        while True:
            with w._cond:
                while w._pending is None and not w._stopping:
                    w._cond.wait()
                if w._stopping:
                    return
                req, w._pending = w._pending, None
                w._running = req
            w._execute(req)
            with w._cond:
                w._running = None
                w._cond.notify_all()


class Worker(QObject):
    """Runs :class:`Request` objects one at a time off the UI thread; latest request wins.

    Signals (all delivered on the UI thread)
    -------
    started(Request), progress(Request, float, str), finished(Request, object result),
    failed(Request, str message), cancelled(Request), idle()
    """

    started = Signal(object)
    progress = Signal(object, float, str)
    finished = Signal(object, object)
    failed = Signal(object, str)
    cancelled = Signal(object)
    idle = Signal()

    def __init__(self, synchronous: bool = False, parent: QObject | None = None):
        super().__init__(parent)
        self.synchronous = bool(synchronous)
        self._cond = threading.Condition()
        self._pending: Request | None = None
        self._running: Request | None = None
        self._latest_id = 0
        self._stopping = False
        self._thread: _Thread | None = None
        self._last_progress = 0.0

    # -- UI-thread API --------------------------------------------------------------------
    @property
    def latest_id(self) -> int:
        """Id of the newest submitted request; a result with another id is stale."""
        return self._latest_id

    def submit(self, request: Request) -> Request:
        """Queue ``request``, superseding whatever was pending or running; returns it."""
        if not isinstance(request, Request):
            raise TypeError(f"submit expects a Request, got {type(request).__name__}")
        self._latest_id = request.id
        if self.synchronous:
            self._execute(request)
            return request
        with self._cond:
            dropped, self._pending = self._pending, request
            self._cond.notify_all()
        if dropped is not None:
            self.cancelled.emit(dropped)
        if self._thread is None:
            self._thread = _Thread(self)
            self._thread.start()
        return request

    def cancel(self) -> None:
        """Drop the pending request and ask the running one to stop (latest_id moves on)."""
        self._latest_id = next(_ids)
        with self._cond:
            dropped, self._pending = self._pending, None
        if dropped is not None:
            self.cancelled.emit(dropped)

    def shutdown(self, timeout_ms: int = 5000) -> None:
        """Stop the thread (cancelling the running job); call before the app exits."""
        self._latest_id = next(_ids)
        with self._cond:
            self._stopping = True
            self._pending = None
            self._cond.notify_all()
        if self._thread is not None:
            self._thread.wait(timeout_ms)
            self._thread = None

    # -- worker-thread side -------------------------------------------------------------------
    def _execute(self, req: Request) -> None:
        rid = req.id

        def cancelled() -> bool:
            return rid != self._latest_id or self._stopping

        def progress(fraction: float, label: str = "") -> None:
            # Throttled: a signal per call would flood the UI thread's queue.
            now = time.monotonic()
            if now - self._last_progress >= 0.05 or fraction >= 1.0:
                self._last_progress = now
                self.progress.emit(req, float(fraction), str(label))
            if cancelled():
                raise Cancelled(f"{req.kind} superseded by a newer request")

        self.started.emit(req)
        t0 = time.perf_counter()
        try:
            result = req.fn(progress, cancelled)
            if cancelled():
                raise Cancelled(f"{req.kind} superseded by a newer request")
        except Cancelled:
            req.seconds = time.perf_counter() - t0
            self.cancelled.emit(req)
        except SplineSkinError as err:
            req.seconds = time.perf_counter() - t0
            self.failed.emit(req, str(err))
        except Exception as err:  # a library bug: report it, keep the editor alive
            req.seconds = time.perf_counter() - t0
            tb = traceback.format_exc(limit=6)
            req.bug = True
            self.failed.emit(req, f"{type(err).__name__}: {err}\n\n{tb}")
        else:
            req.seconds = time.perf_counter() - t0
            self.finished.emit(req, result)
        finally:
            if self._pending is None:
                self.idle.emit()
