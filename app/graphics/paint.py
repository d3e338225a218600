"""Qt pens and brushes from core's paint values (:mod:`splineskin.core.svg.paint`).

Everything about what the SVG says (colours, opacities, gradients, dashes) is read in core;
this module only turns those values into Qt objects. Paths are drawn in *user* coordinates
(the element's CTM already applied to the control points), so lengths in the element's local
units (stroke width, dashes) are scaled by the CTM's mean scale, and userSpaceOnUse gradients
get the CTM as their brush transform.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from PySide6.QtCore import QPointF, Qt
from PySide6.QtGui import (QBrush, QColor, QGradient, QLinearGradient, QPen, QRadialGradient,
                           QTransform)

from splineskin.core.geometry import affine
from splineskin.core.svg.paint import Color, Gradient, GradientResolver, Stroke, resolve_paint

_SPREADS = {"pad": QGradient.PadSpread, "reflect": QGradient.ReflectSpread,
            "repeat": QGradient.RepeatSpread}
_CAPS = {"round": Qt.RoundCap, "square": Qt.SquareCap}
_JOINS = {"round": Qt.RoundJoin, "bevel": Qt.BevelJoin}


def qcolor(color: Color) -> QColor:
    """A core :class:`~splineskin.core.svg.paint.Color` → QColor."""
    c = QColor(color.r, color.g, color.b)
    c.setAlphaF(min(1.0, max(0.0, color.alpha)))
    return c


def qtransform(T: np.ndarray) -> QTransform:
    """(2,3) SVG matrix [[a,c,e],[b,d,f]] → QTransform (Qt's row-vector convention)."""
    a, b, c, d, e, f = affine.to_abcdef(T)
    return QTransform(a, b, c, d, e, f)


def gradient_brush(g: Gradient, ctm: np.ndarray) -> QBrush:
    """A QBrush for gradient ``g`` painted on an element whose CTM is ``ctm`` (2,3)."""
    geo = g.geometry
    if g.kind == "linear":
        grad: QGradient = QLinearGradient(QPointF(geo["x1"], geo["y1"]),
                                          QPointF(geo["x2"], geo["y2"]))
    else:
        grad = QRadialGradient(QPointF(geo["cx"], geo["cy"]), geo["r"],
                               QPointF(geo["fx"], geo["fy"]))
    grad.setSpread(_SPREADS[g.spread])
    for stop in g.stops:
        grad.setColorAt(stop.offset, qcolor(stop.color))
    if g.bounding_box_units:
        grad.setCoordinateMode(QGradient.ObjectMode)  # bbox units, brush transform applies
        brush = QBrush(grad)
        brush.setTransform(qtransform(g.transform))
    else:
        brush = QBrush(grad)
        # local gradient coordinates → user space: gradientTransform then the element's CTM
        brush.setTransform(qtransform(affine.compose(np.asarray(ctm, float), g.transform)))
    return brush


def _brush(paint: Color | Gradient | None, ctm: np.ndarray) -> QBrush | None:
    if paint is None:
        return None
    if isinstance(paint, Gradient):
        return gradient_brush(paint, ctm)
    return QBrush(qcolor(paint))


def _pen(brush: QBrush, stroke: Stroke, scale: float) -> QPen | None:
    """A QPen for a stroke in local units, drawn in user space grown by ``scale``."""
    width = stroke.width * scale
    if width <= 0:
        return None
    pen = QPen(brush, width)
    pen.setCapStyle(_CAPS.get(stroke.linecap, Qt.FlatCap))
    pen.setJoinStyle(_JOINS.get(stroke.linejoin, Qt.SvgMiterJoin))
    pen.setMiterLimit(stroke.miterlimit)
    if stroke.dashes is not None:
        # Qt's dash lengths are in units of the pen width
        pen.setDashPattern([max(v * scale / width, 1e-3) for v in stroke.dashes])
        pen.setDashOffset(stroke.dash_offset * scale / width)
    return pen


@dataclass
class Paint:
    """What a path item needs: brush (or None), pen (or None), item opacity, even-odd flag."""

    brush: QBrush | None
    pen: QPen | None
    opacity: float
    evenodd: bool


def make_paint(style: dict, ctm: np.ndarray, gradients: GradientResolver | None) -> Paint:
    """Pen/brush/opacity for one element from its computed ``style`` dict and its ``ctm``."""
    p = resolve_paint(style, gradients)
    stroke = _brush(p.stroke, ctm)
    pen = _pen(stroke, p.stroke_style, affine.mean_scale(ctm)) if stroke is not None else None
    return Paint(_brush(p.fill, ctm), pen, p.opacity, p.evenodd)
