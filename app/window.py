"""The editor's main window: menus, toolbar, docks, status bar, dialogs, error display.

The file flows behind the File menu (open, import, save, export, which drawing a rig belongs
to) are :mod:`splineskin.app.files`; the window asks the questions and shows the results.

Every action that can fail because of the user's input catches
:class:`splineskin.core.errors.SplineSkinError` and shows it (status bar + a non-modal message box); the
current work is never lost. Dialogs go through :meth:`MainWindow.ask` / :meth:`MainWindow.ask_path`
so that tests can answer them without blocking.
"""
from __future__ import annotations

import statistics
import traceback
from collections import deque
from pathlib import Path

import numpy as np
from PySide6.QtCore import QSize, Qt, QTimer, Signal
from PySide6.QtGui import QAction, QIcon, QKeySequence, QUndoStack
from PySide6.QtWidgets import (QFileDialog, QLabel, QMainWindow, QMessageBox, QProgressBar,
                               QPushButton, QToolBar)

from splineskin.app import canvas, commands, files
from splineskin.app.canvas import Canvas
from splineskin.app.document import EditorDocument
from splineskin.app.values import decompose, similarity_transform
from splineskin.app.settings import InspectorPanel, SettingsPanel, add_recent_file, recent_files
from splineskin.core.errors import SplineSkinError

RESOURCES = Path(__file__).resolve().parent.parent / "resources"
SAMPLE = Path(__file__).resolve().parent.parent / "sample_svgs" / "shell.svg"
SVG_FILTER = "SVG drawings (*.svg)"
OPEN_FILTER = "SVG drawings and rigs (*.svg *.json);;SVG drawings (*.svg);;Rigs (*.skin.json);;" \
              "Reference rigs (*-deformation.json);;All files (*)"


def icon(name: str) -> QIcon:
    p = RESOURCES / "icons" / f"{name}.svg"
    return QIcon(str(p)) if p.exists() else QIcon()


class MainWindow(QMainWindow):
    """SplineSkin editor window. ``messageShown(level, text)`` is emitted for every message."""

    messageShown = Signal(str, str)

    def __init__(self, *, synchronous: bool = False, quiet: bool = False):
        super().__init__()
        self.quiet = quiet  # no message boxes (benchmarks, screenshots); messages still emitted
        self.messages: list[tuple[str, str]] = []
        self._boxes: list[QMessageBox] = []
        self.rig_path: Path | None = None
        self.doc = EditorDocument(self, synchronous=synchronous)
        self.undo = QUndoStack(self)
        self.canvas = Canvas(self.doc, self.undo, self)
        self.setCentralWidget(self.canvas)
        self.settings_panel = SettingsPanel(self)
        self.inspector = InspectorPanel(self)
        self.addDockWidget(Qt.RightDockWidgetArea, self.inspector)
        self.addDockWidget(Qt.RightDockWidgetArea, self.settings_panel)
        self._frames: deque[float] = deque(maxlen=30)
        self._build_actions()
        self._build_menus()
        self._build_toolbar()
        self._build_status()
        self.setAcceptDrops(True)
        self.resize(1280, 800)

        d = self.doc
        d.message.connect(self.report)
        d.busyChanged.connect(self._on_busy)
        d.progress.connect(self._on_progress)
        d.settingsChanged.connect(lambda: self.settings_panel.show_settings(d.settings))
        for sig in (d.pointsChanged, d.handlesChanged, d.deformerChanged):
            sig.connect(self._update_status)
        d.transformsChanged.connect(self._update_inspector)
        d.handlesChanged.connect(self._update_inspector)
        self.canvas.selectionChanged.connect(lambda i: self._update_inspector())
        self.canvas.errorRaised.connect(lambda text: self.report("error", text))
        self.canvas.framePainted.connect(self._on_frame)
        self.canvas.toolChanged.connect(self._on_tool)
        self.settings_panel.settingsEdited.connect(self._settings_edited)
        self.inspector.valuesEdited.connect(self._inspector_edited)
        self.undo.cleanChanged.connect(self._on_clean_changed)
        self._update_title()

    # ------------------------------------------------------------------ UI construction
    def _action(self, text, slot, shortcut=None, icon_name=None, checkable=False, tip=None):
        act = QAction(text, self)
        if shortcut is not None:
            if isinstance(shortcut, (list, tuple)):
                act.setShortcuts([QKeySequence(s) for s in shortcut])
            else:
                act.setShortcut(QKeySequence(shortcut))
        if icon_name:
            act.setIcon(icon(icon_name))
        act.setCheckable(checkable)
        if tip:
            act.setStatusTip(tip)
            act.setToolTip(tip)
        if slot is not None:
            act.triggered.connect(slot)
        self.addAction(act)
        return act

    def _build_actions(self) -> None:
        K = QKeySequence.StandardKey
        self.act_open = self._action("&Open…", self.open_dialog, K.Open, "open",
                                     tip="Open an SVG drawing or a rig")
        self.act_import = self._action("&Import Reference Rig…", self.import_reference_dialog,
                                       tip="Import the paper's *-deformation.json")
        self.act_save = self._action("&Save Rig", self.save_rig, K.Save, "save",
                                     tip="Save handles, transforms, joints and settings")
        self.act_save_as = self._action("Save Rig &As…", self.save_rig_as, K.SaveAs)
        self.act_export = self._action("&Export Deformed SVG…", self.export_dialog, "Ctrl+E",
                                       "export", tip="Write the deformed drawing as SVG")
        self.act_fit_page = self._action("&Grow Page to Fit Art on Export", None,
                                         checkable=True,
                                         tip="Export grows the page (viewBox, size) so art "
                                         "dragged beyond it is not cut off")
        self.act_scale_strokes = self._action("&Scale Strokes with the Art", self._export_options,
                                              checkable=True,
                                              tip="Stroke widths and dashes follow each "
                                              "element's local scale (as Illustrator's Scale "
                                              "Strokes & Effects)")
        self.act_scale_strokes.setChecked(True)
        self.act_keep_clones = self._action("Keep &Clones as <use>", self._export_options,
                                            checkable=True,
                                            tip="A <use> stays a <use>, placed by its local map, "
                                            "instead of becoming its own deformed copy")
        self.act_quit = self._action("&Quit", self.close, K.Quit)
        self.act_undo = self.undo.createUndoAction(self, "&Undo")
        self.act_undo.setShortcut(K.Undo)
        self.act_undo.setIcon(icon("undo"))
        self.act_redo = self.undo.createRedoAction(self, "&Redo")
        self.act_redo.setShortcuts([QKeySequence(K.Redo), QKeySequence("Ctrl+Y")])
        self.act_redo.setIcon(icon("redo"))
        self.act_delete = self._action("&Delete Handle", self.canvas.delete_selected, K.Delete)
        self.act_delete.setShortcutContext(Qt.WidgetShortcut)  # the canvas handles Delete
        self.act_reset = self._action("Reset &Pose", self.reset_pose, "Ctrl+R",
                                      tip="All handle transforms back to identity")
        self.act_recompute = self._action("Re&compute Weights", self.doc.request_precompute)
        self.act_fit = self._action("&Fit to Window", self.canvas.fit, ["Ctrl+0"], "fit")
        self.act_zoom_in = self._action("Zoom &In", lambda: self.canvas.zoom(1.25), K.ZoomIn)
        self.act_zoom_out = self._action("Zoom &Out", lambda: self.canvas.zoom(0.8), K.ZoomOut)
        self.act_tool_handle = self._action("&Handle Tool", lambda: self.canvas.set_tool("handle"),
                                            "H", "handle", checkable=True,
                                            tip="Click to add handles; drag to deform")
        self.act_tool_joint = self._action("&Joint Tool", lambda: self.canvas.set_tool("joint"),
                                           "J", "joint", checkable=True,
                                           tip="Click a joint badge to change its kind or pin it")
        self.act_tool_handle.setChecked(True)
        names = {"control": ("Control &Polygons", "control"),
                 "lbs": ("&LBS Target", "lbs"),
                 "weights": ("&Weight Field", "weights"),
                 "mesh": ("&Mesh", "mesh"),
                 "errors": ("Fit &Error", "errors")}
        self.overlay_actions = {}
        for key, (text, ic) in names.items():
            act = self._action(text, lambda on, k=key: self.canvas.set_overlay(k, on),
                               icon_name=ic, checkable=True, tip=f"Show the {text.replace('&', '')}")
            self.overlay_actions[key] = act

    @staticmethod
    def _add_actions(container, actions) -> None:
        """Add ``actions`` to a menu or toolbar in order; ``None`` is a separator."""
        for act in actions:
            if act is None:
                container.addSeparator()
            else:
                container.addAction(act)

    def _build_menus(self) -> None:
        mb = self.menuBar()
        overlays = list(self.overlay_actions.values())
        m = mb.addMenu("&File")
        m.addAction(self.act_open)
        self.recent_menu = m.addMenu("Open &Recent")
        self.recent_menu.aboutToShow.connect(self._fill_recent)
        self._add_actions(m, [self.act_import, None, self.act_save, self.act_save_as,
                              self.act_export, self.act_fit_page, self.act_scale_strokes,
                              self.act_keep_clones, None, self.act_quit])
        self._add_actions(mb.addMenu("&Edit"), [self.act_undo, self.act_redo, None,
                                                self.act_delete, self.act_reset,
                                                self.act_recompute])
        self._add_actions(mb.addMenu("&View"), [
            self.act_fit, self.act_zoom_in, self.act_zoom_out, None, *overlays, None,
            self.settings_panel.toggleViewAction(), self.inspector.toggleViewAction()])
        self._add_actions(mb.addMenu("&Tools"), [self.act_tool_handle, self.act_tool_joint])
        mb.addMenu("&Help").addAction(self._action("&Gestures", self._show_help))

    def _build_toolbar(self) -> None:
        tb = QToolBar("Main", self)
        tb.setObjectName("MainToolbar")
        tb.setIconSize(QSize(22, 22))
        self._add_actions(tb, [self.act_open, self.act_save, self.act_export, None,
                               self.act_undo, self.act_redo, None,
                               self.act_tool_handle, self.act_tool_joint, None,
                               *self.overlay_actions.values(), None, self.act_fit])
        self.addToolBar(tb)

    def _build_status(self) -> None:
        sb = self.statusBar()
        self.lbl_stats = QLabel()
        self.progress = QProgressBar()
        self.progress.setRange(0, 1000)
        self.progress.setMaximumWidth(220)
        self.progress.setTextVisible(True)
        self.progress.setVisible(False)
        self.btn_cancel = QPushButton("Cancel")
        self.btn_cancel.setVisible(False)
        self.btn_cancel.clicked.connect(self.doc.cancel_work)
        sb.addPermanentWidget(self.progress)
        sb.addPermanentWidget(self.btn_cancel)
        sb.addPermanentWidget(self.lbl_stats)
        self._fps_timer = QTimer(self)
        self._fps_timer.setInterval(500)
        self._fps_timer.timeout.connect(self._update_status)
        self._fps_timer.start()
        self._update_status()

    # ------------------------------------------------------------------ messages
    def report(self, level: str, text: str) -> None:
        """Show a message: status bar always; a non-modal box for errors and warnings."""
        self.messages.append((level, text))
        first = text.splitlines()[0] if text else ""
        self.statusBar().showMessage(f"{level.capitalize()}: {first}" if level != "info" else first,
                                     10000)
        self.messageShown.emit(level, text)
        if level in ("error", "warning") and not self.quiet:
            box = QMessageBox(QMessageBox.Critical if level == "error" else QMessageBox.Warning,
                              "SplineSkin", first, QMessageBox.Ok, self)
            if "\n" in text:
                box.setDetailedText(text)
            box.setModal(False)
            box.finished.connect(lambda _=0, b=box: self._boxes.remove(b) if b in self._boxes
                                 else None)
            self._boxes.append(box)
            box.show()

    def report_exception(self, exc_type, exc, tb) -> None:
        """sys.excepthook target: unexpected errors become a dialog, the editor keeps going."""
        text = "".join(traceback.format_exception(exc_type, exc, tb))
        self.report("error", f"Unexpected error: {exc_type.__name__}: {exc}\n\n{text}")

    def ask(self, title: str, text: str, buttons, default) -> QMessageBox.StandardButton:
        """A modal question (tests replace this method)."""
        return QMessageBox.question(self, title, text, buttons, default)

    def ask_path(self, kind: str, caption: str, start: str, filters: str) -> str:
        """A file dialog; ``kind`` is "open" or "save" (tests replace this method)."""
        if kind == "open":
            return QFileDialog.getOpenFileName(self, caption, start, filters)[0]
        return QFileDialog.getSaveFileName(self, caption, start, filters)[0]

    # ------------------------------------------------------------------ status
    def _on_busy(self, busy: bool, label: str) -> None:
        self.progress.setVisible(busy)
        self.btn_cancel.setVisible(busy)
        if busy:
            self.progress.setValue(0)
            self.progress.setFormat(f"{label} %p%")
        self._update_status()

    def _on_progress(self, fraction: float, label: str) -> None:
        self.progress.setValue(int(1000 * max(0.0, min(1.0, fraction))))

    def _on_frame(self, dt: float) -> None:
        if dt < 1.0:
            self._frames.append(dt)

    def fps(self) -> float:
        if not self._frames:
            return 0.0
        return 1.0 / max(statistics.median(self._frames), 1e-6)

    def _update_status(self) -> None:
        d = self.doc
        solve = f"{d.last_solve_ms:.2f} ms" if np.isfinite(d.last_solve_ms) else "—"
        state = "" if d.operator_ready or d.handle_count == 0 else " · weights pending"
        fps = f"{self.fps():.0f} fps" if self._frames else "— fps"
        self.lbl_stats.setText(f"{d.curve_count} curves · {d.handle_count} handles · "
                               f"solve {solve} · {fps}{state}")

    def _update_title(self) -> None:
        name = Path(self.doc.source.name).name if self.doc.source is not None else "untitled"
        self.setWindowTitle(f"{name}[*] — SplineSkin")

    def _on_clean_changed(self, clean: bool) -> None:
        self.setWindowModified(not clean)

    def _on_tool(self, tool: str) -> None:
        self.act_tool_handle.setChecked(tool == "handle")
        self.act_tool_joint.setChecked(tool == "joint")

    def _update_inspector(self) -> None:
        i = self.canvas.selected
        d = self.doc
        if 0 <= i < d.handle_count:
            pos, ang, sc = decompose(d.transforms[i], d.handles[i])
            self.inspector.show_values((i, float(pos[0]), float(pos[1]),
                                        float(np.degrees(ang)), sc))
        else:
            self.inspector.show_values(None)

    def _inspector_edited(self, x: float, y: float, angle_deg: float, scale: float) -> None:
        i = self.canvas.selected
        d = self.doc
        if not 0 <= i < d.handle_count:
            return
        T = similarity_transform(d.handles[i], [x, y], np.radians(angle_deg), scale)
        self._guard(lambda: self.undo.push(commands.TransformHandleCommand(
            d, i, d.transforms[i], T, "Edit Handle")))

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

    def _show_help(self) -> None:
        QMessageBox.information(self, "SplineSkin gestures", canvas.__doc__.split("Gestures", 1)[-1])

    # ------------------------------------------------------------------ files
    def _fill_recent(self) -> None:
        self.recent_menu.clear()
        files = recent_files()
        for f in files:
            self.recent_menu.addAction(f, lambda p=f: self.open_path(p))
        if not files:
            self.recent_menu.addAction("(none)").setEnabled(False)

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
        """Run an ``app.files`` flow; show its warnings or error; reset the view on success."""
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
        self._update_status()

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

    def _export_options(self) -> None:
        """The paint options shape the window's exact view as they shape the export."""
        self.canvas.set_export_options(scale_strokes=self.act_scale_strokes.isChecked(),
                                       expand_clones=not self.act_keep_clones.isChecked())

    def export_dialog(self) -> bool:
        if self.doc.source is None:
            return False
        start = files.default_export_path(self.doc)
        path = self.ask_path("save", "Export deformed SVG", str(start), SVG_FILTER)
        return bool(path) and self.export_svg(path)

    def export_svg(self, path) -> bool:
        """Write the deformed drawing; asks before overwriting the input file."""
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
            files.export_svg(self.doc, p, allow_overwrite_input=allow,
                             fit_page=self.act_fit_page.isChecked(), **self.canvas.export_options)
        except (SplineSkinError, OSError) as err:
            self.report("error", str(err))
            return False
        self.report("info", f"exported {p.name}")
        return True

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
        self.doc.shutdown()
        event.accept()
