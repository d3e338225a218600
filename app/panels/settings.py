"""Settings: the settings dock (weights, mesh, solve, adaptive) and persistent preferences.

The selected handle's typed values are :mod:`splineskin.app.panels.inspector`.

Persistent preferences (recent files, the export settings) go through :func:`app_settings`, the
only place that constructs ``QSettings`` (organisation "SplineSkin", application "SplineSkin");
tests redirect it with ``QSettings.setPath`` / ``setDefaultFormat(IniFormat)`` to a temporary
folder.
"""
from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from PySide6.QtCore import QSettings, Signal
from PySide6.QtWidgets import (QCheckBox, QComboBox, QDockWidget, QDoubleSpinBox, QFormLayout,
                               QLabel, QSpinBox, QWidget)

from splineskin.app.model.values import FLEXIBLE_LIVE, FRAME_MS, EditorSettings, ExportSettings
from splineskin.core.errors import SvgError
from splineskin.core.skin2d.operator import MEASURES
from splineskin.core.weights.fields import WEIGHT_KINDS

ORGANISATION = "SplineSkin"
APPLICATION = "SplineSkin"
MAX_RECENT = 10


def app_settings() -> QSettings:
    """The editor's preferences store (INI format)."""
    return QSettings(QSettings.IniFormat, QSettings.UserScope, ORGANISATION, APPLICATION)


def recent_files() -> list[str]:
    value = app_settings().value("recentFiles", [])
    if isinstance(value, str):
        value = [value]
    return [str(v) for v in (value or []) if v]


def add_recent_file(path: str | Path) -> list[str]:
    """Put ``path`` first in the recent-files list (deduplicated, at most MAX_RECENT)."""
    p = str(Path(path).resolve())
    files = [f for f in recent_files() if f != p]
    files.insert(0, p)
    files = files[:MAX_RECENT]
    s = app_settings()
    s.setValue("recentFiles", files)
    s.sync()
    return files


def stored_export_settings() -> ExportSettings:
    """File ▸ Export Settings as the last session left them; the defaults for what is missing
    or not a value they can take (a preferences file edited by hand)."""
    s = app_settings()
    dpi = s.value("export/imageDpi", "")
    outlines = str(s.value("export/textOutlines", "false")).lower() in ("true", "1")
    try:
        return ExportSettings(image_dpi=float(dpi) if dpi not in ("", None) else None,
                              text_outlines=outlines)
    except (SvgError, TypeError, ValueError):
        return ExportSettings(text_outlines=outlines)


def store_export_settings(value: ExportSettings) -> None:
    """Keep ``value`` for the next session (:func:`stored_export_settings`)."""
    s = app_settings()
    s.setValue("export/imageDpi", "" if value.image_dpi is None else float(value.image_dpi))
    s.setValue("export/textOutlines", bool(value.text_outlines))
    s.sync()


class SettingsPanel(QDockWidget):
    """Dock with the precompute/solve settings. Emits ``settingsEdited(EditorSettings)`` when the
    user changes a value (the window turns it into an undoable command); :meth:`show_settings`
    reflects the document without emitting."""

    settingsEdited = Signal(object)

    def __init__(self, parent=None):
        super().__init__("Settings", parent)
        self.setObjectName("SettingsDock")
        w = QWidget(self)
        form = QFormLayout(w)
        self.rotations = QComboBox()
        self.rotations.addItem("Automatic (puppet)", "auto")
        self.rotations.addItem("Manual", "manual")
        self.rotations.setToolTip("Automatic: a dragged pin bends the art as rigidly as it can "
                                  "and every handle's rotation is solved (as in Puppet Warp); "
                                  "Manual: a handle turns only when you rotate it")
        self.weights = QComboBox()
        for k, label in zip(WEIGHT_KINDS, ("Bounded biharmonic (BBW)", "Shepard (inverse distance)",
                                           "Harmonic coordinates (handles = cage)")):
            self.weights.addItem(label, k)
        self.weights.setToolTip("How each handle's influence spreads over the drawing")
        self.budget = QSpinBox()
        self.budget.setRange(200, 50000)
        self.budget.setSingleStep(500)
        self.budget.setToolTip("Mesh density: vertex budget of the weight mesh (BBW / harmonic)")
        self.region = QComboBox()
        self.region.addItem("Shape (the drawing itself)", "shape")
        self.region.addItem("Rectangle (around the drawing)", "rectangle")
        self.region.setToolTip("Where BBW weights live: on the art's own painted shape, so they "
                               "never cross its gaps, or on a padded rectangle")
        self.expand = QDoubleSpinBox()
        self.expand.setRange(0.0, 1000.0)
        self.expand.setDecimals(2)
        self.expand.setSuffix(" units")
        self.expand.setToolTip("Margin around the painted shape (smaller next to gaps, which "
                               "it never closes)")
        self.solve = QComboBox()
        self.solve.addItem("Regular (C1 at smooth joints)", False)
        self.solve.addItem("Flexible (exact G1)", True)
        self.live = QComboBox()
        for mode, label in zip(FLEXIBLE_LIVE, ("Live when it fits a frame", "Always live",
                                               "After release")):
            self.live.addItem(label, mode)
        self.live.setToolTip("When the flexible solve runs during a drag: live on every mouse "
                             f"move (auto: while one solve takes ≤ {FRAME_MS:.0f} ms), or once "
                             "the drag is released")
        self.measure = QComboBox()
        for m, label in zip(MEASURES, ("Curve length (reference)", "Arc length")):
            self.measure.addItem(label, m)
        self.adaptive = QCheckBox("Split curves that fit badly")
        self.max_error = QDoubleSpinBox()
        self.max_error.setRange(0.001, 1e4)
        self.max_error.setDecimals(3)
        self.max_error.setSuffix(" units")
        self.max_error.setToolTip("Max distance of a fitted curve to its LBS target")
        self.max_curves = QSpinBox()
        self.max_curves.setRange(1, 10_000_000)
        self.max_curves.setSingleStep(1000)
        form.addRow("Rotations", self.rotations)
        form.addRow("Weights", self.weights)
        form.addRow("Region", self.region)
        form.addRow("Expand", self.expand)
        form.addRow("Mesh density", self.budget)
        form.addRow("Refinement", self.solve)
        form.addRow("Flexible drag", self.live)
        form.addRow("Measure", self.measure)
        form.addRow(QLabel("<b>Adaptive</b>"))
        form.addRow(self.adaptive)
        form.addRow("Max error", self.max_error)
        form.addRow("Max curves", self.max_curves)
        self.setWidget(w)
        self._updating = False
        self.show_settings(EditorSettings())
        self.rotations.currentIndexChanged.connect(self._edited)
        self.weights.currentIndexChanged.connect(self._edited)
        self.budget.editingFinished.connect(self._edited)
        self.region.currentIndexChanged.connect(self._edited)
        self.expand.editingFinished.connect(self._edited)
        self.solve.currentIndexChanged.connect(self._edited)
        self.live.currentIndexChanged.connect(self._edited)
        self.measure.currentIndexChanged.connect(self._edited)
        self.adaptive.toggled.connect(self._edited)
        self.max_error.editingFinished.connect(self._edited)
        self.max_curves.editingFinished.connect(self._edited)

    def show_settings(self, s: EditorSettings) -> None:
        self._updating = True
        try:
            self.rotations.setCurrentIndex(self.rotations.findData(s.rotations))
            self.weights.setCurrentIndex(self.weights.findData(s.weights))
            self.budget.setValue(int(s.vertex_budget))
            self.region.setCurrentIndex(self.region.findData(s.region))
            self.expand.setValue(float(s.expand))
            self.region.setEnabled(s.weights == "bbw")
            self.expand.setEnabled(s.weights == "bbw" and s.region == "shape")
            self.solve.setCurrentIndex(1 if s.flexible else 0)
            self.live.setCurrentIndex(self.live.findData(s.flexible_live))
            self.live.setEnabled(s.flexible)
            self.measure.setCurrentIndex(self.measure.findData(s.measure))
            self.adaptive.setChecked(bool(s.adaptive))
            self.max_error.setValue(float(s.max_error))
            self.max_curves.setValue(int(s.max_curves))
            self.budget.setEnabled(s.weights != "shepard")
            self.max_error.setEnabled(s.adaptive)
            self.max_curves.setEnabled(s.adaptive)
        finally:
            self._updating = False
        self._shown = s

    def current(self) -> EditorSettings:
        return replace(self._shown, weights=self.weights.currentData(),
                       rotations=self.rotations.currentData(),
                       vertex_budget=int(self.budget.value()),
                       region=self.region.currentData(), expand=float(self.expand.value()),
                       flexible=bool(self.solve.currentData()),
                       flexible_live=self.live.currentData(),
                       measure=self.measure.currentData(),
                       adaptive=self.adaptive.isChecked(),
                       max_error=float(self.max_error.value()),
                       max_curves=int(self.max_curves.value()))

    def _edited(self, *args) -> None:
        if self._updating:
            return
        s = self.current()
        if s != self._shown:
            self.settingsEdited.emit(s)
