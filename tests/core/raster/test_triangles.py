"""The forward triangle rasteriser (core/raster/triangles.py): identity and affine maps
reproduce the picture (against Pillow's own affine resampling), no seams, premultiplied alpha,
antialiased rim."""
from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage

from splineskin.core.geometry import affine
from splineskin.core.raster import codec, triangles
from splineskin.core.svg.picture import grid, grid_rim, grid_triangles


def mesh(w: int, h: int, nx: int = 8, ny: int = 6):
    uv = grid(np.array([0.0, 0.0, w, h]), nx, ny).reshape(-1, 2)
    return uv, grid_triangles(nx, ny)


def smooth_picture(w: int, h: int, seed: int = 0) -> np.ndarray:
    """An opaque picture whose colours vary smoothly (resampling methods agree on it)."""
    rng = np.random.default_rng(seed)
    out = np.ones((h, w, 4), np.float32)
    for c in range(3):
        out[..., c] = ndimage.zoom(rng.random((h // 8 + 2, w // 8 + 2)), 8, order=3)[:h, :w]
    return np.clip(out, 0, 1)


def test_identity_reproduces_the_picture():
    rng = np.random.default_rng(1)
    src = rng.random((48, 64, 4)).astype(np.float32)
    src[..., :3] *= src[..., 3:]                        # premultiplied
    uv, tris = mesh(64, 48)
    out = triangles.draw(src, uv, uv, tris, (64, 48))
    np.testing.assert_allclose(out, src, atol=1e-6)


@pytest.mark.parametrize("A", [
    affine.compose(affine.translate(20, 8), affine.rotate(20, 32, 24)),              # a turn
    affine.compose(affine.translate(10, 30), affine.matrix(1.3, 0.2, -0.4, 0.9, 0, 0)),  # shear
], ids=["turn", "shear"])
def test_one_affine_map_matches_pillows_affine_resampling(A):
    from PIL import Image
    w, h, W, H = 64, 48, 120, 110
    src = smooth_picture(w, h)
    uv, tris = mesh(w, h)
    got = triangles.draw(src, uv, affine.apply(A, uv), tris, (W, H))
    inv = affine.invert(A)       # Pillow maps each output pixel centre back (output → input)
    ref = Image.fromarray((src * 255 + 0.5).astype(np.uint8)).transform(
        (W, H), Image.Transform.AFFINE, tuple(inv.ravel()), resample=Image.Resampling.BILINEAR)
    ref = np.asarray(ref).astype(np.float64) / 255
    inside = ndimage.binary_erosion(ref[..., 3] > 0.99, iterations=2)   # off the rim
    assert inside.sum() > 0.5 * w * h
    diff = np.abs(got[..., :3].astype(np.float64) - ref[..., :3])[inside]
    assert diff.max() <= 3 / 255 and diff.mean() <= 1 / 255


def test_a_constant_opaque_picture_stays_opaque_inside_any_warp():
    """No seams: a pixel on an edge shared by two triangles is written, not blended."""
    src = np.ones((32, 32, 4), np.float32)
    uv, tris = mesh(32, 32, 16, 16)
    xy = uv * 2.3 + 10
    xy[:, 0] += 6 * np.sin(uv[:, 1] / 5)              # a bend
    xy[:, 1] += 4 * np.cos(uv[:, 0] / 7)
    out = triangles.draw(src, uv, xy, tris, (110, 110))
    drawn = out[..., 3] > 0
    inside = ndimage.binary_erosion(drawn, iterations=2)
    assert inside.sum() > 3000
    assert np.all(out[inside] == 1.0)                 # exactly: no seam lets the background in


def test_the_rim_is_antialiased_by_coverage():
    src = np.ones((8, 8, 4), np.float32)
    uv, tris = mesh(8, 8, 2, 2)
    out = triangles.draw(src, uv, uv + [2.5, 2.0], tris, (14, 14))   # half a pixel off in x
    a = out[..., 3]
    assert a[5, 2] == pytest.approx(0.5) and a[5, 10] == pytest.approx(0.5)   # left, right rims
    assert a[5, 3] == 1.0 and a[5, 1] == 0.0 and a[1, 5] == 0.0 and a[5, 11] == 0.0


def test_colours_mix_in_premultiplied_alpha():
    """Transparent black beside opaque white: the mixed pixel is half-transparent *white*
    (straight-alpha mixing would draw a grey fringe)."""
    src = np.zeros((4, 4, 4), np.float32)
    src[:, 2:] = 1.0
    uv, tris = mesh(4, 4, 2, 2)
    out = triangles.draw(src, uv, uv + [0.5, 0.0], tris, (5, 4))
    a = out[1, 2, 3]
    assert 0.2 < a < 0.8
    rgba = codec.decode(codec.encode(out), "test")
    assert rgba[1, 2, :3] / rgba[1, 2, 3] == pytest.approx([1, 1, 1], abs=0.02)


def test_boundary_edges_of_a_grid_are_its_rim():
    tris = grid_triangles(3, 2)
    found = {tuple(sorted(e)) for e in triangles.boundary_edges(tris).tolist()}
    assert found == {tuple(sorted(e)) for e in grid_rim(3, 2).tolist()} and len(found) == 10


def test_bad_shapes_are_refused():
    with pytest.raises(ValueError, match="src must be"):
        triangles.draw(np.ones((4, 4, 3)), np.zeros((3, 2)), np.zeros((3, 2)),
                       np.array([[0, 1, 2]]), (4, 4))


def test_the_writer_and_the_cli_load_numba_only_for_a_warp():
    """The kernel's numba stays out of every export without a picture that bends (the hostile
    suite runs the CLI under a memory limit that numba's LLVM alone would use up)."""
    import subprocess
    import sys
    code = ("import sys, splineskin.core.cli.main, splineskin.core.svg.writer; "
            "sys.exit('numba' in sys.modules)")
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0
