"""Triangulated regions for skinning weights: the mesh type, its point locator, the rectangle.

Meshes come from ``scipy.spatial.Delaunay`` on a well-spread point set (never ``igl.triangle``:
Triangle's licence forbids commercial use):

* :func:`rectangle_mesh` — the bounding box of the art and the handles, padded by 10% of its
  diagonal, filled with a regular triangular lattice; the handles are mesh vertices; a Ruppert-style
  circumcentre refinement fixes the few poor triangles next to the handles (minimum angle ≥ 25°)
  and grades the mesh finer around each handle, where BBW weights bend the most.
* the harmonic-coordinates cage is meshed by :mod:`core.weights.cage`, the drawing's own shape
  by :mod:`core.weights.shapemesh`; both reuse the refinement and mesh assembly here.

All return a :class:`RegionMesh` that can locate query points quickly (the solver evaluates
weights at hundreds of thousands of quadrature points): points are sorted along a serpentine
grid order so that qhull's directed walk (``Delaunay.find_simplex``) moves only a step or two
between consecutive points; this measured 45 ms for 200k random points on a 6k-triangle mesh
here, against 180 ms unsorted and 360 ms for ``igl.point_mesh_squared_distance``.

Everything here is deterministic: the same input gives bit-identical arrays.

Example
-------
>>> import numpy as np
>>> mesh = rectangle_mesh(np.array([[0.0, 0.0], [1.0, 0.0]]), np.zeros((0, 2)), vertex_budget=200)
>>> bool(triangle_min_angles(mesh.V, mesh.F).min() >= 20.0)
True
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np
from scipy.spatial import Delaunay

from splineskin.core.errors import WeightsError

#: Padding of the rectangle region on every side, as a fraction of the bounding-box diagonal.
PADDING = 0.1
#: Side of the region when the art and handles span no area at all (a single point).
MIN_SIZE = 1.0
#: Target minimum angle of the refinement, degrees (Ruppert's bound is ~20.7°; 25° is reached
#: in practice and leaves margin over the 20° the weights need).
TARGET_MIN_ANGLE = 25.0
_SQRT3 = np.sqrt(3.0)


@dataclass(frozen=True, eq=False)
class RegionMesh:
    """A triangle mesh of the weights' domain, with a fast point locator.

    Attributes
    ----------
    V : (n,2) float64 array
        Vertex positions; the handles come first (``handle_vertices`` is ``arange(k)``).
    F : (m,3) int64 array
        Triangles (counter-clockwise), every vertex referenced.
    handle_vertices : (k,) int64 array
        Index in ``V`` of each handle, in handle order.
    bounds : (4,) float64 array
        ``[xmin, ymin, xmax, ymax]`` of the mesh.
    edge_length : float
        Typical edge length of the mesh away from the handles (the lattice spacing).
    boundary : (b,) int64 array
        Boundary vertices in order around the domain (cage meshes); empty for rectangles,
        whose boundary is the rectangle ``bounds``.
    """

    V: np.ndarray
    F: np.ndarray
    handle_vertices: np.ndarray
    bounds: np.ndarray
    edge_length: float
    boundary: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    _delaunay: Delaunay | None = field(default=None, repr=False)
    _face_of_simplex: np.ndarray | None = field(default=None, repr=False)
    #: (m_all,3) column order of each qhull simplex's vertices in F (identity or a swap).
    _simplex_perm: np.ndarray | None = field(default=None, repr=False)

    def locate(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Triangle and barycentric coordinates of each point.

        Parameters
        ----------
        points : (q,2) float64 array
            Query points; for a rectangle mesh, clamp them to ``bounds`` first.

        Returns
        -------
        faces : (q,) int64 array
            Row of ``F`` containing each point, ``-1`` where a point is outside the mesh.
        bary : (q,3) float64 array
            Barycentric coordinates in that triangle (clipped to [0,1], summing to 1);
            undefined (zeros) where ``faces`` is ``-1``.

        Cost: O(q log q) for the spatial sort plus a short walk per point; ~50 ms for 200k
        points. Pure function, any thread.
        """
        P = np.ascontiguousarray(points, dtype=np.float64)
        q = P.shape[0]
        faces = np.full(q, -1, np.int64)
        bary = np.zeros((q, 3))
        if q == 0:
            return faces, bary
        simplex = np.empty(q, np.int64)
        order = _serpentine_order(P, self.bounds, int(np.sqrt(len(self.F)) / 2) + 1)
        simplex[order] = self._delaunay.find_simplex(P[order])
        found = simplex >= 0
        faces[found] = self._face_of_simplex[simplex[found]]
        ok = faces >= 0
        T = self._delaunay.transform[simplex[ok]]              # (q',3,2) affine maps to bary
        b01 = np.einsum("qij,qj->qi", T[:, :2, :], P[ok] - T[:, 2, :])
        b = np.column_stack([b01, 1.0 - b01.sum(axis=1)])
        # Points on an edge may come out at -1e-16; clip so weights stay in [0,1].
        np.clip(b, 0.0, 1.0, out=b)
        b /= b.sum(axis=1, keepdims=True)
        # qhull's simplices are not oriented; F was reordered counter-clockwise, so permute the
        # barycentric columns with it.
        perm = self._simplex_perm[simplex[ok]]
        bary[ok] = np.take_along_axis(b, perm, axis=1)
        return faces, bary


def triangle_min_angles(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Smallest interior angle of each triangle, degrees: (m,) from V (n,2), F (m,3)."""
    A, B, C = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    a = np.linalg.norm(B - C, axis=1)
    b = np.linalg.norm(C - A, axis=1)
    c = np.linalg.norm(A - B, axis=1)
    # The smallest angle is opposite the shortest side; law of cosines, clipped for rounding.
    s = np.sort(np.column_stack([a, b, c]), axis=1)
    cos = (s[:, 1] ** 2 + s[:, 2] ** 2 - s[:, 0] ** 2) / np.maximum(2 * s[:, 1] * s[:, 2], 1e-300)
    return np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))


def region_bounds(handles: np.ndarray, art_points: np.ndarray, *,
                  padding: float = PADDING) -> np.ndarray:
    """The weights' rectangle: bbox of handles and art padded by ``padding`` × its diagonal.

    Parameters
    ----------
    handles : (k,2) float64 array
    art_points : (p,2) float64 array (may be empty)

    Returns
    -------
    (4,) float64 array ``[xmin, ymin, xmax, ymax]``. A drawing with no extent (one point) gets a
    square of side :data:`MIN_SIZE`; a straight line gets a band of half-width ``padding`` × length.
    """
    allp = np.vstack([handles, art_points])
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    diag = float(np.hypot(*(hi - lo)))
    scale = float(np.abs(allp).max())
    if diag <= 1e-9 * (1.0 + scale):
        diag = MIN_SIZE / padding / 2.0         # the pad alone then makes a MIN_SIZE square
    pad = padding * diag
    return np.array([lo[0] - pad, lo[1] - pad, hi[0] + pad, hi[1] + pad])


def rectangle_mesh(handles: np.ndarray, art_points: np.ndarray, *, vertex_budget: int = 3000,
                   padding: float = PADDING, graded: bool = True) -> RegionMesh:
    """Mesh of the padded bounding rectangle with every handle a vertex.

    Parameters
    ----------
    handles : (k,2) float64 array
        Handle positions, pairwise distinct (the caller checks separation).
    art_points : (p,2) float64 array
        Every control point of the drawing; all lie inside the mesh.
    vertex_budget : int
        Upper bound on the vertex count (at least 50); the lattice is sized so that lattice,
        handles and the refinement around them stay within it.
    padding : float
        Margin on every side as a fraction of the bounding-box diagonal.
    graded : bool
        Refine towards each handle (target edge h/3 at the handle, growing by half the
        distance), where BBW weights bend the most; False keeps the lattice spacing.

    Returns
    -------
    RegionMesh
        Minimum angle ≥ 20° (≥ 25° in practice), handles at ``V[:k]``.

    Cost: a few Delaunay triangulations of ``vertex_budget`` points, ~30 ms at 3000.
    """
    handles = np.asarray(handles, dtype=np.float64)
    bounds = region_bounds(handles, art_points, padding=padding)
    W, H = bounds[2] - bounds[0], bounds[3] - bounds[1]
    k = len(handles)
    target = float(vertex_budget) - k
    mesh = None
    for _attempt in range(8):
        # Hexagonal lattice density: 2/(√3 h²) points per unit area.
        h = np.sqrt(2.0 * W * H / (_SQRT3 * max(target, 16.0)))
        mesh = _build_rectangle(handles, bounds, h, graded)
        n = len(mesh.V)
        if n <= vertex_budget or target <= 16.0:
            break
        # The refinement around handles (and lattice rounding) cost more than estimated:
        # shrink the lattice's share by the overshoot.
        target -= (n - vertex_budget) * 1.2 + 2
    return mesh


def _build_rectangle(handles: np.ndarray, bounds: np.ndarray, h: float, graded: bool) -> RegionMesh:
    x0, y0, x1, y1 = bounds
    nx = max(2, int(round((x1 - x0) / h)))
    ny = max(2, int(round((y1 - y0) / (h * _SQRT3 / 2))))
    dx, dy = (x1 - x0) / nx, (y1 - y0) / ny
    rows = []
    for j in range(ny + 1):
        y = y0 + j * dy
        if j % 2 == 0:
            xs = x0 + dx * np.arange(nx + 1)
            # exactly x1, like the offset rows' last point: x0 + nx·dx can miss it by an ulp,
            # and a right edge that zig-zags by an ulp triangulates into zero-area slivers
            # whose cotangent weights turn every BBW weight into NaN (issue 13)
            xs[-1] = x1
        else:   # offset row, closed by the two boundary points
            xs = np.concatenate([[x0], x0 + dx * (np.arange(nx) + 0.5), [x1]])
        rows.append(np.column_stack([xs, np.full(len(xs), y)]))
    lattice = np.vstack(rows)
    # Lattice points closer than half a spacing to a handle would make slivers: drop them and
    # let the refinement fill the hole around the handle.
    near = _min_dist(lattice, handles) < 0.5 * h
    points = np.vstack([handles, lattice[~near]])
    spacing = min(dx, dy / (_SQRT3 / 2))
    inner = np.array([x0, y0, x1, y1]) + np.array([1, 1, -1, -1]) * 0.25 * spacing

    def accept(c):
        return (c[:, 0] > inner[0]) & (c[:, 0] < inner[2]) & (c[:, 1] > inner[1]) & (c[:, 1] < inner[3])

    def size(c):
        # Graded target edge length: h/3 at a handle, growing by half the distance, h far away.
        return np.minimum(spacing, spacing / 3 + 0.5 * _min_dist(c, handles))

    points, d = _refine(points, accept, size if graded else None, keep=None)
    mesh = _make_mesh(points, d, np.ones(len(d.simplices), bool), len(handles), bounds, spacing)
    return mesh


#: qhull's options for the meshes: scipy's defaults without ``Qc`` (which keeps the points
#: qhull drops, at about a third of the time); :func:`triangulate` finds those itself.
QHULL_OPTIONS = "Qbb Qz Q12 Qt"


def triangulate(points: np.ndarray) -> tuple[Delaunay, np.ndarray]:
    """Delaunay triangulation of ``points`` (n,2) and the indices (d,) of the points it left
    out (duplicates, or a point on top of another within qhull's precision)."""
    d = Delaunay(points, qhull_options=QHULL_OPTIONS)
    used = np.zeros(len(points), bool)
    used[d.simplices.ravel()] = True
    return d, np.flatnonzero(~used)


def _refine(points: np.ndarray, accept: Callable, size: Callable | None,
            keep: Callable | None, max_rounds: int = 40,
            conform: Callable | None = None) -> tuple[np.ndarray, Delaunay]:
    """Insert circumcentres of poor or oversized triangles until none is left.

    ``accept(c)`` says which candidate points lie well inside the domain, ``size(c)`` gives the
    target edge length there, ``keep(centroids)`` which triangles belong to the domain (None:
    all) and ``conform(points, d)`` returns extra points (boundary splits) or None once the
    boundary is conforming. Batch Ruppert/Chew: the Delaunay circumcircle of a triangle is
    empty, so its centre is at least R from every existing point; candidates are taken worst
    first and dropped when within R/2 of one already taken.
    """
    for _round in range(max_rounds):
        d, dropped = triangulate(points)
        if len(dropped):
            raise WeightsError(f"region triangulation dropped {len(dropped)} duplicate points")
        if conform is not None:
            extra = conform(points, d)
            if extra is not None:
                points = np.vstack([points, extra])
                continue
        S = d.simplices
        A, B, C = points[S[:, 0]], points[S[:, 1]], points[S[:, 2]]
        centre, radius = _circumcircles(A, B, C)
        angles = triangle_min_angles(points, S)
        bad = angles < TARGET_MIN_ANGLE
        if size is not None:
            longest = np.max(np.stack([np.linalg.norm(A - B, axis=1), np.linalg.norm(B - C, axis=1),
                                       np.linalg.norm(C - A, axis=1)]), axis=0)
            bad |= longest > 1.5 * size((A + B + C) / 3)
        if keep is not None:
            bad &= keep((A + B + C) / 3)
        idx = np.flatnonzero(bad)
        idx = idx[accept(centre[idx])]
        if len(idx) == 0:
            return points, d
        # Worst (smallest angle) first, ties by simplex index: deterministic.
        idx = idx[np.lexsort((idx, angles[idx]))]
        chosen = _greedy_separated(centre[idx], 0.5 * radius[idx])
        points = np.vstack([points, centre[idx[chosen]]])
    return points, Delaunay(points)


def _greedy_separated(C: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Indices of candidates ``C`` (c,2) kept greedily in order, each ≥ r_i from those kept."""
    kept: list[int] = []
    for i in range(len(C)):
        if kept:
            dist = np.hypot(*(C[kept] - C[i]).T)
            if np.any(dist < r[i]):
                continue
        kept.append(i)
    return np.array(kept, np.int64)


def _circumcircles(A, B, C) -> tuple[np.ndarray, np.ndarray]:
    """Circumcentres (m,2) and radii (m,) of triangles with corners A, B, C (m,2)."""
    b, c = B - A, C - A
    den = 2.0 * (b[:, 0] * c[:, 1] - b[:, 1] * c[:, 0])
    den = np.where(np.abs(den) < 1e-300, 1e-300, den)
    b2, c2 = (b * b).sum(axis=1), (c * c).sum(axis=1)
    ux = (c[:, 1] * b2 - b[:, 1] * c2) / den
    uy = (b[:, 0] * c2 - c[:, 0] * b2) / den
    return A + np.column_stack([ux, uy]), np.hypot(ux, uy)


def _make_mesh(points, d, kept, k, bounds, spacing, boundary=None) -> RegionMesh:
    S = d.simplices.astype(np.int64)
    # Orient counter-clockwise (qhull does not promise an orientation); remember the column
    # permutation so located barycentric coordinates match F's columns.
    A, B, C = points[S[:, 0]], points[S[:, 1]], points[S[:, 2]]
    cross = (B[:, 0] - A[:, 0]) * (C[:, 1] - A[:, 1]) - (B[:, 1] - A[:, 1]) * (C[:, 0] - A[:, 0])
    perm = np.tile(np.arange(3, dtype=np.int64), (len(S), 1))
    perm[cross < 0] = [0, 2, 1]
    S = np.take_along_axis(S, perm, axis=1)
    face_of_simplex = np.full(len(S), -1, np.int64)
    face_of_simplex[kept] = np.arange(int(kept.sum()))
    F = np.ascontiguousarray(S[kept])
    used = np.zeros(len(points), bool)
    used[F.ravel()] = True
    if not used.all():
        # Only cage meshes can leave points in dropped triangles; remap so every V is used.
        remap = np.cumsum(used) - 1
        if not used[:k].all():
            raise WeightsError("a handle is not a vertex of the region mesh")
        points, F = points[used], remap[F]
        boundary = None if boundary is None else remap[boundary]
    _install_transforms(d)
    mesh = RegionMesh(V=np.ascontiguousarray(points), F=F,
                      handle_vertices=np.arange(k, dtype=np.int64), bounds=np.asarray(bounds, float),
                      edge_length=float(spacing),
                      boundary=np.zeros(0, np.int64) if boundary is None else boundary,
                      _delaunay=d, _face_of_simplex=face_of_simplex, _simplex_perm=perm)
    for arr in (mesh.V, mesh.F, mesh.handle_vertices, mesh.bounds, mesh.boundary):
        arr.flags.writeable = False
    return mesh


def _install_transforms(d: Delaunay) -> None:
    """Give ``d`` its barycentric transforms, computed here in closed form.

    scipy computes ``Delaunay.transform`` (which ``find_simplex`` needs) with one LAPACK call per
    simplex; with scipy's threaded OpenBLAS on a loaded machine that took 1–10 s for 1500
    triangles here (2 ms single-threaded). The 2×2 inverses are cheap in numpy; scipy caches the
    result in ``_transform``, so fill that cache (layout as documented for ``transform``:
    ``[:, :2, :]`` = inverse of the edge matrix, ``[:, 2, :]`` = last vertex).
    """
    if getattr(d, "_transform", "absent") is not None:
        return      # already computed, or a scipy without this cache: let scipy do it
    P = d.points[d.simplices]                                    # (m,3,2)
    r = P[:, 2, :]
    a, b = P[:, 0, 0] - r[:, 0], P[:, 1, 0] - r[:, 0]
    c, e = P[:, 0, 1] - r[:, 1], P[:, 1, 1] - r[:, 1]
    det = a * e - b * c
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = np.stack([np.stack([e, -b], axis=1), np.stack([-c, a], axis=1)], axis=1) / det[:, None, None]
    T = np.empty((len(P), 3, 2))
    T[:, :2, :] = inv
    T[:, 2, :] = r
    d._transform = T


def _serpentine_order(P: np.ndarray, bounds: np.ndarray, G: int) -> np.ndarray:
    """Permutation visiting points ``P`` (q,2) row by row of a G×G grid, alternating direction."""
    lo = bounds[:2]
    span = np.maximum(bounds[2:] - lo, 1e-300)
    ij = np.clip(((P - lo) / span * G).astype(np.int64), 0, G - 1)
    col = np.where(ij[:, 1] % 2 == 0, ij[:, 0], G - 1 - ij[:, 0])
    return np.argsort(ij[:, 1] * G + col, kind="stable")


def _min_dist(P: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """Distance from each point of P (a,2) to the nearest point of Q (b,2), chunked."""
    out = np.empty(len(P))
    step = max(1, 2_000_000 // max(len(Q), 1))
    for s in range(0, len(P), step):
        diff = P[s:s + step, None, :] - Q[None, :, :]
        out[s:s + step] = np.sqrt((diff ** 2).sum(axis=2).min(axis=1))
    return out
