"""app.model.workers: one background thread, latest request wins, cancellation, synchronous mode."""
from __future__ import annotations

import threading

import pytest

from splineskin.app.model.workers import Request, Worker
from splineskin.core.errors import Cancelled, SvgError


def test_synchronous_mode_runs_in_the_callers_thread(qapp):
    w = Worker(synchronous=True)
    got = []
    w.finished.connect(lambda req, res: got.append((req.kind, res)))
    w.submit(Request("x", lambda progress, cancelled: threading.get_ident()))
    assert got == [("x", threading.get_ident())]


def test_latest_request_wins_and_the_old_one_is_cancelled(qtbot):
    w = Worker()
    started = threading.Event()
    release = threading.Event()
    finished, cancelled = [], []
    w.finished.connect(lambda req, res: finished.append(res))
    w.cancelled.connect(lambda req: cancelled.append(req.kind))

    def slow(progress, is_cancelled):
        started.set()
        while not is_cancelled():  # a well-behaved job polls cancelled()
            release.wait(0.01)
        raise Cancelled("stopped")

    w.submit(Request("slow", slow))
    assert started.wait(10)
    with qtbot.waitSignal(w.finished, timeout=10000):
        fast = w.submit(Request("fast", lambda p, c: threading.get_ident()))
    assert fast.id == w.latest_id
    assert finished and finished[-1] != threading.get_ident()  # ran on the worker thread
    qtbot.waitUntil(lambda: "slow" in cancelled, timeout=5000)
    w.shutdown()


def test_domain_errors_are_reported_not_raised(qapp):
    w = Worker(synchronous=True)
    failed = []
    w.failed.connect(lambda req, text: failed.append(text))

    def bad(progress, cancelled):
        raise SvgError("broken.svg: bad path data")

    w.submit(Request("x", bad))
    assert failed == ["broken.svg: bad path data"]


def test_progress_is_delivered_and_submit_checks_its_argument(qapp):
    w = Worker(synchronous=True)
    seen = []
    w.progress.connect(lambda req, f, label: seen.append((f, label)))

    def job(progress, cancelled):
        progress(1.0, "done")
        return 1

    w.submit(Request("x", job))
    assert seen == [(1.0, "done")]
    with pytest.raises(TypeError, match="Request"):
        w.submit(lambda p, c: 0)
