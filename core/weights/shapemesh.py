"""Conforming quality triangulation of the shape region's components (no Triangle, no igl.triangle).

:func:`shape_mesh` meshes polygons with holes — one or several disjoint components at once — so
that every polygon edge is a union of mesh edges (conforming Delaunay), every handle is a
vertex, and triangles have a minimum angle of about 20° or more away from sharp corners of the
input (refinement targets 25°, as :mod:`core.weights.mesh`). Steps:

1. :func:`size_field` — the target edge length: ``h0`` from the vertex budget, ``h0/3`` at a
   handle growing by half the distance (BBW bends most there), and a third of the local
   thickness along narrow parts (boundary samples facing each other across the material), so a
   part beside a slit is at least three triangles across; it grows by half the distance away
   from the boundary;
2. :func:`_boundary` — the rings, simplified within a small fraction of ``h0`` and split into
   pieces no longer than the local size;
3. an interior hexagonal lattice, then Delaunay refinement (batch Ruppert/Chew, as the
   rectangle mesher): a missing boundary piece or one whose diametral circle holds a new
   circumcentre is split at its middle; otherwise circumcentres of poor or oversized triangles
   are inserted; triangles whose centroid lies outside every component are dropped;
4. with handles, step 3 runs twice: first without them, to convergence (remembered for the
   parts and size), then from that state with the boundary and lattice made finer where the
   handles ask for it (:func:`_patched`) — so a handle edit costs a few rounds around the
   handles, and the mesh still depends on the parts, handles and size only.

Example
-------
>>> import shapely
>>> import numpy as np
>>> ring = shapely.Polygon([(0, 0), (10, 0), (10, 10), (0, 10)], [[(3, 3), (7, 3), (7, 7), (3, 7)]])
>>> m, part = shape_mesh([ring], np.array([[1.0, 1.0]]), vertex_budget=300)
>>> bool(triangle_min_angles(m.V, m.F).min() >= 20.0), int(m.handle_vertices[0]), set(part.tolist())
(True, 0, {0})
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np
import shapely
from scipy.spatial import cKDTree

from splineskin.core.errors import WeightsError
from splineskin.core.weights.mesh import (TARGET_MIN_ANGLE, RegionMesh, _circumcircles, _greedy_separated,
                                          _make_mesh, triangle_min_angles, triangulate)
from splineskin.core.weights.shape import (resample_rings, facing_distance, part_of_points,
                                           ring_normals)

_SQRT3 = np.sqrt(3.0)
#: Growth of the target edge length away from handles and narrow parts (per unit distance).
GRADING = 0.5
MAX_ROUNDS = 150
LEVELS = 3
#: Nothing is refined below this fraction of the local target size (sharp input corners).
MIN_EDGE = 0.02
#: Missing boundary pieces are split down to this fraction of the lattice spacing.
CONFORM_EDGE = 1e-4
#: Along narrow parts the target edge is the local thickness divided by this.
NARROW = 3.0
#: Share of the vertex budget the first size estimate aims at (grading, narrow parts and the
#: refinement add the rest; BBW's cost grows faster than the vertex count).
TARGET_SHARE = 0.55
#: The vertex budget is met within this factor (a rebuild costs more than a few vertices).
BUDGET_SLACK = 1.1

__all__ = ["shape_mesh", "size_field", "triangle_min_angles"]


class SizeField:
    """Target edge length h(x) over the region: see the module docstring, step 1."""

    def __init__(self, h0: float, handles: np.ndarray, samples: np.ndarray, sample_h: np.ndarray):
        self.h0 = float(h0)
        self.handles = handles
        self.samples = samples
        self.sample_h = sample_h
        fine = sample_h < h0
        self._tree = cKDTree(samples[fine]) if fine.any() else None
        self._fine_h = sample_h[fine]
        self._htree = cKDTree(handles) if len(handles) else None

    def __call__(self, x: np.ndarray) -> np.ndarray:
        h = np.full(len(x), self.h0)
        if self._htree is not None:
            d, _ = self._htree.query(x)
            h = np.minimum(h, self.h0 / 3.0 + GRADING * d)
        if self._tree is not None:
            k = min(4, len(self._fine_h))
            d, j = self._tree.query(x, k=k)
            d, j = d.reshape(len(x), k), j.reshape(len(x), k)
            h = np.minimum(h, (self._fine_h[j] + GRADING * d).min(axis=1))
        return h


def thickness(parts: list, spacing: float, reach: float) -> tuple[np.ndarray, np.ndarray]:
    """Boundary samples (b,2) ``spacing`` apart and the local thickness (b,) of the material
    there (distance to the sample facing it across the parts, or 3 × the gap it faces across
    empty space when that is less; inf beyond ``reach``)."""
    pts, lengths = resample_rings(_rings_of(parts), spacing)
    nrm = ring_normals(pts, lengths)
    # Across a narrow gap the boundary pieces must be short too, or the two sides' Delaunay
    # edges would bridge the gap: pieces there are no longer than the gap is wide.
    gap = facing_distance(pts, nrm, reach, outward=True)
    return pts, np.minimum(facing_distance(pts, nrm, reach, outward=False), NARROW * gap)


@lru_cache(maxsize=8)
def _thickness(parts: tuple, spacing: float, reach: float) -> tuple[np.ndarray, np.ndarray]:
    """:func:`thickness`, remembered: it depends on the parts only, not on the handles, and the
    editor meshes the same region again after every handle edit (~0.1 s saved each time)."""
    pts, t = thickness(list(parts), spacing, reach)
    pts.flags.writeable = False
    t.flags.writeable = False
    return pts, t


@lru_cache(maxsize=8)
def _simplified(parts: tuple, tolerance: float) -> tuple:
    """The parts simplified within ``tolerance`` (and made valid again), remembered likewise."""
    return tuple(shapely.make_valid(shapely.simplify(p, tolerance)) for p in parts)


def size_field(parts: list, handles: np.ndarray, h0: float, thick=None) -> SizeField:
    """The target edge length of :func:`shape_mesh` (module docstring, step 1); ``thick`` is
    :func:`thickness`'s result when already known."""
    pts, t = thick if thick is not None else _thickness(tuple(parts), h0 / 4.0, 3.0 * h0)
    return SizeField(h0, handles, pts, np.maximum(np.minimum(h0, t / NARROW), 1e-6 * h0))


def _rings_of(parts: list) -> list[np.ndarray]:
    out = []
    for p in parts:
        p = shapely.orient_polygons(p, exterior_cw=False)
        for ring in [p.exterior, *p.interiors]:
            c = np.asarray(ring.coords)[:-1]
            if len(c) >= 3:
                out.append(c)
    return out


def _split(c: np.ndarray, size) -> np.ndarray:
    """Closed ring (r,2) with each edge split into pieces ≤ ``size`` at its middle (a callable
    of points; a fixed spacing is :func:`~splineskin.core.weights.shape.resample_rings`)."""
    seg = np.roll(c, -1, axis=0) - c
    length = np.hypot(*seg.T)
    target = size((c + np.roll(c, -1, axis=0)) / 2.0)
    n = np.maximum(1, np.ceil(length / target).astype(np.int64))
    t = np.concatenate([np.arange(m) / m for m in n])
    idx = np.repeat(np.arange(len(c)), n)
    return c[idx] + t[:, None] * seg[idx]


def _boundary(parts: list, size: SizeField):
    """Boundary samples (b,2), their ring (b,) and position along the ring (b,)."""
    pts, ring_id, pos = [], [], []
    for r, c in enumerate(_rings_of(parts)):
        s = c
        for _ in range(3):      # sizes vary along the ring: split, then re-check the pieces
            s = _split(s, size)
        pts.append(s)
        ring_id.append(np.full(len(s), r))
        pos.append(np.arange(len(s), dtype=np.float64))
    return np.vstack(pts), np.concatenate(ring_id), np.concatenate(pos)


def _pieces(ring_id: np.ndarray) -> np.ndarray:
    """(b,2) consecutive sample pairs of each ring, closing every ring (samples sorted by ring)."""
    idx = np.arange(len(ring_id))
    nxt = idx + 1
    last = np.r_[ring_id[1:] != ring_id[:-1], True]
    starts = np.r_[0, np.flatnonzero(last)[:-1] + 1]
    nxt[last] = starts
    return np.column_stack([idx, nxt])


def _hex(bounds, h) -> np.ndarray:
    nx = int(np.ceil((bounds[2] - bounds[0]) / h)) + 1
    ny = int(np.ceil((bounds[3] - bounds[1]) / (h * _SQRT3 / 2))) + 1
    if nx * ny > 4_000_000:
        raise WeightsError("the shape region is too fine for its vertex budget")
    jj, ii = np.mgrid[0:ny + 1, 0:nx + 1]
    return np.column_stack([bounds[0] + h * (ii + 0.5 * (jj % 2)).ravel(),
                            bounds[1] + h * _SQRT3 / 2 * jj.ravel()])


def _lattice(parts: list, h0: float, avoid: np.ndarray, size: SizeField) -> np.ndarray:
    """Graded interior points: hexagonal lattices of spacing h0·2^-j, each where the target size
    is in its octave, clear of the boundary samples and handles ``avoid``."""
    out = []
    for part in parts:
        b = np.array(part.bounds)
        for j in range(LEVELS):
            h = h0 / 2 ** j
            L = _hex(b, h)
            L = L[part_of_points([part], L) >= 0]
            if len(L) == 0:
                continue
            sz = size(L)
            L = L[(sz >= h * 0.75) & (sz < 1.5 * h)] if j else L[sz >= 0.75 * h]
            out.append(L)
    L = np.vstack(out) if out else np.zeros((0, 2))
    if len(L) and len(avoid):
        d, _ = cKDTree(avoid).query(L)
        L = L[d > 0.6 * np.maximum(size(L), 1e-12)]
    return L


def estimate_vertices(parts: list, handles: np.ndarray, h0: float, thick=None) -> float:
    """Vertices a mesh of target size h0 will have: ∫ 2/(√3 h²) dA + ∮ 1/h ds, sampled."""
    size = size_field(parts, handles, h0, thick)
    area = float(sum(p.area for p in parts))
    h = h0 / 2.0
    L = np.vstack([_hex(np.array(p.bounds), h) for p in parts])
    L = L[part_of_points(parts, L) >= 0]
    inner = 0.0 if len(L) == 0 else float(np.mean(2.0 / (_SQRT3 * size(L) ** 2))) * area
    rim = float(np.sum(np.hypot(*np.diff(size.samples, axis=0).T).clip(max=h0) / size.sample_h[1:]))
    return inner + rim


def shape_mesh(parts: list, handles: np.ndarray, *, vertex_budget: int = 3000,
               density: float = 1.0) -> tuple[RegionMesh, np.ndarray]:
    """Mesh of the polygons ``parts`` (disjoint shapely Polygons) with ``handles`` (k,2) as vertices.

    Parameters
    ----------
    parts : list of shapely.Polygon
    handles : (k,2) float64 array
        Inside the parts, clear of their boundary (the caller snaps them).
    vertex_budget : int
        Bound on the vertex count, met within :data:`BUDGET_SLACK` (10%) unless narrow parts
        need more (they keep at least three triangles across whatever the budget).
    density : float
        Multiplies the vertex budget's lattice share (the editor's "mesh density").

    Returns
    -------
    mesh : RegionMesh
        Handles at ``V[:k]``; ``mesh.boundary`` is empty (the boundary is the parts').
    face_part : (m,) int64 array
        Component of each triangle (index into ``parts``).

    Raises WeightsError when the parts have no area or the refinement does not converge.
    Cost: a few Delaunay triangulations of ``vertex_budget`` points (~0.2 s at 3000).
    """
    handles = np.asarray(handles, dtype=np.float64).reshape(-1, 2)
    area = float(sum(p.area for p in parts))
    perim = float(sum(p.length for p in parts))
    if area <= 0:
        raise WeightsError("the shape region has no area to mesh")
    target = max(float(vertex_budget) * TARGET_SHARE * density, 16.0)
    qa, qb = 2.0 * area / _SQRT3, perim
    h0 = 1.0 / ((-qb + np.sqrt(qb * qb + 4 * qa * target)) / (2 * qa))
    thick = _thickness(tuple(parts), h0 / 4.0, 3.0 * h0 * 1.15 ** 8)
    for _step in range(8):     # grading and narrow parts cost vertices: grow h0 until it fits
        if estimate_vertices(parts, handles, h0, thick) <= target:
            break
        h0 *= 1.15
    mesh = face_part = None
    h_first = h0
    for _attempt in range(3):
        mesh, face_part = _build(parts, handles, h0)
        if len(mesh.V) <= BUDGET_SLACK * vertex_budget or h0 >= 2.0 * h_first:
            break
        # (narrow parts keep their small triangles whatever h0 is: the budget gives way to
        # them rather than coarsen the rest beyond twice the first guess)
        h0 = min(h0 * np.sqrt(len(mesh.V) / (0.9 * vertex_budget)), 2.0 * h_first)
    return mesh, face_part


def _build(parts: list, handles: np.ndarray, h0: float) -> tuple[RegionMesh, np.ndarray]:
    k = len(handles)
    # One polygon set for everything (boundary samples and the inside test): the simplified one.
    parts = list(_simplified(tuple(parts), 0.02 * h0))
    size = size_field(parts, handles, h0)
    B, ring_id, pos, interior = _patched(parts, handles, h0, size)
    if k and len(interior):
        d, _ = cKDTree(handles).query(interior)
        interior = interior[d > 0.5 * size(interior)]
    mesh, face_part, _state = _refine(parts, handles, h0, size, B, ring_id, pos, interior)
    return mesh, face_part


@lru_cache(maxsize=4)
def _base_state(parts: tuple, h0: float):
    """Step 3 without handles, to convergence: the boundary samples, their rings and positions
    and the interior points (read-only), and the size field without handles. Remembered: it
    is the same for every handle set of these parts at this size, so a handle edit in the
    editor only patches it (:func:`_patched`)."""
    parts = list(parts)
    none = np.zeros((0, 2))
    size = size_field(parts, none, h0)
    B, ring_id, pos = _boundary(parts, size)
    interior = _lattice(parts, h0, B, size)
    _mesh, _fp, state = _refine(parts, none, h0, size, B, ring_id, pos, interior)
    for a in state:
        a.flags.writeable = False
    return state, size


def _patched(parts: list, handles: np.ndarray, h0: float, size: SizeField):
    """Where the refinement with handles starts: the converged state without handles
    (:func:`_base_state`) with, where the handles' finer size applies, boundary pieces halved
    down to it and the interior points replaced by the graded lattice there. The mesh is a
    function of the parts, handles and h0 alone (not of what was meshed before); the
    refinement then only works around the handles (4 rounds instead of 17 on the octopus)."""
    (B, ring_id, pos, interior), size0 = _base_state(tuple(parts), h0)
    if len(handles) == 0:
        return B, ring_id, pos, interior
    for _ in range(3):        # boundary pieces longer than the handles' size are halved
        pieces = _pieces(ring_id)
        a, b = B[pieces[:, 0]], B[pieces[:, 1]]
        length = np.hypot(*(b - a).T)
        split = length > size((a + b) / 2.0)
        if not split.any():
            break
        B, ring_id, pos = _split_pieces(B, ring_id, pos, pieces, split)
    # (a point is in a handle's zone where the handle makes the target size a quarter smaller,
    # the threshold at which _lattice changes octave)
    interior = interior[size(interior) >= 0.75 * size0(interior)]
    L = _lattice(parts, h0, np.vstack([handles, B]), size)
    L = L[size(L) < 0.75 * size0(L)]
    if len(L) and len(interior):
        dd, _ = cKDTree(interior).query(L)
        L = L[dd > 0.6 * size(L)]
    return B, ring_id, pos, np.vstack([interior, L])


def _refine(parts: list, handles: np.ndarray, h0: float, size: SizeField, B, ring_id, pos,
            interior):
    """Step 3's refinement from boundary samples ``B`` (b,2) with their ``ring_id`` and
    ``pos`` and ``interior`` points → (mesh, face_part, the converged (B, ring_id, pos,
    interior))."""
    k = len(handles)
    h_min = MIN_EDGE * h0
    for _round in range(MAX_ROUNDS):
        pieces = _pieces(ring_id)
        a, b = B[pieces[:, 0]], B[pieces[:, 1]]
        length = np.hypot(*(b - a).T)
        points = np.vstack([handles, B, interior])
        d, dropped = triangulate(points)
        if len(dropped):
            interior, B = _separate_duplicates(dropped, k, B, interior, h_min)
            continue
        S = d.simplices
        face_part = part_of_points(parts, points[S].mean(axis=1))
        # a missing piece is split far below h_min: a piece left out lets triangles bridge a gap
        split = _missing_pieces(d, pieces + k, len(points)) & (length > CONFORM_EDGE * h0)
        # poor triangles in the same round: circumcentres that encroach a piece split it
        # (Ruppert), the others are inserted
        cand, radius = _poor_triangles(points, S, face_part, size, h_min)
        enc = _encroached(cand, B, pieces)
        hit = np.unique(enc[enc >= 0])
        if len(hit):       # an encroached piece is split unless already tiny for its place
            mid = (a[hit] + b[hit]) / 2.0
            split[hit[length[hit] > 2 * MIN_EDGE * size(mid)]] = True
        free = (enc < 0) & (part_of_points(parts, cand) >= 0)
        cand, radius = cand[free], radius[free]
        if not split.any() and len(cand) == 0:
            break
        if len(cand):
            cand = cand[_greedy_separated(cand, radius)]
        if split.any():
            # Ruppert: free vertices inside the diametral circle of a split piece go
            inside = _encroached(np.vstack([interior, cand]), B, pieces[split]) >= 0
            interior, cand = interior[~inside[:len(interior)]], cand[~inside[len(interior):]]
            B, ring_id, pos = _split_pieces(B, ring_id, pos, pieces, split)
        interior = np.vstack([interior, cand])
    # (after MAX_ROUNDS the mesh is used as it is: a few triangles may stay below 25°)
    T = points[d.simplices]
    area2 = np.abs((T[:, 1, 0] - T[:, 0, 0]) * (T[:, 2, 1] - T[:, 0, 1])
                   - (T[:, 1, 1] - T[:, 0, 1]) * (T[:, 2, 0] - T[:, 0, 0]))
    # qhull leaves flat simplices between collinear samples on the convex hull: not triangles
    kept = (face_part >= 0) & (area2 > 1e-9 * h0 * h0)
    bounds = np.array(shapely.total_bounds(np.array(parts, dtype=object)), dtype=np.float64)
    mesh = _make_mesh(points, d, kept, k, bounds, h0)
    return mesh, face_part[kept].astype(np.int64), (B, ring_id, pos, interior)




def _separate_duplicates(dup: np.ndarray, k: int, B: np.ndarray, interior: np.ndarray,
                         h_min: float) -> tuple[np.ndarray, np.ndarray]:
    """Points qhull found on top of others: interior ones are dropped; boundary samples (two
    rings touching at a point) move a little along their ring, towards the next sample."""
    nb = len(B)
    if (dup < k).any():
        raise WeightsError("shape mesh: a handle coincides with another mesh vertex")
    inner = dup[dup >= k + nb] - k - nb
    interior = np.delete(interior, inner, axis=0)
    ring = dup[(dup >= k) & (dup < k + nb)] - k
    if len(ring):
        B = B.copy()
        nxt = np.minimum(ring + 1, nb - 1)
        step = B[nxt] - B[ring]
        B[ring] += 0.05 * step + (np.hypot(*step.T) == 0)[:, None] * h_min * 0.05
    return interior, B


def _poor_triangles(points, S, face_part, size, h_min) -> tuple[np.ndarray, np.ndarray]:
    """Circumcentres (c,2) of the kept triangles that are too thin or too big, worst first, with
    the spacing radius (c,) that keeps a batch of insertions apart (half the circumradius)."""
    A, B, C = points[S[:, 0]], points[S[:, 1]], points[S[:, 2]]
    E = np.stack([np.hypot(*(A - B).T), np.hypot(*(B - C).T), np.hypot(*(C - A).T)], axis=1)
    angles = triangle_min_angles(points, S)
    kept = np.flatnonzero(face_part >= 0)
    h = np.full(len(S), np.inf)
    h[kept] = size((A[kept] + B[kept] + C[kept]) / 3.0)      # at the centroids, once
    # Triangles already far below the local target size sit in a sharp corner of the input:
    # no refinement fixes those, so leave them.
    bad = (face_part >= 0) & (E.min(axis=1) > MIN_EDGE * h) & (
        (angles < TARGET_MIN_ANGLE) | (E.max(axis=1) > 1.5 * h))
    idx = np.flatnonzero(bad)
    idx = idx[np.lexsort((idx, angles[idx]))]
    cc, r = _circumcircles(A[idx], B[idx], C[idx])
    return cc, 0.5 * r


def _missing_pieces(d, pieces: np.ndarray, n: int) -> np.ndarray:
    S = d.simplices.astype(np.int64)
    e = np.sort(np.vstack([S[:, [0, 1]], S[:, [1, 2]], S[:, [2, 0]]]), axis=1)
    codes = np.unique(e[:, 0] * n + e[:, 1])
    p = np.sort(pieces, axis=1)
    return ~np.isin(p[:, 0] * n + p[:, 1], codes)


def _encroached(C: np.ndarray, B: np.ndarray, pieces: np.ndarray) -> np.ndarray:
    """For each point of C (c,2) a boundary piece whose diametral circle holds it, else -1."""
    out = np.full(len(C), -1, np.int64)
    if len(C) == 0:
        return out
    a, b = B[pieces[:, 0]], B[pieces[:, 1]]
    mid, half = (a + b) / 2.0, np.hypot(*(b - a).T) / 2.0
    kk = min(16, len(mid))
    dist, j = cKDTree(mid).query(np.nan_to_num(C, nan=1e300, posinf=1e300, neginf=-1e300), k=kk)
    dist, j = dist.reshape(len(C), kk), j.reshape(len(C), kk)
    j = np.minimum(j, len(mid) - 1)                # "no neighbour" (inf distance) comes as len(mid)
    inside = dist < half[j] * (1.0 - 1e-9)
    hit = inside.any(axis=1)
    out[hit] = j[hit, np.argmax(inside[hit], axis=1)]
    return out


def _split_pieces(B, ring_id, pos, pieces, split):
    """Insert the midpoint of every flagged piece, keeping samples sorted along their rings."""
    a, b = pieces[split, 0], pieces[split, 1]
    mid = (B[a] + B[b]) / 2.0
    wrap = b < a                       # the closing piece of a ring: after its last sample
    new_pos = np.where(wrap, pos[a] + 0.5, (pos[a] + pos[b]) / 2.0)
    B = np.vstack([B, mid])
    ring_id = np.concatenate([ring_id, ring_id[a]])
    pos = np.concatenate([pos, new_pos])
    order = np.lexsort((pos, ring_id))
    B, ring_id, pos = B[order], ring_id[order], pos[order]
    # renumber positions 0..r-1 per ring so later midpoints stay exact
    first = np.r_[0, np.flatnonzero(ring_id[1:] != ring_id[:-1]) + 1]
    counts = np.diff(np.r_[first, len(ring_id)])
    pos = (np.arange(len(ring_id)) - np.repeat(first, counts)).astype(np.float64)
    return B, ring_id, pos
