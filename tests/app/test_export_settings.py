"""File ▸ Export Settings: the picture resolution and text as outlines reach every export and
the exact view; Cancel changes nothing; the menu's Text as Outlines is the same state.

The resolution is checked on the written ``<image>`` itself: a warped picture is drawn at
``dpi / 96`` pixels per unit of the page, so its PNG's width is its box's width on the page
(``width`` × the length of its ``transform``'s first column) times ``dpi / 96``, to within the
writer's rounding of ``width``.
"""
from __future__ import annotations

import base64
import re
import struct
from pathlib import Path

import numpy as np
import pytest
from PySide6.QtCore import Qt

from splineskin.app.model.values import ExportSettings
from splineskin.app.panels.settings import app_settings, stored_export_settings
from splineskin.core.errors import SvgError
from splineskin.core.geometry import affine
from splineskin.core.svg.transform import parse_transform

SAMPLES = Path(__file__).resolve().parents[2] / "sample_svgs"
IMAGE_RE = re.compile(rb"<image\b[^>]*>")


def warped_picture(data: bytes) -> tuple[int, float]:
    """(PNG width in pixels, the box's width on the page) of the one warped ``<image>``."""
    tags = IMAGE_RE.findall(data)
    assert len(tags) == 1, tags
    attrs = dict(re.findall(rb'([\w:-]+)="([^"]*)"', tags[0]))
    href = attrs[b"xlink:href"] if b"xlink:href" in attrs else attrs[b"href"]
    assert href.startswith(b"data:image/png;base64,"), href[:40]   # resampled, not moved
    png = base64.b64decode(href.split(b",", 1)[1])
    width_px = struct.unpack(">I", png[16:20])[0]              # IHDR width
    M = parse_transform(attrs.get(b"transform", b"").decode())
    return width_px, float(attrs[b"width"]) * float(np.hypot(*M[:, 0]))


def assert_drawn_at(data: bytes, dpi: float) -> None:
    px, page = warped_picture(data)
    assert px == pytest.approx(page * dpi / 96.0, abs=1.0), (px, page, dpi)


def bent_picture(make_window):
    """sample_svgs/picture.svg posed by picture.skin.json (three handles, the third turned:
    the picture bends)."""
    win = make_window(SAMPLES / "picture.svg")
    assert win.load_rig_onto_current(SAMPLES / "picture.skin.json"), win.messages
    assert win.doc.operator_ready and not win.doc.is_identity(), win.messages
    return win


def choose_dpi_by_keyboard(qtbot, dialog, dpi: int) -> None:
    """Alt+P switches to a fixed resolution, the spin box takes the digits, Enter is OK."""
    dialog.activateWindow()            # (offscreen has no window manager to activate it)
    qtbot.waitUntil(dialog.isActiveWindow)
    assert dialog.focusWidget() is dialog.own            # the keyboard starts on the choice
    with qtbot.waitSignal(dialog.fixed.toggled, timeout=5_000):   # (a mnemonic clicks later)
        qtbot.keyClick(dialog.own, Qt.Key_P, Qt.AltModifier)
    assert dialog.fixed.isChecked() and dialog.dpi.isEnabled()
    dialog.dpi.setFocus()
    dialog.dpi.selectAll()
    qtbot.keyClicks(dialog.dpi, str(dpi))
    with qtbot.waitSignal(dialog.accepted, timeout=5_000):
        qtbot.keyClick(dialog.dpi, Qt.Key_Return)


def test_the_dialog_sets_the_dpi_of_the_exported_pictures(make_window, qtbot, tmp_path):
    win = bent_picture(make_window)
    own = tmp_path / "own.svg"
    assert win.export_svg(own), win.messages
    choose_dpi_by_keyboard(qtbot, win.export_settings_dialog(), 288)
    assert win.export_prefs.value == ExportSettings(image_dpi=288.0)
    fine = tmp_path / "fine.svg"
    assert win.export_svg(fine, plain=True), win.messages
    assert_drawn_at(fine.read_bytes(), 288)
    assert warped_picture(fine.read_bytes())[0] > 2 * warped_picture(own.read_bytes())[0]
    assert win.save_drawing_as(tmp_path / "saved.svg"), win.messages   # the same for a save
    assert_drawn_at((tmp_path / "saved.svg").read_bytes(), 288)


def test_the_spin_box_takes_only_what_image_dpi_accepts(make_window, qtbot):
    win = make_window(SAMPLES / "picture.svg")
    dialog = win.export_settings_dialog()
    assert not dialog.dpi.isEnabled() and dialog.dpi.value() == 96   # off, 96 once on
    dialog.fixed.setChecked(True)
    for typed, shown in (("0", 96), ("20000", 2000), ("10001", 1000)):
        dialog.dpi.selectAll()
        qtbot.keyClicks(dialog.dpi, typed)       # a digit that leaves the range is refused
        dialog.dpi.interpretText()
        assert dialog.dpi.value() == shown, typed
    dialog.dpi.setValue(50_000)
    assert dialog.dpi.value() == 10_000 and dialog.value().image_dpi == 10_000.0
    dialog.reject()
    with pytest.raises(SvgError, match="from 1 to 10000"):
        ExportSettings(image_dpi=0.5)


def test_the_dpi_reaches_the_exact_view(make_window, qtbot):
    win = bent_picture(make_window)
    dialog = win.export_settings_dialog()
    dialog.fixed.setChecked(True)
    dialog.dpi.setValue(192)
    with qtbot.waitSignal(win.canvas.exactShown, timeout=60_000):
        dialog.accept()
    assert win.canvas.exact.export_settings == ExportSettings(image_dpi=192.0)
    assert_drawn_at(win.canvas.exact.data, 192)


def test_cancel_changes_nothing(make_window, qtbot, tmp_path):
    win = bent_picture(make_window)
    before = win.export_prefs.value
    changed = []
    win.export_prefs.changed.connect(changed.append)
    dialog = win.export_settings_dialog()
    dialog.fixed.setChecked(True)
    dialog.dpi.setValue(600)
    dialog.outlines.setChecked(True)
    qtbot.keyClick(dialog, Qt.Key_Escape)
    assert dialog.result() == dialog.DialogCode.Rejected
    assert win.export_prefs.value == before == ExportSettings() and not changed
    assert not win.acts.act_text_outlines.isChecked()
    assert win.canvas.exact.export_settings == before and stored_export_settings() == before
    assert dialog.value() != before              # (the dialog did show other settings)


def test_text_outlines_in_the_dialog_and_the_menu_are_one_state(make_window, qtbot):
    win = make_window(SAMPLES / "paint" / "text.svg")
    act = win.acts.act_text_outlines
    act.trigger()                                            # the menu turns it on …
    assert win.export_prefs.value.text_outlines
    dialog = win.export_settings_dialog()
    assert dialog.outlines.isChecked()                       # … the dialog shows it …
    dialog.outlines.setChecked(False)
    dialog.accept()
    assert not act.isChecked() and not win.export_prefs.value.text_outlines   # … and back
    assert win.canvas.exact.export_settings.text_outlines is False


def test_text_outlines_reach_the_export_and_the_exact_view(make_window, qtbot, tmp_path):
    win = make_window(SAMPLES / "paint" / "text.svg")
    win.doc.add_handles([[60.0, 100.0], [140.0, 100.0]])
    qtbot.waitUntil(lambda: win.doc.operator_ready, timeout=60_000)
    with qtbot.waitSignal(win.canvas.exactShown, timeout=60_000):
        win.doc.set_transforms(np.stack([np.eye(2, 3), affine.rotate(20, 140.0, 100.0)]))
    assert b"<text" in win.canvas.exact.data                 # off: the view shows text
    dialog = win.export_settings_dialog()
    dialog.outlines.setChecked(True)
    with qtbot.waitSignal(win.canvas.exactShown, timeout=60_000):
        dialog.accept()
    out = tmp_path / "outlined.svg"
    assert win.export_svg(out, plain=True), win.messages
    data = out.read_bytes()
    assert b"<text" not in data and b'aria-label="Skin"' in data
    assert win.canvas.exact.data == data                     # the view is the export


def test_a_text_left_as_text_says_so_on_export(make_window, tmp_path):
    from splineskin.core.errors import SplineSkinWarning
    path = tmp_path / "nofont.svg"
    path.write_text('<svg xmlns="http://www.w3.org/2000/svg" width="120" height="60">'
                    '<rect width="120" height="60" fill="#9cf"/><text id="t" x="5" y="40" '
                    'font-family="No Such Family">hi</text></svg>')
    win = make_window(path)
    win.export_prefs.use(ExportSettings(text_outlines=True))
    with pytest.warns(SplineSkinWarning, match="<text id='t'>: left as text") as seen:
        assert win.export_svg(tmp_path / "out.svg", plain=True), win.messages
    assert len([w for w in seen if "left as text" in str(w.message)]) == 1
    assert b"<text" in (tmp_path / "out.svg").read_bytes()


def test_the_settings_last_across_sessions(make_window):
    win = make_window(path=None)
    win.export_prefs.set(ExportSettings(image_dpi=150.0, text_outlines=True))
    again = make_window(path=None)
    assert again.export_prefs.value == ExportSettings(image_dpi=150.0, text_outlines=True)
    assert again.acts.act_text_outlines.isChecked()
    assert again.canvas.exact.export_settings == again.export_prefs.value
    s = app_settings()
    s.setValue("export/imageDpi", "lots")      # a preferences file edited by hand
    s.sync()
    assert stored_export_settings() == ExportSettings(text_outlines=True)


def test_a_value_for_this_window_only_is_not_kept(make_window):
    # what bench --gui does: it measures with the defaults, whatever the user keeps
    win = make_window(path=None)
    kept = stored_export_settings()
    win.export_prefs.use(ExportSettings(image_dpi=72.0))
    assert win.canvas.exact.export_settings == ExportSettings(image_dpi=72.0)
    assert stored_export_settings() == kept


def test_frames_warp_their_pictures_at_the_dpi(make_window, qtbot, tmp_path):
    win = bent_picture(make_window)
    win.export_prefs.set(ExportSettings(image_dpi=48.0))
    folder = tmp_path / "frames"
    with qtbot.waitSignal(win.exporter.done, timeout=120_000):
        assert win.export_animation(str(folder) + "/"), win.messages
    frames = sorted(folder.glob("frame_*.svg"))
    assert len(frames) == win.doc.animation.frames and (folder / "frame_0000.png").is_file()
    bent = [f.read_bytes() for f in frames if b"data:image/png" in f.read_bytes()]
    assert len(bent) >= len(frames) // 2               # (the frames near rest keep the JPEG)
    for data in bent:
        assert_drawn_at(data, 48)


def test_help_names_the_dialog_and_what_it_sets():
    from splineskin.app.help import gestures_html
    text = gestures_html()
    assert "File ▸ Export Settings…" in text and "pixels per inch" in text
    assert "--image-dpi" in text and "Text as outlines" in text
