"""SVG presentation style → Qt pens and brushes (colours, opacity, strokes, gradients).

Input is the computed style dict of ``core.svgdoc.Document.element_style(i)`` (strings, as in
the SVG). Paths are drawn in *user* coordinates (the element's CTM already applied to the
control points), so lengths given in the element's local units (stroke width, dashes) are scaled
by the CTM's mean scale, and userSpaceOnUse gradients get the CTM as their brush transform.

Supported: named / ``#rgb`` / ``#rrggbb`` / ``#rrggbbaa`` / ``rgb()`` / ``rgba()`` colours,
``currentColor``, ``none``; fill-rule; fill/stroke/element opacity; stroke width, caps, joins,
miter limit, dashes; ``linearGradient`` / ``radialGradient`` with stops, ``href`` inheritance,
``gradientUnits``, ``gradientTransform`` and ``spreadMethod``. Not supported (drawn as the
nearest plain paint): patterns, masks, filters, clip paths, markers.
"""
from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np
from PySide6.QtCore import QPointF, Qt
from PySide6.QtGui import (QBrush, QColor, QGradient, QLinearGradient, QPen, QRadialGradient,
                           QTransform)

_NUM = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?%?")
_URL = re.compile(r"url\(\s*['\"]?#([^)'\"]+)['\"]?\s*\)\s*(.*)")
XLINK = "{http://www.w3.org/1999/xlink}href"


def local_name(tag) -> str:
    return tag.rsplit("}", 1)[-1] if isinstance(tag, str) else ""


def parse_length(text, default: float = 0.0) -> float:
    """A number with an optional unit (px, pt, mm, ...) in user units; ``default`` if bad."""
    if text is None:
        return default
    m = _NUM.match(str(text).strip())
    if not m:
        return default
    v = m.group(0)
    unit = str(text).strip()[len(v):].strip()
    try:
        if v.endswith("%"):
            return float(v[:-1]) / 100.0
        x = float(v)
    except ValueError:
        return default
    factor = {"": 1, "px": 1, "pt": 4 / 3, "pc": 16, "mm": 96 / 25.4, "cm": 96 / 2.54,
              "in": 96}.get(unit, 1)
    return x * factor


def parse_opacity(text, default: float = 1.0) -> float:
    if text is None:
        return default
    t = str(text).strip()
    try:
        v = float(t[:-1]) / 100.0 if t.endswith("%") else float(t)
    except ValueError:
        return default
    return min(1.0, max(0.0, v))


def parse_color(text, current: str = "black") -> QColor | None:
    """An SVG colour → QColor; None for ``none``/``transparent``/unknown paint."""
    if text is None:
        return None
    t = str(text).strip()
    if t in ("", "none", "transparent"):
        return None
    if t == "currentColor":
        t = current if current != "currentColor" else "black"
    tl = t.lower()
    if tl.startswith("rgb"):
        parts = re.findall(r"[-+]?[\d.]+%?", t)
        vals = []
        for i, p in enumerate(parts[:4]):
            if p.endswith("%"):
                v = float(p[:-1]) / 100.0 * (255 if i < 3 else 1)
            else:
                v = float(p)
            vals.append(v)
        if len(vals) < 3:
            return None
        c = QColor(*(int(round(min(255, max(0, v)))) for v in vals[:3]))
        if len(vals) == 4:
            c.setAlphaF(min(1.0, max(0.0, vals[3])))
        return c
    if t.startswith("#") and len(t) in (5, 9):  # SVG2 #rgba / #rrggbbaa (Qt reads #aarrggbb)
        h = t[1:]
        if len(h) == 4:
            h = "".join(ch * 2 for ch in h)
        try:
            r, g, b, a = (int(h[i:i + 2], 16) for i in (0, 2, 4, 6))
        except ValueError:
            return None
        return QColor(r, g, b, a)
    c = QColor.fromString(t) if hasattr(QColor, "fromString") else QColor(t)
    return c if c.isValid() else None


def ctm_scale(ctm: np.ndarray) -> float:
    """Mean linear scale of a (2,3) CTM (how much local lengths grow in user space)."""
    return float(np.sqrt(abs(np.linalg.det(np.asarray(ctm, float)[:, :2])))) or 1.0


def qtransform(T: np.ndarray) -> QTransform:
    """(2,3) SVG matrix [[a,c,e],[b,d,f]] → QTransform (Qt's row-vector convention)."""
    T = np.asarray(T, float)
    return QTransform(T[0, 0], T[1, 0], T[0, 1], T[1, 1], T[0, 2], T[1, 2])


def _parse_transform_attr(text) -> np.ndarray:
    from splineskin.core.svg import transform as ct
    try:
        return ct.parse_transform(text)
    except Exception:  # a bad gradientTransform is drawn without it, not fatal
        return np.array([[1.0, 0, 0], [0, 1.0, 0]])


@dataclass
class Paint:
    """What a path item needs: brush (or None), pen (or None), item opacity, even-odd flag."""

    brush: QBrush | None
    pen: QPen | None
    opacity: float
    evenodd: bool


class GradientResolver:
    """Finds ``<linearGradient>``/``<radialGradient>`` by id in an SVG tree and makes QGradients."""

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
            ref = el.get(XLINK) or el.get("href")
            el = self._by_id.get(ref[1:]) if ref and ref.startswith("#") else None
        return out

    def brush(self, ref_id: str, opacity: float, ctm: np.ndarray) -> QBrush | None:
        el = self._by_id.get(ref_id)
        if el is None or local_name(el.tag) not in ("linearGradient", "radialGradient"):
            return None
        chain = self._chain(el)

        def attr(name, default=None):
            for g in chain:
                if g.get(name) is not None:
                    return g.get(name)
            return default

        stops = []
        for g in chain:  # the first gradient in the chain that has stops supplies them
            stops = [s for s in g if local_name(s.tag) == "stop"]
            if stops:
                break
        units = attr("gradientUnits", "objectBoundingBox")
        bbox_units = units != "userSpaceOnUse"
        kind = local_name(el.tag)

        def coord(name, default):
            v = attr(name)
            if v is None:
                return default
            s = str(v).strip()
            if s.endswith("%"):
                return float(s[:-1]) / 100.0
            return parse_length(s, default)

        if kind == "linearGradient":
            grad: QGradient = QLinearGradient(QPointF(coord("x1", 0.0), coord("y1", 0.0)),
                                              QPointF(coord("x2", 1.0), coord("y2", 0.0)))
        else:
            cx, cy = coord("cx", 0.5), coord("cy", 0.5)
            r = coord("r", 0.5)
            fx, fy = coord("fx", cx), coord("fy", cy)
            grad = QRadialGradient(QPointF(cx, cy), r, QPointF(fx, fy))
        spread = {"reflect": QGradient.ReflectSpread, "repeat": QGradient.RepeatSpread}
        grad.setSpread(spread.get(attr("spreadMethod", "pad"), QGradient.PadSpread))
        last = 0.0
        if not stops:
            return None
        for s in stops:
            style = {}
            for decl in (s.get("style") or "").split(";"):
                if ":" in decl:
                    k, v = decl.split(":", 1)
                    style[k.strip()] = v.strip()
            off = s.get("offset", "0").strip()
            o = float(off[:-1]) / 100 if off.endswith("%") else parse_length(off, 0.0)
            o = min(1.0, max(last, o))  # offsets are clamped to be non-decreasing (SVG 1.1)
            last = o
            c = parse_color(style.get("stop-color", s.get("stop-color", "black"))) or QColor(0, 0, 0, 0)
            c.setAlphaF(c.alphaF() * parse_opacity(style.get("stop-opacity",
                                                             s.get("stop-opacity")), 1.0) * opacity)
            grad.setColorAt(o, c)
        G = _parse_transform_attr(attr("gradientTransform"))
        if bbox_units:
            grad.setCoordinateMode(QGradient.ObjectMode)  # bbox units, brush transform applies
            br = QBrush(grad)
            br.setTransform(qtransform(G))
        else:
            br = QBrush(grad)
            # local gradient coordinates → user space: gradientTransform then the element's CTM
            from splineskin.core.geometry import affine
            br.setTransform(qtransform(affine.compose(np.asarray(ctm, float), G)))
        return br


def make_paint(style: dict, ctm: np.ndarray, gradients: GradientResolver | None) -> Paint:
    """Pen/brush/opacity for one element from its computed ``style`` dict and its ``ctm``."""
    current = style.get("color", "black")

    def paint(prop: str, opacity_prop: str, default: str):
        value = style.get(prop, default)
        op = parse_opacity(style.get(opacity_prop), 1.0)
        m = _URL.match(str(value).strip())
        if m:
            br = gradients.brush(m.group(1), op, ctm) if gradients is not None else None
            if br is not None:
                return br
            value = m.group(2).strip() or "none"  # the fallback colour after url(...)
        c = parse_color(value, current)
        if c is None:
            return None
        c.setAlphaF(c.alphaF() * op)
        return QBrush(c)

    fill = paint("fill", "fill-opacity", "black")
    stroke = paint("stroke", "stroke-opacity", "none")
    pen = None
    width = parse_length(style.get("stroke-width"), 1.0) * ctm_scale(ctm)
    if stroke is not None and width > 0:
        pen = QPen(stroke, width)
        pen.setCapStyle({"round": Qt.RoundCap, "square": Qt.SquareCap}.get(
            style.get("stroke-linecap", "butt"), Qt.FlatCap))
        pen.setJoinStyle({"round": Qt.RoundJoin, "bevel": Qt.BevelJoin}.get(
            style.get("stroke-linejoin", "miter"), Qt.SvgMiterJoin))
        pen.setMiterLimit(parse_length(style.get("stroke-miterlimit"), 4.0))
        dashes = style.get("stroke-dasharray", "none")
        if dashes and dashes != "none":
            vals = [parse_length(v, 0.0) * ctm_scale(ctm)
                    for v in re.split(r"[\s,]+", dashes.strip()) if v]
            if len(vals) % 2:
                vals = vals * 2
            if vals and sum(vals) > 0 and all(v >= 0 for v in vals):
                # Qt's dash lengths are in units of the pen width
                pen.setDashPattern([max(v / width, 1e-3) for v in vals])
                pen.setDashOffset(parse_length(style.get("stroke-dashoffset"), 0.0)
                                  * ctm_scale(ctm) / width)
    visible = style.get("display", "inline") != "none" and \
        style.get("visibility", "visible") not in ("hidden", "collapse")
    opacity = parse_opacity(style.get("opacity"), 1.0) if visible else 0.0
    return Paint(fill, pen, opacity, style.get("fill-rule", "nonzero") == "evenodd")
