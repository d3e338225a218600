"""What SVG elements are painted with, Qt-free: colours, opacity, gradients, strokes.

Input is an element's computed style (:func:`splineskin.core.svg.style.compute_style`:
strings as written in the SVG); output are plain values in the element's *local* units, which
a renderer turns into its own pens and brushes (the editor: :mod:`splineskin.app.graphics.paint`).

Supported: the 147 SVG 1.1 colour keywords, ``#rgb`` / ``#rgba`` / ``#rrggbb`` /
``#rrggbbaa`` (SVG 2), ``rgb()`` / ``rgba()`` with numbers or percentages, ``currentColor``,
``none``; fill-rule; fill / stroke / element opacity; stroke width, caps, joins, miter limit,
dashes; ``linearGradient`` / ``radialGradient`` with stops, ``href`` inheritance,
``gradientUnits``, ``gradientTransform`` and ``spreadMethod``. Not supported (the renderer
draws the nearest plain paint): patterns, masks, filters, clip paths, markers.

A value that does not parse is ignored, as CSS ignores an invalid declaration: the property
keeps its initial value (an unknown colour paints nothing, a bad dash list draws solid).

Example
-------
>>> parse_color("#ff000080")
Color(r=255, g=0, b=0, alpha=0.5019607843137255)
>>> p = resolve_paint({"fill": "rgb(0, 100%, 0)", "fill-opacity": "50%", "stroke": "none"})
>>> p.fill, p.stroke, p.opacity
(Color(r=0, g=255, b=0, alpha=0.5), None, 1.0)
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import NamedTuple
from xml.etree import ElementTree as ET

import numpy as np

from splineskin.core.errors import SvgError
from splineskin.core.geometry.affine import IDENTITY
from splineskin.core.svg.numbers import NUMBER, parse_length
from splineskin.core.svg.style import parse_declarations
from splineskin.core.svg.transform import parse_transform
from splineskin.core.svg.xmltree import XLINK_NS, split_tag

#: SVG 1.1 colour keywords (§4.4) → 0xRRGGBB, from the table below (name, hex digits).
_KEYWORDS = """
aliceblue f0f8ff antiquewhite faebd7 aqua 00ffff aquamarine 7fffd4 azure f0ffff beige f5f5dc
bisque ffe4c4 black 000000 blanchedalmond ffebcd blue 0000ff blueviolet 8a2be2 brown a52a2a
burlywood deb887 cadetblue 5f9ea0 chartreuse 7fff00 chocolate d2691e coral ff7f50
cornflowerblue 6495ed cornsilk fff8dc crimson dc143c cyan 00ffff darkblue 00008b
darkcyan 008b8b darkgoldenrod b8860b darkgray a9a9a9 darkgreen 006400 darkgrey a9a9a9
darkkhaki bdb76b darkmagenta 8b008b darkolivegreen 556b2f darkorange ff8c00 darkorchid 9932cc
darkred 8b0000 darksalmon e9967a darkseagreen 8fbc8f darkslateblue 483d8b darkslategray 2f4f4f
darkslategrey 2f4f4f darkturquoise 00ced1 darkviolet 9400d3 deeppink ff1493 deepskyblue 00bfff
dimgray 696969 dimgrey 696969 dodgerblue 1e90ff firebrick b22222 floralwhite fffaf0
forestgreen 228b22 fuchsia ff00ff gainsboro dcdcdc ghostwhite f8f8ff gold ffd700
goldenrod daa520 gray 808080 green 008000 greenyellow adff2f grey 808080 honeydew f0fff0
hotpink ff69b4 indianred cd5c5c indigo 4b0082 ivory fffff0 khaki f0e68c lavender e6e6fa
lavenderblush fff0f5 lawngreen 7cfc00 lemonchiffon fffacd lightblue add8e6 lightcoral f08080
lightcyan e0ffff lightgoldenrodyellow fafad2 lightgray d3d3d3 lightgreen 90ee90
lightgrey d3d3d3 lightpink ffb6c1 lightsalmon ffa07a lightseagreen 20b2aa lightskyblue 87cefa
lightslategray 778899 lightslategrey 778899 lightsteelblue b0c4de lightyellow ffffe0
lime 00ff00 limegreen 32cd32 linen faf0e6 magenta ff00ff maroon 800000 mediumaquamarine 66cdaa
mediumblue 0000cd mediumorchid ba55d3 mediumpurple 9370db mediumseagreen 3cb371
mediumslateblue 7b68ee mediumspringgreen 00fa9a mediumturquoise 48d1cc mediumvioletred c71585
midnightblue 191970 mintcream f5fffa mistyrose ffe4e1 moccasin ffe4b5 navajowhite ffdead
navy 000080 oldlace fdf5e6 olive 808000 olivedrab 6b8e23 orange ffa500 orangered ff4500
orchid da70d6 palegoldenrod eee8aa palegreen 98fb98 paleturquoise afeeee palevioletred db7093
papayawhip ffefd5 peachpuff ffdab9 peru cd853f pink ffc0cb plum dda0dd powderblue b0e0e6
purple 800080 red ff0000 rosybrown bc8f8f royalblue 4169e1 saddlebrown 8b4513 salmon fa8072
sandybrown f4a460 seagreen 2e8b57 seashell fff5ee sienna a0522d silver c0c0c0 skyblue 87ceeb
slateblue 6a5acd slategray 708090 slategrey 708090 snow fffafa springgreen 00ff7f
steelblue 4682b4 tan d2b48c teal 008080 thistle d8bfd8 tomato ff6347 turquoise 40e0d0
violet ee82ee wheat f5deb3 white ffffff whitesmoke f5f5f5 yellow ffff00 yellowgreen 9acd32
"""
NAMED_COLORS = {name: int(digits, 16)
                for name, digits in zip(*[iter(_KEYWORDS.split())] * 2)}

_URL_RE = re.compile(r"url\(\s*['\"]?#([^)'\"]+)['\"]?\s*\)\s*(.*)", re.S)
_RGB_RE = re.compile(r"rgba?\((.*)\)", re.I | re.S)
_RGB_ARG_RE = re.compile(r"\s*(" + NUMBER + r")(%?)\s*[,/]?")
_LIST_SPLIT_RE = re.compile(r"\s*,\s*|\s+")
_HEX_DIGITS = frozenset("0123456789abcdefABCDEF")
_SPREADS = ("pad", "reflect", "repeat")


class Color(NamedTuple):
    """An sRGB colour: channels 0–255, ``alpha`` in [0, 1]."""

    r: int
    g: int
    b: int
    alpha: float = 1.0

    def fade(self, factor: float) -> Color:
        """The same colour with its alpha multiplied by ``factor``."""
        return self._replace(alpha=self.alpha * factor)


def _channel(value: float) -> int:
    return int(round(min(255.0, max(0.0, value))))


def _rgb_function(args: str) -> Color | None:
    """``rgb()`` / ``rgba()`` arguments: 3 channels (numbers or %), an optional alpha."""
    vals: list[float] = []
    pos = 0
    while pos < len(args.rstrip()) and len(vals) < 4:
        m = _RGB_ARG_RE.match(args, pos)
        if m is None:
            return None
        v = float(m.group(1))
        if m.group(2):
            v = v / 100.0 * (255.0 if len(vals) < 3 else 1.0)
        vals.append(v)
        pos = m.end()
    if len(vals) < 3:
        return None
    alpha = min(1.0, max(0.0, vals[3])) if len(vals) == 4 else 1.0
    return Color(_channel(vals[0]), _channel(vals[1]), _channel(vals[2]), alpha)


def _hex(digits: str) -> Color | None:
    """``rgb`` / ``rgba`` / ``rrggbb`` / ``rrggbbaa`` hex digits (SVG 2 puts alpha last)."""
    if len(digits) not in (3, 4, 6, 8) or not set(digits) <= _HEX_DIGITS:
        return None
    if len(digits) < 6:
        digits = "".join(ch * 2 for ch in digits)
    r, g, b = (int(digits[i:i + 2], 16) for i in (0, 2, 4))
    alpha = int(digits[6:8], 16) / 255.0 if len(digits) == 8 else 1.0
    return Color(r, g, b, alpha)


def parse_color(text: str | None, current: str = "black") -> Color | None:
    """An SVG colour → :class:`Color`; ``None`` for ``none``, ``transparent`` or no colour.

    ``currentColor`` takes ``current`` (the element's computed ``color``).
    """
    if text is None:
        return None
    t = str(text).strip()
    if t.lower() == "currentcolor":
        t = current.strip() if current.strip().lower() != "currentcolor" else "black"
    tl = t.lower()
    if tl in ("", "none", "transparent"):
        return None
    if t.startswith("#"):
        return _hex(t[1:])
    m = _RGB_RE.fullmatch(t)
    if m:
        return _rgb_function(m.group(1))
    rgb = NAMED_COLORS.get(tl)
    return None if rgb is None else Color(rgb >> 16, (rgb >> 8) & 0xFF, rgb & 0xFF)


def parse_opacity(text: str | None, default: float = 1.0) -> float:
    """An opacity (number or percentage) clamped to [0, 1]; ``default`` when missing or bad."""
    if text is None:
        return default
    v = parse_length(str(text), percent_of=1.0)
    if v is None or str(text).strip()[-1:].isalpha():  # opacities have no unit
        return default
    return min(1.0, max(0.0, v))


def _fraction(text: str | None, default: float) -> float:
    """A number, length or percentage (100% = 1); ``default`` when missing or bad."""
    v = parse_length(text, percent_of=1.0)
    return default if v is None else v


# --- gradients --------------------------------------------------------------------------

@dataclass(frozen=True)
class GradientStop:
    """One colour stop: ``offset`` in [0, 1] (non-decreasing along a gradient)."""

    offset: float
    color: Color


@dataclass(frozen=True)
class Gradient:
    """A resolved ``linearGradient`` / ``radialGradient`` (href inheritance applied).

    ``geometry`` holds ``x1 y1 x2 y2`` (linear) or ``cx cy r fx fy`` (radial), in the
    bounding-box fractions when ``bounding_box_units`` and in the element's local units
    otherwise; ``transform`` (2,3) is the ``gradientTransform``; ``spread`` is one of
    ``pad``, ``reflect``, ``repeat``.
    """

    kind: str
    geometry: dict[str, float]
    stops: tuple[GradientStop, ...]
    spread: str = "pad"
    bounding_box_units: bool = True
    transform: np.ndarray = field(default_factory=IDENTITY.copy)


class GradientResolver:
    """Finds gradients by id in an SVG tree and resolves them into :class:`Gradient` values."""

    def __init__(self, root: ET.Element | None):
        self._by_id: dict[str, ET.Element] = {}
        if root is not None:
            for el in root.iter():
                i = el.get("id")
                if i:
                    self._by_id[i] = el

    def _chain(self, el: ET.Element) -> list[ET.Element]:
        """The gradient and the gradients it inherits from through href (cycle-safe)."""
        out, seen = [], set()
        while el is not None and id(el) not in seen:
            seen.add(id(el))
            out.append(el)
            ref = el.get(f"{{{XLINK_NS}}}href") or el.get("href")
            el = self._by_id.get(ref[1:]) if ref and ref.startswith("#") else None
        return out

    def gradient(self, ref_id: str, opacity: float = 1.0) -> Gradient | None:
        """The gradient with id ``ref_id``, its stops faded by ``opacity``; ``None`` when there
        is no such gradient or it has no stops (then the paint's fallback applies)."""
        el = self._by_id.get(ref_id)
        kind = split_tag(el.tag)[1] if el is not None else ""
        if kind not in ("linearGradient", "radialGradient"):
            return None
        chain = self._chain(el)

        def attr(name, default=None):
            return next((g.get(name) for g in chain if g.get(name) is not None), default)

        # the first gradient in the chain that has stops supplies them
        stops = next((s for s in ([c for c in g if split_tag(c.tag)[1] == "stop"] for g in chain)
                      if s), [])
        if not stops:
            return None
        if kind == "linearGradient":
            geometry = {k: _fraction(attr(k), d)
                        for k, d in (("x1", 0.0), ("y1", 0.0), ("x2", 1.0), ("y2", 0.0))}
        else:
            geometry = {k: _fraction(attr(k), 0.5) for k in ("cx", "cy", "r")}
            geometry["fx"] = _fraction(attr("fx"), geometry["cx"])
            geometry["fy"] = _fraction(attr("fy"), geometry["cy"])
        spread = attr("spreadMethod", "pad")
        try:
            G = parse_transform(attr("gradientTransform"))
        except SvgError:  # a bad gradientTransform is drawn without it, not fatal
            G = IDENTITY.copy()
        return Gradient("linear" if kind == "linearGradient" else "radial", geometry,
                        _stops(stops, opacity), spread if spread in _SPREADS else "pad",
                        attr("gradientUnits", "objectBoundingBox") != "userSpaceOnUse", G)


def _stops(nodes: list[ET.Element], opacity: float) -> tuple[GradientStop, ...]:
    """Stop elements → stops; offsets are clamped to be non-decreasing (SVG 1.1 §13.2.4)."""
    out = []
    last = 0.0
    for s in nodes:
        normal, important = parse_declarations(s.get("style"))
        style = {**normal, **important}
        o = min(1.0, max(last, _fraction(s.get("offset", "0"), 0.0)))
        last = o
        color = parse_color(style.get("stop-color", s.get("stop-color", "black"))) \
            or Color(0, 0, 0, 0.0)
        fade = parse_opacity(style.get("stop-opacity", s.get("stop-opacity")), 1.0) * opacity
        out.append(GradientStop(o, color.fade(fade)))
    return tuple(out)


# --- an element's paint -----------------------------------------------------------------

@dataclass(frozen=True)
class Stroke:
    """Stroke geometry in the element's local units; ``dashes`` is ``None`` for a solid line,
    else an even-length tuple of dash and gap lengths."""

    width: float = 1.0
    linecap: str = "butt"
    linejoin: str = "miter"
    miterlimit: float = 4.0
    dashes: tuple[float, ...] | None = None
    dash_offset: float = 0.0


@dataclass(frozen=True)
class PaintStyle:
    """Everything a renderer needs to paint one element.

    ``fill`` / ``stroke`` are a :class:`Color` (fill/stroke opacity folded into its alpha), a
    :class:`Gradient` or ``None`` (not painted); ``opacity`` is the element's group opacity, 0
    when ``display:none`` or ``visibility:hidden``.
    """

    fill: Color | Gradient | None
    stroke: Color | Gradient | None
    stroke_style: Stroke
    opacity: float
    evenodd: bool


def parse_dashes(text: str | None) -> tuple[float, ...] | None:
    """``stroke-dasharray`` → an even-length tuple of lengths, or ``None`` (solid) for
    ``none``, a bad value, a negative length or an all-zero list. An odd list is repeated."""
    if not text or text.strip() == "none":
        return None
    vals = [_fraction(v, -1.0) for v in _LIST_SPLIT_RE.split(text.strip()) if v]
    if len(vals) % 2:
        vals = vals * 2
    if not vals or sum(vals) <= 0 or any(v < 0 for v in vals):
        return None
    return tuple(vals)


def _paint(style: dict, prop: str, opacity_prop: str, default: str,
           gradients: GradientResolver | None) -> Color | Gradient | None:
    value = str(style.get(prop, default)).strip()
    opacity = parse_opacity(style.get(opacity_prop), 1.0)
    m = _URL_RE.match(value)
    if m:
        grad = gradients.gradient(m.group(1), opacity) if gradients is not None else None
        if grad is not None:
            return grad
        value = m.group(2).strip() or "none"  # the fallback colour after url(...)
    color = parse_color(value, style.get("color", "black"))
    return None if color is None else color.fade(opacity)


def resolve_paint(style: dict, gradients: GradientResolver | None = None) -> PaintStyle:
    """The :class:`PaintStyle` of an element from its computed ``style`` dict.

    ``gradients`` resolves ``url(#id)`` paints (without it they take their fallback colour).
    """
    # A percentage stroke width counts as a fraction of 1 (the viewport is not known here).
    stroke = Stroke(
        width=_fraction(style.get("stroke-width"), 1.0),
        linecap=style.get("stroke-linecap", "butt"),
        linejoin=style.get("stroke-linejoin", "miter"),
        miterlimit=_fraction(style.get("stroke-miterlimit"), 4.0),
        dashes=parse_dashes(style.get("stroke-dasharray")),
        dash_offset=_fraction(style.get("stroke-dashoffset"), 0.0))
    visible = style.get("display", "inline") != "none" and \
        style.get("visibility", "visible") not in ("hidden", "collapse")
    return PaintStyle(
        fill=_paint(style, "fill", "fill-opacity", "black", gradients),
        stroke=_paint(style, "stroke", "stroke-opacity", "none", gradients),
        stroke_style=stroke,
        opacity=parse_opacity(style.get("opacity"), 1.0) if visible else 0.0,
        evenodd=style.get("fill-rule", "nonzero") == "evenodd")
