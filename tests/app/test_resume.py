"""Deformed files stay editable in the editor: an export carries its rig, opening it resumes."""
from __future__ import annotations

from pathlib import Path

import numpy as np

SAMPLES = Path(__file__).resolve().parents[2] / "sample_svgs"
HANDLES = [(120.0, 150.0), (280.0, 150.0), (200.0, 300.0)]


def posed_window(make_window, mouse_for):
    win = make_window(rotations=None)
    mouse = mouse_for(win.canvas)
    for p in HANDLES:
        mouse.click(p)
    mouse.drag(HANDLES[2], (30, -40), steps=4)
    assert win.doc.operator_ready and not win.doc.is_identity()
    return win


def test_an_export_reopens_on_its_rest_drawing_and_pose(make_window, mouse_for, tmp_path):
    win = posed_window(make_window, mouse_for)
    out = tmp_path / "bent.svg"
    assert win.export_svg(out), win.messages
    assert b"splineskin:rig" in out.read_bytes()
    again = make_window(out, rotations=None)
    doc = again.doc
    assert doc.handle_count == 3 and doc.settings.rotations == "auto"
    np.testing.assert_allclose(doc.handles, win.doc.handles, atol=1e-9)
    np.testing.assert_allclose(doc.transforms, win.doc.transforms, atol=1e-9)
    # the rest drawing comes back exactly, and the pose gives the same curves
    np.testing.assert_allclose(doc.source.rest_points(), win.doc.source.rest_points(), atol=1e-9)
    np.testing.assert_allclose(doc.points, win.doc.points, atol=1e-6)
    assert any("embedded rig" in text for _, text in again.messages)


def test_export_plain_svg_leaves_the_rig_out(make_window, mouse_for, tmp_path):
    win = posed_window(make_window, mouse_for)
    out = tmp_path / "plain.svg"
    win.ask_path = lambda *a: str(out)
    assert win.export_plain_dialog(), win.messages
    assert b"splineskin" not in out.read_bytes()
    again = make_window(out)
    assert again.doc.handle_count == 0


def test_a_drawing_without_handles_exports_no_metadata(make_window, tmp_path):
    win = make_window()
    out = tmp_path / "same.svg"
    assert win.export_svg(out), win.messages
    assert out.read_bytes() == (SAMPLES / "shell.svg").read_bytes()
