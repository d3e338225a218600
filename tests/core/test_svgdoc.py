"""The SVG document model: loading, transforms, styles, writing back, bad input."""
from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np
import pytest

from splineskin.core.geometry import bezier
from splineskin.core.svg import document as svgdoc
from splineskin.core.svg import xmltree as svgxml
from splineskin.core.geometry import affine
from splineskin.core.svg import transform as tf
from splineskin.core.errors import SvgError
from splineskin.core.fileio import write_atomic

HERE = Path(__file__).resolve().parent
SAMPLES = HERE.parents[1] / "sample_svgs"
NS = 'xmlns="http://www.w3.org/2000/svg"'


def svg(body: str, attrs: str = "") -> bytes:
    return f'<svg {NS} {attrs}>{body}</svg>'.encode()


def local_subpaths(doc, i):
    return [s.points for s in doc.elements[i].subpaths]


# --- the document API -------------------------------------------------------------------------

def test_document_arrays_and_offsets():
    doc = svgdoc.load(svg('<path d="M0 0 L1 0 L1 1 Z M5 5 L6 6"/><circle cx="0" cy="0" r="1"/>'))
    off = doc.spline_offsets()
    assert off.dtype == np.int64 and off[0] == 0 and off[-1] == len(doc.rest_points())
    assert doc.closed_flags().tolist() == [True, False, True]
    assert [(s.element, s.subpath) for s in doc.splines] == [(0, 0), (0, 1), (1, 0)]
    X = doc.rest_points()
    X[:] = 99  # a copy: the document is unchanged
    assert doc.splines[0].points[0, 0, 0] == 0
    np.testing.assert_allclose(doc.bbox(), bezier.bbox(doc.rest_points()))
    np.testing.assert_allclose(doc.bbox()[2:], [6, 6])
    assert [e.tag for e in doc.elements] == ["path", "circle"]
    assert doc.rest_points().dtype == np.float64 and doc.rest_points().shape[1:] == (4, 2)


def test_viewbox_and_size():
    doc = svgdoc.load(svg('<path d="M0 0 L10 10"/>', 'width="2in" height="96" viewBox="-10 0 20 10"'))
    assert (doc.width, doc.height) == (192.0, 96.0)
    # meet: scale min(192/20, 96/10) = 9.6, centred horizontally
    np.testing.assert_allclose(doc.viewbox_transform, affine.matrix(9.6, 0, 0, 9.6, 96 + 0, 0))
    # the splines stay in user coordinates (viewBox not applied)
    np.testing.assert_allclose(doc.rest_points()[0, 3], [10, 10])
    doc = svgdoc.load(svg('<path d="M0 0 L10 10"/>', 'viewBox="0 0 40 20"'))
    assert (doc.width, doc.height) == (40.0, 20.0)


def test_sha256_and_name(tmp_path):
    f = tmp_path / "a.svg"
    f.write_bytes(svg('<path d="M0 0 L1 1"/>'))
    doc = svgdoc.load(f)
    import hashlib
    assert doc.sha256 == hashlib.sha256(f.read_bytes()).hexdigest()
    assert doc.name == "a.svg" and doc.path == f


# --- transforms ---------------------------------------------------------------------------------

NESTED = '''
<g transform="translate(30 -4)">
  <g transform="rotate(25 10 10) scale(1.5 0.7)">
    <g transform="matrix(0.9 0.2 -0.3 1.1 5 6) skewX(12)">
      <path id="p" transform="translate(3 1)" d="M0 0 C10 0 20 10 20 20 L0 25 Z"/>
    </g>
  </g>
</g>'''


def _flattened_twin() -> bytes:
    ctm = tf.parse_transform("translate(30 -4) rotate(25 10 10) scale(1.5 0.7) "
                             "matrix(0.9 0.2 -0.3 1.1 5 6) skewX(12) translate(3 1)")
    pts = affine.apply(ctm, np.array([[0, 0], [10, 0], [20, 10], [20, 20], [0, 25]], float))
    f = [f"{v:.17g}" for v in pts.reshape(-1)]
    d = f"M{f[0]} {f[1]} C{f[2]} {f[3]} {f[4]} {f[5]} {f[6]} {f[7]} L{f[8]} {f[9]} Z"
    return svg(f'<path id="p" d="{d}"/>')


def test_nested_transforms_load_like_the_flattened_twin():
    nested = svgdoc.load(svg(NESTED))
    flat = svgdoc.load(_flattened_twin())
    np.testing.assert_allclose(nested.rest_points(), flat.rest_points(), atol=1e-9)
    assert nested.closed_flags().tolist() == flat.closed_flags().tolist() == [True]
    # the CTM is kept per element
    np.testing.assert_allclose(
        affine.apply(nested.elements[0].ctm, nested.elements[0].subpaths[0].points),
        nested.splines[0].points)


def test_export_restores_original_local_coordinates():
    src = svg(NESTED)
    doc = svgdoc.load(src)
    out = svgdoc.save(doc, doc.rest_points() + 1e-7)
    # the transforms are kept, only d changed, in local coordinates
    assert out.count(b"transform=") == src.count(b"transform=")
    again = svgdoc.load(out)
    for a, b in zip(local_subpaths(doc, 0), local_subpaths(again, 0)):
        np.testing.assert_allclose(a, b, atol=1e-6)
    d = again.elements[0].node.get("d")
    assert d.startswith("M") and d.rstrip().endswith("Z")


def test_nested_svg_viewport_is_part_of_the_ctm():
    doc = svgdoc.load(svg('<svg x="10" y="20" width="100" height="50" viewBox="0 0 10 5">'
                          '<path d="M0 0 L10 5"/></svg>'))
    np.testing.assert_allclose(doc.rest_points()[0, [0, 3]], [[10, 20], [110, 70]])


def test_singular_ctm_is_skipped_with_warning_and_refused_on_export():
    doc = svgdoc.load(svg('<path d="M0 0 L1 1"/><g transform="scale(0)"><path id="flat" d="M0 0 L5 5"/></g>'))
    assert [e.id for e in doc.elements] == [None]
    assert any("<path id='flat'>: skipped" in w and "singular" in w for w in doc.warnings)
    # save refuses to map points through a singular CTM (defensive: load never makes one)
    doc.elements[0].ctm = affine.scale(0.0, 1.0)
    assert svgdoc.save(doc, doc.rest_points()) == doc.source   # untouched: fine
    with pytest.raises(SvgError, match="cannot write <path> .*singular"):
        svgdoc.save(doc, doc.rest_points() + 1.0)


# --- what is drawn -----------------------------------------------------------------------------

def test_not_drawn_containers_are_skipped_use_and_text_become_companions():
    body = ''.join(f'<{t}><path d="M0 0 L9 9"/></{t}>' for t in
                   ("defs", "clipPath", "mask", "symbol", "marker", "pattern"))
    body += ('<path id="real" d="M1 1 L2 2"/><use href="#real" x="4"/><text>hello</text>'
             '<foreign:thing xmlns:foreign="urn:x"><path d="M0 0 L7 7"/></foreign:thing>')
    doc = svgdoc.load(svg(body))
    assert [(e.id, e.role) for e in doc.elements] == [("real", "art"), ("real", "clone"),
                                                      (None, "proxy")]
    assert [o.kind for o in doc.owners] == ["clone", "proxy"]
    np.testing.assert_allclose(doc.splines[1].points, doc.splines[0].points + [4, 0])
    assert doc.warnings == []


def test_display_none_is_kept_and_flagged_hidden():
    doc = svgdoc.load(svg('<g style="display:none"><path id="h" d="M0 0 L1 1"/></g>'
                          '<path id="v" d="M0 0 L1 1"/><path id="h2" display="none" d="M0 0 L2 2"/>'))
    assert [(e.id, e.hidden) for e in doc.elements] == [("h", True), ("v", False), ("h2", True)]


def test_shapes_load_as_splines():
    doc = svgdoc.load(svg(
        '<rect x="1" y="2" width="10" height="5"/>'
        '<rect x="0" y="0" width="10" height="10" rx="2"/>'
        '<circle cx="5" cy="5" r="3"/><ellipse cx="0" cy="0" rx="4" ry="2"/>'
        '<line x1="0" y1="0" x2="3" y2="4"/><polyline points="0,0 1,1 2,0"/>'
        '<polygon points="0 0 4 0 4 4"/><rect width="0" height="5"/>'))
    assert [e.tag for e in doc.elements] == ["rect", "rect", "circle", "ellipse", "line",
                                             "polyline", "polygon"]  # zero-width rect: nothing
    assert doc.closed_flags().tolist() == [True, True, True, True, False, False, True]
    rect = doc.splines[0].points
    np.testing.assert_allclose(bezier.bbox(rect), [1, 2, 11, 7])
    assert len(rect) == 4
    circle = bezier.evaluate(doc.splines[2].points, np.linspace(0, 1, 50)).reshape(-1, 2)
    np.testing.assert_allclose(np.linalg.norm(circle - 5, axis=-1), 3, atol=1e-4)
    np.testing.assert_allclose(doc.splines[4].points, [bezier.line_to_cubic([0, 0], [3, 4])])
    assert doc.segment_counts["arc"] == 4 + 1 + 1 and doc.segment_counts["line"] == 4 + 4 + 1 + 2 + 3


def test_zero_length_path_loads():
    doc = svgdoc.load(svg('<path d="M0 0 L0 0"/>'))
    assert doc.rest_points().shape == (1, 4, 2)
    assert svgdoc.save(doc, doc.rest_points()) == doc.source


def test_lengths_with_units_on_shapes():
    doc = svgdoc.load(svg('<circle cx="1in" cy="0" r="10mm"/>'))
    pts = bezier.evaluate(doc.rest_points(), np.linspace(0, 1, 101)).reshape(-1, 2)
    np.testing.assert_allclose([pts[:, 0].min(), pts[:, 0].max()],
                               [96 - 96 / 2.54, 96 + 96 / 2.54], atol=1e-4)


# --- styles ------------------------------------------------------------------------------------

def test_element_style_cascade():
    doc = svgdoc.load(svg(
        '<style>path { stroke: blue } .leaf { fill: green; stroke-width: 3 } '
        '#special { fill: purple } .imp { fill: gray !important } a > b { fill: red }</style>'
        '<g fill="red" stroke-width="7" opacity="0.5" color="orange">'
        '  <path id="a" d="M0 0 L1 1"/>'
        '  <path id="special" class="leaf" fill="yellow" d="M0 0 L1 1"/>'
        '  <path class="leaf" style="fill: black; stroke: currentColor" d="M0 0 L1 1"/>'
        '  <path class="imp" style="fill: white" d="M0 0 L1 1"/>'
        '  <path style="fill: inherit; stroke-width: inherit" fill="none" d="M0 0 L1 1"/>'
        '</g>'))
    s = [doc.element_style(i) for i in range(5)]
    assert s[0]["fill"] == "red" and s[0]["stroke"] == "blue" and s[0]["stroke-width"] == "7"
    assert s[0]["opacity"] == "1"                     # opacity does not inherit
    assert s[1]["fill"] == "purple" and s[1]["stroke-width"] == "3"  # #id beats .class beats attr
    assert s[2]["fill"] == "black" and s[2]["stroke"] == "orange"    # style attr; currentColor
    assert s[3]["fill"] == "gray"                     # !important beats the style attribute
    assert s[4]["fill"] == "red" and s[4]["stroke-width"] == "7"     # inherit
    assert any("CSS" in w for w in doc.warnings)      # 'a > b' is reported, not applied
    with pytest.raises(IndexError):
        doc.element_style(5)


# --- writing back ------------------------------------------------------------------------------

SHAPE_DOC = ('<?xml version="1.0"?>\n<!-- keep me -->\n'
             '<svg xmlns="http://www.w3.org/2000/svg" xmlns:ink="http://www.inkscape.org/namespaces/inkscape" '
             'width="100" height="100">\n'
             '  <metadata><ink:data ink:x="1">meta</ink:data></metadata>\n'
             '  <rect id="r" class="c" ink:label="box" x="10" y="10" width="30" height="20" rx="5" '
             'fill="#123456" style="stroke:red"><title>box</title></rect>\n'
             '  <circle id="c" cx="70" cy="70" r="10" fill="blue"/>\n'
             '  <text x="5" y="95">text stays</text>\n'
             '</svg>\n').encode()


def test_changed_shape_becomes_path_keeping_everything_else():
    doc = svgdoc.load(SHAPE_DOC)
    pts = [s.points.copy() for s in doc.splines]
    pts[0] = pts[0] + [1.0, 0.0]          # move the rect only
    out = svgdoc.save(doc, pts)
    text = out.decode()
    tag = re.search(r"<path [^>]*>", text).group()
    for attr in ('id="r"', 'class="c"', 'ink:label="box"', 'fill="#123456"', 'style="stroke:red"'):
        assert attr in tag
    for gone in ("x=", "y=", "width=", "rx="):
        assert f" {gone}" not in tag
    assert "<title>box</title></path>" in text          # end tag renamed too
    assert '<circle id="c" cx="70" cy="70" r="10" fill="blue"/>' in text  # unchanged: verbatim
    for keep in ("<!-- keep me -->", '<ink:data ink:x="1">meta</ink:data>', "text stays",
                 '<?xml version="1.0"?>'):
        assert keep in text
    again = svgdoc.load(out)
    np.testing.assert_allclose(again.splines[0].points, pts[0], atol=1e-8)
    assert again.elements[0].tag == "path" and again.closed_flags()[0]


def test_prefixed_svg_namespace_keeps_its_prefix():
    src = (b'<s:svg xmlns:s="http://www.w3.org/2000/svg"><s:circle id="c" cx="5" cy="5" r="2"/>'
           b'</s:svg>')
    doc = svgdoc.load(src)
    out = svgdoc.save(doc, doc.rest_points() * 2)
    assert out.startswith(b'<s:svg xmlns:s="http://www.w3.org/2000/svg"><s:path id="c" d="M')
    np.testing.assert_allclose(svgdoc.load(out).rest_points(), doc.rest_points() * 2, atol=1e-8)


def test_tag_rules_follow_a_shape_turned_into_a_path():
    doc = svgdoc.load(svg('<style>rect { fill: red } path { fill: blue }</style>'
                          '<rect id="r" width="4" height="4" style="stroke: green"/>'))
    out = svgdoc.save(doc, doc.rest_points() + 1)
    again = svgdoc.load(out)
    assert again.elements[0].tag == "path"
    assert again.element_style(0)["fill"] == "red" and again.element_style(0)["stroke"] == "green"


def test_identity_export_is_byte_for_byte():
    for f in sorted(SAMPLES.glob("*.svg")):
        doc = svgdoc.load(f)
        assert svgdoc.save(doc, doc.rest_points()) == f.read_bytes()
        assert svgdoc.save(doc, [s.points for s in doc.splines]) == f.read_bytes()


def test_numbers_keep_ten_significant_digits():
    doc = svgdoc.load(svg('<path d="M1000 1000 L1001 1001"/>'))
    out = svgdoc.save(doc, doc.rest_points() + 1e-6)
    assert b"M1000.000001,1000.000001" in out


def test_save_accepts_more_curves_per_spline():
    doc = svgdoc.load(svg('<path d="M0 0 C0 10 10 10 10 0 Z"/><path d="M20 0 L30 0"/>'))
    closed = doc.splines[0].points
    a, b = bezier.split(closed[0], 0.3)
    out = svgdoc.save(doc, [np.array([a, b, *closed[1:]]), doc.splines[1].points])
    again = svgdoc.load(out)
    assert [len(s.points) for s in again.splines] == [len(closed) + 1, 1]
    assert again.closed_flags().tolist() == [True, False]
    np.testing.assert_allclose(again.splines[0].points[:2], [a, b], atol=1e-9)


@pytest.mark.parametrize("bad, message", [
    (np.zeros((3, 4, 2)), r"must be \(2,4,2\)"),
    ([np.zeros((1, 4, 2))], "must list 2 per-spline arrays"),
    ([np.zeros((1, 4, 2)), np.zeros((0, 4, 2))], r"control_points\[1\] must be \(s,4,2\) with s >= 1"),
    ([np.zeros((1, 4, 2)), np.full((1, 4, 2), np.nan)], "NaN or infinity"),
])
def test_save_checks_its_input(bad, message):
    doc = svgdoc.load(svg('<path d="M0 0 L1 0"/><path d="M0 0 L2 0"/>'))
    with pytest.raises(ValueError, match=message):
        svgdoc.save(doc, bad)


# --- files -------------------------------------------------------------------------------------

def test_export_is_atomic_and_refuses_to_overwrite_the_input(tmp_path):
    f = tmp_path / "in.svg"
    f.write_bytes(svg('<path d="M0 0 L1 0"/>'))
    doc = svgdoc.load(f)
    moved = doc.rest_points() + 1
    with pytest.raises(SvgError, match="refusing to overwrite the input"):
        svgdoc.export(doc, moved, f)
    with pytest.raises(SvgError, match="refusing to overwrite the input"):
        svgdoc.export(doc, moved, tmp_path / "." / "in.svg")
    assert f.read_bytes() == doc.source
    out = tmp_path / "out.svg"
    svgdoc.export(doc, moved, out)
    np.testing.assert_allclose(svgdoc.load(out).rest_points(), moved)
    svgdoc.export(doc, moved, f, allow_overwrite_input=True)
    assert f.read_bytes() == out.read_bytes()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in.svg", "out.svg"]  # no temp files
    with pytest.raises(SvgError, match="cannot write"):
        svgdoc.export(doc, moved, tmp_path / "missing-folder" / "x.svg")


def test_write_atomic_keeps_the_old_file_on_failure(tmp_path, monkeypatch):
    f = tmp_path / "a.txt"
    write_atomic(f, b"old")

    def broken_replace(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", broken_replace)
    with pytest.raises(OSError, match="disk full"):
        write_atomic(f, b"new")
    assert f.read_bytes() == b"old" and [p.name for p in tmp_path.iterdir()] == ["a.txt"]
    with pytest.raises(TypeError, match="bytes"):
        write_atomic(f, "text")


# --- bad input ---------------------------------------------------------------------------------

@pytest.mark.parametrize("data, message", [
    # each case: the input and what the one-line message must say
    (b"", "not a well-formed XML file"),
    (b"just text", "not a well-formed XML file"),
    (b"<svg><path></svg>", "not a well-formed XML file"),
    (b"<html><body/></html>", "not an SVG document \\(the root element is <html>\\)"),
    (b'<svg xmlns="urn:other"/>', "not an SVG document"),
    (svg(""), "no paths to deform"),
    (svg('<text>only text</text><defs><path d="M0 0 L1 1"/></defs>'), "no paths to deform"),
    (svg('<path id="leaf" d="M0 0 L 5 ?"/>'), "bad path data in <path id='leaf'>.*'\\?'"),
    (svg('<path d="M0 0 L 5 Q"/>'), "drawable element #1.*'Q'"),
    (svg('<path d="M0 0 L nan 5"/>'), "'nan'"),
    (svg('<path d="M0 0 L 1e400 5"/>'), "non-finite"),
    (svg('<g transform="scale(1e300)"><path d="M0 0 L1e300 5"/></g>'), "non-finite coordinates"),
    (svg('<circle cx="inf" cy="0" r="1"/>'), "bad cx='inf' on <circle>"),
    (svg('<polygon id="pg" points="0 0 1 x"/>'), "bad points on <polygon id='pg'>.*'x'"),
    (svg('<path transform="rotate(x)" d="M0 0 L1 1"/>'), "bad transform"),
    (b'<!DOCTYPE svg [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;&a;">]><svg/>',
     "refusing DOCTYPE entity 'b'"),
    (b'<!DOCTYPE svg [<!ENTITY x SYSTEM "file:///etc/passwd">]><svg>&x;</svg>',
     "refusing external or parameter entity 'x'"),
    (b'<!DOCTYPE svg [<!ENTITY % p "x">]><svg/>', "refusing external or parameter entity"),
])
def test_bad_input_gives_one_line_svg_error(data, message):
    with pytest.raises(SvgError, match=message) as info:
        svgdoc.load(data)
    assert "\n" not in str(info.value)


def test_illustrator_namespace_entities_are_allowed():
    src = (b'<!DOCTYPE svg PUBLIC "-//W3C//DTD SVG 1.1//EN" "http://www.w3.org/Graphics/SVG/1.1/DTD/svg11.dtd" ['
           b'<!ENTITY ns_svg "http://www.w3.org/2000/svg">]>'
           b'<svg xmlns="&ns_svg;"><path d="M0 0 L1 1"/></svg>')
    doc = svgdoc.load(src)
    assert doc.curve_count() == 1
    assert svgdoc.save(doc, doc.rest_points() + 1).startswith(src[:150])


def test_entity_expansion_is_bounded():
    ents = "".join(f'<!ENTITY e{i} "{"x" * 1000}">' for i in range(3))
    refs = "&e0;&e1;&e2;" * 2000   # 6 MB of text from a 40 kB file
    data = f'<!DOCTYPE svg [{ents}]><svg {NS}><desc>{refs}</desc></svg>'.encode()
    with pytest.raises(SvgError, match="entity expansion"):
        svgdoc.load(data)


def test_file_errors(tmp_path, monkeypatch):
    with pytest.raises(SvgError, match="no such file"):
        svgdoc.load(tmp_path / "missing.svg")
    with pytest.raises(SvgError, match="it is a folder"):
        svgdoc.load(tmp_path)
    f = tmp_path / "big.svg"
    f.write_bytes(svg('<path d="M0 0 L1 1"/>'))
    monkeypatch.setattr(svgdoc, "MAX_BYTES", 10)
    with pytest.raises(SvgError, match="over the .* limit"):
        svgdoc.load(f)
    with pytest.raises(SvgError, match="over the .* limit"):
        svgdoc.load(f.read_bytes())
    monkeypatch.undo()

    def denied(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(svgxml, "open", denied, raising=False)
    with pytest.raises(SvgError, match="permission denied"):
        svgdoc.load(f)
    with pytest.raises(TypeError, match="path or bytes"):
        svgdoc.load(42)


def test_utf16_input_loads_and_writes():
    text = '<?xml version="1.0" encoding="UTF-16"?><svg xmlns="http://www.w3.org/2000/svg"><path id="é" d="M0 0 L1 1"/></svg>'
    doc = svgdoc.load(text.encode("utf-16"))
    out = svgdoc.save(doc, doc.rest_points() + 1)
    again = svgdoc.load(out)
    assert again.elements[0].id == "é"
    np.testing.assert_allclose(again.rest_points(), doc.rest_points() + 1)
