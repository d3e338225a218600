"""Inkscape draws our exports as resvg does (issue 26): the paint samples and Inkscape's own
shapes, bent, exported, then drawn by ``inkscape`` (1.2 here) in one run and by resvg.

Skipped where Inkscape is not installed (Debian: ``apt-get install inkscape``). One Inkscape
start for the whole module (~2 s plus ~0.2 s a file).
"""
from __future__ import annotations

import io
import shutil
import subprocess

import numpy as np
import pytest

from splineskin.core.anim import svganim
from splineskin.core.svg import document as svgdoc
from splineskin.core.svg import writer as svgwriter
from tests.conftest import SAMPLE_DIR, pixel_agreement, render_independent
from tests.core.svg.test_portable import INKSCAPE_SHAPES

#: Samples Inkscape and resvg draw alike as they are (text: other fonts; image: Inkscape draws
#: a data URI's pixels otherwise; filter-blur: another blur), so a difference is the export's.
SKIP = {"text.svg", "image.svg", "filter-blur.svg"}
SIZE = 200
#: Inkscape 1.2 rasterises a pattern tile at a whole number of pixels, so a tile that the map
#: scales (19.09 px instead of 20) lands off resvg's on every dot's edge — in an input file as
#: well (pattern-user.svg with patternTransform="scale(0.9546)": 95.9% of pixels alike). These
#: are held to that: Inkscape draws the pattern, where an href-only copy drew it untransformed.
SCALED_TILES = {"pattern-user": 0.95, "pattern-bbox": 0.95, "pattern-animated": 0.95}


def bend(P: np.ndarray) -> np.ndarray:
    """A smooth non-affine deformation of points (…,2) about the page centre."""
    x, y = P[..., 0] - 100, P[..., 1] - 100
    return np.stack([100 + x + 0.0025 * y * y, 100 + y - 0.12 * x + 0.0015 * x * y], axis=-1)


def exports() -> dict[str, bytes]:
    out = {}
    for path in sorted((SAMPLE_DIR / "paint").glob("*.svg")):
        if path.name not in SKIP:
            doc = svgdoc.load(path)
            out[path.stem] = svgwriter.save(doc, bend(doc.rest_points()))
    doc = svgdoc.load(INKSCAPE_SHAPES)
    out["inkscape-shapes"] = svgwriter.save(doc, bend(doc.rest_points()))
    doc = svgdoc.load(SAMPLE_DIR / "paint" / "pattern-user.svg")
    X = doc.rest_points()
    # an animation: renderers without SMIL (Inkscape, resvg) draw its static frame 0
    out["pattern-animated"] = svganim.animated_svg(doc, [bend(X), X, bend(bend(X))], 12)
    return out


@pytest.fixture(scope="module")
def drawn(tmp_path_factory) -> dict[str, tuple[np.ndarray, bytes]]:
    if shutil.which("inkscape") is None:
        pytest.skip("Inkscape is not installed (apt-get install inkscape)")
    from PIL import Image

    tmp = tmp_path_factory.mktemp("inkscape")
    files = exports()
    actions = ""
    for name, data in files.items():
        (tmp / f"{name}.svg").write_bytes(data)
        actions += (f"file-open:{tmp / name}.svg;export-filename:{tmp / name}.png;"
                    f"export-width:{SIZE};export-background:white;"
                    "export-background-opacity:1;export-do;file-close;")
    subprocess.run(["inkscape", f"--actions={actions}"], capture_output=True, timeout=300,
                   check=False)
    out = {}
    for name, data in files.items():
        png = tmp / f"{name}.png"
        img = np.asarray(Image.open(io.BytesIO(png.read_bytes())).convert("RGBA")) \
            if png.exists() else None
        out[name] = (img, data)
    return out


@pytest.mark.parametrize("name", sorted(exports()))
def test_inkscape_draws_the_export_as_resvg_does(drawn, name):
    img, data = drawn[name]
    assert img is not None, f"Inkscape wrote no PNG for {name}"
    want = render_independent(data, SIZE, img.shape[0] if img.shape[0] != SIZE else None)
    agree = pixel_agreement(img, want)
    goal = SCALED_TILES.get(name, 0.99)
    assert agree >= goal, f"{name}: {agree:.4f} of pixels alike"
