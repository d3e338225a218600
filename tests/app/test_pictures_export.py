"""The editor's export and exact view bend pictures as the command line does."""
from __future__ import annotations

from pathlib import Path

from tests.app.test_live_pictures import pin_three

SAMPLES = Path(__file__).resolve().parents[2] / "sample_svgs"


def pinned_picture(make_window, mouse_for):
    """The picture sample with three handles; returns the window and a drag of the third."""
    win = make_window(SAMPLES / "picture.svg")
    mouse, third = pin_three(win, mouse_for, ((0.2, 0.2), (0.8, 0.2), (0.5, 0.8)))
    return win, lambda: mouse.drag(third, (60, -40), steps=4)


def test_an_exported_picture_follows_the_bend(make_window, mouse_for, tmp_path):
    win, bend = pinned_picture(make_window, mouse_for)
    bend()
    out = tmp_path / "bent.svg"
    assert win.export_svg(out), win.messages
    data = out.read_bytes()
    assert b"data:image/png;base64," in data       # the picture was resampled, not moved
    assert win.export_svg(tmp_path / "plain.svg", plain=True)
    assert b"data:image/png;base64," in (tmp_path / "plain.svg").read_bytes()


def test_the_exact_view_draws_the_bent_picture(make_window, mouse_for, qtbot):
    win, bend = pinned_picture(make_window, mouse_for)
    with qtbot.waitSignal(win.canvas.exactShown, timeout=60_000):
        bend()
    assert b"data:image/png;base64," in win.canvas.exact.data
