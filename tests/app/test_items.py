"""app.canvas.paint and app.canvas.items: core paint values → Qt, paths built from control points."""
from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pytest
from PySide6.QtGui import QColor, QPainterPath

from splineskin.app.graphics.paths import PathBuilder, polyline_path
from splineskin.app.graphics.paint import make_paint
from splineskin.core.svg.paint import GradientResolver

I = np.array([[1.0, 0, 0], [0, 1.0, 0]])


def test_paint_scales_stroke_by_the_ctm_and_applies_opacities(qapp):
    ctm = np.array([[2.0, 0, 5], [0, 2.0, 0]])
    p = make_paint({"fill": "#ff0000", "fill-opacity": "0.5", "stroke": "black",
                    "stroke-width": "3", "opacity": "0.25", "fill-rule": "evenodd",
                    "stroke-linecap": "round"}, ctm, None)
    assert p.pen.widthF() == pytest.approx(6.0)   # local width × CTM scale
    assert p.brush.color().alphaF() == pytest.approx(0.5, abs=0.01)
    assert p.opacity == 0.25 and p.evenodd
    assert make_paint({"fill": "none"}, I, None).brush is None
    assert make_paint({}, I, None).pen is None    # SVG default: black fill, no stroke


def test_gradients_resolve_with_href_inheritance(qapp):
    root = ET.fromstring(
        '<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink">'
        '<linearGradient id="base"><stop offset="0" stop-color="red"/>'
        '<stop offset="1" style="stop-color:blue;stop-opacity:0.5"/></linearGradient>'
        '<linearGradient id="g" xlink:href="#base" x1="0" x2="0" y2="1"/></svg>')
    p = make_paint({"fill": "url(#g)"}, I, GradientResolver(root))
    grad = p.brush.gradient()
    stops = grad.stops()
    assert [s[0] for s in stops] == [0.0, 1.0]
    assert stops[1][1].blue() == 255 and abs(stops[1][1].alphaF() - 0.5) < 0.01
    assert (grad.finalStop().x(), grad.finalStop().y()) == (0.0, 1.0)
    # a missing gradient falls back to the colour after url(...)
    q = make_paint({"fill": "url(#nope) green"}, I, GradientResolver(root))
    assert q.brush.color() == QColor("green")


def reference_path(points, closed):
    path = QPainterPath()
    path.moveTo(*points[0, 0])
    for c in points:
        path.cubicTo(*c[1], *c[2], *c[3])
    if closed:
        path.lineTo(*points[0, 0])
    return path


def test_path_builder_matches_cubicto(qapp):
    rng = np.random.default_rng(3)
    X = rng.random((7, 4, 2)) * 100
    offsets = np.array([0, 3, 5, 7])
    closed = np.array([True, False, True])
    element_of_spline = np.array([0, 0, 1])
    b = PathBuilder(offsets, closed, element_of_spline, 3, [False, True, False])
    paths = b.build(X)
    assert len(paths) == 3 and paths[2].isEmpty()   # element 2 has no curves
    ref = reference_path(X[0:3], True)
    ref.moveTo(*X[3, 0])
    for c in X[3:5]:
        ref.cubicTo(*c[1], *c[2], *c[3])
    got = paths[0]
    assert got.elementCount() == ref.elementCount()
    for i in range(ref.elementCount()):
        a, r = got.elementAt(i), ref.elementAt(i)
        assert (a.type, a.x, a.y) == (r.type, r.x, r.y)
    assert paths[1].fillRule().name == "OddEvenFill"
    assert paths[1].elementCount() == reference_path(X[5:7], True).elementCount()


def test_polyline_path(qapp):
    P = np.arange(12, dtype=float).reshape(2, 3, 2)
    path = polyline_path(P)
    assert path.elementCount() == 6
    assert (path.elementAt(4).x, path.elementAt(4).y) == (8.0, 9.0)


def test_static_backdrop_shows_text_but_hides_the_deformed_art(qapp, make_window):
    from splineskin.app.canvas.backdrop import static_backdrop_svg
    from splineskin.core.svg import document as svgdoc
    from splineskin.core.svg import writer as svgwriter
    from tests.conftest import SAMPLE_DIR

    doc = svgdoc.load(SAMPLE_DIR / "shell.svg")
    data = static_backdrop_svg(doc)
    root = ET.fromstring(data)
    ns = "{http://www.w3.org/2000/svg}"
    assert root.find(f".//{ns}text").text == "Pecten"          # the caption is kept
    hidden = [el for el in root.iter() if el.get("display") == "none"]
    assert len(hidden) == sum(r.role == "art" for r in doc.elements)   # the art hidden
    # the document itself is left as it was
    assert all(ref.node.get("display") is None for ref in doc.elements)
    assert svgwriter.save(doc, doc.rest_points()) == doc.source
    # the window draws it behind the art; a drawing without text gets no backdrop
    win = make_window(SAMPLE_DIR / "shell.svg")
    assert win.canvas.backdrop.item is not None and win.canvas.backdrop.item.zValue() < 0
    plain = svgdoc.load(b'<svg xmlns="http://www.w3.org/2000/svg"><path d="M0 0 L3 0"/></svg>')
    assert static_backdrop_svg(plain) is None



def test_coarsened_builder_draws_flat_curves_as_chords(qapp):
    rng = np.random.default_rng(2)
    P = rng.normal(size=(6, 4, 2)) * 10
    # element 0: a closed spline of 3 curves and an open one of 1; element 1: 2 curves
    builder = PathBuilder(np.array([0, 3, 4, 6]), np.array([True, False, False]), [0, 0, 1], 2,
                          [False, True])
    flat = np.array([False, True, True, False, True, False])
    full, coarse = builder.build(P), builder.coarsened(flat).build(P)
    want = []
    for parts in (((0, 3, True), (3, 4, False)), ((4, 6, False),)):
        path = QPainterPath()
        for a, b, closed in parts:
            path.moveTo(*P[a, 0])
            for c in range(a, b):
                if flat[c]:
                    path.lineTo(*P[c, 3])
                else:
                    path.cubicTo(*P[c, 1], *P[c, 2], *P[c, 3])
            if closed:
                path.lineTo(*P[a, 0])
        want.append(path)
    for got, ref, whole in zip(coarse, want, full):
        assert got.elementCount() == ref.elementCount() < whole.elementCount()
        for i in range(ref.elementCount()):
            g, r = got.elementAt(i), ref.elementAt(i)
            assert (g.type, g.x, g.y) == (r.type, r.x, r.y)
        assert got.fillRule() == whole.fillRule()
    assert coarse[1].fillRule() != coarse[0].fillRule()   # even-odd vs non-zero kept
