"""Lottie (bodymovin) JSON export: every frame's deformed curves as path keyframes.

:func:`to_lottie` turns a document and its deformed control points per frame, ``(F,S,4,2)``
in document coordinates, into the Lottie JSON object (a plain ``dict``); :func:`write_lottie`
writes it compactly and atomically. The schema followed is lottie-web's
(``docs/json``: animation, shape layer ``ty: 4``, group ``gr``, path ``sh``, fill ``fl``,
stroke ``st``, gradient fill / stroke ``gf`` / ``gs``, transform ``tr``); the output is checked
against rlottie, an independent renderer (``tests/core/anim/test_lottie.py``).

Layout of the result:

- one shape layer whose transform is the root ``viewBox`` / ``preserveAspectRatio`` map
  (:attr:`~splineskin.core.svg.document.Document.viewbox_transform`: a scale and a
  translation, never a rotation), so every coordinate inside it is a document coordinate;
- one group per drawn element, in reverse paint order (Lottie draws the *first* item on top):
  one ``sh`` per sub-path, then the stroke, then the fill (so the stroke is painted over the
  fill, as in SVG), then an identity ``tr``;
- a path is animated (``a: 1``) with one linearly eased keyframe per frame, or static when
  all frames agree; vertices ``v`` are absolute, tangents ``i`` / ``o`` relative to their
  vertex; a sub-path written with ``Z`` is ``c: true`` (its closing curve is the last cubic);
- paint follows the deformation as in the SVG export (:mod:`splineskin.core.svg.follow`):
  stroke widths and dashes scale by √|det| of each frame's best-fit local map
  (``scale_strokes``), gradient points move with it.

What is exported, and how (``to_lottie`` never fails on these; it draws the nearest thing):

- art elements (role ``art``) and ``<use>`` clones (role ``clone``): a clone's deformed copy
  is drawn art in the SVG export (the writer expands it into a group), so it is drawn here too,
  at the ``<use>``'s place in paint order;
- fill / stroke colours; opacity = fill- (stroke-) opacity × the element's ``opacity`` × its
  ancestors' (a clone's: up to its target, then the ``<use>`` and its ancestors). Lottie has no
  compositing groups, so group opacity is folded into each paint: exact unless a translucent
  element's fill and stroke, or a translucent group's children, overlap;
- stroke width in document units (local width × √|det CTM|), caps, joins (``miter-clip`` and
  ``arcs`` as miter), miter limit, dashes and dash offset; a stroke in a frame scaled
  differently along its axes is drawn with its mean width (Lottie strokes are one width);
- linear and radial gradients (``href`` chains, ``gradientTransform``, both unit systems —
  ``objectBoundingBox`` resolved against the rest bounding box, then moved by the local map as
  the SVG export does), with stop opacity. A linear gradient's end point is placed so that its
  isolines stay those of the affine image (exact); a radial gradient under a non-similar map
  becomes circular (radius × √|det|) with its focal point mapped; ``spreadMethod`` reflect /
  repeat paint as pad (Lottie has only pad).

Dropped (Lottie shape layers have no counterpart, or rlottie does not draw it): clip paths,
masks, patterns (the fallback colour after ``url(...)``, else nothing), filters, text,
images and ``foreignObject`` (their proxy boxes are not drawn), markers, ``vector-effect``,
``paint-order``, ``display:none`` and ``visibility:hidden`` elements.

Known rlottie behaviours this module writes around (see the tests):

- a keyframe without an easing (``i``) is taken as the last one and discarded after giving
  its value to the previous keyframe: every keyframe but the last has ``i`` / ``o``, the last
  has only ``t`` and ``s``;
- the radius of a radial gradient is measured with an approximate length (alpha max plus
  beta min, up to 7 % off) that is exact along an axis: the end point is written at
  ``start + (r, 0)`` and the focal direction as the highlight angle;
- ``w`` / ``h`` are read as integers: the page size is rounded to whole pixels (the layer
  transform stays exact);
- gradient opacity stops are looked up by interpolation between opacity stops: they are
  written at the colour stops' offsets, and only when some stop is translucent;
- a dash list is read as dash, gap, …, offset: the offset is always written last;
- two stroked sub-paths of one path that start at the same point (within 1/64 px: shapes.svg's
  arc flags, two arcs from one point) can make the whole stroke vanish: such an element's
  sub-paths are stroked each in a group of its own, its fill drawn from all of them together
  (the same picture for opaque strokes; where a translucent stroke overlaps itself across
  sub-paths it is painted twice there);
- not written around: rlottie measures path lengths for dashing with an estimate (alpha max
  plus beta min, exact along the axes, up to 7 % long in between), so its dashes drift along
  curves and slanted lines; lottie-web measures them exactly;
- not written around: rlottie-python returns premultiplied RGBA (the tests composite it so).

Cost: O(F·S) for the paths plus one small affine fit per element and frame when strokes scale
or gradients move; pure, thread-safe (numpy and dicts only).

Example
-------
>>> from splineskin.core.svg.document import load
>>> doc = load(b'<svg xmlns="http://www.w3.org/2000/svg" width="4" height="2">'
...            b'<path d="M0 0 L3 0" stroke="red" fill="none"/></svg>')
>>> anim = to_lottie(doc, doc.rest_points()[None], fps=24)
>>> anim["op"], anim["w"], [it["ty"] for it in anim["layers"][0]["shapes"][0]["it"]]
(1, 4, ['sh', 'st', 'tr'])
"""
from __future__ import annotations

import json
import math

import numpy as np

from splineskin.core.errors import SvgError
from splineskin.core.fileio import write_atomic
from splineskin.core.geometry import affine, bezier
from splineskin.core.svg import follow
from splineskin.core.svg.document import Document, ElementRef
from splineskin.core.svg.paint import (Color, Gradient, GradientResolver, PaintStyle,
                                       resolve_paint)
from splineskin.core.svg.style import compute_style

#: The bodymovin version whose schema this follows.
VERSION = "5.7.4"
#: Decimals kept by :func:`write_lottie` (1e-4 px: far below what a renderer resolves).
DECIMALS = 4
_CAPS = {"butt": 1, "round": 2, "square": 3}
_JOINS = {"miter": 1, "miter-clip": 1, "arcs": 1, "round": 2, "bevel": 3}
#: Linear easing: the out tangent of a keyframe at (0, 0), the in tangent of the next at (1, 1).
_EASE_OUT, _EASE_IN = {"x": 0.0, "y": 0.0}, {"x": 1.0, "y": 1.0}


def to_lottie(doc: Document, frames, fps: float, *, scale_strokes: bool = True,
              name: str | None = None) -> dict:
    """The Lottie animation of ``doc`` deformed to ``frames`` → a JSON-ready ``dict``.

    Parameters
    ----------
    doc : Document
    frames : (F,S,4,2) array_like
        Every frame's control points in document coordinates, all splines concatenated as in
        ``doc.rest_points()`` (same curve counts).
    fps : float
        Frames per second (``fr``); frame ``f`` is shown at ``f / fps`` s, ``op`` = F.
    scale_strokes : bool
        Scale stroke widths and dashes with each element's local map, as the SVG export does.
    name : str, optional
        The animation's and layer's ``nm`` (default: the document's name).

    Returns
    -------
    dict
        ``v, fr, ip, op, w, h, nm, ddd, assets, layers`` (see the module docstring).

    Raises
    ------
    SvgError
        ``frames`` of the wrong shape or with NaN / infinity, ``fps`` not a positive number.
    """
    X = _check_frames(doc, frames)
    fps = _check_fps(fps)
    F = len(X)
    label = doc.name if name is None else str(name)
    context = _Context(doc, X, scale_strokes)
    groups = [g for ref in _paint_order(doc) if (g := context.group(ref)) is not None]
    V = doc.viewbox_transform
    layer = {
        "ddd": 0, "ind": 1, "ty": 4, "nm": label, "sr": 1, "ao": 0, "bm": 0,
        "ip": 0, "op": F, "st": 0,
        # the viewport map is a scale and a translation (transform.viewbox_transform)
        "ks": {"a": _static([0.0, 0.0]), "p": _static([V[0, 2], V[1, 2]]),
               "s": _static([100.0 * V[0, 0], 100.0 * V[1, 1]]), "r": _static(0.0),
               "o": _static(100.0)},
        "shapes": groups[::-1],      # Lottie paints the first item on top
    }
    return {"v": VERSION, "fr": fps, "ip": 0, "op": F,
            "w": max(1, int(round(doc.width))), "h": max(1, int(round(doc.height))),
            "nm": label, "ddd": 0, "assets": [], "layers": [layer]}


def write_lottie(doc: Document, frames, fps: float, path, **kw) -> None:
    """Write :func:`to_lottie`'s animation to ``path`` as compact JSON, atomically.

    Numbers are rounded to :data:`DECIMALS` decimals; NaN and infinity are never written
    (``to_lottie`` refuses them in its input). ``kw`` goes to :func:`to_lottie`.
    """
    data = _rounded(to_lottie(doc, frames, fps, **kw))
    text = json.dumps(data, separators=(",", ":"), allow_nan=False, ensure_ascii=False)
    write_atomic(path, text.encode("utf-8"))


# --- input ------------------------------------------------------------------------------

def _check_frames(doc: Document, frames) -> np.ndarray:
    S = doc.curve_count()
    try:
        X = np.asarray(frames, dtype=np.float64)
    except (TypeError, ValueError) as err:
        raise SvgError(f"frames must be a numeric (F,{S},4,2) array: {err}") from None
    if X.ndim != 4 or X.shape[1:] != (S, 4, 2) or len(X) == 0:
        raise SvgError(f"frames must be (F,{S},4,2) with F >= 1 (the document has {S} "
                       f"curves), got shape {X.shape}")
    if not np.isfinite(X).all():
        bad = int(np.flatnonzero(~np.isfinite(X).reshape(len(X), -1).all(axis=1))[0])
        raise SvgError(f"frames contain NaN or infinity (first in frame {bad})")
    return X


def _check_fps(fps) -> float:
    try:
        value = float(fps)
    except (TypeError, ValueError):
        raise SvgError(f"fps must be a positive number, got {fps!r}") from None
    if not math.isfinite(value) or value <= 0:
        raise SvgError(f"fps must be a positive number, got {fps!r}")
    return value


# --- what is drawn, in which order --------------------------------------------------------

def _paint_order(doc: Document) -> list[ElementRef]:
    """Drawn elements (art and clones) in SVG paint order: by the byte offset of the start tag
    of the element, or for a clone of its ``<use>`` (companions are loaded after the walk)."""
    keyed = []
    for index, ref in enumerate(doc.elements):
        if ref.role == "art":
            keyed.append(((ref._start, 0, index), ref))
        elif ref.role == "clone" and 0 <= ref.owner < len(doc.owners):
            keyed.append(((doc.owners[ref.owner].start, 1, index), ref))
    return [ref for _, ref in sorted(keyed, key=lambda kv: kv[0])]


class _Context:
    """Per-export state: frames, the gradient resolver, the element tree's parent links."""

    def __init__(self, doc: Document, X: np.ndarray, scale_strokes: bool):
        self.doc, self.X, self.scale_strokes = doc, X, scale_strokes
        self.offsets = doc.spline_offsets()
        self.gradients = GradientResolver(doc.root)
        self.parent = {id(c): p for p in (doc.root.iter() if doc.root is not None else ())
                       for c in p}

    def group(self, ref: ElementRef) -> dict | None:
        """The ``gr`` item of one element, or None when it paints nothing."""
        paint = resolve_paint(ref.style, self.gradients)
        if ref.hidden or paint.opacity <= 0:
            return None
        alpha = paint.opacity * self._ancestor_opacity(ref)
        width = paint.stroke_style.width * affine.mean_scale(ref.ctm)
        stroke = paint.stroke if width > 0 else None
        fill = paint.fill
        if (fill is None and stroke is None) or alpha <= 0:
            return None
        splines = range(ref.first_spline, ref.first_spline + len(ref.subpaths))
        per = [self.X[:, self.offsets[i]:self.offsets[i + 1]] for i in splines]
        maps = _Maps(self.doc, ref, per)
        paths = [_path_item(P, self.doc.splines[i].closepath, f"{ref.label} sub-path {j + 1}")
                 for j, (i, P) in enumerate(zip(splines, per))]
        st = None if stroke is None else \
            _stroke_item(paint, stroke, width, alpha, maps, self.scale_strokes)
        fl = None if fill is None else _fill_item(paint, fill, alpha, maps)
        if st is None and fl is None:       # every paint was degenerate
            return None
        if st is not None and _shared_starts(per, self.doc.viewbox_transform):
            # rlottie quirk (module docstring): stroke each sub-path in a group of its own
            items = [_group(f"{p['nm']} stroke", [p, st]) for p in paths]
            if fl is not None:
                items.append(_group(f"{ref.label} fill", paths + [fl]))
            return _group(ref.label, items)
        return _group(ref.label, paths + [x for x in (st, fl) if x is not None])

    def _ancestor_opacity(self, ref: ElementRef) -> float:
        """Product of the group opacities above ``ref`` (for a clone: its target's ancestors
        up to the target, then the ``<use>`` and the ``<use>``'s ancestors)."""
        doc = self.doc
        chain = []
        node = self.parent.get(id(ref.node))
        if ref.role == "clone":
            owner = doc.owners[ref.owner]
            stop = owner.server
            inner = ref.node
            while inner is not None and inner.get("id") != stop:
                inner = self.parent.get(id(inner))
                if inner is not None:
                    chain.append(inner)
            if inner is None:     # the target is not above it (a nested clone): no groups
                chain = []
            node = owner.node
        while node is not None:
            chain.append(node)
            node = self.parent.get(id(node))
        value = 1.0
        for n in chain:
            if not isinstance(n.tag, str):
                continue
            local = n.tag.rsplit("}", 1)[-1]
            style = compute_style(local, n.attrib, None, doc.stylesheet)
            value *= resolve_paint({"opacity": style.get("opacity", "1")}).opacity
        return value


def _group(label: str, items: list[dict]) -> dict:
    """A ``gr`` of ``items`` (first on top) with an identity transform."""
    return {"ty": "gr", "nm": label, "np": len(items), "it": items + [_identity_transform()]}


#: Sub-path starts closer than this (page px) count as shared: rlottie's rasteriser works in
#: 1/64 px, and the stroke quirk of the module docstring appears when two starts meet there.
SHARED_START = 1.0 / 32.0


def _shared_starts(per: list[np.ndarray], viewport: np.ndarray) -> bool:
    """Whether two sub-paths (frames (F,s_i,4,2) each) start at one point in some frame."""
    if len(per) < 2:
        return False
    starts = affine.apply(viewport, np.stack([P[:, 0, 0] for P in per], axis=1))  # (F,n,2)
    gaps = np.linalg.norm(starts[:, :, None] - starts[:, None, :], axis=-1)
    n = len(per)
    gaps[:, np.arange(n), np.arange(n)] = np.inf
    return bool((gaps < SHARED_START).any())


class _Maps:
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


# --- items ------------------------------------------------------------------------------

def _path_item(P: np.ndarray, closepath: bool, label: str) -> dict:
    """The ``sh`` item of one sub-path from its frames ``P`` (F,s,4,2)."""
    shapes = [_bezier(Pf, closepath) for Pf in P]
    same = all(np.array_equal(Pf, P[0]) for Pf in P[1:])
    ks = {"a": 0, "k": shapes[0]} if same else {"a": 1, "k": _keyframes(shapes, wrap=True)}
    return {"ty": "sh", "nm": label, "ks": ks}


def _bezier(P: np.ndarray, closepath: bool) -> dict:
    """One frame's sub-path (s,4,2) as Lottie bezier data.

    Vertices are the curve ends (as the SVG writer writes them: each curve's end is the next
    one's start); a ``Z`` sub-path drops the last vertex, which the closing curve returns to.
    """
    s = len(P)
    v = np.concatenate([P[:1, 0], P[:, 3]])            # (s+1,2)
    o = np.zeros_like(v)
    i = np.zeros_like(v)
    o[:s] = P[:, 1] - v[:s]
    i[1:] = P[:, 2] - v[1:]
    if closepath:
        # the last curve ends at the first vertex: its in tangent belongs to vertex 0
        i[0] = P[-1, 2] - v[0]
        v, i, o = v[:s], i[:s], o[:s]
    return {"c": bool(closepath), "v": v.tolist(), "i": i.tolist(), "o": o.tolist()}


def _stroke_item(paint: PaintStyle, stroke, width: float, alpha: float, maps: _Maps,
                 scale_strokes: bool) -> dict | None:
    st = paint.stroke_style
    scale = maps.scales() if scale_strokes and maps.moving() else np.ones(len(maps.per[0]))
    item = _paint_item(stroke, alpha, maps, "st", "gs")
    if item is None:
        return None
    item.update({"w": _animated(width * scale), "lc": _CAPS.get(st.linecap.strip(), 1),
                 "lj": _JOINS.get(st.linejoin.strip(), 1), "ml": float(st.miterlimit)})
    if st.dashes:
        unit = affine.mean_scale(maps.ref.ctm) * scale
        dashes = []
        for k, length in enumerate(st.dashes):
            kind = "d" if k % 2 == 0 else "g"
            dashes.append({"n": kind, "nm": f"{'dash' if kind == 'd' else 'gap'}{k // 2}",
                           "v": _animated(length * unit)})
        # rlottie reads the list as dash, gap, …, offset: the offset always comes last
        dashes.append({"n": "o", "nm": "offset", "v": _animated(st.dash_offset * unit)})
        item["d"] = dashes
    return item


def _fill_item(paint: PaintStyle, fill, alpha: float, maps: _Maps) -> dict | None:
    item = _paint_item(fill, alpha, maps, "fl", "gf")
    if item is not None:
        item["r"] = 2 if paint.evenodd else 1
    return item


def _paint_item(value, alpha: float, maps: _Maps, solid: str, gradient: str) -> dict | None:
    """A solid (``fl`` / ``st``) or gradient (``gf`` / ``gs``) paint item without its
    stroke geometry; None when it paints nothing."""
    if isinstance(value, Gradient) and len(value.stops) == 1:
        value = value.stops[0].color      # one stop paints its colour (SVG 1.1 §13.2.4)
    if isinstance(value, Color):
        if value.alpha * alpha <= 0:
            return None
        return {"ty": solid, "c": _static([value.r / 255, value.g / 255, value.b / 255, 1.0]),
                "o": _static(100.0 * value.alpha * alpha)}
    return _gradient_item(value, alpha, maps, gradient)


# --- gradients --------------------------------------------------------------------------

def _gradient_item(g: Gradient, alpha: float, maps: _Maps, ty: str) -> dict | None:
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
        item = {"ty": ty, "t": 1, "s": _animated(ends[:, 0]), "e": _animated(ends[:, 1])}
    else:
        c = np.array([geo["cx"], geo["cy"]])
        fpt = np.array([geo["fx"], geo["fy"]])
        if geo["r"] <= 0:
            return _paint_item(g.stops[-1].color, alpha, maps, "fl" if ty == "gf" else "st", ty)
        rad = np.array([_radial(Df, c, geo["r"], fpt) for Df in D])    # (F,6)
        item = {"ty": ty, "t": 2, "s": _animated(rad[:, 0:2]), "e": _animated(rad[:, 2:4]),
                "h": _animated(rad[:, 4]), "a": _animated(rad[:, 5])}
    item["o"] = _static(100.0 * alpha)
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


# --- properties -------------------------------------------------------------------------

def _identity_transform() -> dict:
    """A group's ``tr``: the identity (group coordinates are document coordinates)."""
    return {"ty": "tr", "nm": "Transform", "p": _static([0.0, 0.0]), "a": _static([0.0, 0.0]),
            "s": _static([100.0, 100.0]), "r": _static(0.0), "o": _static(100.0),
            "sk": _static(0.0), "sa": _static(0.0)}


def _static(value) -> dict:
    if isinstance(value, np.ndarray):
        value = value.tolist()
    elif isinstance(value, (list, tuple)):
        value = [float(v) for v in value]
    else:
        value = float(value)
    return {"a": 0, "k": value}


def _animated(values: np.ndarray) -> dict:
    """A property from per-frame values (F,) or (F,d): static when all frames agree."""
    values = np.asarray(values, dtype=np.float64)
    # fits leave rounding noise (a translation's scale is 1 ± 1e-15): that is not animation
    if np.allclose(values, values[:1], rtol=1e-9, atol=1e-12):
        return _static(values[0])
    return {"a": 1, "k": _keyframes([np.atleast_1d(v).tolist() for v in values], wrap=False)}


def _keyframes(values: list, *, wrap: bool) -> list[dict]:
    """Linear keyframes at frames 0…F−1; a path value goes in a one-element list (``wrap``).
    The last keyframe has no easing (rlottie discards its value otherwise: module docstring)."""
    out = []
    for t, v in enumerate(values):
        key = {"t": t, "s": [v] if wrap else v}
        if t < len(values) - 1:
            key["i"], key["o"] = dict(_EASE_IN), dict(_EASE_OUT)
        out.append(key)
    return out


def _rounded(obj):
    """``obj`` with every float rounded to :data:`DECIMALS` (−0.0 written as 0)."""
    if isinstance(obj, float):
        return round(obj, DECIMALS) + 0.0
    if isinstance(obj, dict):
        return {k: _rounded(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_rounded(v) for v in obj]
    return obj
