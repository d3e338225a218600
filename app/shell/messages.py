"""The editor's messages: the status bar line, the Problems log and, for errors, a box.

:class:`Reporter` owns the messages shown so far, the open error boxes and the ``quiet`` flag;
the window's :meth:`~splineskin.app.shell.window.MainWindow.report` is its entry point.
Python warnings (from the loader, the solver, the worker thread) are routed to it too
(:func:`route_python_warnings`), never to the terminal.
"""
from __future__ import annotations

import traceback
import warnings

from PySide6.QtCore import QObject, Signal
from PySide6.QtWidgets import QMessageBox, QStatusBar, QWidget

from splineskin.app.panels.problems import ProblemsDock

#: How long a message stays in the status bar (ms).
STATUS_MS = 10000


class Reporter(QObject):
    """Shows messages: the status bar and the Problems log always (the dock opens for warnings
    and errors); a non-modal box for errors only, unless ``quiet`` (benchmarks, screenshots).

    Signals: shown(str level, str text), for every message. UI thread only.
    """

    shown = Signal(str, str)

    def __init__(self, parent: QWidget, status_bar: QStatusBar, problems: ProblemsDock, *,
                 quiet: bool = False):
        super().__init__(parent)
        self._parent = parent
        self._status_bar = status_bar
        self._problems = problems
        self.quiet = quiet
        self.messages: list[tuple[str, str]] = []   # (level, text), oldest first
        self.boxes: list[QMessageBox] = []          # error boxes still open

    def report(self, level: str, text: str) -> None:
        """Show ``text`` at ``level`` ("info", "warning" or "error")."""
        self.messages.append((level, text))
        first = text.splitlines()[0] if text else ""
        self._status_bar.showMessage(f"{level.capitalize()}: {first}" if level != "info"
                                     else first, STATUS_MS)
        self._problems.add(level, text)
        self.shown.emit(level, text)
        if level == "error" and not self.quiet:
            self._open_box(first, text)

    def _open_box(self, first: str, text: str) -> None:
        box = QMessageBox(QMessageBox.Critical, "SplineSkin", first, QMessageBox.Ok,
                          self._parent)
        if "\n" in text:
            box.setDetailedText(text)
        box.setModal(False)
        box.finished.connect(lambda _=0, b=box: self.boxes.remove(b) if b in self.boxes
                             else None)
        self.boxes.append(box)
        box.show()

    def report_exception(self, exc_type, exc, tb) -> None:
        """sys.excepthook target: unexpected errors become a dialog, the editor keeps going."""
        text = "".join(traceback.format_exception(exc_type, exc, tb))
        self.report("error", f"Unexpected error: {exc_type.__name__}: {exc}\n\n{text}")


class _WarningRelay(QObject):
    """Carries Python warnings from any thread to the window (a queued signal)."""

    warned = Signal(str)


def route_python_warnings(win) -> None:
    """Send every Python warning to ``win``'s messages (status bar + Problems dock) instead of
    the terminal; safe from worker threads. Installed by ``run_editor`` (tests keep warnings
    as errors)."""
    relay = _WarningRelay(win)
    relay.warned.connect(lambda text: win.report("warning", text))
    win._warning_relay = relay

    def show(message, category, filename, lineno, file=None, line=None):
        relay.warned.emit(str(message))

    warnings.showwarning = show
