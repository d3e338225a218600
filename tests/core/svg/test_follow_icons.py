"""Paint follows on real icons from other people's tools (Debian's gartoon theme, made with
Sodipodi/Inkscape: gradients with href chains, strokes, groups with transforms), judged by
resvg. Skipped where the theme is not installed (``apt-get install gnome-icon-theme-gartoon``).
"""
from __future__ import annotations

from pathlib import Path

import pytest

from splineskin.core.errors import SplineSkinError
from splineskin.core.geometry import affine
from splineskin.core.svg import document as svgdoc
from splineskin.core.svg import writer as svgwriter
from tests.conftest import pixel_agreement, render_independent
from tests.core.svg.test_follow import wrapped

ICONS = Path("/usr/share/icons/gartoon/scalable")
#: every 8th icon with a gradient, in name order: a fixed, varied sample of the theme
SAMPLE = sorted(p for p in ICONS.rglob("*.svg") if b"Gradient" in p.read_bytes())[::8] \
    if ICONS.is_dir() else []


@pytest.mark.skipif(not SAMPLE, reason=f"the gartoon icon theme is not installed ({ICONS})")
@pytest.mark.parametrize("path", SAMPLE, ids=lambda p: p.stem)
def test_real_icon_follows_a_similarity(path):
    try:
        doc = svgdoc.load(path)
        before = render_independent(doc.source, 128)
    except (SplineSkinError, ValueError) as err:
        pytest.skip(f"not an input for this test: {err}")
    cx, cy = doc.width / 2, doc.height / 2
    T = affine.compose(affine.translate(cx + 0.05 * doc.width, cy), affine.compose(
        affine.rotate(30), affine.compose(affine.scale(0.8), affine.translate(-cx, -cy))))
    Td = affine.compose(affine.invert(doc.viewbox_transform),
                        affine.compose(T, doc.viewbox_transform))
    got = render_independent(svgwriter.save(doc, affine.apply(Td, doc.rest_points())), 128)
    want = render_independent(wrapped(doc.source, Td), 128)
    agree = pixel_agreement(got, want)
    assert agree >= 0.995, (f"{path.name}: {agree:.4f} (untouched: "
                           f"{pixel_agreement(before, want):.4f})")
