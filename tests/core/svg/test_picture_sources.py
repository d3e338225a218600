"""Where warped pictures come from and what they sit in: linked files, schemes never fetched,
broken and huge pictures, opacity and clips, patterns, ``<use>`` clones, animation."""
from __future__ import annotations

import base64
import re

import numpy as np
import pytest

from splineskin.core import limits, pipeline
from splineskin.core.errors import SplineSkinWarning
from splineskin.core.geometry import affine
from splineskin.core.svg import document as svgdoc
from splineskin.core.svg import picture
from splineskin.core.svg import writer as svgwriter
from tests.core.svg.test_picture import cases

BENT = np.stack([affine.IDENTITY, affine.IDENTITY,
                 affine.compose(affine.translate(0, -20), affine.rotate(35, 180, 100))])
HANDLES = np.array([[20.0, 100.0], [100.0, 100.0], [180.0, 100.0]])
PNG = base64.b64encode(cases.png_bytes(cases.checkerboard(32, 4))).decode()


def page(body: str) -> bytes:
    return ('<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" '
            'width="200" height="200" viewBox="0 0 200 200">'
            '<path d="M20 40 L180 40 L180 160 L20 160 Z" fill="none" stroke="#000"/>'
            + body + "</svg>").encode()


def export(data: bytes, path=None, **kw) -> bytes:
    if path is not None:
        path.write_bytes(data)
    doc = svgdoc.load(path if path is not None else data)
    d = pipeline.build(doc, HANDLES, weights="shepard")
    base = path.parent if path is not None else None
    return svgwriter.save(doc, d.per_spline(d.solve(BENT)), **kw,
                          pictures=picture.Pictures(d.field.evaluate, BENT, base=base))


def image(href: str, extra: str = "") -> str:
    return f'<image x="40" y="60" width="120" height="80" xlink:href="{href}" {extra}/>'


def warped_count(svg: bytes) -> int:
    """How many PNG data URIs of ``svg`` are not the input's picture (warped copies)."""
    return sum(u != PNG.encode() for u in re.findall(rb'href="data:image/png;base64,([^"]*)"', svg))


def test_a_linked_file_beside_the_svg_is_read_and_embedded_warped(tmp_path):
    (tmp_path / "pics").mkdir()
    (tmp_path / "pics" / "board.png").write_bytes(base64.b64decode(PNG))
    out = export(page(image("pics/board.png")), tmp_path / "art.svg")
    assert warped_count(out) == 1 and b"pics/board.png" not in out


@pytest.mark.parametrize("href, why", [
    ("https://example.com/a.png", "is not fetched"),
    ("../outside.png", "outside the SVG's folder"),
    ("/etc/hosts", "outside the SVG's folder"),
    ("missing.png", "is not found"),
    ("data:image/png;base64,iVBORw0KGgo=", "not a picture that can be read"),
], ids=["http", "parent", "absolute", "missing", "broken"])
def test_a_picture_that_cannot_be_read_keeps_its_affine_map_with_one_line(tmp_path, href, why):
    with pytest.warns(SplineSkinWarning, match=why) as caught:
        out = export(page(image(href)), tmp_path / "art.svg")
    assert len(caught) == 1 and "\n" not in str(caught[0].message)
    tag = re.search(rb"<image[^>]*>", out).group(0)
    assert href.encode() in tag and b"transform=" in tag


def test_a_huge_picture_is_refused_and_a_big_warp_is_capped(monkeypatch):
    monkeypatch.setattr(limits, "MAX_PICTURE_PIXELS", 100)
    with pytest.warns(SplineSkinWarning, match="pixel limit of a picture to warp"):
        out = export(page(image(f"data:image/png;base64,{PNG}")))
    assert warped_count(out) == 0
    monkeypatch.setattr(limits, "MAX_PICTURE_PIXELS", 10 ** 8)
    monkeypatch.setattr(limits, "MAX_WARPED_PIXELS", 2000)
    with pytest.warns(SplineSkinWarning, match="lower resolution"):
        out = export(page(image(f"data:image/png;base64,{PNG}")))
    uri = re.search(rb'href="data:image/png;base64,([^"]*)"', out).group(1)
    from splineskin.core.raster import codec
    h, w = codec.decode(base64.b64decode(uri), "x").shape[:2]
    assert w * h <= 2000


def test_opacity_stays_and_a_clip_path_keeps_the_images_frame():
    clip = ('<clipPath id="c" clipPathUnits="userSpaceOnUse"><circle cx="100" cy="100" r="45"/>'
            '</clipPath>')
    out = export(page(clip + image(f"data:image/png;base64,{PNG}",
                                   'opacity="0.5" clip-path="url(#c)"')))
    tag = re.search(rb"<image[^>]*>", out).group(0)
    assert warped_count(out) == 1 and b'opacity="0.5"' in tag
    assert b"transform=" not in tag           # the clip copy is in the image's own user space
    assert b'clip-path="url(#c-ss' in out      # and deformed


def test_an_image_in_a_pattern_follows_the_patterns_map():
    pat = ('<defs><pattern id="p" width="40" height="40" patternUnits="userSpaceOnUse">'
           + image(f"data:image/png;base64,{PNG}").replace('x="40" y="60" width="120" '
                                                             'height="80"', 'width="40" height="40"')
           + '</pattern></defs><rect x="30" y="50" width="140" height="100" fill="url(#p)"/>')
    out = export(page(pat))
    assert warped_count(out) == 0 and b"patternTransform=" in out


def test_a_use_of_an_image_draws_its_own_warped_copy():
    body = ('<defs>' + image(f"data:image/png;base64,{PNG}", 'id="pic"') + '</defs>'
            '<use xlink:href="#pic"/>')
    out = export(page(body))
    assert warped_count(out) == 1
    defs = out[out.index(b"<defs>"):out.index(b"</defs>")]
    assert PNG.encode() in defs              # the referenced original is left as it was
    kept = export(page(body), expand_clones=False)
    assert warped_count(kept) == 0 and re.search(rb"<use[^>]*transform=", kept)


def test_animated_svg_gives_pictures_their_affine_map():
    from splineskin.core.anim import svganim
    doc = svgdoc.load(page(image(f"data:image/png;base64,{PNG}")))
    d = pipeline.build(doc, HANDLES, weights="shepard")
    frames = [d.per_spline(d.solve(T)) for T in (np.tile(affine.IDENTITY, (3, 1, 1)), BENT)]
    out = svganim.animated_svg(doc, frames, 12.0)
    assert warped_count(out) == 0 and b"animateTransform" in out


def test_frames_warp_their_pictures(tmp_path):
    from splineskin.core.anim import frames as framesmod
    doc = svgdoc.load(page(image(f"data:image/png;base64,{PNG}")))
    d = pipeline.build(doc, HANDLES, weights="shepard")
    poses = np.stack([np.tile(affine.IDENTITY, (3, 1, 1)), BENT])
    pts = [d.per_spline(d.solve(T)) for T in poses]
    written = framesmod.write_sequence(doc, pts, tmp_path / "f", jobs=1,
                                       pictures=(picture.Pictures(d.field.evaluate, poses[0]), poses))
    svgs = [p.read_bytes() for p in written]
    assert warped_count(svgs[0]) == 0 and warped_count(svgs[1]) == 1
