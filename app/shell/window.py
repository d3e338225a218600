"""The editor's main window: it builds the document, the canvas, the panels, the actions and
the status line beside each other and wires their signals; it holds the file and export
flows behind the File menu and the dialogs.

The objects built beside the window own their pieces: :class:`~splineskin.app.shell.menus.Actions`
and :class:`~splineskin.app.shell.menus.Menus` the actions, menus and toolbar;
:class:`~splineskin.app.shell.status.StatusLine` the status bar's widgets;
:class:`~splineskin.app.shell.messages.Reporter` the messages (status bar, Problems dock,
error boxes); :class:`~splineskin.app.shell.export_prefs.ExportPreferences` the export
settings, which every export and the canvas's exact view read. The file flows (open, import,
save, export, which drawing a rig belongs to) are :mod:`splineskin.app.shell.files`; the
window asks the questions and shows the results.

Every action that can fail because of the user's input catches
:class:`splineskin.core.errors.SplineSkinError` and shows it; the current work is never lost.
Messages go to the status bar and the Problems dock (a log); only errors also open a non-modal
box. Python warnings are routed there too
(:func:`~splineskin.app.shell.messages.route_python_warnings`), never to the terminal. Dialogs
go through :meth:`MainWindow.ask` / :meth:`MainWindow.ask_path` so that tests can answer them
without blocking.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from PySide6.QtCore import Qt
from PySide6.QtGui import QUndoStack
from PySide6.QtWidgets import QDialog, QFileDialog, QMainWindow, QMessageBox

from splineskin.app.animation import export as animexport
from splineskin.app.animation.onion import OnionSkin
from splineskin.app.animation.timeline import TimelineDock
from splineskin.app.canvas.canvas import Canvas
from splineskin.app.canvas.note import CanvasNote
from splineskin.app.model import commands
from splineskin.app.model.document import EditorDocument
from splineskin.app.panels.gestures import GesturesDialog
from splineskin.app.panels.inspector import InspectorPanel
from splineskin.app.shell.handles import HandleEditing
from splineskin.app.panels.problems import ProblemsDock
from splineskin.app.panels.settings import SettingsPanel, add_recent_file
from splineskin.app.shell import files
from splineskin.app.shell.export_prefs import ExportPreferences
from splineskin.app.shell.menus import Actions, Menus, build_toolbar
from splineskin.app.shell.messages import Reporter
from splineskin.app.shell.recovery import Recovery
from splineskin.app.shell.status import StatusLine
from splineskin.core.errors import SplineSkinError

SAMPLE = Path(__file__).resolve().parents[2] / "sample_svgs" / "shell.svg"
SVG_FILTER = "SVG drawings (*.svg *.svgz)"
OPEN_FILTER = "SVG drawings and rigs (*.svg *.svgz *.json);;SVG drawings (*.svg *.svgz);;" \
              "Rigs (*.skin.json);;Reference rigs (*-deformation.json);;All files (*)"


class MainWindow(QMainWindow):
    """SplineSkin editor window. ``messageShown(level, text)`` is emitted for every message.

    Owns the document, the undo stack, the canvas, the docks and the rig's path; ``acts``
    (:class:`~splineskin.app.shell.menus.Actions`), ``menus``, ``status`` and ``reporter`` own
    the rest. The properties below the constructor are read-only views of those owners.
    """

    def __init__(self, *, synchronous: bool = False, quiet: bool = False):
        super().__init__()
        self.rig_path: Path | None = None
        self.doc = EditorDocument(self, synchronous=synchronous)
        self.undo = QUndoStack(self)
        self.canvas = Canvas(self.doc, self.undo, self)
        self.setCentralWidget(self.canvas)
        self._build_docks()
        # quiet: no message boxes (benchmarks, screenshots); messages still emitted
        self.reporter = Reporter(self, self.statusBar(), self.problems, quiet=quiet)
        self.exporter = animexport.AnimationExporter(self.doc, self, synchronous=synchronous)
        self.help_dialog: QDialog | None = None
        self._fit_on_ready = False
        self.export_prefs = ExportPreferences(self)
        self.acts = Actions(self, self, self.canvas, self.doc, self.undo)
        self.export_prefs.bind(self.acts.act_text_outlines)
        self.menus = Menus(self.menuBar(), self.acts, timeline=self.timeline,
                           docks=[self.settings_panel, self.inspector, self.timeline,
                                  self.problems],
                           open_path=self.open_path)
        self.timeline.onionToggled.connect(self.set_onion)
        self.toolbar = build_toolbar(self, self.acts)
        self.status = StatusLine(self.statusBar(), self.doc, self.canvas, self.cancel_work)
        self.setAcceptDrops(True)
        self.resize(1280, 800)
        self._connect()
        self._update_title()
        #: the session's recovery copy (app/shell/recovery.py): written after changes, removed
        #: on a clean close, offered by the next start after a crash
        self.recovery = Recovery(self)

    def _build_docks(self) -> None:
        self.settings_panel = SettingsPanel(self)
        self.inspector = InspectorPanel(self)
        self.addDockWidget(Qt.RightDockWidgetArea, self.inspector)
        self.addDockWidget(Qt.RightDockWidgetArea, self.settings_panel)
        self.problems = ProblemsDock(self)
        self.addDockWidget(Qt.BottomDockWidgetArea, self.problems)
        self.onion = OnionSkin(self.canvas)
        self.timeline = TimelineDock(self)
        self.addDockWidget(Qt.BottomDockWidgetArea, self.timeline)
        # Hidden until there is an animation (a key set with K or from the Animation menu, a
        # rig with keys opened) or View ▸ Timeline asks: a drawing that is only posed keeps
        # the whole height for the canvas.
        self.timeline.setVisible(False)

    def _connect(self) -> None:
        """Wire the document, canvas, panels and exporter to the window and its owners."""
        d, status = self.doc, self.status
        d.keysChanged.connect(self._show_timeline_for_keys)
        self.canvas.exact.set_export_settings(self.export_prefs.value)
        self.export_prefs.changed.connect(self.canvas.exact.set_export_settings)
        self.exporter.started.connect(lambda label: status.on_busy(True, label))
        self.exporter.progress.connect(lambda f: status.on_progress(f, ""))
        self.exporter.done.connect(self._on_animation_exported)
        self.exporter.failed.connect(self._on_animation_failed)
        self.exporter.cancelled.connect(self._on_animation_cancelled)
        d.message.connect(self.report)
        d.busyChanged.connect(status.on_busy)
        d.progress.connect(status.on_progress)
        d.settingsChanged.connect(lambda: self.settings_panel.show_settings(d.settings))
        for sig in (d.pointsChanged, d.handlesChanged, d.deformerChanged, d.noteChanged):
            sig.connect(status.update_stats)
        d.operatorReady.connect(self._on_operator_ready)
        #: why the drawing does not deform, or what an edit changed, on the canvas itself
        self.note = CanvasNote(self.canvas)
        d.noteChanged.connect(self.note.set_note)
        d.notice.connect(self.note.flash)
        d.notice.connect(lambda text: self.report("info", text))
        self.canvas.errorRaised.connect(lambda text: self.report("error", text))
        self.canvas.framePainted.connect(status.on_frame)
        self.settings_panel.settingsEdited.connect(self._settings_edited)
        self.undo.cleanChanged.connect(self._on_clean_changed)
        #: the inspector bound to the selected handle (app/shell/handles.py)
        self.handle_edits = HandleEditing(d, self.canvas, self.inspector, self.undo, self._guard)
        self.canvas.kindChosen.connect(self.handle_edits.set_kind)

    # ------------------------------------------------------------------ views of the owners
    # Read-only: each piece is owned (and changed) by the object named.
    messageShown = property(lambda self: self.reporter.shown,
                            doc="Signal(level, text) of every message (Reporter.shown).")
    messages = property(lambda self: self.reporter.messages,
                        doc="Every message so far, (level, text) (Reporter.messages).")
    progress = property(lambda self: self.status.progress, doc="StatusLine.progress")
    lbl_job = property(lambda self: self.status.lbl_job, doc="StatusLine.lbl_job")
    lbl_stats = property(lambda self: self.status.lbl_stats, doc="StatusLine.lbl_stats")
    log = property(lambda self: self.problems.log, doc="The Problems dock's log widget.")
    overlay_actions = property(lambda self: self.acts.overlay_actions)
    act_fit_page = property(lambda self: self.acts.act_fit_page)
    act_onion = property(lambda self: self.acts.act_onion)
    act_reset = property(lambda self: self.acts.act_reset)
    act_revert = property(lambda self: self.acts.act_revert)
    act_select_all = property(lambda self: self.acts.act_select_all)
    act_tool_handle = property(lambda self: self.acts.act_tool_handle)
    act_tool_select = property(lambda self: self.acts.act_tool_select)
    act_tool_joint = property(lambda self: self.acts.act_tool_joint)

    @property
    def quiet(self) -> bool:
        """No message boxes (benchmarks, screenshots); owned by the reporter."""
        return self.reporter.quiet

    @quiet.setter
    def quiet(self, value: bool) -> None:
        self.reporter.quiet = bool(value)

    def fps(self) -> float:
        """Frames per second of the last drag frames (StatusLine.fps)."""
        return self.status.fps()

    def cancel_work(self) -> None:
        """The status bar's Cancel: the animation export when one runs, else the document's
        background job."""
        if self.exporter.running:
            self.exporter.cancel()
        else:
            self.doc.cancel_work()

    def _show_timeline_for_keys(self) -> None:
        if self.doc.has_keys and not self.timeline.isVisible():
            self.timeline.setVisible(True)

    def set_onion(self, on: bool) -> None:
        """View ▸ Onion Skin and the timeline's box (kept in step)."""
        self.acts.act_onion.setChecked(bool(on))
        self.timeline.onion.setChecked(bool(on))
        self.onion.set_enabled(bool(on))

    # ------------------------------------------------------------------ animation export
    def export_animation_dialog(self) -> bool:
        """File ▸ Export Animation…: pick a file (the extension picks the format)."""
        if self.doc.source is None:
            return False
        base = files.default_export_path(self.doc)
        start = base.with_name(base.name.replace("-deformed.svg", "-animation.svg"))
        path = self.ask_path("save", "Export animation", str(start), animexport.file_filters())
        return bool(path) and self.export_animation(path)

    def export_animation(self, path) -> bool:
        """Start writing the animation to ``path`` in the background (False: it could not
        start; the reason is in the status bar)."""
        if self.exporter.running:
            self.report("error", "an animation export is already running")
            return False
        try:
            self.exporter.start(str(path), paint=self.canvas.export_options,
                                fit_page=self.acts.fit_page(),
                                image_dpi=self.export_prefs.value.image_dpi)
        except (SplineSkinError, OSError) as err:
            self.report("error", str(err))
            return False
        return True

    def _on_animation_exported(self, written: str) -> None:
        self.status.on_busy(False, "")
        self.report("info", written)        # core's line: what was written, where

    def _on_animation_failed(self, text: str) -> None:
        self.status.on_busy(False, "")
        self.report("error", f"animation export failed: {text}")

    def _on_animation_cancelled(self) -> None:
        self.status.on_busy(False, "")
        self.report("info", "animation export cancelled")

    # ------------------------------------------------------------------ messages
    def report(self, level: str, text: str) -> None:
        """Show a message: status bar and the Problems log always (the dock opens for warnings
        and errors); a non-modal box for errors only (:meth:`Reporter.report`)."""
        self.reporter.report(level, text)

    def report_exception(self, exc_type, exc, tb) -> None:
        """sys.excepthook target: unexpected errors become a dialog, the editor keeps going."""
        self.reporter.report_exception(exc_type, exc, tb)

    def ask(self, title: str, text: str, buttons, default) -> QMessageBox.StandardButton:
        """A modal question (tests replace this method)."""
        return QMessageBox.question(self, title, text, buttons, default)

    def ask_path(self, kind: str, caption: str, start: str, filters: str) -> str:
        """A file dialog; ``kind`` is "open" or "save" (tests replace this method)."""
        if kind == "open":
            return QFileDialog.getOpenFileName(self, caption, start, filters)[0]
        return QFileDialog.getSaveFileName(self, caption, start, filters)[0]

    # ------------------------------------------------------------------ title, inspector, settings
    def _update_title(self) -> None:
        name = Path(self.doc.source.name).name if self.doc.source is not None else "untitled"
        self.setWindowTitle(f"{name}[*] — SplineSkin")

    def _on_clean_changed(self, clean: bool) -> None:
        self.setWindowModified(not clean)

    def _settings_edited(self, s) -> None:
        self._guard(lambda: self.undo.push(commands.SetSettingsCommand(self.doc, s)))

    def _guard(self, fn):
        try:
            return fn()
        except SplineSkinError as err:
            self.report("error", str(err))
        except (ValueError, OSError) as err:
            self.report("error", str(err))
        return None

    def export_settings_dialog(self) -> QDialog:
        """File ▸ Export Settings… (window-modal; returns the open dialog at once)."""
        return self.export_prefs.edit(self)

    def show_help(self) -> QDialog:
        """Help ▸ Gestures: a non-modal window with the gesture table (app/help.py)."""
        if self.help_dialog is None:
            self.help_dialog = GesturesDialog(self)
        self.help_dialog.show()
        self.help_dialog.raise_()
        return self.help_dialog

    # ------------------------------------------------------------------ files
    def confirm_discard(self) -> bool:
        """True when there are no unsaved changes or the user agrees to drop them."""
        if self.undo.isClean():
            return True
        answer = self.ask("Unsaved changes", "The rig has unsaved changes. Save them first?",
                          QMessageBox.Save | QMessageBox.Discard | QMessageBox.Cancel,
                          QMessageBox.Save)
        if answer == QMessageBox.Save:
            return self.save_rig()
        return answer == QMessageBox.Discard

    def open_dialog(self) -> None:
        start = str(self.doc.path.parent) if self.doc.path else ""
        path = self.ask_path("open", "Open drawing or rig", start, OPEN_FILTER)
        if path:
            self.open_path(path)

    def import_reference_dialog(self) -> None:
        path = self.ask_path("open", "Import reference rig", "",
                             "Reference rigs (*-deformation.json);;JSON (*.json)")
        if path:
            self.import_reference(path)

    def _ask_svg(self, caption: str, start: Path) -> str:
        return self.ask_path("open", caption, str(start), SVG_FILTER)

    def _run_file_flow(self, flow, *args) -> bool:
        """Run an ``app.shell.files`` flow; show its warnings or error; reset the view on success."""
        try:
            opened = flow(self.doc, *args)
        except (SplineSkinError, OSError) as err:
            self.report("error", str(err))
            return False
        if opened is None:
            return False
        for text in opened.warnings:
            self.report("warning", text)
        self.opened()
        self.rig_path = opened.rig_path
        for p in opened.recent:
            add_recent_file(p)
        return True

    def open_path(self, path, *, confirm: bool = True) -> bool:
        """Open an SVG, one of our rigs, or a reference rig, by file name. False on failure."""
        if confirm and not self.confirm_discard():
            return False
        return self._run_file_flow(files.open_path, path, self._ask_svg)

    def import_reference(self, path) -> bool:
        """Import the paper's ``*-deformation.json`` (with its SVG when it carries one)."""
        return self._run_file_flow(files.import_reference, path)

    def opened(self) -> None:
        """A new drawing is in the document: clear undo and selection, fit it, update labels."""
        self.undo.clear()
        self.canvas.select(-1)
        self._update_title()
        self.canvas.fit()
        # a rig deforms the art once its weights arrive: fit again then (once)
        self._fit_on_ready = self.doc.handle_count > 0 and not self.doc.operator_ready
        self.status.update_stats()

    def _on_operator_ready(self) -> None:
        if self._fit_on_ready:
            self._fit_on_ready = False
            self.canvas.fit()

    def load_rig_onto_current(self, rig_file) -> bool:
        """--rig: apply a rig (ours or a reference one) to the drawing already open."""
        try:
            warnings = files.apply_rig_file(self.doc, rig_file)
        except (SplineSkinError, OSError) as err:
            self.report("error", str(err))
            return False
        for text in warnings:
            self.report("warning", text)
        self.undo.clear()
        self.canvas.fit()
        self._fit_on_ready = self.doc.handle_count > 0 and not self.doc.operator_ready
        return True

    def save_rig(self) -> bool:
        if self.rig_path is None:
            return self.save_rig_as()
        return self._write_rig(self.rig_path)

    def save_rig_as(self) -> bool:
        if self.doc.source is None:
            return False
        start = files.default_rig_path(self.doc)
        path = self.ask_path("save", "Save rig", str(start), "Rigs (*.skin.json)")
        return bool(path) and self._write_rig(files.with_rig_suffix(Path(path)))

    def _write_rig(self, path: Path) -> bool:
        """Write the rig; after a bake, also the baked rest drawing beside it."""
        try:
            files.write_rig(self.doc, path)
        except (SplineSkinError, OSError) as err:
            self.report("error", f"cannot save the rig: {err}")
            return False
        self.rig_path = path
        self.undo.setClean()
        self.report("info", f"saved {path.name}")
        add_recent_file(path)
        return True

    def export_dialog(self) -> bool:
        if self.doc.source is None:
            return False
        start = files.default_export_path(self.doc)
        path = self.ask_path("save", "Export deformed SVG", str(start), SVG_FILTER)
        return bool(path) and self.export_svg(path)

    def export_plain_dialog(self) -> bool:
        """File ▸ Export Plain SVG: the deformed drawing without its embedded rig."""
        if self.doc.source is None:
            return False
        start = files.default_export_path(self.doc)
        path = self.ask_path("save", "Export plain SVG", str(start), SVG_FILTER)
        return bool(path) and self.export_svg(path, plain=True)

    def export_svg(self, path, *, plain: bool = False) -> bool:
        """Write the deformed drawing, carrying its rig unless ``plain``; asks before
        overwriting the input file."""
        p = Path(path)
        allow = files.is_input(self.doc, p)
        if allow:
            answer = self.ask("Overwrite the input?",
                              f"{p.name} is the drawing you opened. Overwrite it with the "
                              "deformed drawing?", QMessageBox.Yes | QMessageBox.No,
                              QMessageBox.No)
            if answer != QMessageBox.Yes:
                return False
        try:
            files.export_svg(self.doc, p, allow_overwrite_input=allow, plain=plain,
                             fit_page=self.acts.fit_page(),
                             text_to_paths=self.export_prefs.value.text_outlines,
                             image_dpi=self.export_prefs.value.image_dpi,
                             **self.canvas.export_options)
        except (SplineSkinError, OSError) as err:
            self.report("error", str(err))
            return False
        self.report("info", f"exported {p.name}")
        return True

    def save_drawing_as_dialog(self) -> bool:
        if self.doc.source is None:
            return False
        start = self.doc.path if self.doc.path is not None else files.default_export_path(self.doc)
        path = self.ask_path("save", "Save drawing as", str(start), SVG_FILTER)
        return bool(path) and self.save_drawing_as(path)

    def save_drawing_as(self, path) -> bool:
        """Write the deformed drawing to ``path`` and continue on that file (asks before
        replacing the input)."""
        p = Path(path)
        allow = files.is_input(self.doc, p)
        if allow and self.ask("Overwrite the input?",
                              f"{p.name} is the drawing you opened. Replace it with the "
                              "deformed drawing?", QMessageBox.Yes | QMessageBox.No,
                              QMessageBox.No) != QMessageBox.Yes:
            return False
        try:
            files.save_drawing_as(self.doc, p, allow_overwrite_input=allow,
                                  image_dpi=self.export_prefs.value.image_dpi,
                                  **self.canvas.export_options)
        except (SplineSkinError, OSError) as err:
            self.report("error", str(err))
            return False
        self.undo.clear()
        self.rig_path = None
        self._update_title()
        add_recent_file(p)
        self.report("info", f"saved the drawing as {p.name}")
        return True

    def revert_to_original(self) -> None:
        """File ▸ Revert to Original (one undo step)."""
        d = self.doc
        if d.original is None or (d.source is d.original and d.is_identity()):
            self.report("info", "the drawing is already as in its file")
            return
        self._guard(lambda: self.undo.push(commands.RevertToOriginalCommand(d)))

    def reset_pose(self) -> None:
        d = self.doc
        if d.handle_count and not d.is_identity():
            I = np.repeat(np.eye(2, 3)[None], d.handle_count, axis=0)
            self._guard(lambda: self.undo.push(commands.SetAllTransformsCommand(d, I)))

    # ------------------------------------------------------------------ window events
    def dragEnterEvent(self, event) -> None:
        if event.mimeData().hasUrls():
            event.acceptProposedAction()

    def dropEvent(self, event) -> None:
        urls = [u for u in event.mimeData().urls() if u.isLocalFile()]
        if urls:
            event.acceptProposedAction()
            self.open_path(urls[0].toLocalFile())

    def closeEvent(self, event) -> None:
        if not self.confirm_discard():
            event.ignore()
            return
        self.timeline.player.timer.stop()
        self.exporter.shutdown()
        self.doc.shutdown()
        self.recovery.close()
        event.accept()
