"""The Problems dock: a read-only log of the editor's messages, one line each with its time.

It owns the log widget and nothing else: :class:`~splineskin.app.shell.messages.Reporter`
decides what is shown where and calls :meth:`ProblemsDock.add`.
"""
from __future__ import annotations

import time

from PySide6.QtWidgets import QDockWidget, QPlainTextEdit

#: Lines the log keeps (older ones scroll away).
MAX_LINES = 2000


class ProblemsDock(QDockWidget):
    """Dock with the message log (``log``, a read-only ``QPlainTextEdit``); hidden until a
    warning or an error arrives."""

    def __init__(self, parent=None):
        super().__init__("Problems", parent)
        self.setObjectName("ProblemsDock")
        self.log = QPlainTextEdit(self)
        self.log.setReadOnly(True)
        self.log.setMaximumBlockCount(MAX_LINES)
        self.setWidget(self.log)
        self.setVisible(False)

    def add(self, level: str, text: str) -> None:
        """Append one message; a warning or an error opens the dock."""
        self.log.appendPlainText(f"{time.strftime('%H:%M:%S')}  {level:<7} {text}")
        if level in ("error", "warning"):
            self.setVisible(True)
