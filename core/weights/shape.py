"""The shape region: what the drawing paints, as polygons, grown by a gap-aware margin.

The region of the weights is the union of everything the drawing paints — each visible element's
filled area under its fill rule (``nonzero`` / ``evenodd``; open sub-paths are closed by a
straight line, as SVG fills them) and its stroke outline (half the stroke width each side, in
user units after the element's CTM, with its caps and joins) — grown by a margin ("expand").
One addition: a *closed* outline that is stroked but not filled also claims the area it
encloses (under its fill rule), as an artist reads an outline drawing of a box as the box.
Polygon work is shapely 2.x (GEOS). Steps, each a function:

1. :func:`~splineskin.core.weights.painted.painted_area` — per element fill ∪ stroke, then the
   union of all elements (:mod:`splineskin.core.weights.painted` owns this step);
2. :func:`grow` — the margin. It is **gap-aware**: at every boundary sample the margin is
   ``min(expand, 0.3 t)`` where ``t`` is the distance to the nearest boundary sample *facing* it
   across empty space (both outward normals within 60° of the line joining them). A slit, a
   narrow mouth, a small hole or the gap between two separate parts of width ``t`` therefore
   keeps at least ``0.4 t`` open: the margin never closes a gap of the art;
3. the connected parts of the grown union are the **components**; every spline is assigned to
   the component holding most of its samples (:attr:`ShapeRegion.spline_part`).

Example
-------
>>> import numpy as np
>>> square = np.array([[[0, 0], [0, 0], [10, 0], [10, 0]], [[10, 0], [10, 0], [10, 10], [10, 10]],
...                    [[10, 10], [10, 10], [0, 10], [0, 10]], [[0, 10], [0, 10], [0, 0], [0, 0]]], float)
>>> r = from_curves(square, np.array([0, 4]), np.array([True]), expand=1.0)
>>> len(r.parts), round(r.parts[0].area)
(1, 167)
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import shapely

from splineskin.core.errors import WeightsError
from splineskin.core.weights.painted import (closed_polylines, element_area, painted_area,
                                             polylines, union)

#: Default margin around the painted area, user units (Illustrator's "Expand").
DEFAULT_EXPAND = 2.0
#: The margin at a boundary point is at most this fraction of the gap it faces.
GAP_FRACTION = 0.3
#: Two boundary samples face each other when both outward normals are within 60° of the line
#: joining them (cos 60° = 0.5).
FACING_COS = 0.5
#: Polylines approximate the curves with pieces at most this fraction of the drawing's diagonal.
SAMPLE_FRACTION = 1.0 / 600.0
#: Holes thinner than this (user units: a quarter pixel at 100% zoom) are slivers, not gaps.
MIN_VISIBLE = 0.25


@dataclass(frozen=True, eq=False)
class ShapeRegion:
    """The grown painted region of a drawing, split in components.

    Attributes
    ----------
    parts : list of shapely.Polygon
        The components, pairwise disjoint, with holes where the art has holes.
    spline_part : (nsplines,) int64 array
        Component of each spline (its own element's component).
    curve_samples : (c,2) float64 array
        Points along every rest curve; ``curve_sample_part`` (c,) is their spline's component.
    expand : float
        The margin asked for (user units); the margin is smaller next to gaps.
    spacing : float
        Distance between consecutive curve samples (at most).
    """

    parts: list
    spline_part: np.ndarray
    curve_samples: np.ndarray
    curve_sample_part: np.ndarray
    expand: float
    spacing: float
    messages: list = field(default_factory=list)

    @property
    def area(self) -> float:
        return float(sum(p.area for p in self.parts))


# --- the gap-aware margin ----------------------------------------------------------------------

def _rings(geom) -> tuple[list, list[tuple[np.ndarray, bool, int]]]:
    """(polygons, rings) of polygonal ``geom``: its non-empty polygons, exterior rings
    counter-clockwise and holes clockwise (the material on the left), and their rings as
    (vertices (r,2) without repeat, is_exterior, index of its polygon)."""
    out, polys = [], []
    geom = shapely.orient_polygons(geom, exterior_cw=False)
    for poly in shapely.get_parts(geom):
        if not isinstance(poly, shapely.Polygon) or poly.is_empty:
            continue
        for i, ring in enumerate([poly.exterior, *poly.interiors]):
            c = np.asarray(ring.coords)[:-1]
            if len(c) >= 3:
                out.append((c, i == 0, len(polys)))
        polys.append(poly)
    return polys, out


def _ring_neighbours(lengths: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Next and previous vertex (v,) of every vertex of rings of ``lengths`` (r,) laid end to
    end (each ring closes on itself)."""
    first = np.repeat(np.cumsum(lengths) - lengths, lengths)
    local = np.arange(int(lengths.sum())) - first
    size = np.repeat(lengths, lengths)
    return first + (local + 1) % size, first + (local - 1) % size


def resample_rings(rings: list[np.ndarray], spacing: float) -> tuple[np.ndarray, np.ndarray]:
    """Closed rings [(r_i,2)] with their edges split into pieces ≤ ``spacing``, all at once →
    (points (v,2) ring after ring, number of points of each ring (r,))."""
    c = np.vstack(rings)
    nxt, _ = _ring_neighbours(np.array([len(r) for r in rings], np.int64))
    seg = c[nxt] - c
    n = np.maximum(1, np.ceil(np.hypot(*seg.T) / spacing).astype(np.int64))
    t = (np.arange(int(n.sum())) - np.repeat(np.cumsum(n) - n, n)) / np.repeat(n, n)
    idx = np.repeat(np.arange(len(c)), n)
    ring_of_vertex = np.repeat(np.arange(len(rings)), [len(r) for r in rings])
    return c[idx] + t[:, None] * seg[idx], np.bincount(ring_of_vertex, weights=n,
                                                       minlength=len(rings)).astype(np.int64)


def ring_normals(c: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """Outward unit normals (v,2) at the vertices of rings of ``lengths`` (r,) laid end to end
    in ``c`` (v,2), each with the material on its left."""
    nxt, prv = _ring_neighbours(lengths)
    seg = c[nxt] - c
    e = seg / np.maximum(np.hypot(*seg.T), 1e-300)[:, None]
    n_edge = np.column_stack([e[:, 1], -e[:, 0]])            # right side = outside
    n = n_edge + n_edge[prv]
    return n / np.maximum(np.hypot(*n.T), 1e-300)[:, None]


def facing_distance(points: np.ndarray, normals: np.ndarray, radius: float, outward: bool = True
                    ) -> np.ndarray:
    """Distance (b,) from each boundary sample to the nearest sample facing it within ``radius``.

    ``outward``: across empty space (a gap); otherwise across the material (a thickness).
    ``inf`` where nothing faces a sample. Compiled: :func:`core.weights.facing.facing_distance`.
    """
    from splineskin.core.weights import facing      # numba: loaded where a region is built
    return facing.facing_distance(points, normals, radius, FACING_COS, outward)


def grow(painted, expand: float):
    """``painted`` grown by a margin ≤ ``expand`` that keeps every gap open (module docstring).

    Every ring vertex moves along its outward normal by its own margin (exterior rings grow,
    holes shrink); the moved rings are made valid and united with ``painted``.
    """
    if expand <= 0 or painted.is_empty:
        return painted
    polys, rings = _rings(painted)
    if not rings:
        return painted
    pts, lengths = resample_rings([c for c, _, _ in rings], expand / 2.0)
    nrm = ring_normals(pts, lengths)
    gap = facing_distance(pts, nrm, expand / GAP_FRACTION * 1.01)
    margin = np.minimum(expand, GAP_FRACTION * gap)
    moved = pts + margin[:, None] * nrm
    valid = shapely.make_valid(shapely.polygons(shapely.linearrings(
        moved, indices=np.repeat(np.arange(len(rings)), lengths))))
    ext = np.array([e for _, e, _ in rings])
    owner = np.array([o for _, _, o in rings])
    # polygon by polygon (vectorised: thousands of glyphs cost one GEOS call per step, not a
    # union of the whole page): its moved exterior, minus its moved holes — a hole shrinks,
    # what is left of it is the moved ring's inside, less the loops the move turned inside
    # out (make_valid returns those as extra polygons) — and its painted self
    grown = np.array(polys, dtype=object)
    grown[owner[ext]] = valid[ext]
    hole_owner = owner[~ext]
    if len(hole_owner):
        order = np.argsort(hole_owner, kind="stable")
        heads = np.flatnonzero(np.r_[True, np.diff(hole_owner[order]) != 0])
        holes = valid[~ext][order]
        cut = [holes[a] if b - a == 1 else shapely.union_all(holes[a:b])
               for a, b in zip(heads, np.r_[heads[1:], len(order)])]
        with_holes = hole_owner[order][heads]
        grown[with_holes] = shapely.difference(grown[with_holes], np.array(cut, dtype=object))
    grown = shapely.union(grown, np.array(polys, dtype=object))
    return shapely.make_valid(union([g for g in shapely.get_parts(grown)]))


# --- components --------------------------------------------------------------------------------

def part_of_points(parts: list, points: np.ndarray) -> np.ndarray:
    """Index of the part containing each point (q,2) → (q,) int64, -1 outside all.

    One R-tree query for all points (parts do not overlap: a point lies in at most one), so
    the cost grows with the points and parts, not with their product. The tree holds the
    points and the parts query it: GEOS prepares each query geometry once, so every
    containment test is a prepared point-in-polygon test (querying a tree of parts with the
    points tests each point against an unprepared part, O(vertices) each: 10× slower).
    """
    out = np.full(len(points), -1, np.int64)
    if len(points) == 0 or len(parts) == 0:
        return out
    tree = shapely.STRtree(shapely.points(points))
    part, pt = tree.query(parts, predicate="contains")
    out[pt] = part
    return out


def _assign(parts: list, samples: np.ndarray, owner: np.ndarray, n_owners: int) -> np.ndarray:
    """Component (n_owners,) holding most samples of each owner (the lowest index among equal
    counts); nearest component otherwise."""
    where = part_of_points(parts, samples)
    inside = where >= 0
    # the votes of each (owner, part) pair that has any: counted sparsely (a dense owners ×
    # parts table is 45 M entries on a 100k-curve page)
    pairs, votes = np.unique(owner[inside] * len(parts) + where[inside], return_counts=True)
    o, p = pairs // len(parts), pairs % len(parts)
    order = np.lexsort((p, -votes, o))          # per owner: most votes first, then lowest part
    first = order[np.r_[True, o[order][1:] != o[order][:-1]]] if len(order) else order
    result = np.zeros(n_owners, np.int64)
    result[o[first]] = p[first]
    lost = np.ones(n_owners, bool)
    lost[o[first]] = False
    if lost.any():
        first_sample = np.array([np.flatnonzero(owner == k)[0] for k in np.flatnonzero(lost)])
        near = shapely.STRtree(parts).query_nearest(shapely.points(samples[first_sample]),
                                                    all_matches=False)
        result[np.flatnonzero(lost)[near[0]]] = near[1]
    return result


def _drop_specks(geom, min_area: float):
    """``geom`` without parts and holes thinner than :data:`MIN_VISIBLE` or smaller than
    ``min_area``: slivers left between abutting fills are not gaps of the art."""
    parts = shapely.get_parts(shapely.make_valid(geom))
    polys = parts[shapely.get_type_id(parts) == 3]                  # the Polygons
    polys = polys[shapely.area(polys) > min_area]
    holes = shapely.get_num_interior_rings(polys)
    if holes.sum():
        # every hole at once: its area and its mean width 2 · area / perimeter
        owner = np.repeat(np.arange(len(polys)), holes)
        rings = shapely.get_interior_ring(
            polys[owner], np.arange(int(holes.sum())) - np.repeat(np.cumsum(holes) - holes, holes))
        area = shapely.area(shapely.polygons(rings))
        keep = (area > min_area) & (2 * area / shapely.length(rings) > MIN_VISIBLE)
        for i in np.unique(owner[~keep]).tolist():   # only those that lose a hole change
            polys[i] = shapely.Polygon(polys[i].exterior, list(rings[(owner == i) & keep]))
    return union(list(polys))


def build(painted, splines_points: list[np.ndarray], diag: float, expand: float, step: float,
          messages: list | None = None) -> ShapeRegion:
    """The :class:`ShapeRegion` of a painted area and the rest splines [(s_i,4,2)] it came from."""
    messages = [] if messages is None else messages
    min_area = (1e-3 * diag) ** 2
    # part by part: simplifying the whole multipolygon at once checks every part against every
    # other (seconds on a 100k-curve page); parts that come to overlap are united below
    parts = shapely.get_parts(painted)
    painted = _drop_specks(shapely.GeometryCollection(list(shapely.simplify(parts, step / 4.0))),
                           min_area)
    grown = _drop_specks(grow(painted, expand), min_area)
    parts = [p for p in shapely.get_parts(shapely.make_valid(grown))
             if isinstance(p, shapely.Polygon) and p.area > min_area]
    if not parts:
        raise WeightsError("the drawing paints no area to mesh (only hairlines or nothing visible)")
    # stacked copies (an element duplicated in place) are sampled once: a thousand copies
    # would put a thousand coincident samples in every lookup's k-d tree leaf (minutes)
    first, copy_of = first_copies(splines_points)
    samples, owner = [], []
    for j, s in enumerate(polylines([splines_points[i] for i in first], step)):
        samples.append(s)
        owner.append(np.full(len(s), j))
    samples = np.vstack(samples)
    owner = np.concatenate(owner)                       # an index into first
    spline_part = _assign(parts, samples, owner, len(first))[np.searchsorted(first, copy_of)]
    owner = first[owner]
    return ShapeRegion(parts=parts, spline_part=spline_part, curve_samples=samples,
                       curve_sample_part=spline_part[owner], expand=float(expand),
                       spacing=float(step), messages=messages)


def first_copies(arrays: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """``(first, copy_of)``: the indices (u,) of the arrays that equal no earlier one, and for
    each array (n,) the index of its first equal (itself for those in ``first``).

    >>> first_copies([np.zeros(2), np.ones(2), np.zeros(2)])
    (array([0, 1]), array([0, 1, 0]))
    """
    seen: dict = {}
    copy_of = np.empty(len(arrays), np.int64)
    for i, a in enumerate(arrays):
        a = np.ascontiguousarray(a, dtype=np.float64)
        copy_of[i] = seen.setdefault((a.shape, a.tobytes()), i)
    return np.unique(copy_of), copy_of


def _step(rest: np.ndarray) -> tuple[float, float]:
    pts = rest.reshape(-1, 2)
    diag = float(np.hypot(*np.ptp(pts, axis=0))) if len(pts) else 0.0
    if diag <= 0:
        raise WeightsError("the drawing has no extent to build a shape region on")
    return diag, diag * SAMPLE_FRACTION


def from_document(doc, *, expand: float = DEFAULT_EXPAND) -> ShapeRegion:
    """The shape region of a :class:`core.svg.document.Document`. Raises WeightsError when empty."""
    diag, step = _step(doc.rest_points())
    painted = painted_area(doc, step, min_width=1e-3 * diag)
    return build(painted, [s.points for s in doc.splines], diag, expand, step)


def from_curves(rest: np.ndarray, offsets: np.ndarray, closed: np.ndarray, *,
                expand: float = DEFAULT_EXPAND) -> ShapeRegion:
    """Shape region of bare splines: closed ones filled (nonzero), open ones as 1-unit strokes."""
    diag, step = _step(rest)
    areas = []
    lines = closed_polylines([rest[offsets[i]:offsets[i + 1]] for i in range(len(offsets) - 1)],
                              [bool(c) for c in closed], step)
    for i, c in enumerate(lines):
        style = {"fill": "black" if closed[i] else "none", "stroke": "black", "stroke-width": "1"}
        areas.append(element_area([(c, bool(closed[i]))], style, 1.0, step, 1e-3 * diag))
    painted = shapely.make_valid(union(areas))
    return build(painted, [rest[offsets[i]:offsets[i + 1]] for i in range(len(offsets) - 1)],
                 diag, expand, step)
