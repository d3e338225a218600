"""Animated SVG: the ``d`` values at each key time are the per-frame export's, the paint's
transforms are animated alongside, frame 0 renders (resvg) like the rest export."""
from __future__ import annotations

import re
from xml.etree import ElementTree as ET

import numpy as np
import pytest

from splineskin.core import pipeline
from splineskin.core.anim import solve, svganim
from splineskin.core.anim.keys import Animation, Key
from splineskin.core.errors import SvgError
from splineskin.core.geometry import affine, bezier
from splineskin.core.svg import document as svgdoc
from splineskin.core.svg import writer as svgwriter
from tests.conftest import pixel_agreement, render_independent
from tests.core.anim import smil

SVG = "{http://www.w3.org/2000/svg}"
PAINT = ["text.svg", "linear-bbox.svg", "radial-user-transform.svg", "clip-user.svg", "mask.svg",
         "use-clone.svg", "symbol-clone.svg", "stroke-dash.svg", "pattern-user.svg", "image.svg"]


def _animation(doc, frames=6):
    rest = doc.rest_points().reshape(-1, 2)
    lo, hi = rest.min(0), rest.max(0)
    H = np.array([lo + (hi - lo) * f for f in ([0.15, 0.2], [0.85, 0.3], [0.5, 0.85])])
    d = pipeline.build(doc, H, weights="shepard")
    bend = np.array([affine.rotate(35, *H[0]), affine.compose(affine.translate(-15, 10), affine.rotate(-25, *H[1])),
                     affine.compose(affine.translate(10, 0), affine.scale(1.25))])
    anim = Animation(24, frames, [Key(0, np.tile(affine.IDENTITY, (3, 1, 1)), "ease-in-out"),
                                  Key(frames // 2, bend, "linear"),
                                  Key(frames - 1, np.tile(affine.rotate(-20, *((lo + hi) / 2)), (3, 1, 1)))])
    return d, solve.solve_frames(d, anim.all_poses(H))


def _paths(data: bytes) -> list[np.ndarray]:
    """Control points of every drawn art path of an SVG, via our reader."""
    doc = svgdoc.load(data)
    return [doc.splines[i].points for i, r in enumerate(doc.spline_roles()) if r == "art"]


@pytest.fixture(scope="module")
def shell(sample_dir):
    doc = svgdoc.load(str(sample_dir / "shell.svg"))
    d, X = _animation(doc)
    return doc, X, svganim.animated_svg(doc, X, 24)


def test_one_d_animation_per_deformed_path_with_the_frames_key_times(shell):
    doc, X, data = shell
    root = ET.fromstring(data)
    paths = [el for el in root.iter(SVG + "path")]
    anims = [a for p in paths for a in p if a.get("attributeName") == "d"]
    assert len(anims) == len(paths) == 10
    for a in anims:
        times = [float(t) for t in a.get("keyTimes").split(";")]
        np.testing.assert_allclose(times, [f / 6 for f in range(6)] + [1.0], atol=1e-9)
        assert len(a.get("values").split(";")) == 7 and a.get("dur") == "0.25s"
        assert a.get("repeatCount") == "indefinite"


def test_d_values_at_each_key_time_equal_the_per_frame_export(shell):
    doc, X, data = shell
    for f in range(len(X)):
        static, _ = smil.frame(data, f)
        want = _paths(svgwriter.save(doc, X[f]))
        got = _paths(static)
        assert len(got) == len(want)
        for g, w in zip(got, want):
            np.testing.assert_allclose(g, w, atol=1e-6)


def test_frame_0_renders_like_the_rest_export(shell, sample_dir):
    doc, X, data = shell
    np.testing.assert_allclose(X[0], doc.rest_points(), atol=1e-9)
    a = render_independent(data, 300)
    b = render_independent(svgwriter.save(doc, doc.rest_points()), 300)
    assert pixel_agreement(a, b) >= 0.999


@pytest.mark.parametrize("name", PAINT)
def test_paint_is_animated_alongside(sample_dir, name):
    doc = svgdoc.load(str(sample_dir / "paint" / name))
    _d, X = _animation(doc, frames=4)
    data = svganim.animated_svg(doc, X, 12)
    for f in range(4):
        static, seen = smil.frame(data, f)
        a = render_independent(static, 240)
        b = render_independent(svgwriter.save(doc, X[f]), 240)
        assert pixel_agreement(a, b) >= 0.995, (name, f)
    if name in ("text.svg", "linear-bbox.svg", "radial-user-transform.svg", "image.svg"):
        assert seen.get(SVG + "animateTransform", 0) >= 4, "the map of the text/gradient is animated"


def test_fit_page_holds_every_frame(shell):
    doc, X, _ = shell
    data = svganim.animated_svg(doc, X * 1.6, 24, fit_page=True)
    vb = [float(v) for v in ET.fromstring(data).get("viewBox").split()]
    boxes = np.array([bezier.tight_bbox(Xf) for Xf in X * 1.6])
    assert vb[0] <= boxes[:, 0].min() + 1e-6 and vb[0] + vb[2] >= boxes[:, 2].max() - 1e-6
    assert vb[1] <= boxes[:, 1].min() + 1e-6 and vb[1] + vb[3] >= boxes[:, 3].max() - 1e-6
    assert "<animate attributeName=\"viewBox\"" not in data.decode()   # one page for all frames


def test_rotation_of_a_text_map_is_unwrapped(sample_dir):
    doc = svgdoc.load(str(sample_dir / "paint" / "text.svg"))
    rest = doc.rest_points()
    c = rest.reshape(-1, 2).mean(0)
    frames = np.stack([affine.apply(affine.rotate(a, *c), rest.reshape(-1, 2)).reshape(rest.shape)
                       for a in np.linspace(0, 340, 9)])
    data = svganim.animated_svg(doc, frames, 8).decode()
    rot = re.search(r'type="rotate"[^>]*values="([^"]+)"', data).group(1).split(";")
    angles = np.array([float(v) for v in rot])
    assert (np.diff(angles[:-1]) > 0).all() and angles[-2] == pytest.approx(340, abs=1e-6)


def test_bad_input_is_one_line(shell):
    doc, X, _ = shell
    with pytest.raises(SvgError, match="fps must be positive"):
        svganim.animated_svg(doc, X, 0)
    with pytest.raises(SvgError, match="at least one frame"):
        svganim.animated_svg(doc, X[:0], 24)
    with pytest.raises(SvgError):
        svganim.animated_svg(doc, X[:, :5], 24)
