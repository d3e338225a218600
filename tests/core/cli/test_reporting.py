"""How a command reports (core/cli/main.run_reporting): one error line, and work a helper thread
still runs for a failed command finishes without printing after it."""
from __future__ import annotations

import threading
import warnings

from splineskin.core.cli.main import run_reporting
from splineskin.core.errors import SplineSkinWarning, SvgError


def test_warnings_of_work_abandoned_by_an_error_stay_unprinted(capsys):
    go, done = threading.Event(), threading.Event()
    caught: list = []

    def side_work():            # a build's other half, still running when the command fails
        go.wait(10)
        with warnings.catch_warnings(record=True) as seen:
            warnings.warn(SplineSkinWarning("spline 3 joint 0: kept C0"))
        caught.extend(seen)
        done.set()

    def command():
        threading.Thread(target=side_work, daemon=True).start()
        warnings.warn(SplineSkinWarning("said before the error"))
        raise SvgError("a.svg: over the limit")

    assert run_reporting(command) == 2
    go.set()
    assert done.wait(10)
    assert caught == []                                   # filtered out, not shown
    assert capsys.readouterr().err.splitlines() == ["splineskin: error: a.svg: over the limit"]


def test_a_command_that_succeeds_prints_its_warnings_as_lines(capsys):
    def command():
        warnings.warn(SplineSkinWarning("first"))
        warnings.warn(SplineSkinWarning("second"))
        return 0

    assert run_reporting(command) == 0
    assert capsys.readouterr().err.splitlines() == ["splineskin: warning: first",
                                                    "splineskin: warning: second"]
