"""core.svg.writer: the splice writer (byte-for-byte identity, shapes turned into paths, export)."""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from splineskin.core.geometry import bezier
from splineskin.core.svg import document as svgdoc
from splineskin.core.svg import writer as svgwriter
from splineskin.core.geometry import affine
from splineskin.core.errors import SvgError


HERE = Path(__file__).resolve().parent
SAMPLES = HERE.parents[2] / "sample_svgs"
NS = 'xmlns="http://www.w3.org/2000/svg"'


def svg(body: str, attrs: str = "") -> bytes:
    return f'<svg {NS} {attrs}>{body}</svg>'.encode()


def test_singular_ctm_is_skipped_with_warning_and_refused_on_export():
    doc = svgdoc.load(svg('<path d="M0 0 L1 1"/><g transform="scale(0)"><path id="flat" d="M0 0 L5 5"/></g>'))
    assert [e.id for e in doc.elements] == [None]
    assert any("<path id='flat'>: skipped" in w and "singular" in w for w in doc.warnings)
    # save refuses to map points through a singular CTM (defensive: load never makes one)
    doc.elements[0].ctm = affine.scale(0.0, 1.0)
    assert svgwriter.save(doc, doc.rest_points()) == doc.source   # untouched: fine
    with pytest.raises(SvgError, match="cannot write <path> .*singular"):
        svgwriter.save(doc, doc.rest_points() + 1.0)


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
    out = svgwriter.save(doc, pts)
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
    out = svgwriter.save(doc, doc.rest_points() * 2)
    assert out.startswith(b'<s:svg xmlns:s="http://www.w3.org/2000/svg"><s:path id="c" d="M')
    np.testing.assert_allclose(svgdoc.load(out).rest_points(), doc.rest_points() * 2, atol=1e-8)


def test_tag_rules_follow_a_shape_turned_into_a_path():
    doc = svgdoc.load(svg('<style>rect { fill: red } path { fill: blue }</style>'
                          '<rect id="r" width="4" height="4" style="stroke: green"/>'))
    out = svgwriter.save(doc, doc.rest_points() + 1)
    again = svgdoc.load(out)
    assert again.elements[0].tag == "path"
    assert again.element_style(0)["fill"] == "red" and again.element_style(0)["stroke"] == "green"


def test_identity_export_is_byte_for_byte():
    for f in sorted(SAMPLES.glob("*.svg")):
        doc = svgdoc.load(f)
        assert svgwriter.save(doc, doc.rest_points()) == f.read_bytes()
        assert svgwriter.save(doc, [s.points for s in doc.splines]) == f.read_bytes()


def test_numbers_keep_ten_significant_digits():
    doc = svgdoc.load(svg('<path d="M1000 1000 L1001 1001"/>'))
    out = svgwriter.save(doc, doc.rest_points() + 1e-6)
    assert b"M1000.000001,1000.000001" in out


def test_save_accepts_more_curves_per_spline():
    doc = svgdoc.load(svg('<path d="M0 0 C0 10 10 10 10 0 Z"/><path d="M20 0 L30 0"/>'))
    closed = doc.splines[0].points
    a, b = bezier.split(closed[0], 0.3)
    out = svgwriter.save(doc, [np.array([a, b, *closed[1:]]), doc.splines[1].points])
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
    with pytest.raises(SvgError, match=message):
        svgwriter.save(doc, bad)


def test_export_is_atomic_and_refuses_to_overwrite_the_input(tmp_path):
    f = tmp_path / "in.svg"
    f.write_bytes(svg('<path d="M0 0 L1 0"/>'))
    doc = svgdoc.load(f)
    moved = doc.rest_points() + 1
    with pytest.raises(SvgError, match="refusing to overwrite the input"):
        svgwriter.export(doc, moved, f)
    with pytest.raises(SvgError, match="refusing to overwrite the input"):
        svgwriter.export(doc, moved, tmp_path / "." / "in.svg")
    assert f.read_bytes() == doc.source
    out = tmp_path / "out.svg"
    svgwriter.export(doc, moved, out)
    np.testing.assert_allclose(svgdoc.load(out).rest_points(), moved)
    svgwriter.export(doc, moved, f, allow_overwrite_input=True)
    assert f.read_bytes() == out.read_bytes()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in.svg", "out.svg"]  # no temp files
    with pytest.raises(SvgError, match="cannot write"):
        svgwriter.export(doc, moved, tmp_path / "missing-folder" / "x.svg")


def test_utf16_input_loads_and_writes():
    text = '<?xml version="1.0" encoding="UTF-16"?><svg xmlns="http://www.w3.org/2000/svg"><path id="é" d="M0 0 L1 1"/></svg>'
    doc = svgdoc.load(text.encode("utf-16"))
    out = svgwriter.save(doc, doc.rest_points() + 1)
    again = svgdoc.load(out)
    assert again.elements[0].id == "é"
    np.testing.assert_allclose(again.rest_points(), doc.rest_points() + 1)


def test_rewritten_style_keeps_its_entities_escaped():
    """A moved element whose style holds escaped characters stays well-formed XML."""
    from splineskin.core.svg import document as svgdoc
    from splineskin.core.svg import writer as svgwriter

    data = (b'<svg xmlns="http://www.w3.org/2000/svg"><rect width="4" height="2" '
            b'style="font-family:&quot;A&amp;B&quot;;stroke:#000;stroke-width:2"/></svg>')
    doc = svgdoc.load(data)
    out = svgwriter.save(doc, doc.rest_points() * 2.0)      # stroke width follows: style rewritten
    again = svgdoc.load(out)
    assert again.elements[0].style["font-family"] == '"A&B"'
    assert again.elements[0].style["stroke-width"] == "4"


def test_a_cancelled_export_stops_and_an_uncancelled_one_is_the_same():
    from splineskin.core.errors import Cancelled
    doc = svgdoc.load(svg('<path d="M0 0 C1 0 2 1 3 3"/><path d="M5 5 L9 9"/>'))
    moved = doc.rest_points() + 0.5
    want = svgwriter.save(doc, moved)
    assert svgwriter.save(doc, moved, cancelled=lambda: False) == want
    asked = []
    with pytest.raises(Cancelled, match="export cancelled"):
        svgwriter.save(doc, moved, cancelled=lambda: asked.append(1) or len(asked) > 1)
    assert len(asked) == 2          # asked before each element: stopped at the second


def test_only_elements_whose_paint_follows_fit_a_local_map(monkeypatch):
    from splineskin.core.svg import follow
    doc = svgdoc.load(svg(
        '<defs><linearGradient id="g"><stop offset="0"/><stop offset="1" stop-color="red"/>'
        '</linearGradient></defs>'
        '<path id="plain" fill="#123" d="M0 0 L4 0 L4 4 Z"/>'
        '<path id="grad" fill="url(#g)" d="M10 0 L14 0 L14 4 Z"/>'
        '<path id="line" fill="none" stroke="#000" stroke-width="2" d="M20 0 L24 4"/>'))
    fitted = []
    real = follow.local_map
    monkeypatch.setattr(follow, "local_map",
                        lambda rest, new, ctm: fitted.append(len(rest)) or real(rest, new, ctm))
    T = affine.compose(affine.rotate(10), affine.scale(1.5))
    out = svgwriter.save(doc, affine.apply(T, doc.rest_points().reshape(-1, 2)).reshape(-1, 4, 2))
    assert len(fitted) == 2          # the gradient's and the stroke's, not the plain fill's
    assert b"gradientTransform" in out and b'style="fill:url(#g' in out   # its own copy
    assert b"stroke-width:3" in out   # 2 × √det(1.5² ·R) = 3
    fitted.clear()
    out_no_scale = svgwriter.save(doc, doc.rest_points() + 1.0, scale_strokes=False)
    assert len(fitted) == 1 and b"gradientTransform" in out_no_scale   # strokes stay put


def _long_path(n: int) -> bytes:
    rng = np.random.default_rng(3)
    steps = " ".join("l%.4f %.4f" % tuple(v) for v in rng.normal(size=(n, 2)))
    return (f'<svg xmlns="http://www.w3.org/2000/svg"><path id="long" d="M0 0 {steps}"/>'
            '<path id="short" d="M0 0 L5 5"/></svg>').encode()


def test_long_elements_get_short_path_data_with_the_same_geometry():
    """Issue 27: past COMPACT_CURVES an element's data is written short (on a grid of 1e-7 of
    its extent); a moved short element keeps the usual form."""
    doc = svgdoc.load(_long_path(svgwriter.COMPACT_CURVES + 1))
    moved = doc.rest_points() * 1.5 + 0.25
    out = svgwriter.save(doc, moved)
    d = re.search(rb'id="long" d="([^"]*)"', out).group(1)
    assert d.startswith(b"M") and b"l" in d and b"C" not in d     # lines stayed lines
    assert b'id="short" d="M0.25,0.25 C' in out
    again = svgdoc.load(out)
    extent = float(np.ptp(moved.reshape(-1, 2), axis=0).max())
    np.testing.assert_allclose(again.rest_points(), moved, atol=1e-7 * extent)


def test_an_attribute_that_would_reach_the_limit_is_refused(monkeypatch):
    from splineskin.core import limits
    doc = svgdoc.load(_long_path(svgwriter.COMPACT_CURVES + 1))
    monkeypatch.setattr(limits, "MAX_ATTRIBUTE_BYTES", 50_000)
    with pytest.raises(SvgError, match=r"<path id='long'>.*written short.*50000 bytes or more"):
        svgwriter.save(doc, doc.rest_points() * 1.5)


@pytest.mark.parametrize("name", ["mask.svg", "clip-user.svg", "clip-bbox-group.svg",
                                  "symbol-clone.svg"])
def test_an_export_deformed_again_stays_well_formed(name):
    """A clip or mask copy is written with its own xmlns: deforming that export again must not
    carry the first copy's xmlns into the second (a duplicate attribute: not XML)."""
    from splineskin.core import pipeline
    data = (SAMPLES / "paint" / name).read_bytes()
    for _ in range(2):
        doc = svgdoc.load(data, name=name)
        P = doc.rest_points().reshape(-1, 2)
        lo, hi = P.min(axis=0), P.max(axis=0)
        H = lo + (hi - lo) * np.array([[0.2, 0.2], [0.8, 0.3], [0.5, 0.8]])
        d = pipeline.build(doc, H, weights="shepard")
        T = np.repeat(np.eye(2, 3)[None], 3, axis=0)
        T[2, :, 2] = (hi - lo) * 0.05
        data = svgwriter.save(doc, d.per_spline(d.solve(T)))
        again = svgdoc.load(data, name=name)       # well-formed (the reader refuses duplicates)
        assert len(again.splines) >= len(doc.splines)  # (expanded clones add their copies)
