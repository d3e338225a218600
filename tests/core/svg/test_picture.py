"""Pictures that bend (core/svg/picture.py through the writer), judged by resvg."""
from __future__ import annotations

import base64
import importlib.util
import re

import numpy as np
import pytest

from splineskin.core import pipeline
from splineskin.core.geometry import affine
from splineskin.core.raster import codec
from splineskin.core.svg import document as svgdoc
from splineskin.core.svg import embed, picture
from splineskin.core.svg import writer as svgwriter
from tests.conftest import ROOT, pixel_agreement, render_independent

_spec = importlib.util.spec_from_file_location("picture_cases", ROOT / "tools" / "picture_cases.py")
cases = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(cases)


@pytest.fixture(scope="module", params=["shepard", "bbw"])
def board(request):
    """(doc, deformer, handles, bent pose) of the checkerboard-and-grid case: Shepard weights
    (smooth) and BBW (piecewise linear on a mesh: kinks)."""
    doc = svgdoc.load(cases.checkerboard_svg())
    H, T = cases.checkerboard_pose()
    return doc, pipeline.build(doc, H, weights=request.param), H, T


def warped(doc, d, T, **kw) -> bytes:
    return svgwriter.save(doc, d.per_spline(d.solve(T)),
                          pictures=picture.Pictures(d.field.evaluate, T, **kw))


def image_uris(svg: bytes) -> list[bytes]:
    return re.findall(rb'href="(data:[^"]*)"', svg)


def test_a_bend_writes_a_warped_png_with_a_new_box(board):
    doc, d, _, T = board
    out = warped(doc, d, T)
    uris = image_uris(out)
    assert len(uris) == 1 and uris[0].startswith(b"data:image/png;base64,")
    tag = re.search(rb"<image[^>]*>", out).group(0)
    for attr in (b"x=", b"y=", b"width=", b"height=", b'preserveAspectRatio="none"',
                 b"transform="):
        assert attr in tag
    rgba = codec.decode(base64.b64decode(uris[0].split(b",", 1)[1]), "out")
    assert rgba[..., 3].max() == 1.0 and rgba[..., 3].min() == 0.0   # the bent rim is transparent


def test_the_grid_stays_on_the_pictures_edges(board):
    doc, d, _, T = board
    rest = cases.grid_share(doc.source)
    before = cases.grid_share(svgwriter.save(doc, d.per_spline(d.solve(T))))
    after = cases.grid_share(warped(doc, d, T))
    assert after >= 0.95 * rest and after > before + 0.1, (rest, before, after)


def test_identity_pose_is_the_input(board):
    doc, d, H, _ = board
    I = np.tile(affine.IDENTITY, (len(H), 1, 1))
    pics = picture.Pictures(d.field.evaluate, I)
    assert svgwriter.save(doc, doc.rest_points(), pictures=pics) == doc.source
    # the identity solve (rounding noise in the points) keeps the picture as it was
    assert image_uris(warped(doc, d, I)) == image_uris(doc.source)


def test_one_affine_map_on_every_handle_keeps_the_affine_image():
    """LBS of one affine map is that map: no resampling, the image renders as the input
    wrapped in the map (pixel for pixel)."""
    doc = svgdoc.load(ROOT / "sample_svgs" / "paint" / "image.svg")
    H = np.array([[50.0, 60.0], [150.0, 60.0], [100.0, 160.0]])
    d = pipeline.build(doc, H, weights="shepard")
    A = affine.compose(affine.translate(100, 100), affine.compose(affine.rotate(25), affine.compose(
        affine.scale(0.8), affine.translate(-100, -100))))
    out = warped(doc, d, np.tile(A, (3, 1, 1)))
    assert image_uris(out) == image_uris(doc.source)
    from tests.core.svg.test_follow import wrapped
    assert pixel_agreement(render_independent(out), render_independent(wrapped(doc.source, A))) > 0.995


def test_the_grid_bound_holds(board):
    """The piecewise-linear grid misses the LBS field by < ½ output pixel anywhere."""
    doc, d, _, T = board
    pics = picture.Pictures(d.field.evaluate, T)
    owner = next(o for o in doc.owners if o.kind == "proxy")
    L = affine.IDENTITY
    placed = picture._placed(pics, owner, owner.node.get("{http://www.w3.org/1999/xlink}href"),
                             L, "test")
    X, shape = picture._fitted_grid(pics, owner, placed, L)
    ny, nx = shape[0] - 1, shape[1] - 1
    rng = np.random.default_rng(3)
    c = placed.crop
    uv = rng.random((20000, 2)) * (c[2:] - c[:2]) + c[:2]
    # barycentric interpolation in the grid's triangles (split along the b–c diagonal)
    fx, fy = (uv[:, 0] - c[0]) / (c[2] - c[0]) * nx, (uv[:, 1] - c[1]) / (c[3] - c[1]) * ny
    i, j = np.minimum(fx.astype(int), nx - 1), np.minimum(fy.astype(int), ny - 1)
    s, t = fx - i, fy - j
    G = X.reshape(ny + 1, nx + 1, 2)
    a, b, cc, dd = G[j, i], G[j, i + 1], G[j + 1, i], G[j + 1, i + 1]
    low = (s + t <= 1)[:, None]
    lerp = np.where(low, a + s[:, None] * (b - a) + t[:, None] * (cc - a),
                    dd + (1 - s)[:, None] * (cc - dd) + (1 - t)[:, None] * (b - dd))
    P = affine.apply(owner.ctm, affine.apply(placed.P, uv))
    exact = picture.lbs(d.field.evaluate(P), P, T)
    err = np.hypot(*((exact - lerp) * placed.density).T)
    assert err.max() < picture.GRID_TOLERANCE


def test_the_rest_state_brings_the_original_href_back(board):
    from splineskin.core import rig as rigmod
    doc, d, H, T = board
    rig = rigmod.Rig(handles=[rigmod.Handle(h, t) for h, t in zip(H, T)],
                     weights={"kind": "shepard"})
    out = svgwriter.save(doc, d.per_spline(d.solve(T)), rig=rig,
                         pictures=picture.Pictures(d.field.evaluate, T))
    assert image_uris(out) != image_uris(doc.source)
    assert embed.restore(out).rest == doc.source


def test_dpi_sets_the_resolution(board):
    doc, d, _, T = board
    sizes = []
    for dpi in (48, 192):
        uri = image_uris(warped(doc, d, T, dpi=dpi))[0]
        sizes.append(codec.decode(base64.b64decode(uri.split(b",", 1)[1]), "x").shape[1])
    assert 3.5 < sizes[1] / sizes[0] < 4.5
    with pytest.raises(Exception, match="--image-dpi must be"):
        picture.Pictures(d.field.evaluate, T, dpi=0)


def test_slice_crops_and_meet_fits():
    P, crop = picture.placement(np.array([0, 0, 100, 100]), 200, 100, "xMidYMid slice")
    np.testing.assert_allclose(crop, [50, 0, 150, 100])
    P, crop = picture.placement(np.array([0, 0, 100, 100]), 200, 100, None)
    np.testing.assert_allclose(crop, [0, 0, 200, 100])
    np.testing.assert_allclose(affine.apply(P, np.array([[0.0, 0.0], [200, 100]])), [[0, 25], [100, 75]])
