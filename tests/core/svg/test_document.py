"""core.svg.document: the model and the reader (CTMs, viewports, shapes, styles, bad input)."""
from __future__ import annotations


import numpy as np
import pytest

from splineskin.core.geometry import bezier
from splineskin.core.svg import document as svgdoc
from splineskin.core.svg import writer as svgwriter
from splineskin.core.svg import xmltree as svgxml
from splineskin.core.geometry import affine
from splineskin.core.svg import transform as tf
from splineskin.core.errors import SvgError


NS = 'xmlns="http://www.w3.org/2000/svg"'


def svg(body: str, attrs: str = "") -> bytes:
    return f'<svg {NS} {attrs}>{body}</svg>'.encode()


def local_subpaths(doc, i):
    return [s.points for s in doc.elements[i].subpaths]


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
    out = svgwriter.save(doc, doc.rest_points() + 1e-7)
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
    assert svgwriter.save(doc, doc.rest_points()) == doc.source


def test_lengths_with_units_on_shapes():
    doc = svgdoc.load(svg('<circle cx="1in" cy="0" r="10mm"/>'))
    pts = bezier.evaluate(doc.rest_points(), np.linspace(0, 1, 101)).reshape(-1, 2)
    np.testing.assert_allclose([pts[:, 0].min(), pts[:, 0].max()],
                               [96 - 96 / 2.54, 96 + 96 / 2.54], atol=1e-4)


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


@pytest.mark.parametrize("data, message", [
    # each case: the input and what the one-line message must say
    (b"", "not a well-formed XML file"),
    (b"just text", "not a well-formed XML file"),
    (b"<svg><path></svg>", "not a well-formed XML file"),
    (b"<html><body/></html>", "not an SVG document \\(the root element is <html>\\)"),
    (b'<svg xmlns="urn:other"/>', "not an SVG document"),
    (svg(""), "no paths to deform"),
    (svg('<text>only text</text><defs><path d="M0 0 L1 1"/></defs>'), "no paths to deform"),
    (svg('<defs><image width="5" height="5" href="p.png"/></defs>'), "no paths to deform"),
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


def test_a_picture_alone_is_a_drawing_to_deform():
    # its box is a spline of its own, which the picture bends with (Puppet Warp on a photo)
    doc = svgdoc.load(svg('<image x="10" y="20" width="30" height="40" href="p.png"/>'))
    assert [r.role for r in doc.elements] == ["proxy"]
    box = doc.rest_points().reshape(-1, 2)
    np.testing.assert_allclose([box.min(axis=0), box.max(axis=0)], [[10, 20], [40, 60]])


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


@pytest.mark.parametrize("transform", ["scale(1e-310)", "scale(1e-160) scale(1e-160)",
                                       "matrix(1e-101 0 0 1e-101 5 5)"])
def test_elements_shrunk_to_nothing_are_skipped_where_the_ctm_is_made(transform):
    """Issue 27: an element whose CTM underflows is skipped with a warning (as scale(0) is), and
    the rest of the drawing deforms and exports; the skipped element stays as written."""
    src = (f'<svg xmlns="http://www.w3.org/2000/svg"><path id="t" transform="{transform}" '
           'd="M0 0 L1 1 L0 1 Z"/><path id="a" d="M0 0 L9 0 L9 9 Z"/></svg>').encode()
    doc = svgdoc.load(src)
    assert [e.id for e in doc.elements] == ["a"]
    assert any("<path id='t'>: skipped" in w and "1e-100" in w for w in doc.warnings)
    out = svgwriter.save(doc, doc.rest_points() + 1)
    assert f'<path id="t" transform="{transform}" d="M0 0 L1 1 L0 1 Z"/>'.encode() in out
    np.testing.assert_allclose(svgdoc.load(out).rest_points(), doc.rest_points() + 1)
