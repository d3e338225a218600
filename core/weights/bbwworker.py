"""One persistent helper process that runs a share of a numeric job beside this process.

:data:`WORKER` starts ``python -m splineskin.core.weights.bbwworker MODULE…`` on first use, in
the background, and talks to it over pipes with pickled messages: a request is
``("module:function", argument)``, the answer ``("ok", result)`` or ``("error", text)``. The BBW
solver (:mod:`core.weights.bbwqp`) sends every other handle there while it solves the rest, which
is close to twice as fast on two cores.

Why a plain subprocess and not ``multiprocessing``: a spawned ``multiprocessing`` child runs the
parent's main script again (a user's script without an ``if __name__ == "__main__"`` guard would
run twice, side effects included), and forking a threaded Qt process is unsafe. Here the child
only imports the modules it is given.

Thread: :meth:`Worker.ready` and :meth:`Worker.submit` may be called from any thread; one request
is in flight at a time (a caller that finds the worker busy, starting or broken solves alone).
A failure of the helper never fails the job: the pending answer is ``None`` and the caller does
the share itself; a broken helper is started anew on a later call.
"""
from __future__ import annotations

import atexit
import importlib
import os
import pickle
import select
import subprocess
import sys
import threading

#: Seconds :meth:`Worker.ready` waits for a starting helper when asked to wait.
START_TIMEOUT = 60.0
#: After this many helpers died or failed to start, none is started again in this process.
MAX_FAILURES = 3
_READY = b"R"


class Pending:
    """The answer to one request: :meth:`result` blocks until it comes (None on failure)."""

    def __init__(self, worker: "Worker", proc: subprocess.Popen):
        self._worker = worker
        self._proc = proc

    def done(self) -> bool:
        """True when the answer has come (or the helper is gone): :meth:`result` won't wait."""
        try:
            return bool(select.select([self._proc.stdout], [], [], 0)[0])
        except (OSError, ValueError):
            return True

    def result(self):
        try:
            status, value = pickle.load(self._proc.stdout)
        except (EOFError, OSError, pickle.UnpicklingError):
            self._worker._broken(self._proc)
            return None
        finally:
            self._worker._release()
        if status != "ok":
            return None
        return value


class Worker:
    """The helper process (see the module docstring)."""

    def __init__(self, modules: tuple[str, ...]):
        self.modules = modules
        self._lock = threading.Lock()
        self._proc: subprocess.Popen | None = None
        self._started = False
        self._busy = False
        self._failures = 0

    def _start(self) -> None:
        env = dict(os.environ)
        env.setdefault("OPENBLAS_NUM_THREADS", "1")
        env["PYTHONPATH"] = os.pathsep.join([p for p in sys.path if p])
        self._proc = subprocess.Popen(
            [sys.executable, "-m", __name__, *self.modules], stdin=subprocess.PIPE,
            stdout=subprocess.PIPE, env=env, close_fds=True)
        self._started = False

    def ready(self, wait: bool = False) -> bool:
        """True when the helper is up and idle (it is started, in the background, if not).
        ``wait``: wait for a starting helper (up to :data:`START_TIMEOUT` s)."""
        with self._lock:
            if self._busy:
                return False
            if self._proc is None or self._proc.poll() is not None:
                if self._failures >= MAX_FAILURES:
                    return False
                try:
                    self._start()
                except OSError:
                    self._proc = None
                    self._failures += 1
                    return False
            if not self._started:
                r, _, _ = select.select([self._proc.stdout], [], [], START_TIMEOUT if wait else 0)
                if not r:
                    return False
                if self._proc.stdout.read(1) != _READY:
                    self._broken_locked(self._proc)
                    return False
                self._started = True
            return True

    def submit(self, target: str, argument) -> Pending | None:
        """Send ``target(argument)`` (``"module:function"``) to an idle helper; None if it is not."""
        with self._lock:
            if self._busy or not self._started or self._proc is None:
                return None
            try:
                pickle.dump((target, argument), self._proc.stdin, protocol=pickle.HIGHEST_PROTOCOL)
                self._proc.stdin.flush()
            except (OSError, pickle.PicklingError):
                self._broken_locked(self._proc)
                return None
            self._busy = True
            return Pending(self, self._proc)

    def _release(self) -> None:
        with self._lock:
            self._busy = False

    def _broken(self, proc) -> None:
        with self._lock:
            self._broken_locked(proc)

    def _broken_locked(self, proc) -> None:
        if proc is self._proc:
            self._proc = None
            self._started = False
            self._failures += 1
        try:
            proc.kill()
            proc.wait(timeout=5)
        except (OSError, subprocess.TimeoutExpired):
            pass

    def close(self) -> None:
        """Stop the helper (at exit): its input closes and it ends."""
        with self._lock:
            proc, self._proc = self._proc, None
        if proc is not None and proc.poll() is None:
            try:
                proc.stdin.close()
                proc.wait(timeout=2)
            except (OSError, subprocess.TimeoutExpired):
                proc.kill()


#: The helper of the BBW solver.
WORKER = Worker(("splineskin.core.weights.bbwqp",))
atexit.register(WORKER.close)


def _serve(modules: list[str]) -> None:
    """The helper's loop: answer requests on stdin until it closes (or, when its parent is
    gone without closing it — a process that ended with ``os._exit`` — until an answer finds
    no reader: then it ends quietly)."""
    try:
        _answer(modules)
    except BrokenPipeError:
        os._exit(0)        # nobody reads stderr's traceback either; flushing would fail again


def _answer(modules: list[str]) -> None:
    out = os.fdopen(os.dup(1), "wb")
    os.dup2(2, 1)                # stray prints go to stderr, not into the answers
    for name in modules:
        importlib.import_module(name)
    out.write(_READY)
    out.flush()
    inp = sys.stdin.buffer
    while True:
        try:
            target, argument = pickle.load(inp)
        except EOFError:
            return
        module, func = target.split(":")
        try:
            answer = ("ok", getattr(importlib.import_module(module), func)(argument))
        except Exception as err:            # reported to the parent, which does the work itself
            answer = ("error", f"{type(err).__name__}: {err}")
        pickle.dump(answer, out, protocol=pickle.HIGHEST_PROTOCOL)
        out.flush()


if __name__ == "__main__":
    _serve(sys.argv[1:])
