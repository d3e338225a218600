"""app.drag.sprites: on heavy drags whole clusters draw from images of their rest art under
their cluster's map — the same picture as their paths, in paint order — and never at rest."""
from __future__ import annotations

import numpy as np
import pytest
from PySide6.QtGui import QPainter

from splineskin.app.drag import clusters as dragclusters

from splineskin.app.drag import sprites as dragsprites
from tests.app.test_draglayers import _image_array, pressed_on_cells


def _blocks(img: np.ndarray, n: int = 4) -> np.ndarray:
    """The image's RGB averaged over n×n blocks (what a pixel of resampling blur leaves)."""
    h, w = (img.shape[0] // n) * n, (img.shape[1] // n) * n
    rgb = img[:h, :w, :3].astype(float)
    return rgb.reshape(h // n, n, w // n, n, 3).mean(axis=(1, 3))


@pytest.fixture
def dragging(make_window, mouse_for, tmp_path, monkeypatch):
    """A heavy drag (every frame counts as slow) on a page of clusters of several cells, the
    left handle dragged by a few pixels per step; yields (canvas, doc, mouse, start)."""
    monkeypatch.setattr(dragclusters, "EXTENT_REL", 0.2)
    win, mouse, start = pressed_on_cells(make_window, mouse_for, tmp_path)
    canvas, doc = win.canvas, win.doc

    def drag(steps, heavy=True):
        for k in range(1, steps + 1):
            canvas.drag.aa_paint_ms = 1e9 if heavy else 0.0   # the last antialiased frame's paint
            mouse.move_px(start + (3.0 * k, 1.4 * k))
    yield canvas, doc, mouse, start, drag


def test_scale_range_is_the_smallest_and_largest_stretch():
    rot = np.array([[[0.6, -0.8, 5.0], [0.8, 0.6, 1.0]]])
    shear = np.array([[[1.0, 1.0, 0.0], [0.0, 1.0, 0.0]]])
    lo, hi = dragsprites.scale_range(np.concatenate([rot, 2.0 * rot, shear]))
    s = np.linalg.svd(shear[0, :, :2], compute_uv=False)
    np.testing.assert_allclose(lo, [1.0, 2.0, s.min()], rtol=1e-12)
    np.testing.assert_allclose(hi, [1.0, 2.0, s.max()], rtol=1e-12)


def test_whole_clusters_of_a_heavy_drag_draw_their_sprites_like_their_paths(dragging):
    canvas, doc, mouse, start, drag = dragging
    drag(6)
    cl, sprites = canvas.drag.clusters, canvas.drag.sprites
    assert sprites.shown > 0, "whole clusters of a heavy drag draw from sprites"
    moved = dragclusters.moved(cl.shown)
    assert (sprites.on & moved).any(), "some of them move"
    for k in np.flatnonzero(sprites.on).tolist():
        sprite = sprites.sprite[k]
        assert cl.whole[k] and sprite.parentItem() is cl.items[k]
        assert sprite.isVisibleTo(cl.items[k])          # (its cluster may be in a drag layer)
        assert cl.items[k].opacity() == 0.0            # its paths hidden in one call …
        a, b = cl.starts[k], cl.starts[k + 1]
        assert all(it.opacity() > 0 and it.isVisibleTo(cl.items[k]) for it in canvas.art[a:b])
    for k in np.flatnonzero(~sprites.on).tolist():
        assert cl.items[k].opacity() == 1.0
        assert k not in sprites.sprite or not sprites.sprite[k].isVisibleTo(cl.items[k])
    with_sprites = _image_array(canvas)
    # the same frame from the paths (antialiased as the sprites are painted)
    on = sprites.on.copy()
    sprites.off()
    assert sprites.shown == 0 and all(it.opacity() == 1.0 for it in cl.items)
    canvas.setRenderHint(QPainter.Antialiasing, True)
    live = _image_array(canvas)
    canvas.setRenderHint(QPainter.Antialiasing, False)
    assert len(np.unique(live.reshape(-1, 4), axis=0)) > 3   # the art is on screen
    diff = np.abs(_blocks(with_sprites) - _blocks(live))
    assert diff.mean() < 1.0 and diff.max() < 40.0, (diff.mean(), diff.max())
    # … and the sprites drawn where the rest art is would miss the moved art by far
    sprites._show(on)
    maps = cl.shown.copy()
    dragclusters.set_maps(cl.items, np.flatnonzero(on), np.broadcast_to(
        dragclusters.IDENTITY, (int(on.sum()), 2, 3)))
    unmoved = np.abs(_blocks(_image_array(canvas)) - _blocks(live))
    dragclusters.set_maps(cl.items, np.flatnonzero(on), maps[on])
    assert unmoved.max() > 4 * diff.max()


def test_sprites_never_show_at_rest_and_serve_the_next_drag(dragging):
    canvas, doc, mouse, start, drag = dragging
    drag(6)
    sprites, cl = canvas.drag.sprites, canvas.drag.clusters
    made = dict(sprites.sprite)
    assert made
    mouse.release_px(start + (18.0, 8.4))
    assert sprites.shown == 0 and all(it.opacity() == 1.0 for it in cl.items)
    assert not any(s.isVisibleTo(s.parentItem()) for s in sprites.sprite.values())
    exact = canvas.ensure_builder().build(doc.points)
    for e, (item, want) in enumerate(zip(canvas.art, exact)):
        assert canvas.art_transform(e).isIdentity() and item.path() == want
    # the next drag in the same view reuses the sprites it made
    start = mouse.press(doc.handle_positions()[0])
    for k in range(1, 5):
        canvas.drag.aa_paint_ms = 1e9
        mouse.move_px(start + (-2.0 * k, 1.0 * k))
    assert sprites.shown > 0
    assert all(sprites.sprite[k] is s for k, s in made.items())
    mouse.release_px(start + (-8.0, 4.0))


def test_a_light_drag_makes_no_sprites(dragging):
    canvas, doc, mouse, start, drag = dragging
    drag(6, heavy=False)
    assert canvas.drag.clusters.whole.any() and not canvas.drag.sprites.sprite
    assert canvas.drag.sprites.shown == 0


def test_a_view_change_drops_the_sprites(dragging):
    canvas, doc, mouse, start, drag = dragging
    drag(6)
    sprites = canvas.drag.sprites
    made = list(sprites.sprite.values())
    assert sprites.shown > 0
    canvas.zoom(1.25)       # (a wheel turn during the drag): the images are for the old view
    assert not sprites.sprite and sprites.shown == 0
    assert all(s.scene() is None for s in made)
    assert all(it.opacity() == 1.0 for it in canvas.drag.clusters.items)


def test_large_or_stretched_clusters_paint_live(dragging, monkeypatch):
    canvas, doc, mouse, start, drag = dragging
    monkeypatch.setattr(dragsprites, "MAX_SPRITE_PX", 16)
    drag(4)
    sprites = canvas.drag.sprites
    assert not sprites.sprite and sprites.none[canvas.drag.clusters.whole].all()
    monkeypatch.undo()
    monkeypatch.setattr(dragclusters, "EXTENT_REL", 0.2)
    canvas.zoom(1.0001)     # a new view: sprites may be made again
    drag(4)
    cl = canvas.drag.clusters
    assert sprites.on.any()
    # a whole cluster whose map magnifies (or shrinks) its art beyond MAX_SCALE paints live
    s = dragsprites.MAX_SCALE * 1.01
    stretched = sprites.on.copy()
    stretched[np.flatnonzero(stretched)[1::2]] = False
    cl.shown[stretched, :, :2] *= np.where(np.arange(stretched.sum()) % 2, s, 1 / s)[:, None,
                                                                                   None]
    sprites.step(True)
    assert not (sprites.on & stretched).any() and sprites.on.any()
    assert all(cl.items[k].opacity() == 1.0 for k in np.flatnonzero(stretched))
