"""Lottie paint that follows the deformation: per-frame local maps, strokes, fills, gradients.

Owns the paint items of the Lottie export (:mod:`splineskin.core.anim.lottie`, whose module
docstring lists what is exported and the rlottie behaviours written around): an element's
best-fit local map per frame (:class:`FrameMaps`, as the SVG export's
:func:`splineskin.core.svg.follow.local_map`), the stroke item (:func:`stroke_item`: width
and dashes scaled by √|det| of the map, caps, joins), the fill item (:func:`fill_item`) and
solid or gradient paint (linear gradients exact under the affine image, radial ones circular
with the focal point mapped). Pure, thread-safe (numpy and dicts only).
"""
from __future__ import annotations

import math

import numpy as np

from splineskin.core.geometry import affine, bezier
from splineskin.core.svg import follow
from splineskin.core.svg.document import Document, ElementRef
from splineskin.core.svg.paint import Color, Gradient, PaintStyle
from splineskin.core.anim.lottievalues import animated, static

_CAPS = {"butt": 1, "round": 2, "square": 3}
_JOINS = {"miter": 1, "miter-clip": 1, "arcs": 1, "round": 2, "bevel": 3}


class FrameMaps:
    """An element's best-fit local map per frame, computed once when asked for:
    ``doc_maps()`` → (F,2,3) document-space maps ``A_f = C·L_f·C⁻¹``, ``scales()`` → (F,)."""

    def __init__(self, doc: Document, ref: ElementRef, per: list[np.ndarray]):
        self.doc, self.ref, self.per = doc, ref, per
        self._L = None
        self._moving: bool | None = None

    def moving(self) -> bool:
        """Whether any frame differs from the rest pose."""
        if self._moving is None:
            rest = [self.doc.splines[self.ref.first_spline + j].points
                    for j in range(len(self.per))]
            self._moving = not all((P == R[None]).all() for P, R in zip(self.per, rest))
        return self._moving

    def local(self) -> np.ndarray:
        """(F,2,3) local maps (identity for frames equal to the rest pose)."""
        if self._L is None:
            ref = self.ref
            rest = [self.doc.splines[ref.first_spline + j].points for j in range(len(self.per))]
            F = len(self.per[0])
            L = np.repeat(affine.IDENTITY[None], F, axis=0)
            if not affine.is_singular(ref.ctm):
                for f in range(F):
                    new = [P[f] for P in self.per]
                    if not all(np.array_equal(a, b) for a, b in zip(rest, new)):
                        L[f] = follow.local_map(rest, new, ref.ctm)
            self._L = L
        return self._L

    def scales(self) -> np.ndarray:
        return np.array([follow.stroke_scale(L) for L in self.local()])


def stroke_item(paint: PaintStyle, stroke, width: float, alpha: float, maps: FrameMaps,
                 scale_strokes: bool) -> dict | None:
    st = paint.stroke_style
    scale = maps.scales() if scale_strokes and maps.moving() else np.ones(len(maps.per[0]))
    item = _paint_item(stroke, alpha, maps, "st", "gs")
    if item is None:
        return None
    item.update({"w": animated(width * scale), "lc": _CAPS.get(st.linecap.strip(), 1),
                 "lj": _JOINS.get(st.linejoin.strip(), 1), "ml": float(st.miterlimit)})
    if st.dashes:
        unit = affine.mean_scale(maps.ref.ctm) * scale
        dashes = []
        for k, length in enumerate(st.dashes):
            kind = "d" if k % 2 == 0 else "g"
            dashes.append({"n": kind, "nm": f"{'dash' if kind == 'd' else 'gap'}{k // 2}",
                           "v": animated(length * unit)})
        # rlottie reads the list as dash, gap, …, offset: the offset always comes last
        dashes.append({"n": "o", "nm": "offset", "v": animated(st.dash_offset * unit)})
        item["d"] = dashes
    return item


def fill_item(paint: PaintStyle, fill, alpha: float, maps: FrameMaps) -> dict | None:
    item = _paint_item(fill, alpha, maps, "fl", "gf")
    if item is not None:
        item["r"] = 2 if paint.evenodd else 1
    return item


def _paint_item(value, alpha: float, maps: FrameMaps, solid: str, gradient: str) -> dict | None:
    """A solid (``fl`` / ``st``) or gradient (``gf`` / ``gs``) paint item without its
    stroke geometry; None when it paints nothing."""
    if isinstance(value, Gradient) and len(value.stops) == 1:
        value = value.stops[0].color      # one stop paints its colour (SVG 1.1 §13.2.4)
    if isinstance(value, Color):
        if value.alpha * alpha <= 0:
            return None
        return {"ty": solid, "c": static([value.r / 255, value.g / 255, value.b / 255, 1.0]),
                "o": static(100.0 * value.alpha * alpha)}
    return _gradient_item(value, alpha, maps, gradient)


# --- gradients --------------------------------------------------------------------------

def _gradient_item(g: Gradient, alpha: float, maps: FrameMaps, ty: str) -> dict | None:
    ref = maps.ref
    if affine.is_singular(ref.ctm):
        return None
    # gradient space → element user space (the writer's B·G) → document, per frame C·L_f·B·G
    M = g.transform
    if g.bounding_box_units:
        rest = np.concatenate([maps.doc.splines[ref.first_spline + j].points
                               for j in range(len(maps.per))])
        x0, y0, x1, y1 = bezier.tight_bbox(affine.apply(affine.invert(ref.ctm), rest))
        if x1 - x0 <= 0 or y1 - y0 <= 0:
            return None                   # SVG: a bounding-box gradient on a line paints nothing
        M = affine.compose(affine.matrix(x1 - x0, 0.0, 0.0, y1 - y0, x0, y0), M)
    if affine.is_singular(M):
        return None
    Ls = maps.local() if maps.moving() else np.repeat(affine.IDENTITY[None], len(maps.per[0]), 0)
    D = [affine.compose(ref.ctm, affine.compose(L, M)) for L in Ls]
    geo = g.geometry
    if g.kind == "linear":
        p1 = np.array([geo["x1"], geo["y1"]])
        p2 = np.array([geo["x2"], geo["y2"]])
        if np.allclose(p1, p2):
            return _paint_item(g.stops[-1].color, alpha, maps, "fl" if ty == "gf" else "st",
                               ty)    # a zero-length vector paints the last stop (§13.2.2)
        ends = np.array([_linear_ends(Df, p1, p2) for Df in D])        # (F,2,2)
        item = {"ty": ty, "t": 1, "s": animated(ends[:, 0]), "e": animated(ends[:, 1])}
    else:
        c = np.array([geo["cx"], geo["cy"]])
        fpt = np.array([geo["fx"], geo["fy"]])
        if geo["r"] <= 0:
            return _paint_item(g.stops[-1].color, alpha, maps, "fl" if ty == "gf" else "st", ty)
        rad = np.array([_radial(Df, c, geo["r"], fpt) for Df in D])    # (F,6)
        item = {"ty": ty, "t": 2, "s": animated(rad[:, 0:2]), "e": animated(rad[:, 2:4]),
                "h": animated(rad[:, 4]), "a": animated(rad[:, 5])}
    item["o"] = static(100.0 * alpha)
    item["g"] = _stops(g)
    return item


def _linear_ends(D: np.ndarray, p1: np.ndarray, p2: np.ndarray) -> np.ndarray:
    """Start and end (2,2) of the linear gradient ``p1 → p2`` mapped by ``D`` (2,3).

    The colour at q is t = (D⁻¹q − p1)·d/|d|², d = p2 − p1, i.e. (q − Dp1)·n with
    n = D_lin⁻ᵀ d/|d|²: the mapped gradient starts at Dp1 and ends at Dp1 + n/|n|² (its
    isolines stay the images of the original ones, which moving p2 by D would not give).
    """
    d = p2 - p1
    s = affine.apply(D, p1)
    if affine.is_singular(D):             # a collapsed frame: any direction draws the same
        return np.stack([s, affine.apply(D, p2)])
    n = np.linalg.solve(D[:, :2].T, d) / float(d @ d)
    return np.stack([s, s + n / float(n @ n)])


def _radial(D: np.ndarray, c: np.ndarray, r: float, f: np.ndarray) -> np.ndarray:
    """(6,) start, end, highlight length (% of r) and angle (degrees) of a radial gradient
    mapped by ``D`` (2,3): circular with radius r·√|det D|, focal point mapped."""
    s = affine.apply(D, c)
    radius = r * affine.mean_scale(D)
    # along x: rlottie measures start→end with an approximate length that is exact on an axis
    e = s + np.array([radius, 0.0])
    off = affine.apply(D, f) - s
    dist = float(np.hypot(*off))
    # SVG moves a focal point outside the circle onto it; Lottie's highlight is below 100 %
    length = min(99.0, 100.0 * dist / radius) if radius > 0 else 0.0
    angle = math.degrees(math.atan2(off[1], off[0])) if dist > 0 else 0.0
    return np.array([s[0], s[1], e[0], e[1], length, angle])


def _stops(g: Gradient) -> dict:
    """``g``: colour stops (offset, r, g, b)…, then (offset, alpha)… when any is translucent."""
    colours, alphas = [], []
    for stop in g.stops:
        col = stop.color
        colours += [stop.offset, col.r / 255, col.g / 255, col.b / 255]
        alphas += [stop.offset, col.alpha]
    k = colours + (alphas if any(st.color.alpha < 1 for st in g.stops) else [])
    return {"p": len(g.stops), "k": {"a": 0, "k": k}}
