"""The editor window's actions, menus and toolbar (mixed into :class:`~splineskin.app.shell.window.MainWindow`).

Split from the window so that a reader finds every command, its shortcut and its place in one
module; the slots themselves stay on the window.
"""
from __future__ import annotations

from pathlib import Path

from PySide6.QtCore import QSize, Qt
from PySide6.QtGui import QAction, QIcon, QKeySequence
from PySide6.QtWidgets import QToolBar

RESOURCES = Path(__file__).resolve().parents[2] / "resources"


def icon(name: str) -> QIcon:
    """The bundled icon ``resources/icons/NAME.svg`` (an empty icon when it is missing)."""
    p = RESOURCES / "icons" / f"{name}.svg"
    return QIcon(str(p)) if p.exists() else QIcon()


class MenusMixin:
    """Builds the window's QActions, menus and toolbar; needs the window's slots and
    ``undo``, ``canvas`` and ``overlay_actions``."""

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
        self.act_save_as = self._action("Save Rig &As…", self.save_rig_as, "Ctrl+Alt+S")
        self.act_save_drawing_as = self._action(
            "Save Drawing A&s…", self.save_drawing_as_dialog, K.SaveAs,
            tip="Write the deformed drawing (SVG or SVGZ) and continue on that file")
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
        self.act_export_anim = self._action(
            "Export &Animation…", self.export_animation_dialog, "Ctrl+Shift+E",
            tip="Write the timeline's frames: animated SVG, Lottie JSON, GIF, WebP or a folder "
            "of frames (the file name's extension picks)")
        self.act_onion = self._action("&Onion Skin", self.set_onion, "O", checkable=True,
                                      tip="Draw the previous and next frames faintly under the "
                                      "art")
        self.act_revert = self._action(
            "Re&vert to Original", self.revert_to_original,
            tip="The drawing as in its file, handles kept at their places (undoable)")
        self.act_quit = self._action("&Quit", self.close, K.Quit)
        self.act_undo = self.undo.createUndoAction(self, "&Undo")
        self.act_undo.setShortcut(K.Undo)
        self.act_undo.setIcon(icon("undo"))
        self.act_redo = self.undo.createRedoAction(self, "&Redo")
        self.act_redo.setShortcuts([QKeySequence(K.Redo), QKeySequence("Ctrl+Y")])
        self.act_redo.setIcon(icon("redo"))
        self.act_delete = self._action("&Delete Handles", self.canvas.delete_selected, K.Delete)
        self.act_delete.setShortcutContext(Qt.WidgetShortcut)  # the canvas handles Delete
        self.act_select_all = self._action("Select &All Handles", self.canvas.select_all,
                                           K.SelectAll)
        self.act_deselect = self._action("Dese&lect", lambda: self.canvas.set_selection([]))
        self.act_reset = self._action("Reset &Pose", self.reset_pose, "Ctrl+R",
                                      tip="All handle transforms back to identity")
        self.act_recompute = self._action("Re&compute Weights", self.doc.request_precompute)
        self.act_fit = self._action("&Fit to Window", self.canvas.fit, ["Ctrl+0"], "fit")
        self.act_zoom_in = self._action("Zoom &In (+)", self.canvas.zoom_in, K.ZoomIn)
        self.act_zoom_out = self._action("Zoom &Out (-)", self.canvas.zoom_out, K.ZoomOut)
        self.act_zoom_1 = self._action("Zoom &1:1 (1)", self.canvas.zoom_1to1)
        self.act_zoom_sel = self._action("Zoom to &Selection (3)", self.canvas.zoom_selection)
        self.act_zoom_page = self._action("Zoom to Pa&ge (5)", self.canvas.zoom_page)
        self.act_tool_handle = self._action("&Handle Tool", lambda: self.canvas.set_tool("handle"),
                                            "H", "handle", checkable=True,
                                            tip="Click to add handles; drag to deform")
        self.act_tool_select = self._action("&Select Tool", lambda: self.canvas.set_tool("select"),
                                            "V", "select", checkable=True,
                                            tip="Drag a rubber band to select handles")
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
                              self.act_save_drawing_as, self.act_export, self.act_export_anim,
                              self.act_fit_page,
                              self.act_scale_strokes, self.act_keep_clones, None,
                              self.act_revert, None, self.act_quit])
        self._add_actions(mb.addMenu("&Edit"), [self.act_undo, self.act_redo, None,
                                                self.act_select_all, self.act_deselect,
                                                self.act_delete, None, self.act_reset,
                                                self.act_recompute])
        self._add_actions(mb.addMenu("&View"), [
            self.act_fit, self.act_zoom_1, self.act_zoom_sel, self.act_zoom_page,
            self.act_zoom_in, self.act_zoom_out, None, *overlays, self.act_onion, None,
            self.settings_panel.toggleViewAction(), self.inspector.toggleViewAction(),
            self.timeline.toggleViewAction(), self.problems.toggleViewAction()])
        a = self.timeline.actions
        show = self.timeline.toggleViewAction()
        show.setShortcut("Ctrl+T")
        self._add_actions(mb.addMenu("&Animation"), [
            show, None, a["play"], a["loop"], None, a["first"], a["prev_key"], a["prev_frame"],
            a["next_frame"], a["next_key"], a["last"], None, a["set_key"], a["delete_key"]])
        self._add_actions(mb.addMenu("&Tools"), [self.act_tool_handle, self.act_tool_select,
                                                 self.act_tool_joint])
        mb.addMenu("&Help").addAction(self._action("&Gestures", self._show_help))

    def _build_toolbar(self) -> None:
        tb = QToolBar("Main", self)
        tb.setObjectName("MainToolbar")
        tb.setIconSize(QSize(22, 22))
        self._add_actions(tb, [self.act_open, self.act_save, self.act_export, None,
                               self.act_undo, self.act_redo, None,
                               self.act_tool_handle, self.act_tool_select,
                               self.act_tool_joint, None,
                               *self.overlay_actions.values(), None, self.act_fit])
        self.addToolBar(tb)

