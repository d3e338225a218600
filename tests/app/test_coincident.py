"""Handles that coincide (issue 27, point 5): a rest move stops short of another handle, a
weights failure is said on the canvas and in the status bar (once in the Problems dock, never
in a box) and the drawing stays draggable."""
from __future__ import annotations

import numpy as np
from PySide6.QtCore import Qt

from splineskin.app.model import commands
from splineskin.core.weights.fields import min_handle_distance


def _with_handles(win, points):
    for p in points:
        win.undo.push(commands.AddHandleCommand(win.doc, p))
    assert win.doc.operator_ready, win.messages


def _drags(win, mouse, index) -> bool:
    """Drag handle ``index`` by 30 px: does the art move?"""
    before = win.doc.points.copy()
    mouse.drag(win.doc.handles[index], (30, 20))
    moved = not np.allclose(win.doc.points, before)
    win.undo.undo()
    return moved


def test_ctrl_drag_onto_another_handle_stops_short(make_window, mouse_for):
    win = make_window()
    _with_handles(win, [[200.0, 150.0], [300.0, 220.0], [250.0, 320.0]])
    d, mouse = win.doc, mouse_for(win.canvas)
    start = mouse.view_pos(d.handles[1])
    delta = mouse.view_pos(d.handles[0]) - start        # right onto handle 0
    mouse.drag(d.handles[1], delta, steps=6, mods=Qt.ControlModifier)
    gap = float(np.hypot(*(d.handles[1] - d.handles[0])))
    tol = min_handle_distance(d.handles, d.source.rest_points().reshape(-1, 2))
    assert tol < gap < 10 * tol                          # stopped at the minimum distance
    assert win.undo.count() == 4                        # the move is one undo step
    assert d.operator_ready and d.note == ""             # the weights were computed
    assert "stopped next to handle 1" in win.note.text()  # said on the canvas …
    assert any("stopped next to handle 1" in t for _, t in win.messages)   # … and the bar
    assert _drags(win, mouse, 0) and _drags(win, mouse, 2)
    win.undo.undo()                                     # the rest move undone
    assert float(np.hypot(*(d.handles[1] - d.handles[0]))) > 50


def test_a_weights_failure_is_said_once_and_the_drawing_still_drags(make_window, mouse_for):
    win = make_window()
    _with_handles(win, [[200.0, 150.0], [300.0, 220.0], [250.0, 320.0]])
    d, mouse = win.doc, mouse_for(win.canvas)
    H = d.handles.copy()
    H[2] = H[1] + 1e-4                                  # two handles land on each other
    for k in range(3):                                  # and later edits keep the cause
        d.set_handles(H, d.transforms, d.kinds)
        H[0] += 1.0
    assert not d.operator_ready
    assert d.note.startswith("weights not computed: handles 1 and 2")
    assert "does not deform" in win.note.text() and "handles 1 and 2" in win.note.text()
    assert "weights not computed" in win.lbl_stats.text()
    failures = [(lvl, t) for lvl, t in win.messages if "failed" in t]
    assert [lvl for lvl, _ in failures] == ["warning"]   # one line, no error box
    assert win.reporter.boxes == []
    assert _drags(win, mouse, 0)                        # the last operator still drags it
    H[2] = [250.0, 320.0]
    d.set_handles(H, d.transforms, d.kinds)             # the cause is gone: so is the note
    assert d.operator_ready and win.note.text() == ""
