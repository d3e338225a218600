"""Lottie (bodymovin) JSON export: every frame's deformed curves as path keyframes.

:func:`to_lottie` turns a document and its deformed control points per frame, ``(F,S,4,2)``
in document coordinates, into the Lottie JSON object (a plain ``dict``); :func:`write_lottie`
writes it compactly and atomically. The schema followed is lottie-web's
(``docs/json``: animation, shape layer ``ty: 4``, image layer ``ty: 2``, null layer ``ty: 3``,
group ``gr``, path ``sh``, fill ``fl``, stroke ``st``, gradient fill / stroke ``gf`` / ``gs``,
transform ``tr``, mask); the output is checked against rlottie, an independent renderer
(``tests/core/anim/test_lottie.py``, ``test_lottieimages.py``).

Layout of the result:

- one shape layer whose transform is the root ``viewBox`` / ``preserveAspectRatio`` map
  (:attr:`~splineskin.core.svg.document.Document.viewbox_transform`: a scale and a
  translation, never a rotation), so every coordinate inside it is a document coordinate —
  or, when the drawing has pictures, one such layer for each run of shapes between two
  pictures, and between them each picture's image layer (``ty: 2``, its embedded asset in
  ``assets``), moved per frame by the picture's best-fit affine map — the map the animated
  SVG export gives it — with its placement, CTM and ``preserveAspectRatio`` folded in (a
  ``slice`` crop is a mask; a shear goes to a parent null layer: rlottie reads no skew), at
  its place in paint order (:mod:`splineskin.core.anim.lottieimages`);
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
masks, patterns (the fallback colour after ``url(...)``, else nothing), filters, text and
``foreignObject`` (their proxy boxes are not drawn), markers, ``vector-effect``,
``paint-order``, ``display:none`` and ``visibility:hidden`` elements; a picture that cannot be
read (warned by :func:`to_lottie`, one line each). Pictures do not bend here (frames and movies
warp them). :func:`write_lottie` announces each kind the drawing uses
(:mod:`splineskin.core.anim.lottiedrops`).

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
- not written around: rlottie-python returns premultiplied RGBA (the tests composite it so);
  rlottie samples an image layer's pixels nearest-neighbour, so a small picture stretched
  over a large box is drawn blocky where resvg and browsers smooth it.

Cost: O(F·S) for the paths plus one small affine fit per element and frame when strokes scale
or gradients move, plus one decode of each picture; pure but for the warning of a picture that
cannot be read, thread-safe.

This module owns the animation, its layer, the paint order, the groups and the paths; the
paint items (local maps, strokes, fills, gradients) are :mod:`splineskin.core.anim.lottiepaint`'s,
the property values and keyframes :mod:`splineskin.core.anim.lottievalues`'.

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
from splineskin.core.geometry import affine
from splineskin.core.svg.document import Document, ElementRef
from splineskin.core.svg.paint import GradientResolver, resolve_paint
from splineskin.core.svg.style import compute_style
from splineskin.core.anim import lottiedrops, lottieimages
from splineskin.core.anim.lottiepaint import FrameMaps, fill_item, stroke_item
from splineskin.core.anim.lottievalues import identity_transform, keyframes, rounded, static

#: The bodymovin version whose schema this follows.
VERSION = "5.7.4"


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

    Warns
    -----
    LottieDropWarning
        One line for each picture that cannot be read (linked pictures are read beside
        ``doc.path``); it is left out.
    """
    X = _check_frames(doc, frames)
    fps = _check_fps(fps)
    F = len(X)
    label = doc.name if name is None else str(name)
    context = _Context(doc, X, scale_strokes)
    assets = lottieimages.Assets()
    layers: list[dict] = []     # bottom first
    groups: list[dict] = []     # the shapes drawn since the last picture, bottom first
    for ref in _paint_order(doc):
        if lottieimages.is_image(doc, ref):
            drawn = context.image(ref, assets, 1 + len(layers) + bool(groups))
            if drawn:
                if groups:
                    layers.append(_shape_layer(doc, label, groups, 1 + len(layers), F))
                    groups = []
                layers.extend(drawn)
        elif (g := context.group(ref)) is not None:
            groups.append(g)
    if groups or not layers:
        layers.append(_shape_layer(doc, label, groups, 1 + len(layers), F))
    return {"v": VERSION, "fr": fps, "ip": 0, "op": F,
            "w": max(1, int(round(doc.width))), "h": max(1, int(round(doc.height))),
            "nm": label, "ddd": 0, "assets": assets.items, "layers": layers[::-1]}


def _shape_layer(doc: Document, label: str, groups: list[dict], ind: int, F: int) -> dict:
    """A shape layer of ``groups`` (bottom first) in document coordinates."""
    V = doc.viewbox_transform
    return {
        "ddd": 0, "ind": ind, "ty": 4, "nm": label, "sr": 1, "ao": 0, "bm": 0,
        "ip": 0, "op": F, "st": 0,
        # the viewport map is a scale and a translation (transform.viewbox_transform)
        "ks": {"a": static([0.0, 0.0]), "p": static([V[0, 2], V[1, 2]]),
               "s": static([100.0 * V[0, 0], 100.0 * V[1, 1]]), "r": static(0.0),
               "o": static(100.0)},
        "shapes": groups[::-1],      # Lottie paints the first item on top
    }


def write_lottie(doc: Document, frames, fps: float, path, **kw) -> None:
    """Write :func:`to_lottie`'s animation to ``path`` as compact JSON, atomically.

    Numbers are rounded to :data:`~splineskin.core.anim.lottievalues.DECIMALS` decimals; NaN and infinity are never written
    (``to_lottie`` refuses them in its input). ``kw`` goes to :func:`to_lottie`. What the
    export leaves out is warned, one :class:`~.lottiedrops.LottieDropWarning` per kind.
    """
    data = rounded(to_lottie(doc, frames, fps, **kw))
    lottiedrops.warn_dropped(doc)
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
    """Drawn elements (art, clones, image proxies) in SVG paint order: by the byte offset of
    the start tag of the element, or for what a clone draws of its ``<use>``, then of the
    element inside the clone's target (companions are loaded after the walk)."""
    keyed = []
    for index, ref in enumerate(doc.elements):
        if ref.role == "art":
            keyed.append(((ref._start, 0, 0, index), ref))
        elif ref.role == "clone" and 0 <= ref.owner < len(doc.owners):
            keyed.append(((doc.owners[ref.owner].start, 1, ref._start, index), ref))
        elif lottieimages.is_image(doc, ref):
            clone = _clone_of(doc, ref)
            key = (ref._start, 0, 0, index) if clone is None else (clone.start, 1, ref._start, index)
            keyed.append((key, ref))
    return [ref for _, ref in sorted(keyed, key=lambda kv: kv[0])]


def _clone_of(doc: Document, ref: ElementRef):
    """The clone owner (:class:`~splineskin.core.svg.companions.Owner`) whose ``<use>`` draws
    ``ref`` (a clone's shape, or a picture read inside a clone), or None."""
    if not 0 <= ref.owner < len(doc.owners):
        return None
    owner = doc.owners[ref.owner]
    if ref.role == "clone":
        return owner
    if ref.role == "proxy" and 0 <= owner.clone < len(doc.owners):
        return doc.owners[owner.clone]
    return None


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
        maps = FrameMaps(self.doc, ref, per)
        paths = [_path_item(P, self.doc.splines[i].closepath, f"{ref.label} sub-path {j + 1}")
                 for j, (i, P) in enumerate(zip(splines, per))]
        st = None if stroke is None else \
            stroke_item(paint, stroke, width, alpha, maps, self.scale_strokes)
        fl = None if fill is None else fill_item(paint, fill, alpha, maps)
        if st is None and fl is None:       # every paint was degenerate
            return None
        if st is not None and _shared_starts(per, self.doc.viewbox_transform):
            # rlottie quirk (module docstring): stroke each sub-path in a group of its own
            items = [_group(f"{p['nm']} stroke", [p, st]) for p in paths]
            if fl is not None:
                items.append(_group(f"{ref.label} fill", paths + [fl]))
            return _group(ref.label, items)
        return _group(ref.label, paths + [x for x in (st, fl) if x is not None])

    def image(self, ref: ElementRef, assets: lottieimages.Assets, ind: int) -> list[dict]:
        """The layers of image proxy ``ref`` (:func:`.lottieimages.image_layers`)."""
        if ref.hidden:
            return []
        alpha = resolve_paint(ref.style).opacity * self._ancestor_opacity(ref)
        splines = range(ref.first_spline, ref.first_spline + len(ref.subpaths))
        per = [self.X[:, self.offsets[i]:self.offsets[i + 1]] for i in splines]
        return lottieimages.image_layers(self.doc, ref, per, alpha, assets, ind)

    def _ancestor_opacity(self, ref: ElementRef) -> float:
        """Product of the group opacities above ``ref`` (for what a clone draws: its target's
        ancestors up to the target, then the ``<use>`` and the ``<use>``'s ancestors)."""
        doc = self.doc
        chain = []
        node = self.parent.get(id(ref.node))
        owner = _clone_of(doc, ref)
        if owner is not None:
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
    return {"ty": "gr", "nm": label, "np": len(items), "it": items + [identity_transform()]}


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


# --- items ------------------------------------------------------------------------------

def _path_item(P: np.ndarray, closepath: bool, label: str) -> dict:
    """The ``sh`` item of one sub-path from its frames ``P`` (F,s,4,2)."""
    shapes = [_bezier(Pf, closepath) for Pf in P]
    same = all(np.array_equal(Pf, P[0]) for Pf in P[1:])
    ks = {"a": 0, "k": shapes[0]} if same else {"a": 1, "k": keyframes(shapes, wrap=True)}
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
