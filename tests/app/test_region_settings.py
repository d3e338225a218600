"""The editor's region settings: Region / Expand in the settings dock, saved in the rig, and the
visible fallback when the art paints no area."""
from __future__ import annotations

import numpy as np

from splineskin.app.model.values import EditorSettings

LEG_HANDLES = np.array([[192.0, 130.0], [142.0, 480.0], [242.0, 480.0]])


def test_region_and_expand_are_settings_that_rebuild_and_save(make_window, sample_dir):
    win = make_window(sample_dir / "legs.svg")
    for h in LEG_HANDLES:
        win.doc.add_handle(h)
    assert win.doc.operator_ready and win.doc.deformer.field.region == "shape"
    panel = win.settings_panel
    panel.region.setCurrentIndex(panel.region.findData("rectangle"))
    assert win.doc.settings.region == "rectangle"
    assert win.doc.deformer.field.region == "rectangle"
    assert not panel.expand.isEnabled()
    rig = win.doc.to_rig()
    assert rig.weights["region"] == "rectangle" and rig.weights["expand"] == 2.0
    win.undo.undo()
    assert win.doc.settings.region == "shape" and panel.region.currentData() == "shape"


def test_hairline_art_falls_back_to_the_rectangle_with_a_message(make_window, tmp_path):
    f = tmp_path / "hair.svg"
    f.write_text('<svg xmlns="http://www.w3.org/2000/svg" width="300" height="200">'
                 '<path d="M10,10 L150,120 L290,10" fill="none" stroke="#000" stroke-width="0.01"/>'
                 '</svg>')
    win = make_window(f)
    for h in ([10.0, 10.0], [290.0, 10.0]):
        win.doc.add_handle(np.array(h))
    assert win.doc.operator_ready and win.doc.deformer.field.region == "rectangle"
    assert any(level == "warning" and "rectangle" in text for level, text in win.messages)


def test_settings_validate_region_and_expand():
    import pytest
    with pytest.raises(ValueError, match="region"):
        EditorSettings(region="circle")
    with pytest.raises(ValueError, match="expand"):
        EditorSettings(expand=-1.0)
