"""The process's helper threads (Qt-free).

* :func:`second_thread` takes half of a big compute step: numpy's products and the compiled
  kernels release the GIL, so on two cores or more the regular solve's matrix-vector product of
  a large drawing, or a flexible round's chains, run half here and half on the calling thread.
  Work is handed over only when it is big enough to pay for the hand-off (~0.1 ms); callers
  share the thread and queue (a task never waits for another task: nothing deadlocks).
* :func:`side_thread` builds the weight-free part of an operator while the caller computes the
  weights (:func:`splineskin.core.pipeline.build`; seconds on a big drawing) — apart from the
  first, so that a drag's half-steps never queue behind it.
* :func:`build_thread` builds what a drag will use once ready (the editor's element moments,
  :mod:`splineskin.core.skin2d.moments`) — apart from both, so that neither a precompute's
  side work nor a drag's half-steps wait behind a build.
* :func:`export_thread` writes and renders the editor's exact view of a settled drawing
  (:func:`splineskin.core.svg.writer.save`, then resvg; seconds on a big drawing) — apart from
  the others, so that no drag or build waits behind an export, and at the lowest CPU priority,
  so that it takes only the cores that interactive work leaves idle (resvg's render cannot be
  stopped midway: at normal priority it took a core from the click that adds a handle).
"""
from __future__ import annotations

import os
import threading
from concurrent.futures import ThreadPoolExecutor

import numpy as np

_POOLS: dict = {}                  # started on first use
_LOCK = threading.Lock()


def _pool(name: str, need_cores: bool, yielding: bool = False) -> ThreadPoolExecutor | None:
    with _LOCK:
        if name not in _POOLS:
            _POOLS[name] = None if need_cores and (os.cpu_count() or 1) < 2 else \
                ThreadPoolExecutor(max_workers=1, thread_name_prefix=f"splineskin-{name}",
                                   initializer=_lowest_priority if yielding else None)
        return _POOLS[name]


def _lowest_priority() -> None:
    """Run the calling thread at the lowest CPU priority (Linux: a thread's own nice value;
    elsewhere nothing): it then takes only the cores that interactive work leaves idle."""
    try:
        os.setpriority(os.PRIO_PROCESS, threading.get_native_id(), 19)
    except (AttributeError, OSError):   # pragma: no cover - not Linux, or not allowed
        pass


def second_thread() -> ThreadPoolExecutor | None:
    """The thread for half of a step, or None on a one-core machine."""
    return _POOLS["half"] if "half" in _POOLS else _pool("half", need_cores=True)


def build_thread() -> ThreadPoolExecutor:
    """The thread for builds whose result is picked up when done (module docstring)."""
    return _POOLS["build"] if "build" in _POOLS else _pool("build", need_cores=False)


def export_thread() -> ThreadPoolExecutor:
    """The thread for exports rendered while the caller goes on (module docstring)."""
    return _POOLS["export"] if "export" in _POOLS else _pool("export", need_cores=False,
                                                             yielding=True)


def side_thread() -> ThreadPoolExecutor:
    """The thread for work beside the caller's (on any machine: it overlaps, it is not split)."""
    return _POOLS["side"] if "side" in _POOLS else _pool("side", need_cores=False)


def in_halves(run, bounds: np.ndarray, min_work: int) -> list:
    """``run(lo, hi)`` over pieces ``0:n`` of some work, piece i covering units
    ``bounds[i]:bounds[i+1]`` ((n+1,) ascending) → its results in order: one call, or — with
    ``bounds[-1]`` ≥ ``min_work`` units, two pieces or more and a second core — two, split at
    the piece boundary nearest half the units, the second half on :func:`second_thread`.
    ``run`` must write only what its own pieces own."""
    n = len(bounds) - 1
    total = int(bounds[-1]) if n >= 0 else 0
    helper = second_thread() if total >= min_work and n >= 2 else None
    if helper is None:
        return [run(0, n)]
    half = int(np.clip(np.searchsorted(bounds, total // 2), 1, n - 1))
    other = helper.submit(run, half, n)
    first = run(0, half)
    return [first, other.result()]
