"""The editor window's actions, menus and toolbar, built beside the window.

:class:`Actions` owns every ``QAction`` of the window (its text, shortcut, icon, tip and the
checked state of the toggles: tools, overlays, onion skin, export options — but Text as
Outlines, a view of the window's export settings, ``export_prefs.py``) and connects each
to the method it is given: a window command (:class:`WindowCommands`), a canvas or document
method, or the undo stack. :class:`Menus` lays them out in the menu bar and owns Open Recent;
:func:`build_toolbar` puts the main ones on a toolbar. A reader finds every command, its
shortcut and its place here; the slots themselves stay with their owners.
"""
from __future__ import annotations

from pathlib import Path
from typing import Callable, Protocol, Sequence

from PySide6.QtCore import QSize, Qt
from PySide6.QtGui import QAction, QIcon, QKeySequence, QUndoStack
from PySide6.QtWidgets import QDockWidget, QMainWindow, QMenuBar, QToolBar, QWidget

from splineskin.app.panels.settings import recent_files

RESOURCES = Path(__file__).resolve().parents[2] / "resources"

#: The overlays of the View menu and the toolbar: key → (menu text, icon name).
OVERLAYS = {"control": ("Control &Polygons", "control"),
            "lbs": ("&LBS Target", "lbs"),
            "weights": ("&Weight Field", "weights"),
            "mesh": ("&Mesh", "mesh"),
            "errors": ("Fit &Error", "errors")}


def icon(name: str) -> QIcon:
    """The bundled icon ``resources/icons/NAME.svg`` (an empty icon when it is missing)."""
    p = RESOURCES / "icons" / f"{name}.svg"
    return QIcon(str(p)) if p.exists() else QIcon()


class WindowCommands(Protocol):
    """The window's slots that :class:`Actions` triggers."""

    def open_dialog(self) -> object: ...
    def import_reference_dialog(self) -> object: ...
    def save_rig(self) -> bool: ...
    def save_rig_as(self) -> bool: ...
    def save_drawing_as_dialog(self) -> bool: ...
    def export_dialog(self) -> bool: ...
    def export_plain_dialog(self) -> bool: ...
    def export_animation_dialog(self) -> bool: ...
    def export_settings_dialog(self) -> object: ...
    def set_onion(self, on: bool) -> None: ...
    def revert_to_original(self) -> None: ...
    def reset_pose(self) -> None: ...
    def show_help(self) -> object: ...
    def close(self) -> bool: ...


def add_actions(container, actions) -> None:
    """Add ``actions`` to a menu or toolbar in order; ``None`` is a separator."""
    for act in actions:
        if act is None:
            container.addSeparator()
        else:
            container.addAction(act)


class Actions:
    """Every QAction of the window, as attributes ``act_*`` and ``overlay_actions`` (key →
    action). Actions with a shortcut are added to ``owner`` so that they work wherever the
    focus is. The tool actions follow ``canvas.toolChanged``; the export-option toggles set
    the canvas's export options. UI thread only."""

    def __init__(self, owner: QWidget, commands: WindowCommands, canvas, doc,
                 undo: QUndoStack):
        self._owner, self._canvas = owner, canvas
        self._file_actions(commands)
        self._edit_actions(commands, doc, undo)
        self._view_actions(commands)
        self._tool_actions()
        self.act_help = self._action("&Gestures", commands.show_help)
        canvas.toolChanged.connect(self.show_tool)

    def _action(self, text, slot, shortcut=None, icon_name=None, checkable=False, tip=None):
        act = QAction(text, self._owner)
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
        self._owner.addAction(act)
        return act

    def _file_actions(self, w: WindowCommands) -> None:
        K = QKeySequence.StandardKey
        self.act_open = self._action("&Open…", w.open_dialog, K.Open, "open",
                                     tip="Open an SVG drawing or a rig")
        self.act_import = self._action("&Import Reference Rig…", w.import_reference_dialog,
                                       tip="Import the paper's *-deformation.json")
        self.act_save = self._action("&Save Rig", w.save_rig, K.Save, "save",
                                     tip="Save handles, transforms, joints and settings")
        self.act_save_as = self._action("Save Rig &As…", w.save_rig_as, "Ctrl+Alt+S")
        self.act_save_drawing_as = self._action(
            "Save Drawing A&s…", w.save_drawing_as_dialog, K.SaveAs,
            tip="Write the deformed drawing (SVG or SVGZ) and continue on that file")
        self.act_export = self._action("&Export Deformed SVG…", w.export_dialog, "Ctrl+E",
                                       "export", tip="Write the deformed drawing as SVG; it "
                                       "carries its rig, so opening it again resumes the pose")
        self.act_export_plain = self._action(
            "Export &Plain SVG…", w.export_plain_dialog,
            tip="Write the deformed drawing without the rig and rest state it would carry")
        self.act_fit_page = self._action("&Grow Page to Fit Art on Export", None,
                                         checkable=True,
                                         tip="Export grows the page (viewBox, size) so art "
                                         "dragged beyond it is not cut off")
        self.act_scale_strokes = self._action("&Scale Strokes with the Art",
                                              self._apply_export_options, checkable=True,
                                              tip="Stroke widths and dashes follow each "
                                              "element's local scale (as Illustrator's Scale "
                                              "Strokes & Effects)")
        self.act_scale_strokes.setChecked(True)
        self.act_keep_clones = self._action("Keep &Clones as <use>", self._apply_export_options,
                                            checkable=True,
                                            tip="A <use> stays a <use>, placed by its local map, "
                                            "instead of becoming its own deformed copy")
        self.act_text_outlines = self._action(
            "&Text as Outlines on Export", None, checkable=True,
            tip="Export writes <text> as paths of its glyph outlines, bent with the art (the "
            "pose is solved again for the outlines; the settled view shows them so)")
        self.act_export_settings = self._action(
            "Export Setti&ngs…", w.export_settings_dialog,
            tip="The resolution of pictures that bend and text as outlines, for every export")
        self.act_export_anim = self._action(
            "Export &Animation…", w.export_animation_dialog, "Ctrl+Shift+E",
            tip="Write the timeline's frames: animated SVG, Lottie JSON, GIF, WebP or a folder "
            "of frames (the file name's extension picks)")
        self.act_onion = self._action("&Onion Skin", w.set_onion, "O", checkable=True,
                                      tip="Draw the previous and next frames faintly under the "
                                      "art")
        self.act_revert = self._action(
            "Re&vert to Original", w.revert_to_original,
            tip="The drawing as in its file, handles kept at their places (undoable)")
        self.act_quit = self._action("&Quit", w.close, K.Quit)

    def _edit_actions(self, w: WindowCommands, doc, undo: QUndoStack) -> None:
        K = QKeySequence.StandardKey
        canvas = self._canvas
        self.act_undo = undo.createUndoAction(self._owner, "&Undo")
        self.act_undo.setShortcut(K.Undo)
        self.act_undo.setIcon(icon("undo"))
        self.act_redo = undo.createRedoAction(self._owner, "&Redo")
        self.act_redo.setShortcuts([QKeySequence(K.Redo), QKeySequence("Ctrl+Y")])
        self.act_redo.setIcon(icon("redo"))
        self.act_delete = self._action("&Delete Handles", canvas.delete_selected, K.Delete)
        self.act_delete.setShortcutContext(Qt.WidgetShortcut)  # the canvas handles Delete
        self.act_select_all = self._action("Select &All Handles", canvas.select_all,
                                           K.SelectAll)
        self.act_deselect = self._action("Dese&lect", lambda: canvas.set_selection([]))
        self.act_reset = self._action("Reset &Pose", w.reset_pose, "Ctrl+R",
                                      tip="All handle transforms back to identity")
        self.act_recompute = self._action("Re&compute Weights", doc.request_precompute)

    def _view_actions(self, w: WindowCommands) -> None:
        K = QKeySequence.StandardKey
        canvas = self._canvas
        self.act_fit = self._action("&Fit to Window", canvas.fit, ["Ctrl+0"], "fit")
        self.act_zoom_in = self._action("Zoom &In (+)", canvas.zoom_in, K.ZoomIn)
        self.act_zoom_out = self._action("Zoom &Out (-)", canvas.zoom_out, K.ZoomOut)
        self.act_zoom_1 = self._action("Zoom &1:1 (1)", canvas.zoom_1to1)
        self.act_zoom_sel = self._action("Zoom to &Selection (3)", canvas.zoom_selection)
        self.act_zoom_page = self._action("Zoom to Pa&ge (5)", canvas.zoom_page)

    def _tool_actions(self) -> None:
        canvas = self._canvas
        self.act_tool_handle = self._action("&Handle Tool", lambda: canvas.set_tool("handle"),
                                            "H", "handle", checkable=True,
                                            tip="Click to add handles; drag to deform")
        self.act_tool_select = self._action("&Select Tool", lambda: canvas.set_tool("select"),
                                            "V", "select", checkable=True,
                                            tip="Drag a rubber band to select handles")
        self.act_tool_joint = self._action("&Joint Tool", lambda: canvas.set_tool("joint"),
                                           "J", "joint", checkable=True,
                                           tip="Click a joint badge to change its kind or pin it")
        self.act_tool_handle.setChecked(True)
        self.overlay_actions: dict[str, QAction] = {}
        for key, (text, ic) in OVERLAYS.items():
            act = self._action(text, lambda on, k=key: canvas.set_overlay(k, on),
                               icon_name=ic, checkable=True, tip=f"Show the {text.replace('&', '')}")
            self.overlay_actions[key] = act

    def show_tool(self, tool: str) -> None:
        """Check the action of ``tool`` ("handle", "select" or "joint"), uncheck the others."""
        self.act_tool_handle.setChecked(tool == "handle")
        self.act_tool_select.setChecked(tool == "select")
        self.act_tool_joint.setChecked(tool == "joint")

    def fit_page(self) -> bool:
        """File ▸ Grow Page to Fit Art on Export is on."""
        return self.act_fit_page.isChecked()

    def _apply_export_options(self) -> None:
        """The paint options shape the window's exact view as they shape the export."""
        self._canvas.set_export_options(scale_strokes=self.act_scale_strokes.isChecked(),
                                        expand_clones=not self.act_keep_clones.isChecked())


class Menus:
    """The menu bar: File, Edit, View, Animation, Tools, Help. ``docks`` get a toggle in View
    (in order); ``timeline`` gives the Animation menu its actions; Open Recent lists
    :func:`~splineskin.app.panels.settings.recent_files` and calls ``open_path(file)``."""

    def __init__(self, menubar: QMenuBar, actions: Actions, *, docks: Sequence[QDockWidget],
                 timeline, open_path: Callable[[str], object]):
        self._open_path = open_path
        a = actions
        m = menubar.addMenu("&File")
        m.addAction(a.act_open)
        self.recent_menu = m.addMenu("Open &Recent")
        self.recent_menu.aboutToShow.connect(self.fill_recent)
        add_actions(m, [a.act_import, None, a.act_save, a.act_save_as, a.act_save_drawing_as,
                        a.act_export, a.act_export_plain, a.act_export_anim, a.act_fit_page,
                        a.act_scale_strokes,
                        a.act_keep_clones, a.act_text_outlines, a.act_export_settings, None,
                        a.act_revert, None, a.act_quit])
        add_actions(menubar.addMenu("&Edit"), [a.act_undo, a.act_redo, None, a.act_select_all,
                                               a.act_deselect, a.act_delete, None, a.act_reset,
                                               a.act_recompute])
        add_actions(menubar.addMenu("&View"), [
            a.act_fit, a.act_zoom_1, a.act_zoom_sel, a.act_zoom_page, a.act_zoom_in,
            a.act_zoom_out, None, *a.overlay_actions.values(), a.act_onion, None,
            *(dock.toggleViewAction() for dock in docks)])
        t = timeline.actions
        show = timeline.toggleViewAction()
        show.setShortcut("Ctrl+T")
        add_actions(menubar.addMenu("&Animation"), [
            show, None, t["play"], t["loop"], None, t["first"], t["prev_key"], t["prev_frame"],
            t["next_frame"], t["next_key"], t["last"], None, t["set_key"], t["delete_key"]])
        add_actions(menubar.addMenu("&Tools"), [a.act_tool_handle, a.act_tool_select,
                                                a.act_tool_joint])
        menubar.addMenu("&Help").addAction(a.act_help)

    def fill_recent(self) -> None:
        """Open Recent, filled each time it opens."""
        self.recent_menu.clear()
        files = recent_files()
        for f in files:
            self.recent_menu.addAction(f, lambda p=f: self._open_path(p))
        if not files:
            self.recent_menu.addAction("(none)").setEnabled(False)


def build_toolbar(window: QMainWindow, a: Actions) -> QToolBar:
    """The main toolbar (open, save, export, undo, tools, overlays, fit), added to ``window``."""
    tb = QToolBar("Main", window)
    tb.setObjectName("MainToolbar")
    tb.setIconSize(QSize(22, 22))
    add_actions(tb, [a.act_open, a.act_save, a.act_export, None, a.act_undo, a.act_redo, None,
                     a.act_tool_handle, a.act_tool_select, a.act_tool_joint, None,
                     *a.overlay_actions.values(), None, a.act_fit])
    window.addToolBar(tb)
    return tb
