"""Autosave and recovery (app/shell/recovery.py): a change leads to a copy within the delay,
the copy is a rig naming the drawing, a clean close removes it, a session that is gone has its
copy offered and restored, two windows keep two copies."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from splineskin.app.model import commands
from splineskin.app.shell import recovery
from splineskin.core import rig as crig

SAMPLES = Path(__file__).resolve().parents[2] / "sample_svgs"


def _pose(win) -> None:
    """Add a handle on the art and move it (two undo steps)."""
    d = win.doc
    for p in ([200.0, 150.0], [260.0, 200.0]):
        win.undo.push(commands.AddHandleCommand(d, p))
    T2 = d.transforms.copy()
    T2[1, :, 2] = (12.0, -7.0)
    win.undo.push(commands.SetAllTransformsCommand(d, T2, "Move"))


def test_folder_follows_xdg_state_home(temp_state):
    assert recovery.recovery_folder() == temp_state


def test_a_change_leads_to_a_valid_rig_naming_the_drawing(make_window, qtbot, temp_state):
    win = make_window()
    with qtbot.waitSignal(win.recovery.written, timeout=5000) as blocker:
        _pose(win)
    path = blocker.args[0]
    assert path == str(win.recovery.path) and win.recovery.path.parent == temp_state
    rig = crig.load_rig(path)                  # a valid rig of our format
    assert len(rig.handles) == 2
    np.testing.assert_allclose(rig.transforms(), win.doc.transforms)
    assert rig.source["sha256"] == win.doc.source.sha256
    info = json.loads(win.recovery.path.read_text())["recovery"]
    assert info["drawing"] == "shell.svg" and info["path"] == str((SAMPLES / "shell.svg").resolve())


def test_clean_close_removes_the_copy(make_window, qtbot, temp_state):
    win = make_window()
    with qtbot.waitSignal(win.recovery.written, timeout=5000):
        _pose(win)
    assert win.recovery.path.exists()
    win.undo.setClean()
    win.close()
    assert not list(temp_state.glob("session-*"))


def test_a_leftover_copy_is_offered_and_restores_the_pose(make_window, qtbot, temp_state):
    a = make_window()
    with qtbot.waitSignal(a.recovery.written, timeout=5000):
        _pose(a)
    T, H, copy = a.doc.transforms.copy(), a.doc.handles.copy(), a.recovery.path
    b = make_window()
    assert b.recovery.leftovers() == []        # a's session is alive: its copy is not offered
    a.recovery.abandon()                       # as a kill -9 would: the copy stays, unlocked
    offered = b.recovery.offer()
    assert offered == [copy]
    assert b.recovery.accept()
    np.testing.assert_allclose(b.doc.handles, H)
    np.testing.assert_allclose(b.doc.transforms, T)
    assert b.isWindowModified() and not b.undo.isClean()
    assert not copy.exists()                   # restored: the old copy is gone
    assert any("restored shell.svg" in text for _, text in b.messages)
    # the restored work is b's session now: it has its own copy
    with qtbot.waitSignal(b.recovery.written, timeout=5000):
        b.recovery.changed()
    assert b.recovery.path.exists()


def test_decline_discards_the_copy(make_window, qtbot, temp_state):
    a = make_window()
    with qtbot.waitSignal(a.recovery.written, timeout=5000):
        _pose(a)
    a.recovery.abandon()
    b = make_window()
    assert b.recovery.offer() == [a.recovery.path]
    b.recovery.decline()
    assert not a.recovery.path.exists() and b.recovery.leftovers() == []


def test_two_windows_keep_two_copies(make_window, qtbot, temp_state):
    a, b = make_window(), make_window()
    with qtbot.waitSignal(a.recovery.written, timeout=5000):
        _pose(a)
    with qtbot.waitSignal(b.recovery.written, timeout=5000):
        _pose(b)
        b.undo.push(commands.SetAllTransformsCommand(
            b.doc, np.repeat(np.eye(2, 3)[None], 2, axis=0), "Reset"))
    assert a.recovery.path != b.recovery.path
    copies = sorted(temp_state.glob("session-*.skin.json"))
    assert copies == sorted([a.recovery.path, b.recovery.path])
    ta = crig.load_rig(a.recovery.path).transforms()
    tb = crig.load_rig(b.recovery.path).transforms()
    assert not np.allclose(ta, tb)


def test_a_baked_or_embedded_drawing_is_kept_beside_the_copy(make_window, qtbot, temp_state):
    a = make_window()
    a.doc.path = None                          # e.g. the SVG a reference rig carried
    with qtbot.waitSignal(a.recovery.written, timeout=5000):
        _pose(a)
    rest = a.recovery.path.with_name(a.recovery.path.name.replace(".skin.json", "-rest.svg"))
    assert rest.read_bytes() == a.doc.source.source
    a.recovery.abandon()
    b = make_window()
    b.recovery.offer()
    assert b.recovery.accept()
    assert b.doc.source.sha256 == a.doc.source.sha256
    np.testing.assert_allclose(b.doc.transforms, a.doc.transforms)
