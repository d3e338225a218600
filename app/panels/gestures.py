"""Help ▸ Gestures: a non-modal window with the gesture table (the text is :mod:`splineskin.app.help`)."""
from __future__ import annotations

from PySide6.QtWidgets import QDialog, QDialogButtonBox, QTextBrowser, QVBoxLayout

from splineskin.app.help import gestures_html


class GesturesDialog(QDialog):
    """The gesture table in a browser with a Close button; not modal."""

    def __init__(self, parent=None):
        super().__init__(parent)
        self.setWindowTitle("SplineSkin gestures")
        text = QTextBrowser(self)
        text.setHtml(gestures_html())
        text.setOpenLinks(False)
        buttons = QDialogButtonBox(QDialogButtonBox.Close, self)
        buttons.rejected.connect(self.close)
        lay = QVBoxLayout(self)
        lay.addWidget(text)
        lay.addWidget(buttons)
        self.resize(720, 780)
