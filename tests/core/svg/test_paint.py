"""core.svg.paint: colours, opacity, dashes, gradients and an element's paint, without Qt."""
from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pytest

from splineskin.core.svg.paint import (NAMED_COLORS, Color, Gradient, GradientResolver,
                                       parse_color, parse_dashes, parse_opacity, resolve_paint)


@pytest.mark.parametrize("text, rgba", [
    ("red", (255, 0, 0, 1.0)),                 # SVG named colour
    ("  ReD ", (255, 0, 0, 1.0)),              # keywords are case-insensitive, blanks ignored
    ("#0f0", (0, 255, 0, 1.0)),                # short hex
    ("#0f08", (0, 255, 0, 0x88 / 255)),        # SVG2 #rgba
    ("#11223380", (17, 34, 51, 128 / 255)),    # SVG2 #rrggbbaa (alpha last, not #aarrggbb)
    ("rgb(10, 20, 30)", (10, 20, 30, 1.0)),
    ("rgb(100%, 0%, 50%)", (255, 0, 128, 1.0)),  # 50% of 255 = 127.5 rounds to 128
    ("rgba(0,0,255,0.5)", (0, 0, 255, 0.5)),
    ("rgba(0 0 255 / 50%)", (0, 0, 255, 0.5)),   # CSS4 space syntax
    ("rgb(300, -5, 1e2)", (255, 0, 100, 1.0)),   # channels clamp; exponents are numbers
])
def test_parse_color(text, rgba):
    c = parse_color(text)
    assert (c.r, c.g, c.b) == rgba[:3]
    assert c.alpha == pytest.approx(rgba[3])


@pytest.mark.parametrize("text", [None, "", "none", "transparent", "#12", "#ggg", "rgb(1,2)",
                                  "rgb(a,b,c)", "notacolour", "url(#g)"])
def test_parse_color_gives_none_for_no_colour(text):
    assert parse_color(text) is None


def test_parse_color_current_and_keyword_table():
    assert parse_color("currentColor", current="blue") == Color(0, 0, 255)
    assert parse_color("currentcolor", current="currentColor") == Color(0, 0, 0)
    assert len(NAMED_COLORS) == 147   # SVG 1.1 §4.4
    assert NAMED_COLORS["cornflowerblue"] == 0x6495ED and NAMED_COLORS["grey"] == NAMED_COLORS["gray"]


@pytest.mark.parametrize("text, value", [
    ("0.5", 0.5), ("50%", 0.5), ("2", 1.0), ("-1", 0.0), (None, 0.25), ("bad", 0.25),
    ("0.5px", 0.25),
])
def test_parse_opacity_clamps_and_defaults(text, value):
    assert parse_opacity(text, 0.25) == value


@pytest.mark.parametrize("text, dashes", [
    ("none", None), ("5 3", (5.0, 3.0)), ("5,3,2", (5.0, 3.0, 2.0, 5.0, 3.0, 2.0)),
    ("1mm 2", (96 / 25.4, 2.0)), ("0 0", None), ("5 -1", None), ("5 x", None),
])
def test_parse_dashes(text, dashes):
    got = parse_dashes(text)
    assert got == (None if dashes is None else pytest.approx(dashes))


def test_resolve_paint_folds_opacities_and_hides_invisible_elements():
    p = resolve_paint({"fill": "#ff0000", "fill-opacity": "0.5", "stroke": "black",
                       "stroke-width": "3", "opacity": "0.25", "fill-rule": "evenodd",
                       "stroke-linecap": "round"})
    assert p.fill == Color(255, 0, 0, 0.5) and p.stroke == Color(0, 0, 0, 1.0)
    assert p.stroke_style.width == 3.0 and p.stroke_style.linecap == "round"
    assert p.opacity == 0.25 and p.evenodd
    assert resolve_paint({}).fill == Color(0, 0, 0) and resolve_paint({}).stroke is None
    assert resolve_paint({"visibility": "hidden"}).opacity == 0.0
    assert resolve_paint({"display": "none"}).opacity == 0.0


GRADIENTS = ET.fromstring(
    '<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink">'
    '<linearGradient id="base" spreadMethod="reflect"><stop offset="0" stop-color="red"/>'
    '<stop offset="40%" style="stop-color:blue;stop-opacity:0.5"/>'
    '<stop offset="0.2" stop-color="lime"/></linearGradient>'
    '<linearGradient id="g" xlink:href="#base" x1="0" x2="0" y2="1" '
    'gradientUnits="userSpaceOnUse" gradientTransform="translate(5 0)"/>'
    '<radialGradient id="r" href="#base" cx="25%"/>'
    '<linearGradient id="empty"/><linearGradient id="loop" href="#loop"/></svg>')


def test_gradients_resolve_with_href_inheritance():
    res = GradientResolver(GRADIENTS)
    g = res.gradient("g", opacity=0.5)
    assert isinstance(g, Gradient) and g.kind == "linear" and g.spread == "reflect"
    assert g.geometry == {"x1": 0.0, "y1": 0.0, "x2": 0.0, "y2": 1.0}
    assert not g.bounding_box_units
    np.testing.assert_array_equal(g.transform, [[1, 0, 5], [0, 1, 0]])
    # offsets never decrease; stop-opacity and the paint's opacity multiply
    assert [s.offset for s in g.stops] == [0.0, 0.4, 0.4]
    assert g.stops[1].color == Color(0, 0, 255, 0.25)
    r = res.gradient("r")
    assert r.kind == "radial" and r.bounding_box_units
    assert r.geometry == {"cx": 0.25, "cy": 0.5, "r": 0.5, "fx": 0.25, "fy": 0.5}
    assert res.gradient("empty") is None and res.gradient("loop") is None
    assert res.gradient("nope") is None


def test_url_paint_falls_back_to_the_colour_after_it():
    res = GradientResolver(GRADIENTS)
    assert isinstance(resolve_paint({"fill": "url(#g)"}, res).fill, Gradient)
    assert resolve_paint({"fill": "url(#nope) green"}, res).fill == Color(0, 128, 0)
    assert resolve_paint({"fill": "url(#g) green"}).fill == Color(0, 128, 0)  # no resolver
    assert resolve_paint({"fill": "url(#nope)"}, res).fill is None
