"""Issue 14, "the editor as artists expect it": selection, gestures that survive window
managers, rest / pose / original, harmonic cages, .svgz, Save Drawing As, Inkscape zoom keys,
messages that stay out of the way. Real events on the canvas viewport, offscreen."""
from __future__ import annotations

import gzip
import warnings
from pathlib import Path

import numpy as np
import pytest
from PySide6.QtCore import Qt
from PySide6.QtGui import QMouseEvent
from PySide6.QtWidgets import QDialog

from splineskin.app.shell import messages as appmessages
from splineskin.app.help import RING_TOOLTIP, gestures_html
from splineskin.app.model.values import EditorSettings
from splineskin.core.errors import SvgError
from splineskin.core.svg import document as svgdoc

SAMPLES = Path(__file__).resolve().parents[2] / "sample_svgs"
SHELL = SAMPLES / "shell.svg"
HANDLES = [(120.0, 150.0), (280.0, 150.0), (200.0, 300.0)]


def add_three(win, mouse):
    for p in HANDLES:
        mouse.click(p)
    assert win.doc.handle_count == 3 and win.doc.operator_ready, win.messages
    return win.doc.points.copy()


def band(mouse, a, b, mods=Qt.ShiftModifier):
    """Rubber band from user point ``a`` to ``b`` (Shift-drag on empty canvas by default)."""
    start = mouse.press(a, mods)
    end = mouse.view_pos(b)
    for t in (0.3, 0.7, 1.0):
        mouse.move_px(start + t * (end - start), mods)
    mouse.release_px(end, mods)


def angle_of(T):
    return float(np.arctan2(T[1, 0], T[0, 0]))


# -- gestures that survive window managers ----------------------------------------------------
def test_ctrl_shift_drag_rotates_like_alt_drag(make_window, mouse_for):
    win = make_window()
    mouse = mouse_for(win.canvas)
    add_three(win, mouse)
    mouse.drag(HANDLES[1], (60, 0), steps=4, mods=Qt.ControlModifier | Qt.ShiftModifier)
    T = win.doc.transforms[1]
    assert angle_of(T) == pytest.approx(np.radians(0.5 * 60), abs=1e-6)
    np.testing.assert_allclose(T[:, :2].T @ T[:, :2], np.eye(2), atol=1e-12)  # a rotation
    np.testing.assert_allclose(win.doc.handle_positions()[1], HANDLES[1], atol=1e-9)
    assert win.undo.undoText() == "Rotate Handle"
    # Alt-drag still rotates the same way (where the window manager lets it through)
    mouse.drag(HANDLES[0], (60, 0), steps=4, mods=Qt.AltModifier)
    assert angle_of(win.doc.transforms[0]) == pytest.approx(np.radians(30), abs=1e-6)


def test_help_and_ring_tooltip_name_the_rotate_gesture(make_window, mouse_for):
    win = make_window()
    mouse_for(win.canvas).click(HANDLES[0])
    assert "Ctrl+Shift" in RING_TOOLTIP and win.canvas.ring.toolTip() == RING_TOOLTIP
    dlg = win.show_help()
    assert isinstance(dlg, QDialog) and not dlg.isModal() and dlg.isVisible()
    assert "Ctrl+Shift-drag" in gestures_html() and "Revert to Original" in gestures_html()
    dlg.close()


# -- selection --------------------------------------------------------------------------------
def test_rubber_band_selects_three_handles_moved_together_in_one_undo_step(make_window,
                                                                           mouse_for):
    win = make_window()
    mouse = mouse_for(win.canvas)
    add_three(win, mouse)
    win.canvas.set_selection([])
    band(mouse, (70.0, 110.0), (330.0, 330.0))
    assert sorted(win.canvas.selection) == [0, 1, 2]
    assert win.doc.handle_count == 3, "a rubber band adds no handle"
    count = win.undo.count()
    before = win.doc.handle_positions().copy()
    mouse.drag(HANDLES[0], (30, 0), steps=5)
    moved = win.doc.handle_positions() - before
    np.testing.assert_allclose(moved, np.repeat(moved[:1], 3, axis=0), atol=1e-9)
    assert moved[0, 0] > 1 and abs(moved[0, 1]) < 1e-9
    assert win.undo.count() == count + 1 and win.undo.undoText() == "Move 3 Handles"
    win.undo.undo()
    np.testing.assert_allclose(win.doc.handle_positions(), before, atol=1e-12)


def test_rotate_and_scale_a_selection_about_its_common_centre(make_window, mouse_for):
    win = make_window()
    mouse = mouse_for(win.canvas)
    add_three(win, mouse)
    win.act_select_all.trigger()
    c = np.mean(HANDLES, axis=0)
    mouse.drag(HANDLES[0], (0, 40), steps=6, mods=Qt.ControlModifier | Qt.ShiftModifier)
    P = win.doc.handle_positions()
    np.testing.assert_allclose(np.linalg.norm(P - c, axis=1),
                               np.linalg.norm(np.array(HANDLES) - c, axis=1), rtol=1e-9)
    angles = [angle_of(T) for T in win.doc.transforms]
    assert abs(angles[0]) > 0.05 and np.allclose(angles, angles[0])
    np.testing.assert_allclose(P.mean(axis=0), c, atol=1e-9)   # the centre stays
    mouse.drag(P[2], (40, 0), steps=4, mods=Qt.ShiftModifier)   # scale about the centre
    Q = win.doc.handle_positions()
    ratio = np.linalg.norm(Q - c, axis=1) / np.linalg.norm(P - c, axis=1)
    assert np.allclose(ratio, ratio[0]) and abs(ratio[0] - 1) > 1e-3
    assert sorted(win.canvas.selection) == [0, 1, 2]


def test_click_shift_click_ctrl_a_escape_and_the_select_tool(make_window, mouse_for, qtbot):
    win = make_window()
    mouse = mouse_for(win.canvas)
    add_three(win, mouse)
    cv = win.canvas
    mouse.click(HANDLES[0])
    assert cv.selection == [0]
    mouse.click(HANDLES[1], mods=Qt.ShiftModifier)
    assert cv.selection == [0, 1]
    mouse.click(HANDLES[0], mods=Qt.ShiftModifier)
    assert cv.selection == [1]
    assert win.doc.is_identity(), "a Shift-click without motion scales nothing"
    win.act_select_all.trigger()
    assert cv.selection == [0, 1, 2]
    qtbot.keyClick(cv, Qt.Key_Escape)
    assert cv.selection == [] and cv.selected == -1
    win.act_select_all.trigger()
    win.act_tool_select.trigger()
    mouse.click((60.0, 340.0))            # empty canvas with the select tool: deselect
    assert cv.selection == [] and win.doc.handle_count == 3
    band(mouse, (100.0, 100.0), (300.0, 200.0), mods=None)   # plain drag: a band
    assert sorted(cv.selection) == [0, 1]
    win.act_tool_handle.trigger()
    mouse.click((200.0, 60.0))            # the handle tool still adds with one click
    assert win.doc.handle_count == 4 and cv.selection == [3]


def test_delete_removes_every_selected_handle_in_one_step(make_window, mouse_for, qtbot):
    win = make_window()
    mouse = mouse_for(win.canvas)
    add_three(win, mouse)
    mouse.click(HANDLES[0])
    mouse.click(HANDLES[2], mods=Qt.ShiftModifier)
    qtbot.keyClick(win.canvas, Qt.Key_Delete)
    assert win.doc.handle_count == 1
    np.testing.assert_allclose(win.doc.handles[0], HANDLES[1], atol=1e-9)
    win.undo.undo()
    assert win.doc.handle_count == 3


def test_delete_during_a_drag_ends_it_and_removes_the_handle(make_window, mouse_for, qtbot):
    win = make_window()
    mouse = mouse_for(win.canvas)
    rest = add_three(win, mouse)
    start = mouse.press(HANDLES[0])
    mouse.move_px(start + (25, 10))
    assert win.canvas.dragging
    qtbot.keyClick(win.canvas, Qt.Key_Delete)
    assert not win.canvas.dragging and win.doc.handle_count == 2
    mouse.release_px(start + (25, 10))
    assert win.doc.handle_count == 2
    np.testing.assert_allclose(win.doc.handles, HANDLES[1:], atol=1e-9)
    np.testing.assert_allclose(win.doc.points, rest, atol=1e-9)  # the drag's motion dropped
    win.undo.undo()
    assert win.doc.handle_count == 3


# -- rest, pose, original ---------------------------------------------------------------------
def test_reset_pose_and_revert_to_original_after_adding_to_a_deformed_drawing(make_window,
                                                                              mouse_for):
    win = make_window()
    mouse = mouse_for(win.canvas)
    file_points = svgdoc.load(str(SHELL)).rest_points()
    add_three(win, mouse)
    mouse.drag(HANDLES[2], (30, 20))                 # bend a "foot"
    mouse.click((200.0, 60.0))                       # a 4th handle: bakes the bent shape
    assert win.doc.baked and win.doc.handle_count == 4
    baked_rest = win.doc.points.copy()
    mouse.drag((200.0, 60.0), (0, -25))
    win.act_reset.trigger()                          # identity on the rest (bent) art
    np.testing.assert_array_equal(win.doc.points, baked_rest)
    count = win.undo.count()
    win.act_revert.trigger()
    assert win.undo.count() == count + 1 and win.undo.undoText() == "Revert to Original"
    assert np.array_equal(win.doc.points, file_points), "the file's control points exactly"
    assert not win.doc.baked and win.doc.is_identity() and win.doc.handle_count == 4
    np.testing.assert_allclose(win.doc.handles[:3], HANDLES, atol=1e-9)
    assert win.doc.operator_ready
    win.undo.undo()
    np.testing.assert_array_equal(win.doc.points, baked_rest)
    assert win.doc.baked


# -- harmonic cages ---------------------------------------------------------------------------
def test_harmonic_cage_without_dialogs_and_in_angular_order(make_window, mouse_for):
    win = make_window()
    win.quiet = False                                # boxes would open here
    mouse = mouse_for(win.canvas)
    win.doc.set_settings(EditorSettings(weights="harmonic", vertex_budget=800))
    corners = [(100.0, 100.0), (300.0, 300.0), (300.0, 100.0), (100.0, 300.0)]  # a bow tie
    for k, p in enumerate(corners[:2]):
        mouse.click(p)
        assert f"{k + 1} placed" in win.doc.note and "add" in win.doc.note
        assert win.doc.note in win.lbl_stats.text()
    assert not [m for m in win.messages if m[0] == "error"] and not win.reporter.boxes
    for p in corners[2:]:
        mouse.click(p)
    assert win.doc.note == "" and win.doc.operator_ready, win.messages
    assert "pending" not in win.lbl_stats.text()
    assert win.settings_panel.weights.currentData() == "harmonic"
    H = win.doc.handles
    c = H.mean(axis=0)
    ang = np.unwrap(np.arctan2(H[:, 1] - c[1], H[:, 0] - c[0]))
    assert np.all(np.diff(ang) > 0), "handles follow their angular order"
    np.testing.assert_allclose(sorted(map(tuple, H.tolist())), sorted(corners), atol=1e-6)
    assert not [m for m in win.messages if m[0] == "error"] and not win.reporter.boxes
    last = int(np.argmin(np.linalg.norm(H - corners[3], axis=1)))
    assert win.canvas.selection == [last], "the handle just added stays selected"


# -- files ------------------------------------------------------------------------------------
def test_svgz_round_trip_and_bomb(make_window, mouse_for, tmp_path):
    src = tmp_path / "shell.svgz"
    src.write_bytes(gzip.compress(SHELL.read_bytes()))
    win = make_window(src)
    assert np.array_equal(win.doc.points, svgdoc.load(str(SHELL)).rest_points())
    mouse = mouse_for(win.canvas)
    add_three(win, mouse)
    mouse.drag(HANDLES[0], (30, 0))
    out = tmp_path / "bent.svgz"
    assert win.export_svg(out), win.messages
    assert out.read_bytes()[:2] == b"\x1f\x8b"
    back = svgdoc.load(str(out))
    art = np.repeat(np.array(back.spline_roles()) == "art", [len(s.points) for s in back.splines])
    np.testing.assert_allclose(back.rest_points()[art], win.doc.points[art], atol=1e-5)
    bomb = tmp_path / "bomb.svgz"
    bomb.write_bytes(gzip.compress(b"<svg>" + b" " * (svgdoc.MAX_BYTES + 10)))
    with pytest.raises(SvgError, match="decompressed"):
        svgdoc.load(str(bomb))
    with pytest.raises(SvgError, match="gzip"):
        svgdoc.load(gzip.compress(b"<svg/>")[:-12])


def test_save_drawing_as_makes_the_deformed_drawing_the_document(make_window, mouse_for,
                                                                 tmp_path):
    win = make_window()
    mouse = mouse_for(win.canvas)
    add_three(win, mouse)
    mouse.drag(HANDLES[1], (0, 30))
    bent, where = win.doc.points.copy(), win.doc.handle_positions().copy()
    out = tmp_path / "bent.svg"
    assert win.save_drawing_as(out), win.messages
    assert win.doc.path == out and win.doc.is_identity() and not win.doc.baked
    assert "bent.svg" in win.windowTitle()
    art = np.repeat(np.array(win.doc.source.spline_roles()) == "art",
                    [len(s.points) for s in win.doc.source.splines])
    np.testing.assert_allclose(win.doc.points[art], bent[art], atol=1e-5)
    np.testing.assert_allclose(win.doc.handles, where, atol=1e-9)
    assert win.doc.original is win.doc.source      # Revert now goes to bent.svg


def reopen_without_asking(win, rig):
    """Save the window's rig to ``rig`` and open it again, failing if a file dialog would
    come up; the deformed points before reopening."""
    assert win._write_rig(rig)
    pose = win.doc.points.copy()

    def never(*args):
        raise AssertionError(f"asked for a file: {args}")

    win.ask_path = never
    assert win.open_path(rig, confirm=False), win.messages
    return pose


def test_a_rig_saved_elsewhere_reopens_its_drawing_without_asking(make_window, mouse_for,
                                                                  tmp_path):
    drawing = tmp_path / "art" / "shell.svg"
    drawing.parent.mkdir()
    drawing.write_bytes(SHELL.read_bytes())
    win = make_window(drawing)
    mouse = mouse_for(win.canvas)
    add_three(win, mouse)
    mouse.drag(HANDLES[0], (20, 0))
    rig = tmp_path / "rigs" / "pose.skin.json"
    rig.parent.mkdir()
    pose = reopen_without_asking(win, rig)
    assert win.doc.path == drawing
    np.testing.assert_allclose(win.doc.points, pose, atol=1e-9)


# -- view -------------------------------------------------------------------------------------
def test_inkscape_zoom_keys(make_window, mouse_for, qtbot):
    win = make_window()
    cv = win.canvas
    mouse = mouse_for(cv)
    add_three(win, mouse)
    qtbot.keyClick(cv, Qt.Key_1)
    assert cv.zoom_factor == pytest.approx(1.0)
    qtbot.keyClick(cv, Qt.Key_Plus)
    assert cv.zoom_factor == pytest.approx(1.25)
    qtbot.keyClick(cv, Qt.Key_Minus)
    qtbot.keyClick(cv, Qt.Key_Minus)
    assert cv.zoom_factor == pytest.approx(0.8)
    vw, vh = cv.viewport().width(), cv.viewport().height()

    def view_box(P):
        V = cv.map_to_view(P)
        return V.min(axis=0), V.max(axis=0)

    qtbot.keyClick(cv, Qt.Key_5)                    # the page fills the window
    src = win.doc.source
    page = cv.mapFromScene(0, 0), cv.mapFromScene(src.width, src.height)
    w, h = page[1].x() - page[0].x(), page[1].y() - page[0].y()
    assert max(w / vw, h / vh) == pytest.approx(1.0, abs=0.03)
    cv.select(1)
    qtbot.keyClick(cv, Qt.Key_3)                    # zoom to the (one) selected handle
    c = cv.map_to_view(win.doc.handle_positions()[1])[0]
    assert abs(c[0] - vw / 2) < 3 and abs(c[1] - vh / 2) < 3
    assert cv.zoom_factor > 2
    cv.set_selection([])
    qtbot.keyClick(cv, Qt.Key_3)                    # no selection: all handles
    lo, hi = view_box(win.doc.handle_positions())
    assert lo.min() >= 0 and hi[0] <= vw and hi[1] <= vh
    assert max((hi - lo) / (vw, vh)) > 0.6
    qtbot.keyClick(cv, Qt.Key_4)                    # the drawing
    lo, hi = view_box(win.doc.points.reshape(-1, 2))
    assert lo.min() >= 0 and hi[0] <= vw and hi[1] <= vh


def test_initial_fit_uses_what_is_drawn(make_window, tmp_path):
    icon = tmp_path / "icon.svg"
    icon.write_text('<svg xmlns="http://www.w3.org/2000/svg" width="400" height="400">'
                    '<path d="M0 0H400V400H0Z" fill="none" stroke="none"/>'
                    '<rect x="150" y="150" width="100" height="100" fill="#36c"/></svg>')
    win = make_window(icon)
    cv = win.canvas
    V = cv.map_to_view(np.array([[150.0, 150.0], [250.0, 250.0]]))
    size = V[1] - V[0]
    assert max(size / (cv.viewport().width(), cv.viewport().height())) > 0.8


# -- messages out of the way ------------------------------------------------------------------
def test_loader_notes_and_python_warnings_go_to_the_problems_dock(make_window, tmp_path):
    odd = tmp_path / "odd.svg"
    odd.write_text('<svg xmlns="http://www.w3.org/2000/svg" width="100" height="100">'
                   '<path d="M10 10L10 10L90 10L90 90Z" fill="#c33"/></svg>')
    win = make_window(None)
    win.quiet = False
    assert win.open_path(odd, confirm=False), win.messages
    assert ("warning", "1 zero-length segment(s) dropped") in win.messages
    assert win.problems.isVisible() and "zero-length" in win.log.toPlainText()
    assert not win.reporter.boxes, "warnings open no box"
    with warnings.catch_warnings():
        warnings.simplefilter("always")
        appmessages.route_python_warnings(win)
        warnings.warn("a solver note for the user")
        from PySide6.QtWidgets import QApplication
        QApplication.processEvents()
    assert ("warning", "a solver note for the user") in win.messages
    assert "a solver note for the user" in win.log.toPlainText()
    assert win.problems.isVisible() and not win.reporter.boxes


def test_status_bar_has_no_fps_while_idle_and_progress_stays_on_one_line(make_window,
                                                                         mouse_for):
    win = make_window()
    mouse = mouse_for(win.canvas)
    add_three(win, mouse)
    mouse.drag(HANDLES[0], (20, 0))
    win.status.update_stats()
    assert "fps" not in win.lbl_stats.text()
    label = "Computing bbw weights for 18 handles on a drawing of 21,720 curves, region meshing"
    win.status.on_busy(True, label)
    assert win.progress.format() == "%p%"
    shown = win.lbl_job.text()
    assert shown != label and win.lbl_job.toolTip() == label
    assert win.lbl_job.fontMetrics().horizontalAdvance(shown) <= win.lbl_job.width()
    assert "\n" not in shown and not win.lbl_job.wordWrap()
    win.status.on_busy(False, "")


# -- the flexible solve during a drag ---------------------------------------------------------
@pytest.mark.parametrize("mode, live", [("live", True), ("release", False)])
def test_flexible_solve_live_or_after_release(make_window, mouse_for, mode, live):
    win = make_window()
    mouse = mouse_for(win.canvas)
    add_three(win, mouse)
    # manual rotations: the pose a release settles to is the one the drag left
    win.doc.set_settings(EditorSettings(flexible=True, flexible_live=mode, rotations="manual"))
    assert win.doc.operator_ready
    start = mouse.press(HANDLES[0])
    mouse.move_px(start + (15, 0))
    mouse.move_px(start + (30, 0))
    T = win.doc.transforms.copy()
    flexible = np.asarray(win.doc.deformer.solve(T, mode="flexible"))
    regular = np.asarray(win.doc.deformer.solve(T))
    assert not np.allclose(flexible, regular)
    np.testing.assert_allclose(win.doc.points, flexible if live else regular, atol=1e-9)
    assert win.doc.live_flexible() == live
    mouse.release_px(start + (30, 0))
    np.testing.assert_allclose(win.doc.points, flexible, atol=1e-9)  # refined on release


def test_auto_runs_live_only_while_it_fits_a_frame(make_window, mouse_for, qtbot):
    win = make_window()
    mouse = mouse_for(win.canvas)
    add_three(win, mouse)
    doc = win.doc
    doc.set_settings(EditorSettings(flexible=True, flexible_live="auto"))
    qtbot.waitUntil(lambda: doc.operator_ready and doc.deformer.operator.flexible_ready,
                    timeout=60_000)
    doc.solver._flexible_ms.clear()
    assert doc.live_flexible(), "unmeasured, its structure ready: try it live"
    doc.solver._flexible_ms.extend([40.0, 35.0, 50.0])
    assert not doc.live_flexible()
    doc.solver._flexible_ms.append(3.0)
    assert doc.live_flexible()


def test_the_flexible_solver_is_prepared_in_the_background(make_window, mouse_for, qtbot):
    """With the flexible solve on, a new operator's flexible structure is built (and its
    kernels loaded) on a background thread as the operator is adopted, not by the first drag."""
    import threading

    from splineskin.app.model import solving

    win = make_window()
    add_three(win, mouse_for(win.canvas))
    doc = win.doc
    built_on = []
    prepare = solving._prepare_flexible

    def recording(deformer):
        op = deformer.operator
        make = op.flexible_solver
        op.flexible_solver = lambda: (built_on.append(threading.current_thread().name), make())[1]
        prepare(deformer)

    solving._prepare_flexible, restore = recording, prepare
    try:
        doc.set_settings(EditorSettings(flexible=True, flexible_live="auto"))
        qtbot.waitUntil(lambda: doc.operator_ready and doc.deformer.operator._flex is not None,
                        timeout=60_000)
    finally:
        solving._prepare_flexible = restore
    assert "prepare-flexible" in built_on


def test_octopus_rig_opens_fitted_and_its_saved_rig_reopens_without_asking(make_window,
                                                                           paper_dir, tmp_path):
    win = make_window(paper_dir / "octopus" / "bbw" / "alec-octopus-deformation.json")
    cv = win.canvas
    V = cv.map_to_view(win.doc.points.reshape(-1, 2))
    assert V.min() >= 0 and V[:, 0].max() <= cv.viewport().width() \
        and V[:, 1].max() <= cv.viewport().height(), "the deformed art is not cut off"
    rig = tmp_path / "octopus.skin.json"
    pose = reopen_without_asking(win, rig)
    np.testing.assert_allclose(win.doc.points, pose, atol=1e-9)


def test_a_rig_is_fitted_again_once_its_weights_arrive(make_window, paper_dir, qtbot):
    win = make_window(None, synchronous=False)
    with qtbot.waitSignal(win.doc.operatorReady, timeout=120_000):
        assert win.open_path(paper_dir / "octopus" / "bbw" / "alec-octopus-deformation.json",
                             confirm=False), win.messages
    qtbot.waitUntil(lambda: not win._fit_on_ready, timeout=5000)
    cv = win.canvas
    shown = cv.map_to_view(win.doc.points.reshape(-1, 2))
    cv.fit()                                    # what F would show: the same view
    np.testing.assert_allclose(cv.map_to_view(win.doc.points.reshape(-1, 2)), shown, atol=0.5)


def test_a_new_handle_builds_on_the_operator_in_use(make_window, mouse_for):
    """The precompute after a handle edit takes over what does not depend on the handles
    (constraints) and starts BBW from the last weights — with the same result as from scratch."""
    from splineskin.core import pipeline

    win = make_window()
    mouse = mouse_for(win.canvas)
    add_three(win, mouse)
    doc = win.doc
    before = doc.deformer
    mouse.click((200.0, 200.0))
    assert doc.handle_count == 4 and doc.operator_ready, win.messages
    after = doc.deformer
    assert after is not before and after.operator.param is before.operator.param
    fresh = pipeline.build(doc.source, doc.handles, weights=doc.settings.weights,
                           vertex_budget=doc.settings.vertex_budget, flexible=doc.settings.flexible)
    T = np.tile(np.eye(2, 3), (4, 1, 1))
    T[3, :, 2] = [25.0, -15.0]
    np.testing.assert_allclose(after.solve(T), fresh.solve(T), atol=1e-6)
