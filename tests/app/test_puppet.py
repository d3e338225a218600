"""Puppet pins in the editor (automatic rotations): real mouse events, offscreen.

On ``sample_svgs/legs.svg`` with pins on both hips and both feet, the issue's swing: the left
foot's pin dragged along the arc of a 30° turn about the left hip."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from PySide6.QtCore import Qt

from splineskin.core.geometry.compare import region_distortion

SAMPLES = Path(__file__).resolve().parents[2] / "sample_svgs"
PINS = [(142.0, 140.0), (237.0, 140.0), (237.0, 470.0), (142.0, 470.0)]
FOOT_TARGET = np.array([307.0, 425.8])
LEFT_SHIN = (90, 300, 192, 430)


def legs(make_window, mouse_for, rotations="auto"):
    win = make_window(SAMPLES / "legs.svg", rotations=None if rotations == "auto" else rotations)
    mouse = mouse_for(win.canvas)
    for p in PINS:
        mouse.click(p)
    assert win.doc.handle_count == 4 and win.doc.operator_ready, win.messages
    return win, mouse


def drag_to(win, mouse, start, target, steps=12, mods=None):
    """Drag the handle at ``start`` so that its point lands on ``target`` (user units)."""
    a = mouse.press(start, mods)
    b = mouse.view_pos(target)
    for k in range(1, steps + 1):
        mouse.move_px(a + (b - a) * k / steps, mods)
    mouse.release_px(b, mods)


def test_new_drawings_start_in_automatic_and_the_puppet_is_ready(make_window, mouse_for):
    win, _ = legs(make_window, mouse_for)
    assert win.doc.settings.rotations == "auto"
    assert win.doc.kinds == ("pin",) * 4
    assert win.doc.puppet.ready()   # synchronous worker: built with the operator


def test_swinging_a_foot_bends_the_leg_and_the_other_pins_stay(make_window, mouse_for):
    win, mouse = legs(make_window, mouse_for)
    doc = win.doc
    rest = doc.points.copy()
    drag_to(win, mouse, PINS[3], FOOT_TARGET)
    P = doc.handle_positions()
    np.testing.assert_allclose(P[:3], PINS[:3], atol=1e-6)      # the still pins stay put
    np.testing.assert_allclose(P[3], FOOT_TARGET, atol=0.05 * 5)  # the dragged pin follows
    A = doc.transforms[3, :, :2]
    assert np.degrees(np.arctan2(A[1, 0], A[0, 0])) < -20, "the foot turns with the swing"
    dist, turn = region_distortion(rest, doc.points, LEFT_SHIN)
    assert dist <= 0.06 and turn <= -20, (dist, turn)
    assert win.undo.count() == 5, "the whole drag is one undo step"
    after = doc.points.copy()
    win.undo.undo()
    assert np.array_equal(doc.points, rest)
    assert np.array_equal(doc.transforms, np.repeat(np.eye(2, 3)[None], 4, axis=0))
    win.undo.redo()
    np.testing.assert_allclose(doc.points, after, atol=1e-12)


def test_manual_rotations_only_translate_the_dragged_handle(make_window, mouse_for):
    win, mouse = legs(make_window, mouse_for, rotations="manual")
    drag_to(win, mouse, PINS[3], FOOT_TARGET)
    T = win.doc.transforms
    np.testing.assert_allclose(T[:3], np.repeat(np.eye(2, 3)[None], 3, axis=0))
    np.testing.assert_allclose(T[3, :, :2], np.eye(2))


def test_escape_puts_the_whole_pose_back(make_window, mouse_for, qtbot):
    win, mouse = legs(make_window, mouse_for)
    before = win.doc.points.copy()
    a = mouse.press(PINS[3])
    mouse.move_px(a + np.array([60.0, -20.0]))
    assert not np.allclose(win.doc.points, before)
    qtbot.keyClick(win.canvas.viewport(), Qt.Key_Escape)
    assert np.array_equal(win.doc.transforms, np.repeat(np.eye(2, 3)[None], 4, axis=0))
    np.testing.assert_allclose(win.doc.points, before, atol=1e-9)
    assert win.undo.count() == 4


def test_rotating_a_pin_makes_it_posed_and_auto_rotate_makes_it_a_pin(make_window, mouse_for):
    win, mouse = legs(make_window, mouse_for)
    doc = win.doc
    mouse.drag(PINS[3], (40, 0), steps=4, mods=Qt.AltModifier)
    assert doc.kinds[3] == "posed"
    A = doc.transforms[3, :, :2]
    assert np.degrees(np.arctan2(A[1, 0], A[0, 0])) == pytest.approx(0.5 * 40, abs=1e-6)
    count = win.undo.count()
    win.canvas.select(3)
    win.inspector.auto_rotate.click()
    assert doc.kinds[3] == "pin" and win.undo.count() == count + 1
    win.undo.undo()
    assert doc.kinds[3] == "posed"
    win.undo.undo()            # the rotation and the kind it gave, one step
    assert doc.kinds == ("pin",) * 4


def test_the_handle_menu_makes_starch(make_window, mouse_for):
    win, mouse = legs(make_window, mouse_for)
    menus = []
    win.canvas.gestures.kindChosen.connect(menus.append)
    from PySide6.QtGui import QMouseEvent
    mouse.send(QMouseEvent.Type.MouseButtonPress, PINS[1], button=Qt.RightButton,
               buttons=Qt.RightButton)
    menu = win.canvas.gestures.handle_menu
    assert menu is not None
    act = next(a for a in menu.actions() if a.data() == "starch")
    act.trigger()
    menu.close()
    assert menus == ["starch"] and win.doc.kinds[1] == "starch"


def test_a_pin_added_on_a_posed_drawing_keeps_the_rest_and_lands_on_the_click(make_window,
                                                                             mouse_for):
    win, mouse = legs(make_window, mouse_for)
    doc = win.doc
    drag_to(win, mouse, PINS[3], FOOT_TARGET)
    source = doc.source
    click = (doc.handle_positions()[3] + doc.handle_positions()[0]) / 2   # on the bent leg
    mouse.click(click)
    assert doc.handle_count == 5 and doc.source is source and not doc.baked
    np.testing.assert_allclose(doc.handle_positions()[4], click, atol=1e-6)
    assert doc.kinds[4] == "pin"


def test_the_saved_rig_says_auto_with_kinds_and_the_solved_pose(make_window, mouse_for,
                                                                tmp_path):
    win, mouse = legs(make_window, mouse_for)
    drag_to(win, mouse, PINS[3], FOOT_TARGET)
    mouse.drag(PINS[1], (20, 0), steps=2, mods=Qt.AltModifier)
    path = tmp_path / "legs.skin.json"
    win.ask_path = lambda *a: str(path)
    assert win.save_rig(), win.messages
    data = json.loads(path.read_text())
    assert data["rotations"] == "auto"
    assert [h["kind"] for h in data["handles"]] == ["pin", "posed", "pin", "pin"]
    T = np.array([h["transform"] for h in data["handles"]], float)
    np.testing.assert_allclose(T, win.doc.transforms.transpose(0, 2, 1).reshape(4, 6), atol=1e-9)
    win2 = make_window(path, rotations="manual")    # a rig opens in its own mode, with its kinds and pose
    assert win2.doc.settings.rotations == "auto" and win2.doc.kinds == win.doc.kinds
    np.testing.assert_allclose(win2.doc.points, win.doc.points, atol=1e-6)
