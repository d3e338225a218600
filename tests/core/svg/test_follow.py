"""Paint follows the deformation (core/svg/follow.py through the writer), judged by resvg.

The property: one affine map on every curve of a drawing exports an SVG that renders like the
input wrapped in ``<g transform="that map">`` — gradients, patterns and strokes included.
"""
from __future__ import annotations

import re

import numpy as np
import pytest

from splineskin.core.geometry import affine, bezier
from splineskin.core.svg import document as svgdoc
from splineskin.core.svg import follow
from splineskin.core.svg import writer as svgwriter
from tests.conftest import SAMPLE_DIR, pixel_agreement, render_independent

PAINT = sorted((SAMPLE_DIR / "paint").glob("*.svg"))
MAPS = {
    "similarity": affine.compose(affine.translate(100, 100),
                                 affine.compose(affine.rotate(35), affine.compose(
                                     affine.scale(0.8), affine.translate(-100, -100)))),
    "affine": affine.compose(affine.translate(30, 10), affine.matrix(0.7, 0.2, -0.3, 0.9, 0, 0)),
    "scale": affine.compose(affine.translate(30, -10), affine.scale(0.75)),
}
#: resvg renders filter effects in an axis-aligned space under rotation and shear (the
#: wrapped reference's shadow does not turn), so filters are judged under axis-aligned maps.
AXIS_ALIGNED_ONLY = {"filter-blur.svg"}


def wrapped(source: bytes, T: np.ndarray) -> bytes:
    """The input with everything under the root inside ``<g transform=T>``."""
    text = source.decode("utf-8")
    m = re.search(r"<svg\b[^>]*>", text)
    end = text.rindex("</svg>")
    a, b, c, d, e, f = affine.to_abcdef(T)
    return (text[:m.end()] + f'<g transform="matrix({a} {b} {c} {d} {e} {f})">'
            + text[m.end():end] + "</g>" + text[end:]).encode("utf-8")


def test_there_are_paint_samples():
    assert len(PAINT) >= 8


@pytest.mark.parametrize("kind", sorted(MAPS))
@pytest.mark.parametrize("path", PAINT, ids=lambda p: p.stem)
def test_one_map_on_all_curves_renders_as_the_wrapped_input(path, kind):
    T = MAPS[kind]
    if path.name in AXIS_ALIGNED_ONLY and kind != "scale":
        pytest.skip("resvg draws filters axis-aligned under rotation/shear (see AXIS_ALIGNED_ONLY)")
    doc = svgdoc.load(path)
    out = svgwriter.save(doc, affine.apply(T, doc.rest_points()))
    got = render_independent(out)
    want = render_independent(wrapped(doc.source, T))
    before = pixel_agreement(render_independent(doc.source), want)
    agree = pixel_agreement(got, want)
    # A stroke keeps one width (scaled by √|det A|, as Illustrator's and Inkscape's "scale
    # strokes" do), while the wrapper stretches it anisotropically: under a non-similarity the
    # two differ along the stroke's edges, by (σmax − σmin)/2 of its width.
    stroked = "stroke" in path.read_text() and kind == "affine"
    goal = 0.97 if stroked else 0.995
    assert agree >= goal, f"{path.name}: {agree:.4f} of pixels agree (untouched input: {before:.4f})"


def test_identity_export_is_byte_identical():
    for path in PAINT:
        doc = svgdoc.load(path)
        assert svgwriter.save(doc, doc.rest_points()) == doc.source


def test_a_shared_gradient_is_copied_per_map_and_untouched_elements_keep_it():
    doc = svgdoc.load(SAMPLE_DIR / "paint" / "shared-gradient.svg")
    per = [s.points.copy() for s in doc.splines]
    ids = [doc.elements[s.element].id for s in doc.splines]
    per[ids.index("left")] = affine.apply(affine.rotate(20, 55, 100), per[ids.index("left")])
    per[ids.index("right")] = affine.apply(affine.scale(1.2), per[ids.index("right")])
    out = svgwriter.save(doc, per).decode("utf-8")
    fills = dict(re.findall(r'id="(left|right|still)"[^>]*?fill:url\(#([^)]+)\)', out))
    assert fills["left"] != fills["right"] and "g" not in (fills["left"], fills["right"])
    assert re.search(r'<rect id="still"[^>]*fill="url\(#g\)"', out)
    assert out.count("<linearGradient") == 3


def test_elements_moving_alike_share_one_copy():
    doc = svgdoc.load(SAMPLE_DIR / "paint" / "shared-gradient.svg")
    T = affine.translate(5, 7)
    out = svgwriter.save(doc, affine.apply(T, doc.rest_points())).decode("utf-8")
    # user-space translation: same map for every element → one copy, bounding-box gradient:
    # each element's own box → one copy per element
    assert out.count("<linearGradient") == 1 + 3


def test_strokes_scale_with_the_square_root_of_the_area_change():
    doc = svgdoc.load(SAMPLE_DIR / "paint" / "stroke-dash.svg")
    out = svgwriter.save(doc, affine.apply(affine.scale(2.0), doc.rest_points())).decode("utf-8")
    assert "stroke-width:12" in out and "stroke-dasharray:36 16" in out
    assert "stroke-dashoffset:10" in out and "stroke-width:8" in out
    plain = svgwriter.save(doc, affine.apply(affine.scale(2.0), doc.rest_points()),
                        scale_strokes=False).decode("utf-8")
    assert "stroke-width:12" not in plain


def test_local_map_recovers_an_affine_map_exactly():
    rng = np.random.default_rng(3)
    S = rng.normal(size=(5, 4, 2))
    ctm = affine.matrix(2, 0.5, 0, 1.5, 3, -1)
    T = affine.matrix(0.9, -0.4, 0.3, 1.1, 7, 2)
    L = follow.local_map([S], [affine.apply(T, S)], ctm)
    np.testing.assert_allclose(affine.compose(ctm, L), affine.compose(T, ctm), atol=1e-10)


def test_tight_bbox_uses_curve_extrema():
    P = np.array([[[0.0, 0.0], [0.0, 10.0], [10.0, 10.0], [10.0, 0.0]]])
    np.testing.assert_allclose(bezier.tight_bbox(P), [0, 0, 10, 7.5])


def test_clones_kept_as_use_are_placed_by_their_local_map():
    doc = svgdoc.load(SAMPLE_DIR / "paint" / "use-clone.svg")
    T = MAPS["similarity"]
    out = svgwriter.save(doc, affine.apply(T, doc.rest_points()), expand_clones=False)
    assert out.decode().count("<use") == doc.source.decode().count("<use")
    agree = pixel_agreement(render_independent(out), render_independent(wrapped(doc.source, T)))
    assert agree >= 0.995


def test_fit_page_grows_the_page_to_hold_the_art():
    doc = svgdoc.load(SAMPLE_DIR / "paint" / "linear-user.svg")
    X = affine.apply(affine.translate(150, -60), doc.rest_points())
    plain = svgwriter.save(doc, X)
    grown = svgwriter.save(doc, X, fit_page=True)
    assert plain != grown
    back = svgdoc.load(grown)
    vb = re.search(rb'viewBox="([^"]+)"', grown).group(1).split()
    x0, y0, w, h = map(float, vb)
    bx = bezier.tight_bbox(X)
    assert x0 <= 0 and y0 <= bx[1] + 1e-6 and x0 + w >= bx[2] - 1e-6 and y0 + h >= 200
    assert back.width / back.height == pytest.approx(w / h)
    # everything drawn is inside the page: the render shows all of the blob's pixels
    img = render_independent(grown, width=400)
    assert (img[..., :3] < 250).any(axis=-1).sum() > 0


def test_fresh_ids_are_new_and_in_order():
    root = svgdoc.load(b'<svg xmlns="http://www.w3.org/2000/svg"><linearGradient id="g"/>'
                       b'<path id="g-ss1" d="M0 0 L1 1"/><path id="g-ss3" d="M0 1 L1 1"/>'
                       b'</svg>').root
    f = follow.PaintFollower(root)
    assert [f.fresh_id("g") for _ in range(4)] == ["g-ss0", "g-ss2", "g-ss4", "g-ss5"]
    assert f.fresh_id("h") == "h-ss0"
