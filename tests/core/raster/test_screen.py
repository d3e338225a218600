"""The on-screen mesh kernel (core/raster/screen.py): identity reproduces the picture exactly,
an affine map agrees with Pillow's own bilinear resampling, no seams between triangles, the
pyramid and its levels."""
from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage

from splineskin.core.geometry import affine
from splineskin.core.raster import screen, triangles
from splineskin.core.svg.picture import grid, grid_triangles


def mesh(w: int, h: int, nx: int = 8, ny: int = 6):
    uv = grid(np.array([0.0, 0.0, w, h]), nx, ny).reshape(-1, 2)
    return uv, grid_triangles(nx, ny)


def smooth_rgba(w: int, h: int, seed: int = 0) -> np.ndarray:
    """(h,w,4) uint8, opaque, colours varying smoothly (resampling methods agree on it)."""
    rng = np.random.default_rng(seed)
    out = np.full((h, w, 4), 255, np.uint8)
    for c in range(3):
        out[..., c] = np.clip(ndimage.zoom(rng.random((h // 8 + 2, w // 8 + 2)), 8,
                                           order=3)[:h, :w] * 255, 0, 255)
    return out


def unpack(out: np.ndarray) -> np.ndarray:
    return out.view(np.uint8).reshape(out.shape + (4,))


def test_identity_reproduces_the_picture_exactly():
    rng = np.random.default_rng(3)
    rgba = rng.integers(0, 256, (37, 53, 4)).astype(np.uint8)
    uv, tris = mesh(53, 37, 7, 5)
    out = np.zeros((37, 53), np.uint32)
    screen.draw(screen.packed(rgba), uv, uv, tris, out)
    np.testing.assert_array_equal(unpack(out), rgba)     # every pixel centre, its own value


@pytest.mark.parametrize("A", [
    affine.compose(affine.translate(30, 6), affine.rotate(25, 40, 30)),             # a turn
    affine.compose(affine.translate(12, 20), affine.matrix(1.4, 0.3, -0.2, 0.8, 0, 0)),  # shear
    affine.matrix(0.6, 0, 0, 0.7, 5, 9),                                            # shrink
])
def test_an_affine_map_agrees_with_pillow(A):
    from PIL import Image
    w, h = 80, 60
    rgba = smooth_rgba(w, h)
    uv, tris = mesh(w, h)
    out = np.zeros((110, 130), np.uint32)
    screen.draw(screen.packed(rgba), uv, affine.apply(A, uv), tris, out)
    # Pillow's inverse map (output px → source px) of the same affine, centres at +½
    inv = affine.invert(A)
    ref = np.asarray(Image.fromarray(rgba).transform(
        (130, 110), Image.AFFINE, (inv[0, 0], inv[0, 1], inv[0, 2], inv[1, 0], inv[1, 1], inv[1, 2]),
        resample=Image.BILINEAR))
    got = unpack(out)
    # compare inside the picture, a pixel away from its edges (edge handling differs)
    inside = ndimage.binary_erosion(ref[..., 3] == 255, iterations=2) & \
        ndimage.binary_erosion(got[..., 3] == 255, iterations=2)
    assert inside.sum() > 0.5 * w * h * abs(np.linalg.det(A[:, :2]))
    diff = np.abs(got[inside].astype(int) - ref[inside].astype(int))
    assert diff.max() <= 3, diff.max()


def test_a_bent_mesh_has_no_seams_and_matches_the_export_kernel():
    w, h = 96, 64
    rgba = smooth_rgba(w, h, seed=5)
    uv, tris = mesh(w, h, 16, 12)
    # a smooth bend: rows lifted by a sine, columns sheared
    xy = np.column_stack([uv[:, 0] * 1.2 + 0.15 * uv[:, 1] + 8,
                          uv[:, 1] + 10 * np.sin(uv[:, 0] / 20) + 12])
    out = np.zeros((100, 140), np.uint32)
    screen.draw(screen.packed(rgba), uv, xy, tris, out)
    got = unpack(out)
    ref = triangles.draw(rgba.astype(np.float32) / 255, uv, xy, tris, (140, 100))
    full = ref[..., 3] > 0.999          # pixels the export kernel covers wholly (no rim)
    assert full.sum() > 5000
    assert (got[full, 3] == 255).all()  # no hole, no seam: every one drawn, opaque
    diff = np.abs(got[full, :3].astype(float) - ref[full, :3] * 255)
    assert diff.max() <= 2.0, diff.max()


def test_a_flipped_triangle_is_drawn_and_a_degenerate_one_skipped():
    rgba = np.full((4, 4, 4), 200, np.uint8)
    uv = np.array([[0, 0], [4, 0], [0, 4], [4, 4]], float)
    xy = uv[:, ::-1].copy()                 # a mirror: the triangles turn the other way
    out = np.zeros((4, 4), np.uint32)
    screen.draw(screen.packed(rgba), uv, xy, np.array([[0, 1, 2], [1, 3, 2]]), out)
    assert (unpack(out) == 200).all()
    out[:] = 0
    flat = np.array([[0, 0], [2, 2], [4, 4], [4, 4]], float)    # all on one line
    screen.draw(screen.packed(rgba), uv, flat, np.array([[0, 1, 2]]), out)
    assert not out.any()


def test_the_mesh_is_cut_at_the_buffer_edge():
    rgba = np.full((10, 10, 4), 255, np.uint8)
    uv, tris = mesh(10, 10, 2, 2)
    out = np.zeros((6, 6), np.uint32)
    screen.draw(screen.packed(rgba), uv, uv * 3 - 7, tris, out)   # mostly outside
    assert out.all()


def test_bad_buffers_are_refused():
    uv, tris = mesh(4, 4, 1, 1)
    src = screen.packed(np.zeros((4, 4, 4), np.uint8))
    with pytest.raises(ValueError, match="out must be"):
        screen.draw(src, uv, uv, tris, np.zeros((4, 4, 4), np.uint8))
    with pytest.raises(ValueError, match="src must be"):
        screen.draw(np.zeros((4, 4), np.float32), uv, uv, tris, np.zeros((4, 4), np.uint32))


def test_the_pyramid_halves_with_a_box_filter():
    rgba = np.zeros((64, 40, 4), np.uint8)
    rgba[::2, ::2] = 200                    # a fine pattern: the box filter averages it
    levels = screen.pyramid(rgba)
    assert [lv.shape[:2] for lv in levels] == [(64, 40), (32, 20), (16, 10), (8, 5)]
    assert (levels[1] == 50).all()
    assert screen.level_for(1.0, 4) == 0 and screen.level_for(2.0, 4) == 0
    assert screen.level_for(3.0, 4) == 1 and screen.level_for(5.0, 4) == 2
    assert screen.level_for(1e6, 4) == 3    # the coarsest there is


def test_a_big_buffer_drawn_in_two_halves_is_the_same_as_in_one(monkeypatch):
    w, h = 200, 160
    rgba = smooth_rgba(w, h, seed=8)
    uv, tris = mesh(w, h, 10, 8)
    xy = np.column_stack([uv[:, 0] * 2.1 + 0.3 * uv[:, 1], uv[:, 1] * 2.0 + 9 * np.sin(uv[:, 0] / 30)])
    halves = np.zeros((360, 520), np.uint32)
    assert halves.size >= screen.SPLIT_PIXELS
    screen.draw(screen.packed(rgba), uv, xy, tris, halves)
    monkeypatch.setattr(screen, "SPLIT_PIXELS", 10**12)
    whole = np.zeros_like(halves)
    screen.draw(screen.packed(rgba), uv, xy, tris, whole)
    assert whole.any()
    np.testing.assert_array_equal(halves, whole)
