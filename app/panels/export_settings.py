"""File ▸ Export Settings…: how the editor writes the bent drawing (a small modal dialog).

It edits an :class:`~splineskin.app.model.values.ExportSettings` and owns nothing: it opens on
the value it is given and :meth:`ExportSettingsDialog.value` is what the user chose; the
window's owner of the setting takes it on OK (``app/shell/export_prefs.py``), Cancel leaves it
as it was. The spin box only takes 1–10,000 pixels per inch, the range ``--image-dpi`` checks
(:func:`splineskin.core.svg.picture.check_dpi`), so a bad value cannot be entered.

Keyboard: it opens on the resolution chosen; Alt+E / Alt+P pick the resolution, Alt+T the
text, Tab walks the fields, Enter is OK and Esc is Cancel.
"""
from __future__ import annotations

from PySide6.QtWidgets import (QButtonGroup, QCheckBox, QDialog, QDialogButtonBox, QGroupBox,
                               QHBoxLayout, QLabel, QRadioButton, QSpinBox, QVBoxLayout)

from splineskin.app.model.values import ExportSettings

#: Pixels per inch the spin box shows when a fixed resolution is switched on (CSS's 96 dpi:
#: one pixel per user unit).
DEFAULT_DPI = 96
#: The spin box's range: what ``--image-dpi`` accepts.
DPI_RANGE = (1, 10_000)


class ExportSettingsDialog(QDialog):
    """Pictures: each one's own resolution or N pixels per inch; text as outlines; OK/Cancel.

    :meth:`value` is the settings shown (those it opened on until the user changes them)."""

    def __init__(self, value: ExportSettings, parent=None):
        super().__init__(parent)
        self.setWindowTitle("Export Settings")
        self.own = QRadioButton("&Each picture's own resolution")
        self.fixed = QRadioButton("&Pixels per inch of the page:")
        group = QButtonGroup(self)
        group.addButton(self.own)
        group.addButton(self.fixed)
        self.dpi = QSpinBox()
        self.dpi.setRange(*DPI_RANGE)
        self.dpi.setSuffix(" ppi")
        self.dpi.setAccessibleName("Pixels per inch")
        self.dpi.setToolTip("96 ppi is one pixel per CSS pixel of the page; 300 for print")
        self.outlines = QCheckBox("&Text as outlines")
        self.outlines.setToolTip(
            "Export Deformed SVG and Export Plain SVG write <text> as paths of its glyph "
            "outlines, bent with the art (the pose is solved again for the outlines); the "
            "settled view shows them so. Animations keep text as text")
        buttons = QDialogButtonBox(QDialogButtonBox.Ok | QDialogButtonBox.Cancel, self)
        buttons.accepted.connect(self.accept)
        buttons.rejected.connect(self.reject)
        self.fixed.toggled.connect(self.dpi.setEnabled)
        self._lay_out(buttons)
        self.show_value(value)

    def _lay_out(self, buttons: QDialogButtonBox) -> None:
        pictures = QGroupBox("Pictures that bend")
        p = QVBoxLayout(pictures)
        p.addWidget(self.own)
        row = QHBoxLayout()
        row.addWidget(self.fixed)
        row.addWidget(self.dpi)
        row.addStretch(1)
        p.addLayout(row)
        note = QLabel("Every SVG written, the settled view, frames and movies "
                      "(as <tt>--image-dpi</tt>).")
        note.setWordWrap(True)
        p.addWidget(note)
        text = QGroupBox("Text")
        QVBoxLayout(text).addWidget(self.outlines)
        lay = QVBoxLayout(self)
        lay.addWidget(pictures)
        lay.addWidget(text)
        lay.addWidget(buttons)
        self.setTabOrder(self.own, self.fixed)
        self.setTabOrder(self.fixed, self.dpi)
        self.setTabOrder(self.dpi, self.outlines)

    def show_value(self, value: ExportSettings) -> None:
        """Show ``value`` (a fixed resolution shows its dpi; none shows :data:`DEFAULT_DPI`,
        greyed until switched on)."""
        fixed = value.image_dpi is not None
        self.fixed.setChecked(fixed)
        self.own.setChecked(not fixed)
        self.dpi.setValue(int(round(value.image_dpi)) if fixed else DEFAULT_DPI)
        self.dpi.setEnabled(fixed)
        self.outlines.setChecked(bool(value.text_outlines))
        # the keyboard starts on the choice made (a dialog's default is its OK button)
        (self.fixed if fixed else self.own).setFocus()

    def value(self) -> ExportSettings:
        """The settings as shown."""
        dpi = float(self.dpi.value()) if self.fixed.isChecked() else None
        return ExportSettings(image_dpi=dpi, text_outlines=self.outlines.isChecked())
