"""The process's one helper thread for splitting a compute step in two (Qt-free).

Numpy's products and the compiled kernels release the GIL, so on a machine with two cores or
more a big step can run half on the calling thread and half on this one: the regular solve's
matrix-vector product of a large drawing, a flexible round's chains. Work is handed over only
when it is big enough to pay for the hand-off (~0.1 ms); several callers share the thread and
queue (nothing deadlocks: a task never waits for another task).
"""
from __future__ import annotations

import os
import threading
from concurrent.futures import ThreadPoolExecutor

_HELPER: list = []                 # started on first use
_LOCK = threading.Lock()


def second_thread() -> ThreadPoolExecutor | None:
    """The helper thread, or None on a one-core machine."""
    if not _HELPER:
        with _LOCK:
            if not _HELPER:
                _HELPER.append(None if (os.cpu_count() or 1) < 2 else
                               ThreadPoolExecutor(max_workers=1, thread_name_prefix="splineskin-half"))
    return _HELPER[0]
