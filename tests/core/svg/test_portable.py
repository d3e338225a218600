"""Exports every client draws alike (core/svg/portable.py, inkscape_attrs.py, follow.py's
self-contained copies): the written structure, judged by resvg; Inkscape itself draws them in
test_inkscape_export.py."""
from __future__ import annotations

import re
from xml.etree import ElementTree as ET

import numpy as np
import pytest

from splineskin.core.anim import svganim
from splineskin.core.geometry import affine
from splineskin.core.svg import document as svgdoc
from splineskin.core.svg import portable
from splineskin.core.svg import writer as svgwriter
from splineskin.core.svg.inkscape_attrs import SHAPE_PARAMETERS, shape_parameter
from tests.conftest import SAMPLE_DIR, pixel_agreement, render_independent
from tests.core.svg.test_follow import MAPS, wrapped

PAINT = SAMPLE_DIR / "paint"
TURN = affine.compose(affine.translate(100, 100), affine.compose(
    affine.rotate(25), affine.compose(affine.matrix(0.9, 0, 0.2, 0.8, 0, 0),
                                      affine.translate(-100, -100))))
SVG = "http://www.w3.org/2000/svg"

#: An Inkscape 1.2 ellipse arc, star and spiral (paths drawn from their parameters there).
INKSCAPE_SHAPES = b"""<svg xmlns="http://www.w3.org/2000/svg"
 xmlns:sodipodi="http://sodipodi.sourceforge.net/DTD/sodipodi-0.dtd"
 xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" width="200" height="200">
<path sodipodi:type="arc" id="arc" inkscape:label="eye" sodipodi:cx="60" sodipodi:cy="60"
 sodipodi:rx="30" sodipodi:ry="20" sodipodi:start="0" sodipodi:end="3" sodipodi:open="true"
 sodipodi:arc-type="arc" d="m 90,60 a 30,20 0 0 1 -18.2,18.4 30,20 0 0 1 -41.5,-15.6"
 fill="none" stroke="#000" stroke-width="4"/>
<path sodipodi:type="star" id="star" sodipodi:sides="5" sodipodi:cx="140" sodipodi:cy="140"
 sodipodi:r1="40" sodipodi:r2="16" sodipodi:arg1="0.95" sodipodi:arg2="1.58"
 inkscape:flatsided="false" inkscape:rounded="0" inkscape:randomized="0"
 d="M 163,172 139,156 116,173 124,145 101,128 130,128 139,100 148,127 177,127 154,144 Z"
 fill="#fc0"/>
<path id="lpe" inkscape:path-effect="#pe1" inkscape:original-d="M 20,180 L 80,120"
 d="M 20,180 L 80,120" stroke="#00f" stroke-width="3"/>
</svg>"""


def _copies(out: str) -> list[ET.Element]:
    root = ET.fromstring(out)
    return [n for n in root.iter() if re.search(r"-ss\d+$", n.get("id") or "")
            and n.tag.rsplit("}", 1)[-1] in ("linearGradient", "radialGradient", "pattern")]


@pytest.mark.parametrize("name", ["linear-user", "linear-bbox", "radial-href", "shared-gradient",
                                  "radial-user-transform", "stroke-gradient", "pattern-user",
                                  "pattern-bbox"])
def test_paint_copies_need_no_href(name):
    doc = svgdoc.load(PAINT / f"{name}.svg")
    out = svgwriter.save(doc, affine.apply(TURN, doc.rest_points())).decode()
    copies = _copies(out)
    assert copies, "the map moves the paint: there are copies"
    for c in copies:
        local = c.tag.rsplit("}", 1)[-1]
        assert not any(k.endswith("href") for k in c.attrib), ET.tostring(c)
        kids = [k.tag.rsplit("}", 1)[-1] for k in c]
        assert kids and (local == "pattern" or set(kids) == {"stop"}), kids
        want = {"linearGradient": {"x1", "y1", "x2", "y2"},
                "radialGradient": {"cx", "cy", "r"}}.get(local, {"width", "height"})
        if local != "pattern" and c.get("gradientUnits") == "userSpaceOnUse" \
                and name == "linear-user":
            assert want <= set(c.attrib)
    # the rendering is that of the wrapped input (the old href copies drew it so in resvg too)
    agree = pixel_agreement(render_independent(out.encode()),
                            render_independent(wrapped(doc.source, TURN)))
    assert agree > 0.97, agree


def test_radial_copy_of_an_href_chain_carries_geometry_and_stops():
    doc = svgdoc.load(PAINT / "radial-href.svg")
    out = svgwriter.save(doc, affine.apply(TURN, doc.rest_points())).decode()
    (copy,) = _copies(out)
    assert {k: copy.get(k) for k in ("cx", "cy", "r", "fx", "fy")} == \
        {"cx": "0.4", "cy": "0.35", "r": "0.6", "fx": "0.3", "fy": "0.3"}
    assert [s.get("stop-color") for s in copy] == ["#fff", "#39f", "#013"]


def test_ids_inside_a_pattern_copy_are_left_out_or_renamed_with_their_references():
    src = (b'<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" '
           b'width="100" height="100"><defs><pattern id="p" patternUnits="userSpaceOnUse" '
           b'width="10" height="10"><rect id="cell" width="5" height="5"/>'
           b'<use id="u" xlink:href="#cell" x="5" y="5"/></pattern></defs>'
           b'<path d="M10 10H90V90H10Z" fill="url(#p)"/></svg>')
    doc = svgdoc.load(src)
    out = svgwriter.save(doc, affine.apply(affine.rotate(10, 50, 50), doc.rest_points())).decode()
    (copy,) = _copies(out)
    rect, use = list(copy)
    assert use.get("id") is None and rect.get("id") not in (None, "cell")
    assert use.get("{http://www.w3.org/1999/xlink}href") == "#" + rect.get("id")


def test_an_animated_pattern_copy_carries_the_patterns_content():
    doc = svgdoc.load(PAINT / "pattern-user.svg")
    X = doc.rest_points()
    frames = [affine.apply(affine.rotate(a, 100, 100), X) for a in (0, 10, 20)]
    out = svganim.animated_svg(doc, frames, 12).decode()
    (copy,) = _copies(out)
    assert not any(k.endswith("href") for k in copy.attrib)
    assert [k.tag.rsplit("}", 1)[-1] for k in copy][-2:] == ["rect", "circle"]
    assert copy.find(f"{{{SVG}}}animateTransform") is not None


def test_inkscape_shape_parameters_are_dropped_where_the_geometry_is_rewritten():
    doc = svgdoc.load(INKSCAPE_SHAPES)
    assert svgwriter.save(doc, doc.rest_points()) == doc.source     # untouched: kept
    out = svgwriter.save(doc, affine.apply(affine.translate(3, 4), doc.rest_points()))
    assert not re.search(rb"sodipodi:(type|cx|cy|rx|ry|start|end|open|arc-type|sides|r1|r2|arg)"
                         rb"|inkscape:(flatsided|rounded|randomized|original-d|path-effect)", out)
    assert b'inkscape:label="eye"' in out and b'id="star"' in out
    assert all(shape_parameter(p) for p in SHAPE_PARAMETERS) and not shape_parameter(b"id")
    # only one element moved: the others keep theirs
    per = [s.points.copy() for s in doc.splines]
    per[0] = per[0] + 1.0
    one = svgwriter.save(doc, per)
    assert b'sodipodi:type="star"' in one and b'sodipodi:type="arc"' not in one


def test_a_written_clip_path_has_no_transform_its_children_carry_it():
    doc = svgdoc.load(PAINT / "clip-bbox-group.svg")
    out = svgwriter.save(doc, affine.apply(TURN, doc.rest_points())).decode()
    clip = re.search(r"<clipPath\b[^>]*>(.*?)</clipPath>", out.split("</defs>", 1)[1], re.S)
    assert clip and "transform=" not in clip.group(0)[:clip.group(0).index(">")]
    # the clip's own rotate(10 0.5 0.5) and its bounding box, on the ellipse (now a path)
    assert re.search(r'<path[^>]*transform="matrix\(', clip.group(1))
    agree = pixel_agreement(render_independent(out.encode()),
                            render_independent(wrapped(doc.source, TURN)))
    assert agree > 0.99, agree


@pytest.mark.parametrize("name, prop", [("clip-user", "clip-path"), ("mask", "mask")])
def test_clip_and_mask_copies_are_presentation_attributes(name, prop):
    doc = svgdoc.load(PAINT / f"{name}.svg")
    out = svgwriter.save(doc, affine.apply(TURN, doc.rest_points())).decode()
    assert re.search(rf'\s{prop}="url\(#[^)]*-ss\d+\)"', out)
    assert not re.search(rf'style="[^"]*{prop}\s*:', out)


def test_a_clip_path_declared_in_style_moves_to_the_attribute():
    src = (b'<svg xmlns="http://www.w3.org/2000/svg" width="100" height="100"><defs>'
           b'<clipPath id="c"><circle cx="50" cy="50" r="30"/></clipPath></defs>'
           b'<path d="M10 10H90V90H10Z" style="fill:#f00;clip-path:url(#c)"/></svg>')
    doc = svgdoc.load(src)
    out = svgwriter.save(doc, affine.apply(affine.translate(5, 0), doc.rest_points())).decode()
    assert re.search(r'<path[^>]*style="fill:#f00"[^>]*clip-path="url\(#c-ss0\)"', out) or \
        re.search(r'<path[^>]*clip-path="url\(#c-ss0\)"[^>]*style="fill:#f00"', out), out


def test_reference_keeps_a_style_sheet_clip_in_style():
    doc = svgdoc.load(b'<svg xmlns="http://www.w3.org/2000/svg"><style>.k{clip-path:url(#c)}'
                      b'</style><path class="k" d="M0 0H9V9Z"/></svg>')
    node = next(n for n in doc.root.iter() if n.get("class") == "k")
    assert portable.reference(node, "clip-path", "url(#n)", doc.stylesheet) == \
        ({"clip-path": "url(#n)"}, {})
    assert portable.reference(node, "clip-path", "url(#n)") == ({}, {"clip-path": "url(#n)"})


def test_an_expanded_symbol_keeps_its_viewport_clip():
    # the stars' stroke tips stick out of the symbol's viewBox: clipped in the input, so in the
    # export too (without the clip 0.5% of pixels differ at all, with it 0.01%)
    doc = svgdoc.load(PAINT / "symbol-clone.svg")
    T = MAPS["similarity"]
    out = svgwriter.save(doc, affine.apply(T, doc.rest_points()))
    assert out.count(b"-viewport-ss") == 4          # two clips, each referenced once
    got = render_independent(out, 400)
    want = render_independent(wrapped(doc.source, T), 400)
    assert pixel_agreement(got, want, tolerance=0) > 0.999


def test_a_symbol_that_shows_its_overflow_gets_no_clip():
    text = (PAINT / "symbol-clone.svg").read_bytes().replace(b'viewBox="0 0 10 10"',
                                                           b'viewBox="0 0 10 10" overflow="visible"')
    doc = svgdoc.load(text)
    out = svgwriter.save(doc, affine.apply(TURN, doc.rest_points()))
    assert b"-viewport-ss" not in out and b"<use" not in out


def test_frame_on_children_skips_nested_elements_and_comments():
    inner = b'<!-- a --><g><path d="M0 0"/></g><text x="1">t<tspan>u</tspan></text>'
    out = portable.frame_on_children(inner, "scale(2)")
    assert out == (b'<!-- a --><g transform="scale(2)"><path d="M0 0"/></g>'
                   b'<text x="1" transform="scale(2)">t<tspan>u</tspan></text>')


def test_identity_exports_stay_byte_identical():
    for path in sorted(PAINT.glob("*.svg")) + sorted(SAMPLE_DIR.glob("*.svg")):
        doc = svgdoc.load(path)
        assert svgwriter.save(doc, doc.rest_points()) == doc.source, path.name
    assert np.isfinite(TURN).all()
