"""The painted area: what a drawing paints, as shapely polygons (fill rules, strokes, unions).

Owns step 1 of the shape region (:mod:`splineskin.core.weights.shape`): each visible element's
filled area under its fill rule (``nonzero`` / ``evenodd``; open sub-paths closed by a straight
line, as SVG fills them; a closed outline stroked but not filled claims what it encloses) and
its stroke outline (half the stroke width each side, in user units after the element's CTM,
with its caps and joins), then the union of all elements (:func:`union`: only the pieces that
touch are united). The curves are sampled as polylines first (:func:`polylines`). Polygon
work is shapely 2.x (GEOS).

Example
-------
>>> square = np.array([[0, 0], [10, 0], [10, 10], [0, 10]], float)
>>> fill_area([square, square * 0.5 + 2.5], "evenodd").area     # a square with a hole
75.0
"""
from __future__ import annotations

import hashlib
import math

import numpy as np
import scipy.sparse as sp
import shapely
from scipy.sparse.csgraph import connected_components

_CAPS = {"butt": "flat", "round": "round", "square": "square"}
_JOINS = {"miter": "mitre", "miter-clip": "mitre", "arcs": "round", "round": "round", "bevel": "bevel"}


# --- sampling --------------------------------------------------------------------------------

def polylines(splines: list[np.ndarray], step: float) -> list[np.ndarray]:
    """Points along each chain of cubics (s_i,4,2), pieces ≈ ≤ ``step`` → [(n_i,2)], ends included.

    One vectorised evaluation for all curves; the piece count of a curve comes from its control
    polygon's length (an upper bound of its arc length).
    """
    if not splines:
        return []
    P = np.concatenate(splines)
    L = np.hypot(*np.diff(P, axis=1).transpose(2, 0, 1)).sum(axis=1)
    n = np.minimum(64, np.maximum(1, np.ceil(L / step))).astype(np.int64)
    curve = np.repeat(np.arange(len(P)), n)
    first = np.cumsum(n) - n
    t = (np.arange(len(curve)) - first[curve] + 1) / n[curve]
    B = np.column_stack([(1 - t) ** 3, 3 * t * (1 - t) ** 2, 3 * t * t * (1 - t), t ** 3])
    pts = np.einsum("qi,qid->qd", B, P[curve])
    curve_end = np.cumsum([len(sp) for sp in splines])
    per_curve_end = np.cumsum(n)
    bounds = np.concatenate([[0], per_curve_end[curve_end - 1]])
    return [np.vstack([sp[0, 0][None], pts[bounds[i]:bounds[i + 1]]]) for i, sp in enumerate(splines)]


def closed_polylines(splines: list[np.ndarray], closed: list[bool], step: float) -> list[np.ndarray]:
    """:func:`polylines` of all ``splines`` at once without repeated consecutive points, and a
    closed one without its last point when it comes back to its first (as
    ``np.allclose`` judges: the ring closes itself)."""
    lines = polylines(splines, step)
    if not lines:
        return []
    P = np.vstack(lines)
    n = np.array([len(c) for c in lines])
    first = np.cumsum(n) - n
    keep = np.ones(len(P), bool)
    keep[1:] = np.any(np.abs(np.diff(P, axis=0)) > 0, axis=1)
    keep[first] = True
    kept = np.add.reduceat(keep.astype(np.int64), first)
    P = P[keep]
    start = np.cumsum(kept) - kept
    end = start + kept - 1
    a, b = P[start], P[end]
    back = (np.array(closed) & (kept > 1)
            & np.all(np.abs(a - b) <= 1e-8 + 1e-5 * np.abs(b), axis=1))
    return [P[i:j + 1 - int(d)] for i, j, d in zip(start.tolist(), end.tolist(), back.tolist())]


# --- painting --------------------------------------------------------------------------------

def _winding(points: np.ndarray, ring: np.ndarray) -> np.ndarray:
    """Winding number (q,) of ``points`` (q,2) around the closed polygon ``ring`` (r,2)."""
    a, b = ring, np.roll(ring, -1, axis=0)
    x, y = points[:, 0:1], points[:, 1:2]
    cross = (b[:, 0] - a[:, 0]) * (y - a[:, 1]) - (b[:, 1] - a[:, 1]) * (x - a[:, 0])
    up = (a[:, 1] <= y) & (b[:, 1] > y) & (cross > 0)
    down = (a[:, 1] > y) & (b[:, 1] <= y) & (cross < 0)
    return up.sum(axis=1) - down.sum(axis=1)


def _nested_fill(rings, polys, rule):
    """Fill of rings that do not cross (nested, like glyph outlines with counters), or None."""
    if len(rings) > 16 or not all(p.is_valid for p in polys):
        return None
    lines = [p.exterior for p in polys]
    for i in range(len(lines)):
        for j in range(i + 1, len(lines)):
            if lines[i].intersects(lines[j]):
                return None
    n = len(rings)
    orient = np.where(shapely.is_ccw([p.exterior for p in polys]), 1, -1)
    # i inside j: the rings do not cross or touch, so one vertex of ring i tells, and for a
    # valid (simple) ring a non-zero winding number is its inside — one GEOS call for all pairs
    I, J = np.nonzero(~np.eye(n, dtype=bool))
    probe = np.array([r[0] for r in rings])
    inside = np.zeros((n, n), dtype=bool)
    inside[I, J] = shapely.contains_xy(np.array(polys, dtype=object)[J], probe[I, 0], probe[I, 1])
    depth_wind = orient + (inside * orient[None, :]).sum(axis=1)       # winding just inside i
    parity = 1 + inside.sum(axis=1)
    filled = (parity % 2 == 1) if rule == "evenodd" else (depth_wind != 0)
    # direct children of i: rings inside i and inside nothing else that is inside i
    direct = inside & ~((inside.astype(np.int64) @ inside.astype(np.int64)) > 0)
    pieces = []
    for i in np.flatnonzero(filled).tolist():
        kids = np.flatnonzero(direct[:, i]).tolist()
        if not kids:
            pieces.append(polys[i])
        else:
            cut = polys[kids[0]] if len(kids) == 1 else shapely.union_all([polys[j] for j in kids])
            pieces.append(polys[i].difference(cut))
    if not pieces:
        return shapely.Polygon()
    return pieces[0] if len(pieces) == 1 else shapely.union_all(pieces)


def fill_area(rings: list[np.ndarray], rule: str):
    """Area filled by closed polygons ``rings`` [(r,2)] under SVG ``rule`` → shapely geometry."""
    rings = [r for r in rings if len(r) >= 3]
    if not rings:
        return shapely.Polygon()
    polys = [shapely.Polygon(r) for r in rings]
    if len(rings) == 1 and polys[0].is_valid:
        return polys[0]
    nested = _nested_fill(rings, polys, rule)
    if nested is not None:
        return nested
    # General case: faces of the noded rings, kept by their winding number.
    lines = shapely.union_all([shapely.LineString(np.vstack([r, r[:1]])) for r in rings])
    faces = list(shapely.get_parts(shapely.polygonize(shapely.get_parts(lines))))
    if not faces:
        return shapely.Polygon()
    reps = shapely.get_coordinates(shapely.point_on_surface(faces))
    wind = sum(_winding(reps, r) for r in rings)
    keep = (wind % 2 == 1) if rule == "evenodd" else (wind != 0)
    return shapely.union_all([f for f, k in zip(faces, keep) if k])


def _number(text, default: float) -> float:
    try:
        v = float(str(text).strip().rstrip("px"))
    except (TypeError, ValueError):
        return default
    return v if math.isfinite(v) else default


def _paints(style: dict, prop: str) -> bool:
    value = str(style.get(prop, "none")).strip()
    return value not in ("none", "transparent", "") and _number(style.get(prop + "-opacity", "1"), 1.0) > 0


def element_area(chains: list[tuple[np.ndarray, bool]], style: dict, ctm_scale: float, step: float,
                 min_width: float):
    """Painted area of one element: ``chains`` [(polyline (n,2), closed)] in user units."""
    pieces = []
    rule = "evenodd" if str(style.get("fill-rule", "nonzero")).strip() == "evenodd" else "nonzero"
    width = _number(style.get("stroke-width", "1"), 1.0) * ctm_scale
    stroked = _paints(style, "stroke") and width >= min_width
    if _paints(style, "fill"):
        pieces.append(fill_area([c for c, _closed in chains], rule))
    elif stroked and any(closed for _c, closed in chains):
        # A closed outline drawn without fill still reads as the shape it encloses (a box
        # drawn as its outline moves as a box; the paper's reference meshes it so too).
        pieces.append(fill_area([c for c, closed in chains if closed], rule))
    if stroked:
        cap = _CAPS.get(str(style.get("stroke-linecap", "butt")).strip(), "flat")
        join = _JOINS.get(str(style.get("stroke-linejoin", "miter")).strip(), "mitre")
        limit = max(1.0, _number(style.get("stroke-miterlimit", "4"), 4.0))
        lines = []
        for c, closed in chains:
            if len(c) >= 2:
                lines.append(shapely.LinearRing(c) if closed and len(c) >= 3 else shapely.LineString(c))
        if lines:
            pieces.append(shapely.union_all(shapely.buffer(
                np.array(lines, dtype=object), width / 2.0, quad_segs=4, cap_style=cap,
                join_style=join, mitre_limit=limit)))
    if not pieces:
        return shapely.Polygon()
    return shapely.union_all(pieces)


#: Below this many geometries one GEOS union is as fast as grouping them first.
GROUPED_UNION_MIN = 64


def union(geoms):
    """The union of ``geoms`` (areas), uniting only the ones that touch: a drawing's parts are
    mostly apart (glyphs, limbs), and one GEOS union of thousands of them costs seconds where
    an R-tree query and the unions of the few touching groups cost a fraction."""
    polys = [g for g in geoms if g is not None and not g.is_empty]
    if len(polys) < GROUPED_UNION_MIN:
        return shapely.union_all(polys) if polys else shapely.Polygon()
    arr = np.array(polys, dtype=object)
    a, b = shapely.STRtree(arr).query(arr, predicate="intersects")
    n = len(arr)
    _, label = connected_components(sp.coo_matrix((np.ones(len(a)), (a, b)), shape=(n, n)),
                                    directed=False)
    order = np.argsort(label, kind="stable")
    cuts = np.flatnonzero(np.diff(label[order])) + 1
    merged = [arr[group[0]] if len(group) == 1 else shapely.union_all(arr[group])
              for group in np.split(order, cuts)]
    out = [g for g in shapely.get_parts(np.array(merged, dtype=object))
           if isinstance(g, shapely.Polygon) and not g.is_empty]
    return shapely.MultiPolygon(out) if len(out) > 1 else (out[0] if out else shapely.Polygon())


def painted_area(doc, step: float, min_width: float):
    """Union of what the document's visible elements paint → shapely (Multi)Polygon."""
    # clip and mask shapes paint nothing themselves (they trim what their owner paints);
    # clones and the boxes of text and images are painted
    refs = [ref for ref in doc.elements
            if not ref.hidden and getattr(ref, "role", "art") not in ("clip", "mask")]
    splines = [doc.splines[ref.first_spline:ref.first_spline + len(ref.subpaths)] for ref in refs]
    lines = iter(closed_polylines([s.points for group in splines for s in group],
                                   [bool(s.closed) for group in splines for s in group], step))
    areas, seen = [], set()
    for ref, group in zip(refs, splines):
        chains = [(next(lines), bool(s.closed)) for s in group]
        det = abs(float(ref.ctm[0, 0] * ref.ctm[1, 1] - ref.ctm[0, 1] * ref.ctm[1, 0]))
        # a copy stacked on an element (same outline, same paint) adds no area, and GEOS
        # unites coincident outlines slowly (a thousand copies of a stroke: a minute)
        key = _area_key(chains, ref.style, det)
        if key not in seen:
            seen.add(key)
            areas.append(element_area(chains, ref.style, math.sqrt(det), step, min_width))
    return shapely.make_valid(union(areas)) if areas else shapely.Polygon()


#: The style properties :func:`element_area` reads.
_AREA_STYLE = ("fill", "fill-opacity", "fill-rule", "stroke", "stroke-opacity", "stroke-width",
               "stroke-linecap", "stroke-linejoin", "stroke-miterlimit")


def _area_key(chains: list[tuple[np.ndarray, bool]], style: dict, det: float) -> tuple:
    """What an element's painted area depends on: equal keys, equal areas."""
    h = hashlib.blake2b(digest_size=16)     # a digest, not the bytes: a page's outlines
    for c, closed in chains:                # would all be kept twice
        h.update(np.ascontiguousarray(c).tobytes() + (b"c" if closed else b"o") + bytes([0]))
    return det, tuple(str(style.get(p)) for p in _AREA_STYLE), h.digest()
