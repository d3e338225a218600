"""Paint follows the deformation: each deformed element's best-fit local affine map, composed
into the paint that SVG cannot bend (DESIGN.md, "Paint follows the deformation").

Geometry is re-fitted by the solver; everything an element paints *with* — gradients,
patterns, stroke widths and dashes — gets the element's best-fit affine map

    A_e = argmin_A Σ_i |A p_i − p'_i|²

over samples ``p_i`` of its rest curves and ``p'_i`` of its fitted curves (document
coordinates), expressed in the element's own user space as ``L_e = C⁻¹ A_e C`` (``C`` its CTM),
because that is the space in which its paint servers are defined.

* Gradients (linear, radial; ``userSpaceOnUse`` and ``objectBoundingBox``; ``href`` chains;
  ``gradientTransform``; ``spreadMethod``) and patterns (``patternTransform``): the element gets
  its own copy of the server, ``<linearGradient id="g-ss0" gradientTransform="L·G" …>``, which is
  self-contained: every attribute its ``href`` chain gives it is written out, with the stops (a
  pattern's content) of the first server in the chain that has them — Inkscape 1.2 inherits no
  ``x1``/``cx``… through ``href`` and Chromium draws nothing for an animated pattern copy that is
  only an ``href``. Ids inside a copy are left out, or renamed where the copy refers to them.
  Elements that share a server and move alike share one copy; untouched elements keep the
  original. A server in
  ``objectBoundingBox`` units is copied in ``userSpaceOnUse`` units, with the rest bounding box
  ``B`` folded into its transform (``L·B·G``) and its coordinates resolved to numbers, so the new
  (deformed) bounding box does not move it a second time.
  A pattern whose *content* is in ``objectBoundingBox`` units keeps the original (its content
  would have to be rewritten; rare in files from Inkscape and Illustrator).
* ``stroke-width``, ``stroke-dasharray`` and ``stroke-dashoffset`` scale by ``√|det L_e|``
  ("scale strokes", on by default).

The functions here are pure: the writer (:mod:`splineskin.core.svg.document`) asks
:class:`PaintFollower` for the style properties to set on an element and the server elements to
insert before it. Cost: a few hundred flops per element, no allocation per curve sample beyond
``(8s, 2)`` arrays.
"""
from __future__ import annotations

import functools
import math
import re
from dataclasses import dataclass, field
from xml.etree import ElementTree as ET
from typing import Callable

import numpy as np

from splineskin.core.geometry import affine, bezier
from splineskin.core.svg import numbers
from splineskin.core.svg.numbers import format_number
from splineskin.core.svg.servercopy import (content_attrs, inherited as _inherited, local as _local,
                                            self_contained, serialise)
from splineskin.core.svg.transform import parse_transform

XLINK_HREF = "{http://www.w3.org/1999/xlink}href"
#: Curve parameters sampled per cubic when fitting an element's local map (ends included, so
#: a single straight segment still gives two distinct points per curve).
MAP_SAMPLES = np.linspace(0.0, 1.0, 8)

_URL_RE = re.compile(r"^\s*url\(\s*['\"]?#([^)'\"]+)['\"]?\s*\)\s*(.*)$")
_SERVER_TAGS = ("linearGradient", "radialGradient", "pattern", "filter")
#: Coordinate attributes of each server and their initial values (SVG 1.1 §13.2, §13.3).
_COORDS = {
    "linearGradient": {"x1": "0%", "y1": "0%", "x2": "100%", "y2": "0%"},
    "radialGradient": {"cx": "50%", "cy": "50%", "r": "50%", "fx": None, "fy": None, "fr": "0%"},
    "pattern": {"x": "0", "y": "0", "width": "0", "height": "0"},
}
_UNITS = {"linearGradient": ("gradientUnits", "gradientTransform"),
          "radialGradient": ("gradientUnits", "gradientTransform"),
          "pattern": ("patternUnits", "patternTransform")}


def local_map(rest: list[np.ndarray], new: list[np.ndarray], ctm: np.ndarray) -> np.ndarray:
    """The element's best-fit affine map in its own user space → (2,3).

    Parameters
    ----------
    rest, new : lists of (s_i,4,2) arrays
        The element's rest and fitted splines in document coordinates (curve counts may
        differ per spline after adaptive splits: such splines are paired by arc length).
    ctm : (2,3)
        The element's current transformation matrix (local → document).
    """
    if all(len(S0) == len(S1) for S0, S1 in zip(rest, new)):
        # rest and new side by side (s,4,4), every spline in one evaluation: the writer fits
        # a map per element and frame, and per-spline calls cost more than the arithmetic
        PQ = _spline_samples([np.concatenate([S0, S1], axis=-1) for S0, S1 in zip(rest, new)])
        P, Q = PQ[:, :2], PQ[:, 2:]
    else:
        # adaptive splits changed the curve count: the curve parameter no longer matches,
        # so pair points at equal fractions of arc length instead (exact for similarities)
        n = [8 * max(len(S0), len(S1)) for S0, S1 in zip(rest, new)]
        P = np.concatenate([_arc_samples(S0, m) for S0, m in zip(rest, n)])
        Q = np.concatenate([_arc_samples(S1, m) for S1, m in zip(new, n)])
    return affine.compose(affine.invert(ctm), affine.compose(_fit(P, Q), ctm))


#: Below this ratio of its samples' second to first principal extent an element counts as
#: thin (a stroke, a rib): its map across itself is not determined by its own points, so it
#: gets the best similarity (a stroke then scales with its length change, as in Illustrator).
THIN = 0.2


def _fit(P: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """The map (2,3) taking samples ``P`` (n,2) to ``Q``: :func:`affine.fit` when the samples
    spread (second over first singular value of the centred ``P`` above :data:`THIN`), else
    :func:`affine.fit_similarity`.

    Both from one 2×2 scatter matrix (an SVD and a least-squares solve per element and frame
    cost more than the rest of the fit): samples that spread span the plane with σ₁/σ₂ < 5,
    so the normal equations, of condition below 25, give the least-squares map to rounding.
    """
    cp = P.mean(axis=0)
    X = P - cp
    (a, b), (_, d) = X.T @ X
    half = 0.5 * (a + d)
    root = math.sqrt(max(half * half - (a * d - b * b), 0.0))
    big, small = half + root, half - root            # σ₁², σ₂²
    if not (big > 0 and small > THIN * THIN * big):
        return affine.fit_similarity(P, Q)
    cq = Q.mean(axis=0)
    D = np.array([[d, -b], [-b, a]]) @ (X.T @ (Q - cq - X)) / (a * d - b * b)
    Lin = np.eye(2) + D.T
    return np.concatenate([Lin, (cq - Lin @ cp)[:, None]], axis=1)


def _spline_samples(splines: list[np.ndarray]) -> np.ndarray:
    """Points (8·Σs,d) along splines (s,4,d), 8 per curve at equal steps of each spline's
    parameter u ∈ [0,1] (a sample at a curve's end is its successor's start)."""
    counts = tuple(len(S) for S in splines)
    basis, curve = (_cached_layout if sum(counts) <= CACHED_LAYOUT_CURVES else _sample_layout)(
        counts)
    S = splines[0] if len(splines) == 1 else np.concatenate(splines)
    out = np.empty((len(curve), S.shape[-1]))
    for a in range(0, len(curve), SAMPLE_CHUNK):     # the gathered curves (q,4,d) by pieces:
        b = a + SAMPLE_CHUNK                         # a 200k-curve path would need 200 MB
        out[a:b] = np.einsum("qk,qkd->qd", basis[a:b], S[curve[a:b]])
    return out


#: Samples evaluated at once by :func:`_spline_samples`, and the most curves of an element
#: whose sample layout is kept (256 layouts of at most 512 curves: at most 42 MB).
SAMPLE_CHUNK = 65536
CACHED_LAYOUT_CURVES = 512


def _sample_layout(counts: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray]:
    """The Bernstein basis (q,4) at :func:`_spline_samples`'s parameters and the curve (q,) of
    each sample, for splines of ``counts`` curves: the same for an element in every frame
    of an animation (and for its copies), so kept for small elements (:func:`_cached_layout`)."""
    s = np.array(counts, dtype=np.int64)
    first = np.cumsum(s) - s
    n = np.repeat(s, s)[:, None]                                      # (Σs,1) its spline's s
    local = np.arange(len(n))[:, None] - np.repeat(first, s)[:, None]
    u = (local + MAP_SAMPLES[None, :]) / n                            # (Σs,8) in [0,1]
    i = np.minimum((u * n).astype(np.int64), n - 1)
    basis = bezier.bernstein((u * n - i).ravel())
    basis.flags.writeable = False
    curve = (i + np.repeat(first, s)[:, None]).ravel()
    curve.flags.writeable = False
    return basis, curve


_cached_layout = functools.lru_cache(maxsize=256)(_sample_layout)


def _arc_samples(S: np.ndarray, n: int) -> np.ndarray:
    """``n`` points (n,2) along spline ``S`` (s,4,2) at equal steps of arc length."""
    dense = _at(S, np.linspace(0.0, 1.0, 16 * n))
    run = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(dense, axis=0), axis=1))])
    if run[-1] == 0.0:
        return np.repeat(dense[:1], n, axis=0)
    f = np.linspace(0.0, run[-1], n)
    return np.stack([np.interp(f, run, dense[:, 0]), np.interp(f, run, dense[:, 1])], axis=1)


def _at(S: np.ndarray, u: np.ndarray) -> np.ndarray:
    s = len(S)
    i = np.minimum((u * s).astype(np.int64), s - 1)
    t = u * s - i
    return np.einsum("qk,qkd->qd", bezier.bernstein(t), S[i])


def stroke_scale(L: np.ndarray) -> float:
    """How much a stroke width scales under ``L`` (2,3): √|det| (area-preserving mean)."""
    return float(np.sqrt(abs(affine.determinant(L))))


@dataclass
class FollowEdit:
    """What the writer does to one element: ``style`` properties to set (they go into the
    ``style`` attribute, which outranks presentation attributes and style sheets) and server
    elements (UTF-8 bytes) to insert just before the element's start tag."""

    style: dict[str, str] = field(default_factory=dict)
    inserts: list[bytes] = field(default_factory=list)


class PaintFollower:
    """Copies of paint servers for deformed elements, shared when the map is the same.

    Built once per export from the document's element tree; :meth:`edit` is called for every
    element whose geometry changed. Not thread-safe (one per export).
    """

    def __init__(self, root: ET.Element | None, *, scale_strokes: bool = True,
                 stable: bool = False):
        self.scale_strokes = scale_strokes
        #: one copy per element and server, made even for the identity map, so every pose of an
        #: animation gives the same elements with other attribute values (:mod:`..anim.svganim`)
        self.stable = stable
        self._servers: dict[str, ET.Element] = {}
        self._ids: set[str] = set()
        for node in (root.iter() if root is not None else ()):
            nid = node.get("id")
            if nid:
                self._ids.add(nid)
                if _local(node.tag) in _SERVER_TAGS:
                    self._servers.setdefault(nid, node)
        self._copies: dict[tuple, str] = {}
        self._next_id: dict[str, int] = {}   # base → the first number fresh_id may give it

    def follows(self, style: dict[str, str]) -> bool:
        """Whether an element with computed ``style`` has paint that follows its local map
        (:meth:`edit` can change something): a paint server or filter, or a stroke that
        scales; or the follower is stable. Else the map need not be fitted at all."""
        if self.stable:
            return True
        if any("url(" in (style.get(prop, "") or "") for prop in ("fill", "stroke", "filter")):
            return True
        return self.scale_strokes and style.get("stroke", "none") != "none"

    def edit(self, style: dict[str, str], L: np.ndarray, rest_bbox: Callable[[], np.ndarray],
             element: int = -1) -> FollowEdit:
        """The edit of one element with computed ``style``, local map ``L`` (2,3) and rest
        bounding box ``rest_bbox()`` (4,) in its user space (called only for a paint server in
        bounding-box units: most elements need no box) (``element``: its source offset, which
        keeps the copies of a stable follower apart)."""
        out = FollowEdit()
        # copies are shared between elements that move alike, but a stable follower keeps
        # every element's own (keyed by ``element``)
        owner = element if self.stable else None
        if not self.stable and np.allclose(L, affine.IDENTITY, rtol=0, atol=1e-12):
            return out
        for prop in ("fill", "stroke"):
            m = _URL_RE.match(style.get(prop, "") or "")
            if not m or m.group(1) not in self._servers or not self._follows(m.group(1)) \
                    or _local(self._servers[m.group(1)].tag) == "filter":
                continue
            new_id, insert = self._copy(m.group(1), L, rest_bbox, owner)
            if insert:
                out.inserts.append(insert)
            fallback = f" {m.group(2)}" if m.group(2) else ""
            out.style[prop] = f"url(#{new_id}){fallback}"
        m = _URL_RE.match(style.get("filter", "") or "")
        if m and m.group(1) in self._servers and _local(self._servers[m.group(1)].tag) == "filter":
            new_id, insert = self._filter_copy(m.group(1), L, owner)
            if insert:
                out.inserts.append(insert)
            out.style["filter"] = f"url(#{new_id})"
        s = stroke_scale(L)
        if self.scale_strokes and style.get("stroke", "none") != "none" and \
                (self.stable or abs(s - 1) > 1e-9):
            out.style.update(_scaled_stroke(style, s))
        return out

    # -- servers --------------------------------------------------------------------------

    def _copy(self, server_id: str, L: np.ndarray, rest_bbox: Callable[[], np.ndarray],
              owner: int | None = None) -> tuple[str, bytes | None]:
        chain = self._chain(server_id)
        tag = _local(chain[0].tag)
        units_attr, transform_attr = _UNITS[tag]
        units = _inherited(chain, units_attr) or "objectBoundingBox"
        G = parse_transform(_inherited(chain, transform_attr))
        attrs: dict[str, str] = {}
        if units != "objectBoundingBox":
            M = affine.compose(L, G)
        elif tag == "pattern":
            # only the tile is in bounding-box units (the content is in user units unless
            # patternContentUnits says otherwise): resolve the tile against the rest box
            attrs[units_attr] = "userSpaceOnUse"
            attrs.update(_pattern_tile(chain, rest_bbox()))
            M = affine.compose(L, G)
        else:
            # user ← B·G (SVG 1.1 §13.2.2: gradientTransform is right of the box map)
            x0, y0, x1, y1 = rest_bbox()
            B = affine.matrix(max(x1 - x0, 0.0), 0.0, 0.0, max(y1 - y0, 0.0), x0, y0)
            M = affine.compose(L, affine.compose(B, G))
            attrs[units_attr] = "userSpaceOnUse"
            attrs.update(_resolved_coords(chain, tag))
        attrs[transform_attr] = matrix_text(M)
        key = (server_id, tuple(sorted(attrs.items())), owner)
        if key in self._copies:
            return self._copies[key], None
        new_id = self.fresh_id(server_id)
        self._copies[key] = new_id
        copy = self_contained(chain, tag, attrs)
        head = {"id": new_id, **copy.attrib}
        return new_id, serialise(copy, head, content_attrs(copy, self.fresh_id))

    def _filter_copy(self, server_id: str, L: np.ndarray,
                     owner: int | None = None) -> tuple[str, bytes | None]:
        """A copy of filter ``server_id`` whose lengths follow ``L``: blur radii, morphology
        radii and displacement scales ×√|det L|, offsets through L's linear part, a user-space
        filter region mapped by L (a bounding-box region follows the element by itself)."""
        node = self._servers[server_id]
        key = (server_id, owner) if owner is not None else (server_id, tuple(np.round(L, 12).ravel()))
        if key in self._copies:
            return self._copies[key], None
        new_id = self.fresh_id(server_id)
        self._copies[key] = new_id
        lin = np.asarray(L, dtype=np.float64)[:, :2]
        s = stroke_scale(L)
        user_prims = (node.get("primitiveUnits") or "userSpaceOnUse").strip() != "objectBoundingBox"
        attrs = {k: v for k, v in node.attrib.items() if k != "id"}
        attrs["id"] = new_id
        if (node.get("filterUnits") or "").strip() == "userSpaceOnUse":
            attrs.update(_mapped_region(node, L))
        content = content_attrs(node, self.fresh_id)
        return new_id, serialise(node, attrs, lambda el: _filter_lengths(el, lin, s, content(el))
                                  if user_prims else content(el))

    def _follows(self, server_id: str) -> bool:
        """False for a pattern whose content is in bounding-box units: its content would need
        rewriting, so it keeps the original (known limit, see the module docstring)."""
        chain = self._chain(server_id)
        return not (_local(chain[0].tag) == "pattern"
                    and _inherited(chain, "patternContentUnits") == "objectBoundingBox"
                    and _inherited(chain, "viewBox") is None)

    def _chain(self, server_id: str) -> list[ET.Element]:
        """The server and the servers its ``href`` chain reaches (cycles cut)."""
        chain, seen = [], set()
        node = self._servers.get(server_id)
        while node is not None and id(node) not in seen:
            seen.add(id(node))
            chain.append(node)
            ref = node.get(XLINK_HREF) or node.get("href") or ""
            node = self._servers.get(ref[1:]) if ref.startswith("#") else None
        return chain

    def fresh_id(self, base: str) -> str:
        """An id that is in no element of the document and was not given out before."""
        # numbers of a base are given out in order: the search starts after the last one
        # (from 0 each time, the copies of a thousand clipped elements cost n² lookups)
        n = self._next_id.get(base, 0)
        while f"{base}-ss{n}" in self._ids:
            n += 1
        new_id = f"{base}-ss{n}"
        self._ids.add(new_id)
        self._next_id[base] = n + 1
        return new_id


def _resolved_coords(chain: list[ET.Element], tag: str) -> dict[str, str]:
    """Coordinates of a bounding-box server as plain fractions (``50%`` → ``0.5``), defaults
    filled in: once copied into user space, a percentage would mean the viewport instead."""
    out = {}
    own = [n for n in chain if _local(n.tag) == tag]   # coordinates inherit within one kind
    for attr, default in _COORDS[tag].items():
        v = _inherited(own, attr)
        if v is None and attr in ("fx", "fy"):
            v = out["cx" if attr == "fx" else "cy"]
        v = default if v is None else v
        out[attr] = format_number(_fraction(v))
    return out


def _pattern_tile(chain: list[ET.Element], bbox: np.ndarray) -> dict[str, str]:
    """A bounding-box pattern tile in user units of the rest box."""
    own = [n for n in chain if _local(n.tag) == "pattern"]
    x0, y0, x1, y1 = bbox
    w, h = x1 - x0, y1 - y0
    f = {a: _fraction(_inherited(own, a) or d) for a, d in _COORDS["pattern"].items()}
    return {"x": format_number(x0 + f["x"] * w), "y": format_number(y0 + f["y"] * h),
            "width": format_number(f["width"] * w), "height": format_number(f["height"] * h)}


def _fraction(text: str) -> float:
    """A bounding-box coordinate as a fraction: ``50%`` → 0.5, ``0.25`` → 0.25 (else 0)."""
    v = numbers.parse_length(text, percent_of=1.0)
    return v if v is not None and np.isfinite(v) else 0.0


def matrix_text(M: np.ndarray) -> str:
    """``M`` (2,3) as SVG ``matrix(a b c d e f)`` (rounding noise written as 0)."""
    # entries at rounding-noise level of the largest (a 90° turn's cosine) are written as 0
    M = np.where(np.abs(M) < 1e-12 * np.abs(M).max(), 0.0, M)
    a, b, c, d, e, f = affine.to_abcdef(M)
    return "matrix(" + " ".join(format_number(v) for v in (a, b, c, d, e, f)) + ")"


def _scaled_stroke(style: dict[str, str], s: float) -> dict[str, str]:
    """``stroke-width``, dashes and dash offset of ``style`` scaled by ``s`` (plain and px
    lengths; percentages and other units stay as they are)."""
    out = {}
    width = _length(style.get("stroke-width", "1"))
    if width is not None:
        out["stroke-width"] = format_number(width * s)
    dashes = style.get("stroke-dasharray", "none") or "none"
    if dashes.strip() not in ("none", "inherit", ""):
        parts = [_length(p) for p in re.split(r"[\s,]+", dashes.strip()) if p]
        if parts and all(p is not None for p in parts):  # lengths may carry units: not scan_numbers
            out["stroke-dasharray"] = " ".join(format_number(p * s) for p in parts)
    offset = _length(style.get("stroke-dashoffset", "0"))
    if offset:
        out["stroke-dashoffset"] = format_number(offset * s)
    return out


def _length(text: str | None) -> float | None:
    """A stroke length in px (units resolved); None for a percentage or anything else."""
    v = numbers.parse_length(text)
    return v if v is not None and np.isfinite(v) else None


def _filter_lengths(el: ET.Element, lin: np.ndarray, s: float,
                    attrs: dict[str, str]) -> dict[str, str]:
    """Attributes ``attrs`` of filter primitive ``el`` with its lengths mapped (see
    ``_filter_copy``)."""
    out = dict(attrs)
    local = _local(el.tag)
    for attr in ("stdDeviation", "radius"):
        if attr in out and local in ("feGaussianBlur", "feDropShadow", "feMorphology"):
            vals = _numbers(out[attr])
            if vals is not None:
                out[attr] = " ".join(format_number(v * s) for v in vals)
    if local == "feDisplacementMap" and "scale" in out:
        vals = _numbers(out["scale"])
        if vals is not None:
            out["scale"] = " ".join(format_number(v * s) for v in vals)
    if local in ("feOffset", "feDropShadow"):
        dx = _numbers(out.get("dx", "0")) or [0.0]
        dy = _numbers(out.get("dy", "0")) or [0.0]
        v = lin @ np.array([dx[0], dy[0]])
        out["dx"], out["dy"] = format_number(v[0]), format_number(v[1])
    return out


def _mapped_region(node: ET.Element, L: np.ndarray) -> dict[str, str]:
    """A user-space filter region (x, y, width, height) mapped by L, as its bounding box."""
    vals = [_numbers(node.get(a, "0")) for a in ("x", "y", "width", "height")]
    if any(v is None or not v for v in vals):
        return {}
    x, y, w, h = (v[0] for v in vals)
    corners = affine.apply(L, np.array([[x, y], [x + w, y], [x, y + h], [x + w, y + h]]))
    lo, hi = corners.min(axis=0), corners.max(axis=0)
    return {"x": format_number(lo[0]), "y": format_number(lo[1]),
            "width": format_number(hi[0] - lo[0]), "height": format_number(hi[1] - lo[1])}


def _numbers(text: str | None) -> list[float] | None:
    """A comma-wsp number list, or None when it holds anything else."""
    values, bad = numbers.scan_numbers(text)
    return None if bad is not None else values


def merge_style(old: str | None, overrides: dict[str, str | None]) -> str:
    """``old`` style attribute text with ``overrides`` set (replacing earlier declarations of
    those properties, keeping every other declaration and its order; a ``None`` value removes
    the property)."""
    kept = []
    for decl in (old or "").split(";"):
        if ":" in decl and decl.split(":", 1)[0].strip().lower() in overrides:
            continue
        if decl.strip():
            kept.append(decl.strip())
    kept += [f"{k}:{v}" for k, v in overrides.items() if v is not None]
    return ";".join(kept)
