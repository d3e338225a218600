"""The window's export settings: their one owner, the menu toggle that mirrors them, the dialog.

:class:`ExportPreferences` holds the :class:`~splineskin.app.model.values.ExportSettings`
the editor writes with (picture resolution, text as outlines), read from the user's
preferences at start and written back on every change
(:func:`~splineskin.app.panels.settings.stored_export_settings`).
Everything else reads it: the window's SVG, Save Drawing As and animation exports, and the
canvas's exact view through ``changed``. File ▸ Text as Outlines on Export is a view of its
``text_outlines``, not a copy (:meth:`ExportPreferences.bind`); File ▸ Export Settings… edits
the whole value (:meth:`ExportPreferences.edit`).

Thread: UI thread.
"""
from __future__ import annotations

from dataclasses import replace

from PySide6.QtCore import QObject, Signal
from PySide6.QtGui import QAction
from PySide6.QtWidgets import QDialog

from splineskin.app.model.values import ExportSettings
from splineskin.app.panels.export_settings import ExportSettingsDialog
from splineskin.app.panels.settings import store_export_settings, stored_export_settings


class ExportPreferences(QObject):
    """Owner of the editor's :class:`ExportSettings` (module docstring). Signal:
    ``changed(ExportSettings)`` after every change, with the new value."""

    changed = Signal(object)

    def __init__(self, parent=None):
        super().__init__(parent)
        self._value = stored_export_settings()

    @property
    def value(self) -> ExportSettings:
        return self._value

    def set(self, value: ExportSettings) -> None:
        """Take ``value``: kept for the next session, announced by ``changed`` (nothing when it
        is the current one)."""
        if value != self._value:
            store_export_settings(value)
            self.use(value)

    def use(self, value: ExportSettings) -> None:
        """Take ``value`` for this window only, not kept (``bench --gui`` measures with the
        defaults, whatever the user keeps)."""
        if value != self._value:
            self._value = value
            self.changed.emit(value)

    def set_text_outlines(self, on: bool) -> None:
        self.set(replace(self._value, text_outlines=bool(on)))

    def bind(self, action: QAction) -> None:
        """Make the checkable ``action`` (File ▸ Text as Outlines on Export) a view of
        ``text_outlines``: checking it sets the value, and it shows every change of the value,
        from the dialog too. (``toggled``, not ``triggered``: a ``setChecked`` is a change.)"""
        action.setChecked(self._value.text_outlines)
        action.toggled.connect(self.set_text_outlines)
        self.changed.connect(lambda v: action.setChecked(v.text_outlines))

    def edit(self, parent) -> QDialog:
        """File ▸ Export Settings…: the dialog on the current value, window-modal; OK sets what
        it shows, Cancel nothing. Returns at once with the open dialog (tests answer it)."""
        dialog = ExportSettingsDialog(self._value, parent)
        dialog.accepted.connect(lambda: self.set(dialog.value()))
        dialog.finished.connect(dialog.deleteLater)
        dialog.open()
        return dialog
