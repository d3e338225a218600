"""The harmonic-coordinates cage: polygon helpers and the conforming mesh of its interior.

:func:`cage_mesh` meshes the interior of a closed polygon (the handles in order) in named steps:
:func:`_cage_spacing` (lattice spacing from the vertex budget), :func:`_cage_samples` (cage
edges sampled as (edge, t) pairs, so boundary values stay exact after splitting),
:func:`_cage_lattice` (interior hexagonal lattice), :func:`_conform` (Delaunay refinement,
splitting the boundary pieces that are not mesh edges until all are) and :func:`_cage_values`
(the piecewise-linear boundary conditions). The refinement and mesh assembly are
:mod:`core.weights.mesh`'s.

Example
-------
>>> import numpy as np
>>> mesh, values = cage_mesh(np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 3.0], [0.0, 3.0]]), vertex_budget=200)
>>> bool(np.allclose(values.sum(axis=1), 1.0)), mesh.handle_vertices.tolist()
(True, [0, 1, 2, 3])
"""
from __future__ import annotations

import numpy as np

from splineskin.core.errors import WeightsError
from splineskin.core.weights.mesh import RegionMesh, _make_mesh, _refine

_SQRT3 = np.sqrt(3.0)


def polygon_area(cage: np.ndarray) -> float:
    """Signed area of the closed polygon ``cage`` (k,2) (positive counter-clockwise)."""
    x, y = cage[:, 0], cage[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def validate_cage(cage: np.ndarray) -> None:
    """Raise WeightsError unless ``cage`` (k,2) is a simple polygon with k ≥ 3 and nonzero area."""
    k = len(cage)
    if k < 3:
        raise WeightsError(f"harmonic weights need at least 3 handles forming a cage, got {k}")
    a, b = cage, np.roll(cage, -1, axis=0)
    for i in range(k):
        for j in range(i + 1, k):
            adjacent = j == i + 1 or (i == 0 and j == k - 1)
            if adjacent:
                # Neighbouring edges share a vertex; they only clash when they fold back.
                p, v = (a[i], b[i] - a[i]) if j == i + 1 else (a[0], a[0] - a[k - 1])
                u = b[j] - a[j] if j == i + 1 else b[0] - a[0]
                e1 = b[i] - a[i] if j == i + 1 else a[0] - a[k - 1]
                cross = e1[0] * u[1] - e1[1] * u[0]
                if abs(cross) <= 1e-12 * np.hypot(*e1) * np.hypot(*u) and np.dot(e1, u) < 0:
                    raise WeightsError(f"harmonic weights: the cage folds back at handle "
                                       f"{j if j == i + 1 else 0}")
                continue
            if _segments_intersect(a[i], b[i], a[j], b[j]):
                raise WeightsError(f"harmonic weights: the cage is self-intersecting (edge "
                                   f"{i}->{(i + 1) % k} crosses edge {j}->{(j + 1) % k})")
    # After the crossing test: a symmetric bow tie also has zero signed area.
    extent = float(np.hypot(*np.ptp(cage, axis=0)))
    if abs(polygon_area(cage)) <= 1e-9 * extent ** 2:
        raise WeightsError("harmonic weights: the handles' cage polygon has zero area")


def _segments_intersect(p1, p2, p3, p4) -> bool:
    """Closed segments p1p2 and p3p4 intersect (touching and collinear overlap included)."""
    def orient(a, b, c):
        v = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
        scale = max(np.hypot(*(b - a)) * np.hypot(*(c - a)), 1e-300)
        return 0 if abs(v) <= 1e-12 * scale else (1 if v > 0 else -1)

    def on_segment(a, b, c):
        return min(a[0], b[0]) <= c[0] <= max(a[0], b[0]) and min(a[1], b[1]) <= c[1] <= max(a[1], b[1])

    d1, d2 = orient(p3, p4, p1), orient(p3, p4, p2)
    d3, d4 = orient(p1, p2, p3), orient(p1, p2, p4)
    if d1 * d2 < 0 and d3 * d4 < 0:
        return True
    return ((d1 == 0 and on_segment(p3, p4, p1)) or (d2 == 0 and on_segment(p3, p4, p2))
            or (d3 == 0 and on_segment(p1, p2, p3)) or (d4 == 0 and on_segment(p1, p2, p4)))


def inside_polygon(points: np.ndarray, cage: np.ndarray) -> np.ndarray:
    """Even–odd test of points (q,2) against the closed polygon cage (k,2) → (q,) bool."""
    inside = np.zeros(len(points), bool)
    x, y = points[:, 0], points[:, 1]
    for a, b in zip(cage, np.roll(cage, -1, axis=0)):
        crosses = (a[1] > y) != (b[1] > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            xi = a[0] + (y - a[1]) * (b[0] - a[0]) / (b[1] - a[1])
        inside ^= crosses & (x < xi)
    return inside


def nearest_on_polygon(points: np.ndarray, cage: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Nearest point of the closed polygon's boundary to each point.

    Returns ``edge`` (q,) int64 (edge i runs from cage[i] to cage[i+1 mod k]), ``t`` (q,) in
    [0,1] along it, and the distance (q,). Cost O(q k).
    """
    q, k = len(points), len(cage)
    best = np.full(q, np.inf)
    edge = np.zeros(q, np.int64)
    tbest = np.zeros(q)
    for i in range(k):
        a, b = cage[i], cage[(i + 1) % k]
        v = b - a
        t = np.clip(((points - a) @ v) / float(v @ v), 0.0, 1.0)
        dist = np.hypot(*(points - a - t[:, None] * v).T)
        better = dist < best
        best[better], edge[better], tbest[better] = dist[better], i, t[better]
    return edge, tbest, best


def cage_mesh(cage: np.ndarray, *, vertex_budget: int = 3000) -> tuple[RegionMesh, np.ndarray]:
    """Mesh of the interior of the simple polygon ``cage`` (k,2), conforming to its edges.

    Returns
    -------
    mesh : RegionMesh
        Cage vertices at ``V[:k]``; ``mesh.boundary`` lists the boundary vertices in cage order.
    boundary_values : (b,k) float64 array
        Piecewise-linear cage values at ``mesh.boundary``: 1 at a cage vertex, falling linearly
        to 0 at its two neighbours (the harmonic coordinates' boundary conditions).

    Raises WeightsError when the polygon is invalid (see :func:`validate_cage`) or the edges
    cannot be recovered. Cost: a few Delaunay triangulations, ~50 ms at 3000 vertices.
    """
    cage = np.asarray(cage, dtype=np.float64)
    validate_cage(cage)
    h = _cage_spacing(cage, vertex_budget)
    edge, t = _cage_samples(cage, h)
    lattice = _cage_lattice(cage, h)
    points, d, edge, t, nb = _conform(cage, h, edge, t, lattice)
    order = np.concatenate([np.flatnonzero(t == 0.0), np.flatnonzero(t != 0.0)])
    rank = np.empty(nb, np.int64)
    rank[order] = np.arange(nb)
    S = d.simplices
    kept = inside_polygon((points[S[:, 0]] + points[S[:, 1]] + points[S[:, 2]]) / 3, cage)
    bounds = np.concatenate([cage.min(axis=0), cage.max(axis=0)])
    mesh = _make_mesh(points, d, kept, len(cage), bounds, h, boundary=rank)
    return mesh, _cage_values(edge, t, len(cage))


def _cage_spacing(cage: np.ndarray, vertex_budget: int) -> float:
    """Lattice spacing h: n ≈ lattice (2A/(√3 h²)) + boundary samples (L/h), a quadratic in 1/h."""
    area = abs(polygon_area(cage))
    lengths = np.hypot(*(np.roll(cage, -1, axis=0) - cage).T)
    n = max(float(vertex_budget), 16.0)
    qa, qb = 2.0 * area / _SQRT3, float(lengths.sum())
    return 1.0 / ((-qb + np.sqrt(qb * qb + 4 * qa * n)) / (2 * qa))


def _cage_samples(cage: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """Boundary samples as (edge (b,), t (b,)) pairs, about h apart, cage vertices at t = 0."""
    lengths = np.hypot(*(np.roll(cage, -1, axis=0) - cage).T)
    pieces = [np.linspace(0.0, 1.0, max(1, int(np.ceil(L / h))) + 1)[:-1] for L in lengths]
    edge = np.concatenate([np.full(len(p), i) for i, p in enumerate(pieces)])
    return edge, np.concatenate(pieces)


def _cage_lattice(cage: np.ndarray, h: float) -> np.ndarray:
    """Hexagonal lattice points (l,2) inside the cage, at least h/2 from its edges."""
    lo, hi = cage.min(axis=0), cage.max(axis=0)
    nx = int(np.ceil((hi[0] - lo[0]) / h)) + 1
    ny = int(np.ceil((hi[1] - lo[1]) / (h * _SQRT3 / 2))) + 1
    jj, ii = np.mgrid[0:ny + 1, 0:nx + 1]
    lattice = np.column_stack([lo[0] + h * (ii + 0.5 * (jj % 2)).ravel(),
                               lo[1] + h * _SQRT3 / 2 * jj.ravel()])
    lattice = lattice[inside_polygon(lattice, cage)]
    return lattice[nearest_on_polygon(lattice, cage)[2] > 0.5 * h]


def _conform(cage, h, edge, t, lattice):
    """Refine until every boundary piece is a mesh edge → (points, Delaunay, edge, t, b).

    Boundary samples come first in ``points`` (cage vertices first of all, see
    :func:`cage_mesh`), then the interior points. Splits every missing piece at its middle
    (conforming Delaunay by edge splitting); interior points stay while still clear.
    """
    ends = np.roll(cage, -1, axis=0)
    for _outer in range(12):
        bp = cage[edge] + t[:, None] * (ends[edge] - cage[edge])
        nb = len(bp)
        order = np.concatenate([np.flatnonzero(t == 0.0), np.flatnonzero(t != 0.0)])
        rank = np.empty(nb, np.int64)
        rank[order] = np.arange(nb)
        pa = np.column_stack([rank, np.roll(rank, -1)])       # boundary pieces as vertex pairs
        A_, B_ = bp, np.roll(bp, -1, axis=0)

        def keep(c):
            return inside_polygon(c, cage)

        def accept(c):
            if len(c) == 0:
                return np.zeros(0, bool)
            ok = inside_polygon(c, cage) & (nearest_on_polygon(c, cage)[2] > 0.25 * h)
            # Never insert inside a boundary piece's diametral circle: it would break the piece.
            enc = np.einsum("cpd,cpd->cp", c[:, None, :] - A_[None], c[:, None, :] - B_[None]) < 0
            return ok & ~enc.any(axis=1)

        points, d = _refine(np.vstack([bp[order], lattice]), accept, None, keep)
        edges = np.sort(np.vstack([d.simplices[:, [0, 1]], d.simplices[:, [1, 2]],
                                   d.simplices[:, [2, 0]]]).astype(np.int64), axis=1)
        n_all = len(points)
        codes = np.unique(edges[:, 0] * n_all + edges[:, 1])
        pp = np.sort(pa, axis=1)
        missing = ~np.isin(pp[:, 0] * n_all + pp[:, 1], codes)
        if not missing.any():
            return points, d, edge, t, nb
        t_next = np.where(np.roll(edge, -1) == edge, np.roll(t, -1), 1.0)
        e_all = np.concatenate([edge, edge[missing]])
        t_all = np.concatenate([t, 0.5 * (t[missing] + t_next[missing])])
        srt = np.lexsort((t_all, e_all))
        edge, t = e_all[srt], t_all[srt]
        lattice = points[nb:]
        lattice = lattice[nearest_on_polygon(lattice, cage)[2] > 0.25 * h]
    raise WeightsError("harmonic weights: could not triangulate the cage polygon "
                       "(its edges are not recovered by the mesh)")


def _cage_values(edge: np.ndarray, t: np.ndarray, k: int) -> np.ndarray:
    """(b,k) piecewise-linear cage values at the boundary samples (edge, t)."""
    nb = len(edge)
    values = np.zeros((nb, k))
    values[np.arange(nb), edge] = 1.0 - t
    values[np.arange(nb), (edge + 1) % k] += t
    return values
