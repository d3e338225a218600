"""The editor end to end: real mouse events on the canvas viewport, offscreen."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PySide6.QtCore import Qt
from PySide6.QtWidgets import QMessageBox

from splineskin.core.svg import document as svgdoc
from splineskin.core.skin2d.joints import Joint

SAMPLES = Path(__file__).resolve().parents[2] / "sample_svgs"

HANDLES = [(120.0, 150.0), (280.0, 150.0), (200.0, 300.0)]


def add_three(win, mouse):
    for p in HANDLES:
        mouse.click(p)
    assert win.doc.handle_count == 3
    assert win.doc.operator_ready, win.messages  # synchronous worker: ready at once
    return win.doc.points.copy()


def test_open_sample_one_item_per_element(make_window):
    win = make_window()
    doc = win.doc
    assert len(win.canvas.art) == len(doc.source.elements) > 0
    # each item's path passes through its splines' first control points (user coordinates)
    for s, e in enumerate(doc.element_of_spline):
        p0 = doc.points[doc.offsets[s], 0]
        rect = win.canvas.art[e].path().boundingRect()
        assert rect.adjusted(-1e-6, -1e-6, 1e-6, 1e-6).contains(*p0)
    assert win.canvas.art[0].path().elementCount() > 0
    assert "shell.svg" in win.windowTitle()


def test_click_adds_handles_without_moving_art(make_window, mouse_for):
    win = make_window()
    mouse = mouse_for(win.canvas)
    rest = win.doc.points.copy()
    after = add_three(win, mouse)
    np.testing.assert_allclose(after, rest, atol=1e-9)   # identity transforms reproduce input
    np.testing.assert_allclose(win.doc.handles, HANDLES, atol=1e-6)
    assert win.undo.count() == 3


def test_drag_moves_curves_by_their_weights_and_exports(make_window, mouse_for, tmp_path):
    win = make_window()
    mouse = mouse_for(win.canvas)
    rest = add_three(win, mouse)
    mouse.drag(HANDLES[0], (40, 0), steps=6)
    doc = win.doc
    t = doc.transforms[0][:, 2]
    assert t[0] > 1 and abs(t[1]) < 1e-6, "a horizontal drag translates the handle"
    assert win.undo.count() == 4, "a whole drag is one undo step"
    out = tmp_path / "deformed.svg"
    assert win.export_svg(out), win.messages
    back = svgdoc.load(str(out))
    # art is written as curves; the text's box (a companion) comes back as its affine image
    art = np.array(back.spline_roles()) == "art"
    np.testing.assert_array_equal(art, np.array(doc.source.spline_roles()) == "art")
    curve_art = np.repeat(art, [len(s.points) for s in back.splines])
    np.testing.assert_allclose(back.rest_points()[curve_art], doc.points[curve_art], atol=1e-5)
    # every curve end moved by (about) handle 0's weight there times the translation
    ends = rest[curve_art][:, 0]
    w0 = doc.deformer.field.evaluate(ends)[:, 0]
    moved = np.linalg.norm(back.rest_points()[curve_art][:, 0] - ends, axis=1)
    assert moved.max() > 0.5 * np.linalg.norm(t)
    assert np.all(moved <= w0 * np.linalg.norm(t) + 0.15 * np.linalg.norm(t))


def test_alt_drag_rotates_about_the_handle(make_window, mouse_for):
    win = make_window()
    mouse = mouse_for(win.canvas)
    add_three(win, mouse)
    mouse.drag(HANDLES[1], (60, 0), steps=4, mods=Qt.AltModifier)
    T = win.doc.transforms[1]
    A = T[:, :2]
    ang = np.arctan2(A[1, 0], A[0, 0])
    assert ang == pytest.approx(np.radians(0.5 * 60), abs=1e-6)
    np.testing.assert_allclose(A.T @ A, np.eye(2), atol=1e-12)  # a rotation
    np.testing.assert_allclose(win.doc.handle_positions()[1], HANDLES[1], atol=1e-9)
    # Shift-drag scales about the handle
    mouse.drag(HANDLES[1], (40, 0), steps=4, mods=Qt.ShiftModifier)
    A = win.doc.transforms[1][:, :2]
    assert np.sqrt(np.linalg.det(A)) == pytest.approx(np.exp(0.005 * 40), rel=1e-9)
    np.testing.assert_allclose(win.doc.handle_positions()[1], HANDLES[1], atol=1e-9)


def test_undo_redo_restore_exact_control_points(make_window, mouse_for):
    win = make_window()
    mouse = mouse_for(win.canvas)
    before = add_three(win, mouse)
    mouse.drag(HANDLES[2], (0, -50))
    after = win.doc.points.copy()
    assert not np.allclose(after, before)
    win.undo.undo()
    assert np.array_equal(win.doc.points, before)
    win.undo.redo()
    assert np.array_equal(win.doc.points, after)
    for _ in range(4):
        win.undo.undo()
    assert win.doc.handle_count == 0
    np.testing.assert_array_equal(win.doc.points, win.doc.source.rest_points())


def test_adding_a_handle_after_a_drag_bakes_and_does_not_jump(make_window, mouse_for):
    win = make_window()
    mouse = mouse_for(win.canvas)
    add_three(win, mouse)
    mouse.drag(HANDLES[0], (30, 20))
    deformed = win.doc.points.copy()
    mouse.click((200.0, 60.0))
    assert win.doc.handle_count == 4 and win.doc.baked
    assert win.doc.is_identity()
    # the art stays where it was; the text's box (a companion) becomes its affine image
    art = np.repeat(np.array(win.doc.source.spline_roles()) == "art",
                    [len(s.points) for s in win.doc.source.splines])
    np.testing.assert_allclose(win.doc.points[art], deformed[art], atol=1e-6)
    win.undo.undo()  # back to three handles, deformed, on the original drawing
    assert win.doc.handle_count == 3 and not win.doc.baked
    assert np.array_equal(win.doc.points, deformed)


def test_escape_cancels_a_drag(make_window, mouse_for, qtbot):
    win = make_window()
    mouse = mouse_for(win.canvas)
    before = add_three(win, mouse)
    steps = win.undo.count()
    start = mouse.press(HANDLES[0])
    mouse.move_px(start + (50, 30))
    assert not np.allclose(win.doc.points, before)
    qtbot.keyClick(win.canvas, Qt.Key_Escape)
    assert not win.canvas.dragging
    mouse.release_px(start + (50, 30))
    np.testing.assert_array_equal(win.doc.transforms, np.repeat(np.eye(2, 3)[None], 3, 0))
    np.testing.assert_allclose(win.doc.points, before, atol=1e-12)
    assert win.undo.count() == steps


def test_right_click_cancels_a_drag(make_window, mouse_for):
    from PySide6.QtGui import QMouseEvent
    win = make_window()
    mouse = mouse_for(win.canvas)
    add_three(win, mouse)
    start = mouse.press(HANDLES[1])
    mouse.move_px(start + (20, 0))
    mouse.send(QMouseEvent.Type.MouseButtonPress, view=start + (20, 0), button=Qt.RightButton,
               buttons=Qt.LeftButton | Qt.RightButton)
    assert not win.canvas.dragging and win.doc.is_identity()


def test_delete_removes_the_selected_handle(make_window, mouse_for, qtbot):
    win = make_window()
    mouse = mouse_for(win.canvas)
    add_three(win, mouse)
    mouse.click(HANDLES[1])
    assert win.canvas.selected == 1
    qtbot.keyClick(win.canvas, Qt.Key_Delete)
    assert win.doc.handle_count == 2
    np.testing.assert_allclose(win.doc.handles, [HANDLES[0], HANDLES[2]])


def test_joint_tool_changes_a_joint_kind(make_window, mouse_for, qtbot):
    win = make_window()
    mouse = mouse_for(win.canvas)
    add_three(win, mouse)
    win.act_tool_joint.trigger()
    assert win.canvas.tool == "joint" and win.canvas.overlays.badges.isVisible()
    P, kinds, pins, ids = win.canvas.joint_positions()
    # a joint that is not an open end: its kind can be changed
    k = next(i for i, (s, j) in enumerate(ids) if kinds[i] in ("C1", "G1", "A"))
    spline, joint = ids[k]
    with qtbot.waitSignal(win.canvas.jointMenuShown, timeout=2000) as blocker:
        mouse.click(P[k])
    menu = blocker.args[0]
    act = next(a for a in menu.actions() if a.data() == "C0")
    act.trigger()
    menu.close()
    assert win.doc.overrides[(spline, joint)] == Joint("C0", False)
    assert win.doc.operator_ready
    assert win.doc.deformer.joints[spline][joint].kind == "C0"
    pin = next(a for a in win.canvas.show_joint_menu(spline, joint).actions()
               if a.data() == "pinned")
    pin.trigger()
    assert win.doc.deformer.joints[spline][joint].pinned
    win.undo.undo()
    win.undo.undo()
    assert (spline, joint) not in win.doc.overrides


def test_save_and_reload_rig_gives_the_same_deformation(make_window, mouse_for, tmp_path):
    import shutil
    svg = tmp_path / "shell.svg"
    shutil.copy(SAMPLES / "shell.svg", svg)
    win = make_window(svg)
    mouse = mouse_for(win.canvas)
    add_three(win, mouse)
    mouse.drag(HANDLES[0], (25, -15))
    mouse.drag(HANDLES[2], (0, 30), mods=Qt.AltModifier)
    assert not win.undo.isClean()
    rig = tmp_path / "shell.skin.json"
    win.ask_path = lambda *a: str(rig)
    assert win.save_rig(), win.messages
    assert rig.exists() and win.undo.isClean()
    win2 = make_window(rig)
    assert win2.doc.handle_count == 3 and win2.doc.operator_ready
    np.testing.assert_allclose(win2.doc.transforms, win.doc.transforms, atol=1e-12)
    np.testing.assert_allclose(win2.doc.points, win.doc.points, atol=1e-9)


def test_broken_svg_shows_an_error_and_keeps_the_work(make_window, mouse_for, tmp_path):
    win = make_window()
    mouse = mouse_for(win.canvas)
    add_three(win, mouse)
    bad = tmp_path / "broken.svg"
    bad.write_text("<svg xmlns='http://www.w3.org/2000/svg'><path d='M 0 0 L 10 zz'/>")
    shown = []
    win.messageShown.connect(lambda level, text: shown.append((level, text)))
    win.undo.setClean()
    assert not win.open_path(bad)
    assert shown and shown[-1][0] == "error" and "broken.svg" in shown[-1][1]
    assert "broken.svg" in win.statusBar().currentMessage()
    assert win.doc.handle_count == 3 and "shell.svg" in win.windowTitle()


def test_export_never_overwrites_the_input_without_asking(make_window, tmp_path):
    import shutil
    svg = tmp_path / "in.svg"
    shutil.copy(SAMPLES / "shell.svg", svg)
    data = svg.read_bytes()
    win = make_window(svg)
    asked = []
    win.ask = lambda *a: asked.append(a) or QMessageBox.No
    assert not win.export_svg(svg)
    assert asked and svg.read_bytes() == data
    win.ask = lambda *a: QMessageBox.Yes
    assert win.export_svg(svg)


def test_unsaved_changes_prompt_on_close(make_window, mouse_for):
    win = make_window()
    mouse_for(win.canvas).click(HANDLES[0])
    win.ask = lambda *a: QMessageBox.Cancel
    assert not win.close() and win.isVisible()
    win.ask = lambda *a: QMessageBox.Discard
    assert win.close()


def test_recent_files_are_kept_in_temporary_settings(make_window, temp_settings):
    from splineskin.app.panels.settings import recent_files
    make_window(SAMPLES / "shell.svg")
    assert recent_files()[0].endswith("shell.svg")
    assert any(temp_settings.rglob("*.ini"))


def test_inspector_typed_values_set_the_transform(make_window, mouse_for):
    win = make_window()
    mouse = mouse_for(win.canvas)
    add_three(win, mouse)
    mouse.click(HANDLES[0])
    insp = win.inspector
    insp.x.setValue(150.0)
    insp.angle.setValue(90.0)
    insp._edited()
    from splineskin.app.model.values import decompose
    pos, ang, sc = decompose(win.doc.transforms[0], win.doc.handles[0])
    np.testing.assert_allclose(pos, [150.0, 150.0], atol=1e-9)
    assert np.degrees(ang) == pytest.approx(90.0) and sc == pytest.approx(1.0)
    win.undo.undo()
    assert win.doc.is_identity()


def test_settings_change_is_undoable_and_rebuilds(make_window, mouse_for):
    win = make_window()
    add_three(win, mouse_for(win.canvas))
    panel = win.settings_panel
    panel.weights.setCurrentIndex(panel.weights.findData("shepard"))
    assert win.doc.settings.weights == "shepard"
    assert win.doc.operator_ready and win.doc.deformer.field.kind == "shepard"
    win.undo.undo()
    assert win.doc.settings.weights == "bbw" and panel.weights.currentData() == "bbw"


def test_overlays_toggle(make_window, mouse_for):
    win = make_window()
    mouse = mouse_for(win.canvas)
    add_three(win, mouse)
    mouse.drag(HANDLES[0], (30, 0))
    for key, act in win.overlay_actions.items():
        act.trigger()
    c = win.canvas
    assert c.overlays.control.isVisible() and c.overlays.lbs.isVisible() and \
        c.overlays.errors_item.isVisible()
    assert c.overlays.field_item.isVisible()  # handle 0 is selected after the drag
    assert c.overlays.mesh_item.isVisible()   # BBW has a mesh
    assert c.overlays.lbs.path().elementCount() > 0 and c.overlays.errors_item.max_error > 0
    win.grab()  # paints every overlay without error


def test_precompute_runs_in_the_worker_while_the_event_loop_turns(make_window, qtbot,
                                                                   monkeypatch):
    import threading
    from PySide6.QtCore import QTimer
    from splineskin.core import pipeline
    win = make_window(synchronous=False)
    threads = []
    real = pipeline.build

    def build(*a, **k):
        threads.append(threading.get_ident())
        return real(*a, **k)

    monkeypatch.setattr(pipeline, "build", build)
    ticks = []
    timer = QTimer()
    timer.setInterval(5)
    timer.timeout.connect(lambda: ticks.append(1))
    timer.start()
    doc = win.doc
    doc.set_settings(doc.settings.__class__(vertex_budget=6000))
    with qtbot.waitSignal(doc.operatorReady, timeout=120000):
        for p in HANDLES:
            doc.add_handle(p)
        assert doc.busy and not doc.operator_ready
        assert win.progress.isVisible()
    timer.stop()
    assert threads and all(t != threading.get_ident() for t in threads)
    assert len(ticks) >= 3, "the UI thread kept processing events during the precompute"
    assert doc.operator_ready and not win.progress.isVisible()


def test_screenshot_command(tmp_path, qapp, monkeypatch):
    import sys
    from PySide6.QtGui import QImage
    from splineskin.app.shell.main import run_editor
    monkeypatch.setattr(sys, "excepthook", sys.excepthook)
    out = tmp_path / "shot.png"
    assert run_editor(str(SAMPLES / "shell.svg"), screenshot=str(out), size="1100x720") == 0
    img = QImage(str(out))
    assert (img.width(), img.height()) == (1100, 720)
    # the drawing is there: the page is not a single colour
    colors = {img.pixel(x, y) for x in range(100, 700, 7) for y in range(100, 600, 7)}
    assert len(colors) > 5


def test_reference_rig_import_matches_headless_replay(make_window, paper_dir):
    from splineskin.core import pipeline
    from splineskin.core import rig as crig
    ref = paper_dir / "clam-songrun" / "clam-Our-shepard" / "clam-songrun-deformation.json"
    win = make_window(ref)
    assert win.doc.operator_ready, win.messages
    rig = crig.load_rig(ref)
    doc = svgdoc.load(rig.svg_text.encode("utf-8"))
    expected = np.concatenate(pipeline.deform(doc, rig, mode="regular"))
    np.testing.assert_allclose(win.doc.points, expected, atol=1e-9)
    assert not np.allclose(win.doc.points, doc.rest_points())


def _path_points(path) -> np.ndarray:
    return np.array([[path.elementAt(i).x, path.elementAt(i).y]
                     for i in range(path.elementCount())]).reshape(-1, 2)


def _polyline(path, n: int = 400) -> np.ndarray:
    """(q,2,2) segments of a dense polyline through ``path`` (lines as they are, cubics
    sampled at ``n`` steps: far finer than the tolerances compared)."""
    from PySide6.QtGui import QPainterPath
    E = QPainterPath.ElementType
    segs, i, cur = [], 0, None
    t = np.linspace(0.0, 1.0, n + 1)[:, None]
    while i < path.elementCount():
        e = path.elementAt(i)
        p = np.array([e.x, e.y])
        if e.type == E.MoveToElement:
            cur, i = p, i + 1
        elif e.type == E.LineToElement:
            segs.append(np.stack([cur, p])[None])
            cur, i = p, i + 1
        else:
            c1, c2 = (np.array([path.elementAt(i + k).x, path.elementAt(i + k).y])
                      for k in (1, 2))
            q = ((1 - t) ** 3 * cur + 3 * (1 - t) ** 2 * t * p + 3 * (1 - t) * t ** 2 * c1
                 + t ** 3 * c2)
            segs.append(np.stack([q[:-1], q[1:]], axis=1))
            cur, i = c2, i + 3
    return np.concatenate(segs) if segs else np.zeros((0, 2, 2))


def _path_distance(a, b) -> float:
    """How far the curves of path ``a`` reach from those of path ``b`` (one-sided Hausdorff
    distance over dense samples of ``a``, to the segments of ``b``'s polyline)."""
    A, B = _polyline(a, 64), _polyline(b)
    if len(A) == 0 or len(B) == 0:
        return 0.0 if len(A) == len(B) else np.inf
    P = np.concatenate([A[:, 0], A[-1:, 1]])
    s0, d = B[:, 0], B[:, 1] - B[:, 0]
    L2 = np.maximum((d * d).sum(axis=1), 1e-300)
    worst = 0.0
    for chunk in np.array_split(P, max(1, len(P) // 256)):
        t = np.clip(((chunk[:, None] - s0) * d).sum(axis=2) / L2, 0.0, 1.0)
        dist = np.linalg.norm(s0 + t[..., None] * d - chunk[:, None], axis=2).min(axis=1)
        worst = max(worst, float(dist.max()))
    return worst


def test_drag_frames_stay_within_the_tolerance_and_the_release_is_exact(make_window,
                                                                        mouse_for):
    from PySide6.QtGui import QPainter
    from splineskin.app.drag.frames import DRAG_TOL_PX
    win = make_window()
    mouse = mouse_for(win.canvas)
    add_three(win, mouse)
    canvas, doc = win.canvas, win.doc
    start = mouse.press(HANDLES[0])
    for k in range(1, 4):
        mouse.move_px(start + (1.0 * k, 0.5 * k))    # a slow drag: small changes per frame
    exact = canvas.ensure_builder().build(doc.points)
    t = canvas.user_to_view()
    px = float(np.linalg.norm([[t.m11(), t.m12()], [t.m21(), t.m22()]], 2))
    mapped = coarse = 0
    for e, (item, want) in enumerate(zip(canvas.art, exact)):
        drawn = canvas.art_transform(e).map(item.path())
        # the drawn curves (straight ones as lines: dragframes.STRAIGHT_REL) lie within the
        # tolerance of the exact ones, both ways (dense polylines; 1e-3 px of sampling slack)
        assert _path_distance(drawn, want) * px <= DRAG_TOL_PX + 1e-3
        assert _path_distance(want, drawn) * px <= DRAG_TOL_PX + 1e-3
        mapped += not canvas.art_transform(e).isIdentity()
        coarse += drawn.elementCount() < want.elementCount()
    assert mapped > 0, "some elements are drawn by their affine map during the drag"
    assert coarse > 0, "the shell's straight edges are drawn as chords during the drag"
    mouse.release_px(start + (3.0, 1.5))
    exact = canvas.ensure_builder().build(doc.points)
    for e, (item, want) in enumerate(zip(canvas.art, exact)):
        assert canvas.art_transform(e).isIdentity()
        np.testing.assert_allclose(_path_points(item.path()), _path_points(want), atol=1e-9)
    assert canvas.renderHints() & QPainter.Antialiasing
