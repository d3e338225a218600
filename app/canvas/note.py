"""A note drawn on the canvas: why the drawing does not deform, or what an edit just changed.

:class:`CanvasNote` owns one label on the canvas's viewport (top left, fixed pixel size, above
the art, transparent to the mouse). It shows the document's ``note`` (what keeps the weights
from being computed: it stays until the cause is gone) and, for a few seconds, a ``flash``
(a handle that stopped short of another). The window builds it beside the canvas and feeds it
the document's ``noteChanged`` and ``notice``. Thread: UI thread.
"""
from __future__ import annotations

from PySide6.QtCore import QObject, Qt, QTimer
from PySide6.QtWidgets import QLabel

#: How long a flashed note stays (ms).
FLASH_MS = 6000


class CanvasNote(QObject):
    """The note on ``canvas`` (module docstring); ``text()`` is what it shows now ("" hidden)."""

    def __init__(self, canvas):
        super().__init__(canvas)
        self.label = QLabel(canvas.viewport())
        self.label.setObjectName("canvasNote")
        self.label.setWordWrap(True)
        self.label.setAttribute(Qt.WA_TransparentForMouseEvents)
        self.label.setStyleSheet("QLabel#canvasNote { background: rgba(255, 244, 204, 235); "
                                 "color: #5a4300; border: 1px solid #d9b54a; "
                                 "border-radius: 4px; padding: 6px 9px; }")
        self.label.move(12, 12)
        self.label.hide()
        self._lasting = ""
        self._flash = ""
        self._timer = QTimer(self)
        self._timer.setSingleShot(True)
        self._timer.timeout.connect(self._end_flash)

    def text(self) -> str:
        """What the note shows now ("" when it is hidden)."""
        return self.label.text() if self.label.isVisible() else ""

    def set_note(self, text: str) -> None:
        """The document's note (``noteChanged``): shown until it is "" again."""
        self._lasting = f"The drawing does not deform: {text}" if text else ""
        self._show()

    def flash(self, text: str) -> None:
        """Show ``text`` for :data:`FLASH_MS` (below the lasting note, if any)."""
        self._flash = text
        self._timer.start(FLASH_MS)
        self._show()

    def _end_flash(self) -> None:
        self._flash = ""
        self._show()

    def _show(self) -> None:
        text = "\n".join(t for t in (self._lasting, self._flash) if t)
        if not text:
            self.label.hide()
            return
        width = max(240, min(560, self.label.parentWidget().width() - 24))
        self.label.setText(text)
        self.label.setFixedWidth(width)
        self.label.adjustSize()
        self.label.show()
        self.label.raise_()
