"""The timeline: keys, scrubbing, undo, the rig file, playback, onion skin, poses, export.

Headless (offscreen) with a synchronous worker; playback is waited on through the document's
``frameChanged`` signal, never slept on.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PySide6.QtCore import Qt

from splineskin.core import rig as crig
from splineskin.core.anim.solve import solve_frames
from splineskin.core.geometry import affine

HANDLES = [(120.0, 150.0), (280.0, 150.0), (200.0, 300.0)]


def rigged(make_window):
    win = make_window()
    win.doc.add_handles(HANDLES)
    assert win.doc.operator_ready, win.messages
    win.undo.clear()
    return win


def two_keys(win, mouse):
    """Key at 0 (rest), then at frame 10 with handle 0 dragged 60 px right."""
    d, tl = win.doc, win.timeline
    assert not tl.isVisible()               # hidden until there is an animation
    tl.set_key()
    assert tl.isVisible()
    tl.scrub(10)
    mouse.drag(HANDLES[0], (60, 0), steps=4)
    assert d.transforms[0, 0, 2] > 1
    tl.set_key()
    assert d.key_frames() == [0, 10]
    return d.transforms.copy()


def test_scrub_gives_the_core_pose_and_the_solved_art(make_window, mouse_for):
    win = rigged(make_window)
    d = win.doc
    key10 = two_keys(win, mouse_for(win.canvas))
    win.timeline.scrub(5)
    want = d.animation.poses_at([5], d.handles)[0]
    np.testing.assert_allclose(d.transforms, want, atol=1e-12)
    assert 0 < d.transforms[0, 0, 2] < key10[0, 0, 2]          # on its way
    X = solve_frames(d.deformer, want[None])[0]
    np.testing.assert_allclose(d.points, X, atol=1e-9)
    # what the canvas draws is those points: the first art item starts at its first point
    e0 = int(d.element_of_spline[0])
    start = win.canvas.art[e0].path().elementAt(0)
    np.testing.assert_allclose([start.x, start.y], X[d.offsets[0], 0], atol=1e-9)
    # the handle item sits where the pose puts the handle
    h = win.canvas._handles[0].pos()
    np.testing.assert_allclose([h.x(), h.y()], affine.apply(want[0], [HANDLES[0]])[0], atol=1e-9)


def test_delete_key_undo_redo(make_window, mouse_for):
    win = rigged(make_window)
    d, tl = win.doc, win.timeline
    key10 = two_keys(win, mouse_for(win.canvas))
    tl.scrub(10)
    tl.delete_key()
    assert d.key_frames() == [0]
    np.testing.assert_allclose(d.transforms, d.animation.keys[0].transforms)  # holds key 0
    win.undo.undo()
    assert d.key_frames() == [0, 10]
    np.testing.assert_allclose(d.transforms, key10, atol=1e-12)
    win.undo.redo()
    assert d.key_frames() == [0]
    while win.undo.canUndo():
        win.undo.undo()
    assert d.animation is None or not d.animation.keys
    win.undo.redo()
    assert d.key_frames() == [0]


def test_ease_and_timing_are_undoable(make_window, mouse_for):
    win = rigged(make_window)
    d, tl = win.doc, win.timeline
    two_keys(win, mouse_for(win.canvas))
    tl.scrub(0)
    tl.ease.setCurrentText("hold")
    assert d.animation.key_at(0).ease == "hold"
    tl.scrub(5)
    np.testing.assert_allclose(d.transforms, d.animation.keys[0].transforms)   # held
    tl.frames.setValue(60)
    tl.frames.setValue(72)
    assert d.frames == 72
    win.undo.undo()                     # the two spin steps are one undo step
    assert d.frames == 48
    tl.frames.setValue(5)               # a key sits at 10: the box stops at 11
    assert d.frames == 11 and d.key_frames() == [0, 10]
    tl.set_frames(8)                    # asked directly: refused in one line
    assert d.frames == 11 and win.messages[-1][0] == "error"


def test_save_rig_reload_restores_keys_and_poses(make_window, mouse_for, tmp_path):
    import shutil
    svg = tmp_path / "shell.svg"
    shutil.copy(Path(__file__).resolve().parents[2] / "sample_svgs" / "shell.svg", svg)
    win = make_window(svg)
    win.doc.add_handles(HANDLES)
    key10 = two_keys(win, mouse_for(win.canvas))
    win.timeline.poses.save_pose("reach")
    rig_file = tmp_path / "shell.skin.json"
    assert win._write_rig(rig_file), win.messages
    assert crig.load_rig(rig_file).animation.keys[1].frame == 10
    other = make_window(None)
    assert other.open_path(rig_file, confirm=False), other.messages
    d = other.doc
    assert d.key_frames() == [0, 10] and list(d.animation.poses) == ["reach"]
    assert other.timeline.isVisible()               # a rig with keys opens the timeline
    np.testing.assert_allclose(d.animation.key_at(10).transforms, key10, atol=1e-12)
    other.timeline.scrub(10)
    np.testing.assert_allclose(d.transforms, key10, atol=1e-12)


def test_adding_a_handle_on_a_bent_frame_keeps_each_handle_on_its_path(make_window, mouse_for):
    win = rigged(make_window)
    d = win.doc
    two_keys(win, mouse_for(win.canvas))
    d.set_frame(5)
    path = d.animation.poses_at(np.arange(11), d.handles)
    before = np.einsum("fkij,kj->fki", path[..., :2], d.handles) + path[..., 2]
    d.add_handle([200.0, 200.0])                # bakes frame 5's pose as the new rest
    assert all(k.transforms.shape == (4, 2, 3) for k in d.animation.keys)
    path = d.animation.poses_at(np.arange(11), d.handles)
    after = np.einsum("fkij,kj->fki", path[..., :2], d.handles) + path[..., 2]
    np.testing.assert_allclose(after[:, :3][[0, 10]], before[[0, 10]], atol=1e-9)
    np.testing.assert_allclose(after[:, 3], np.broadcast_to([200.0, 200.0], (11, 2)), atol=1e-9)
    win.undo.clear()
    d.remove_handle(3)
    assert all(k.transforms.shape == (3, 2, 3) for k in d.animation.keys)


def ready_to_play(make_window, mouse_for, loop: bool, start: int):
    """Two keys, 12 frames at 240 fps, looping or not, the cursor at ``start``."""
    win = rigged(make_window)
    tl = win.timeline
    two_keys(win, mouse_for(win.canvas))
    tl.frames.setValue(12)
    tl.fps.setValue(240)
    tl.act_loop.setChecked(loop)
    tl.set_loop(loop)
    tl.scrub(start)
    return win, win.doc, tl


def test_play_with_loop_reaches_the_end_and_wraps(make_window, mouse_for, qtbot):
    win, d, tl = ready_to_play(make_window, mouse_for, True, 8)
    with qtbot.waitSignal(d.frameChanged, timeout=5000, check_params_cb=lambda f: f == 11):
        tl.toggle_play()
    with qtbot.waitSignal(d.frameChanged, timeout=5000, check_params_cb=lambda f: f == 0):
        pass
    assert tl.player.playing
    tl.toggle_play()
    assert not tl.player.playing


def test_play_without_loop_stops_at_the_end(make_window, mouse_for, qtbot):
    win, d, tl = ready_to_play(make_window, mouse_for, False, 9)
    tl.toggle_play()
    qtbot.waitUntil(lambda: not tl.player.playing, timeout=5000)
    assert d.frame == 11


def test_space_tap_on_the_canvas_plays_and_pauses(make_window, mouse_for, qtbot):
    win = rigged(make_window)
    two_keys(win, mouse_for(win.canvas))
    qtbot.keyClick(win.canvas, Qt.Key_Space)
    assert win.timeline.player.playing
    qtbot.keyClick(win.canvas, Qt.Key_Space)
    assert not win.timeline.player.playing


def test_onion_skin_toggle(make_window, mouse_for):
    win = rigged(make_window)
    d = win.doc
    win.set_onion(True)
    assert win.onion.visible_items() == []             # no keys: nothing to show
    two_keys(win, mouse_for(win.canvas))
    win.timeline.scrub(5)
    before, after = win.onion.items
    assert before.isVisible() and after.isVisible()
    assert before.zValue() < win.canvas.root.zValue()       # under the art
    assert before.parentItem() is None and \
        win.canvas.art[0].parentItem().parentItem() is win.canvas.root   # (its drag cluster)
    T4 = d.animation.poses_at([4], d.handles)[0]
    X4 = solve_frames(d.deformer, T4[None])[0]
    first = before.path().elementAt(0)
    np.testing.assert_allclose([first.x, first.y], X4[0, 0], atol=1e-9)
    win.timeline.scrub(0)
    assert win.onion.visible_items() == [after]         # no frame before 0
    win.act_onion.trigger()                              # View ▸ Onion Skin off
    assert win.onion.visible_items() == [] and not win.timeline.onion.isChecked()
    win.timeline.onion.setChecked(True)                  # the dock's box turns it back on
    assert win.act_onion.isChecked() and win.onion.visible_items() == [after]


def test_poses_save_apply_rename_delete(make_window, mouse_for):
    win = rigged(make_window)
    d, panel = win.doc, win.timeline.poses
    mouse = mouse_for(win.canvas)
    mouse.drag(HANDLES[1], (0, 50), steps=3)
    bent = d.transforms.copy()
    panel.ask_name = lambda title, default: "bent"
    panel.save_pose()
    assert panel.names() == ["bent"]
    np.testing.assert_allclose(d.transforms, bent)         # saving moves nothing
    win.reset_pose()
    assert d.is_identity()
    panel.list.setCurrentRow(0)
    panel.apply_selected()
    np.testing.assert_allclose(d.transforms, bent, atol=1e-12)
    win.undo.undo()                                       # applying is one undo step
    assert d.is_identity()
    panel.rename_selected("arched")
    assert panel.names() == ["arched"]
    panel.list.setCurrentRow(0)
    panel.delete_selected()
    assert panel.names() == []
    win.undo.undo()
    assert panel.names() == ["arched"]


def test_set_key_without_handles_is_one_line(make_window):
    win = make_window()
    win.timeline.set_key()
    level, text = win.messages[-1]
    assert level == "error" and "handles" in text and "\n" not in text


# the shell's caption is text, which the Lottie export announces it leaves out (a
# LottieDropWarning: shown by the editor's warning routing, an error under pytest's filter)
@pytest.mark.filterwarnings("ignore::splineskin.core.anim.lottiedrops.LottieDropWarning")
@pytest.mark.parametrize("name, magic", [("shell-anim.svg", b"<animate"),
                                         ("shell-anim.json", b'"layers"')])
def test_export_animation_writes_a_file(make_window, mouse_for, tmp_path, name, magic):
    win = rigged(make_window)
    two_keys(win, mouse_for(win.canvas))
    win.timeline.frames.setValue(12)
    out = tmp_path / name
    asked = []
    win.ask_path = lambda kind, caption, start, filters: asked.append(filters) or str(out)
    assert win.export_animation_dialog(), win.messages
    assert "Lottie" in asked[0] and "*.gif" in asked[0]       # core's formats in the dialog
    assert out.is_file() and magic in out.read_bytes()[:4000] + out.read_bytes()[-4000:]
    level, text = win.messages[-1]
    assert level == "info" and out.name in text and "12 frames" in text
    assert not win.exporter.running and not win.progress.isVisible()


def test_export_animation_failure_is_one_line(make_window, mouse_for, tmp_path):
    win = rigged(make_window)
    two_keys(win, mouse_for(win.canvas))
    assert win.export_animation(tmp_path / "missing" / "deeper" / "x.gif") or True
    level, text = win.messages[-1]
    assert level == "error" and "\n" not in text and "Traceback" not in text


def test_a_name_without_extension_is_a_folder_of_frames():
    from splineskin.app.animation.export import target
    assert target("/tmp/out/anim") == "/tmp/out/anim/"
    assert target("/tmp/out/anim.GIF") == "/tmp/out/anim.GIF"
    assert target("/tmp/out/") == "/tmp/out/"


def test_export_animation_without_keys_says_why(make_window, tmp_path):
    win = rigged(make_window)
    assert not win.export_animation(tmp_path / "x.svg")
    level, text = win.messages[-1]
    assert level == "error" and "\n" not in text


def test_dragging_a_key_diamond_retimes_the_key(make_window, mouse_for, qtbot):
    from PySide6.QtCore import QPoint
    from splineskin.app.animation.timeline import ROW_PX, RULER_PX
    win = rigged(make_window)
    d, view = win.doc, win.timeline.view
    key10 = two_keys(win, mouse_for(win.canvas))
    view.resize(800, 120)
    y = RULER_PX + ROW_PX // 2
    start, end = QPoint(round(view.x_of(10)), y), QPoint(round(view.x_of(20)), y)
    with qtbot.waitSignal(view.keyMoved, timeout=2000) as moved:
        qtbot.mousePress(view, Qt.LeftButton, pos=start)
        qtbot.mouseMove(view, QPoint(round(view.x_of(15)), y))
        qtbot.mouseMove(view, end)
        qtbot.mouseRelease(view, Qt.LeftButton, pos=end)
    assert moved.args == [10, 20]
    assert d.key_frames() == [0, 20] and d.frame == 20
    np.testing.assert_allclose(d.animation.key_at(20).transforms, key10)
    win.undo.undo()
    assert d.key_frames() == [0, 10]
    # onto another key: refused with one line, nothing changes
    win.timeline.move_key(10, 0)
    assert d.key_frames() == [0, 10]
    assert "already has a key" in win.messages[-1][1]
