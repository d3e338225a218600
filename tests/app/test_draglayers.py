"""app.drag.layers: still elements of a drag paint from cached images, in paint order, and
never at rest."""
from __future__ import annotations

import numpy as np
import pytest

from splineskin.app.drag import clusters as dragclusters

from splineskin.app.drag import layers as draglayers


def _blob(cx: float, cy: float, r: float) -> str:
    """A closed four-cubic blob (a rounded diamond) centred at (cx, cy)."""
    k = 0.55 * r
    return (f"M{cx + r} {cy} C{cx + r} {cy + k} {cx + k} {cy + r} {cx} {cy + r} "
            f"C{cx - k} {cy + r} {cx - r} {cy + k} {cx - r} {cy} "
            f"C{cx - r} {cy - k} {cx - k} {cy - r} {cx} {cy - r} "
            f"C{cx + k} {cy - r} {cx + r} {cy - k} {cx + r} {cy}Z")


def _page(path) -> None:
    """A 16×6 grid of cells, each an overlapping pair (a dark blob under a lighter one), so a
    wrong paint order would show."""
    parts = ['<svg xmlns="http://www.w3.org/2000/svg" width="520" height="200" '
             'viewBox="0 0 520 200">']
    for j in range(6):
        for i in range(16):
            x, y = 20 + 32 * i, 20 + 32 * j
            parts.append(f'<path fill="#223" d="{_blob(x, y, 10)}"/>')
            parts.append(f'<path fill="#e84" fill-opacity="0.8" d="{_blob(x + 6, y + 4, 8)}"/>')
    parts.append("</svg>")
    path.write_text("\n".join(parts))


def _image_array(canvas) -> np.ndarray:
    img = canvas.viewport().grab().toImage()
    from PySide6.QtGui import QImage
    img = img.convertToFormat(QImage.Format_RGBA8888)
    return np.frombuffer(img.constBits(), np.uint8).reshape(img.height(), img.width(), 4).copy()


def pressed_on_cells(make_window, mouse_for, tmp_path):
    """The cells page (:func:`_page`) in a window with three handles and the left one pressed:
    (window, mouse, press position in viewport px)."""
    page = tmp_path / "cells.svg"
    _page(page)
    win = make_window(page)
    win.doc.add_handles(np.array([[20.0, 100.0], [500.0, 20.0], [500.0, 180.0]]))
    assert win.doc.operator_ready, win.messages
    mouse = mouse_for(win.canvas)
    return win, mouse, mouse.press((20.0, 100.0))


@pytest.mark.parametrize("extent", [None, 0.2])
def test_still_elements_paint_from_runs_like_their_items(make_window, mouse_for, tmp_path,
                                                         monkeypatch, extent):
    if extent is not None:   # clusters of several cells (app/drag/clusters.py)
        monkeypatch.setattr(dragclusters, "EXTENT_REL", extent)
    win, mouse, start = pressed_on_cells(make_window, mouse_for, tmp_path)
    canvas, doc = win.canvas, win.doc
    for k in range(1, 9):      # a slow drag of the left handle: the far right stays still
        mouse.move_px(start + (1.5 * k, 0.7 * k))
    layers = canvas.drag.layers
    assert layers.runs and layers.cached >= draglayers.MIN_RUN
    hidden = [i for i, it in enumerate(canvas.art) if not it.isVisible()]
    assert set(hidden) <= set(np.flatnonzero(layers.layer_of >= 0).tolist())
    # each run is a range of consecutive elements drawn at its place in paint order
    starts = set(canvas.drag.clusters.starts.tolist())
    if extent is not None:
        assert len(starts) < len(canvas.art)
    for a, b, item in layers.runs.values():
        assert (layers.layer_of[a:b] == layers.layer_of[a]).all()
        assert (a - 1) * 1e-6 < item.zValue() < a * 1e-6
        assert a in starts and b in starts   # made of whole clusters
    live = []
    monkeypatch.setattr(draglayers, "paint_items",
                        lambda *args: live.append(args) or None)
    with_runs = _image_array(canvas)
    assert not live, "the runs drew their images, not their items"
    monkeypatch.undo()
    layers.clear()
    assert not layers.runs and all(it.isVisible() for it in canvas.art)
    without = _image_array(canvas)
    # the same picture (compositing a run's premultiplied image may round by one level)
    assert np.abs(with_runs.astype(int) - without.astype(int)).max() <= 2
    assert len(np.unique(without.reshape(-1, 4), axis=0)) > 3   # the art is on screen
    mouse.move_px(start + (14.0, 6.0))
    mouse.release_px(start + (14.0, 6.0))
    # at rest: no run, every element exact and live (then the exact view replaces them)
    assert not layers.runs and all(it.isVisible() for it in canvas.art)
    exact = canvas.ensure_builder().build(doc.points)
    for e, (item, want) in enumerate(zip(canvas.art, exact)):
        assert canvas.art_transform(e).isIdentity() and item.path() == want


def test_a_view_change_drops_the_runs(make_window, mouse_for, tmp_path):
    win, mouse, start = pressed_on_cells(make_window, mouse_for, tmp_path)
    canvas = win.canvas
    for k in range(1, 9):
        mouse.move_px(start + (1.5 * k, 0.7 * k))
    assert canvas.drag.layers.runs
    canvas.zoom(1.25)       # (a wheel turn during the drag): the images are for the old view
    assert not canvas.drag.layers.runs and all(it.isVisible() for it in canvas.art)
    mouse.release_px(start + (12.0, 5.6))


def test_runs_are_antialiased_even_on_heavy_frames(make_window, mouse_for, tmp_path):
    from PySide6.QtGui import QImage, QPainter
    win, mouse, start = pressed_on_cells(make_window, mouse_for, tmp_path)
    canvas = win.canvas
    for k in range(1, 9):
        canvas.drag.aa_paint_ms = 1e9       # every frame counts as slow: live paths lose antialiasing
        mouse.move_px(start + (1.5 * k, 0.7 * k))
    assert not canvas.renderHints() & QPainter.Antialiasing
    assert canvas.drag.layers.runs
    for _a, _b, item in canvas.drag.layers.runs.values():
        img = item.image.convertToFormat(QImage.Format_RGBA8888)
        if img.width() < 8:
            continue
        alpha = np.frombuffer(img.constBits(), np.uint8).reshape(img.height(), -1, 4)[..., 3]
        assert len(np.unique(alpha)) > 8      # edge pixels in between: antialiased
    mouse.release_px(start + (12.0, 5.6))
    assert canvas.renderHints() & QPainter.Antialiasing
