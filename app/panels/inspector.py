"""The handle inspector: typed values (x, y, angle, scale) and the kind of the selected handle.

A dock that owns no state: the window shows the document's values with :meth:`show_values`
(emitting nothing) and turns ``valuesEdited`` and ``kindChosen`` into undoable commands. The
kind (pin, posed, starch; ``app/model/puppet.py``) and the Auto-rotate button matter under
automatic rotations only and are disabled otherwise.
"""
from __future__ import annotations

from PySide6.QtCore import Signal
from PySide6.QtWidgets import (QComboBox, QDockWidget, QDoubleSpinBox, QFormLayout, QLabel,
                               QPushButton, QWidget)

#: the handle kinds as the inspector and the handle menu name them
KIND_LABELS = {"pin": "Pin (rotation solved)", "posed": "Posed (rotation given)",
               "starch": "Starch (stiffens, not pinned)"}


class InspectorPanel(QDockWidget):
    """Typed values of the selected handle: position x, y, angle (degrees) and scale.
    Emits ``valuesEdited(x, y, angle_deg, scale)`` and ``kindChosen(kind)`` (Auto-rotate
    chooses ``"pin"``)."""

    valuesEdited = Signal(float, float, float, float)
    kindChosen = Signal(str)

    def __init__(self, parent=None):
        super().__init__("Handle", parent)
        self.setObjectName("InspectorDock")
        w = QWidget(self)
        form = QFormLayout(w)
        self.label = QLabel("No handle selected")
        self.x, self.y = QDoubleSpinBox(), QDoubleSpinBox()
        for box in (self.x, self.y):
            box.setRange(-1e7, 1e7)
            box.setDecimals(3)
        self.angle = QDoubleSpinBox()
        self.angle.setRange(-3600, 3600)
        self.angle.setDecimals(2)
        self.angle.setSuffix("°")
        self.angle.setWrapping(False)
        self.scale = QDoubleSpinBox()
        self.scale.setRange(0.001, 1000)
        self.scale.setDecimals(4)
        self.scale.setSingleStep(0.05)
        form.addRow(self.label)
        form.addRow("x", self.x)
        form.addRow("y", self.y)
        form.addRow("Angle", self.angle)
        form.addRow("Scale", self.scale)
        self.kind = QComboBox()
        for k, label in KIND_LABELS.items():
            self.kind.addItem(label, k)
        self.kind.setToolTip("Under automatic rotations: a pin's rotation is solved, a posed "
                             "handle keeps the rotation and scale you gave it, starch stiffens "
                             "the art around it without pinning it")
        self.auto_rotate = QPushButton("Auto-rotate")
        self.auto_rotate.setToolTip("Make the handle a pin again: its rotation is solved")
        form.addRow("Kind", self.kind)
        form.addRow(self.auto_rotate)
        self.kind.currentIndexChanged.connect(self._kind_edited)
        self.auto_rotate.clicked.connect(lambda: self.kindChosen.emit("pin"))
        self.setWidget(w)
        self._updating = False
        for box in (self.x, self.y, self.angle, self.scale):
            box.editingFinished.connect(self._edited)
        self.show_values(None)

    def show_values(self, values: tuple[int, float, float, float, float] | None,
                    kind: str | None = None) -> None:
        """Show handle values ``(index, x, y, angle_deg, scale)`` (None: nothing selected) and
        its ``kind`` (None: rotations are manual, kinds do not apply)."""
        self._updating = True
        try:
            enabled = values is not None
            for box in (self.x, self.y, self.angle, self.scale):
                box.setEnabled(enabled)
            self.kind.setEnabled(enabled and kind is not None)
            self.auto_rotate.setEnabled(enabled and kind is not None and kind != "pin")
            self.kind.setCurrentIndex(max(self.kind.findData(kind or "pin"), 0))
            if values is None:
                self.label.setText("No handle selected")
                for box, neutral in ((self.x, 0.0), (self.y, 0.0), (self.angle, 0.0), (self.scale, 1.0)):
                    box.setValue(neutral)
                self._shown = None
                return
            i, x, y, a, s = values
            self.label.setText(f"Handle {i + 1}")
            self.x.setValue(x)
            self.y.setValue(y)
            self.angle.setValue(a)
            self.scale.setValue(s)
            self._shown = (round(x, 3), round(y, 3), round(a, 2), round(s, 4))
        finally:
            self._updating = False

    def _kind_edited(self) -> None:
        if not self._updating:
            self.kindChosen.emit(self.kind.currentData())

    def _edited(self) -> None:
        if self._updating or self._shown is None:
            return
        now = (round(self.x.value(), 3), round(self.y.value(), 3), round(self.angle.value(), 2),
               round(self.scale.value(), 4))
        if now != self._shown:
            self._shown = now
            self.valuesEdited.emit(self.x.value(), self.y.value(), self.angle.value(),
                                   self.scale.value())
