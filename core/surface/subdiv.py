"""Catmull-Clark subdivision as sparse matrices: polygon meshes, refinement, limit masks.

libigl has no Catmull-Clark, so the scheme is written here as linear maps. One refinement level
is a sparse matrix ``S`` (n' × n) taking the positions of a polygon mesh (quads, triangles,
n-gons, open boundaries, extraordinary vertices) to those of the refined all-quad mesh; ``k``
levels compose into ``S_k``; the limit-position masks ``L`` of the refined mesh then give
``M = L S_k`` (q × n) mapping cage vertices onto points of the limit surface (Catmull & Clark
1978; limit masks of Halstead, Kass & DeRose 1993; sharp boundary rules as in Biermann et al.
2000 without the crease rules). Liu, Jacobson & Gingold 2014 (§5) skin the surface through ``M``.

Rules (``n`` = number of edges at a vertex):

- face point: centroid of the face's vertices;
- edge point: interior ``(a + b + f₁ + f₂)/4`` with the two adjacent face points, boundary
  edge the midpoint ``(a + b)/2``;
- vertex point: interior ``((n−2) P + Σ eᵢ/n + Σ fᵢ/n) / n`` (eᵢ edge neighbours, fᵢ face
  points); boundary ``(a + 6P + b)/8`` with its two boundary neighbours (cubic B-spline);
  corner (a boundary vertex with only two edges) stays fixed;
- limit mask on an all-quad mesh: interior ``(n² P + 4 Σ eᵢ + Σ dᵢ) / (n(n+5))`` (dᵢ the vertex
  diagonally opposite in each quad), boundary ``(a + 4P + b)/6``, corner ``P``.

Vertex order of a refined mesh: the old vertices' points first (same indices), then one point
per edge (in :attr:`Topology.edges` order), then one per face. So the first ``n`` rows of every
``S_k`` belong to the cage vertices, and limit points of shared vertices compare across levels.

Every mask is affine (rows sum to 1) and non-negative, so ``M`` reproduces affine maps exactly
and keeps interpolated weights in [0, 1].

Example
-------
>>> import numpy as np
>>> cube = PolyMesh(np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float),
...                 np.array([0, 1, 3, 2, 4, 6, 7, 5, 0, 4, 5, 1, 2, 3, 7, 6, 0, 2, 6, 4, 1, 5, 7, 3]),
...                 np.arange(0, 25, 4))
>>> surface = limit_surface(cube, levels=1)
>>> (surface.M @ cube.vertices)[7].round(6).tolist()   # a corner's limit point
[0.5, 0.5, 0.5]
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from splineskin.core.errors import ObjError


@dataclass(frozen=True)
class PolyMesh:
    """A polygon mesh: vertex positions and faces of any size, stored flat.

    Attributes
    ----------
    vertices : (n,3) float64 array
    face_vertices : (c,) int64 array
        Vertex indices of all faces concatenated (``c`` corners), each face counter-clockwise.
    face_offsets : (f+1,) int64 array
        Face ``i`` is ``face_vertices[face_offsets[i]:face_offsets[i+1]]``.
    """

    vertices: np.ndarray
    face_vertices: np.ndarray
    face_offsets: np.ndarray

    def __post_init__(self) -> None:
        V = np.ascontiguousarray(self.vertices, dtype=np.float64)
        fv = np.ascontiguousarray(self.face_vertices, dtype=np.int64)
        fo = np.ascontiguousarray(self.face_offsets, dtype=np.int64)
        if V.ndim != 2 or V.shape[1] != 3:
            raise ObjError(f"vertices must be (n,3), got {V.shape}")
        if fv.ndim != 1 or fo.ndim != 1 or fo.size < 1 or fo[0] != 0 or fo[-1] != fv.size:
            raise ObjError(f"face_offsets must run from 0 to len(face_vertices)={fv.size}, "
                             f"got {fo[:1].tolist()}..{fo[-1:].tolist()}")
        if np.any(np.diff(fo) < 3):
            raise ObjError("every face needs at least 3 vertices")
        if fv.size and (fv.min() < 0 or fv.max() >= V.shape[0]):
            raise ObjError(f"face vertex indices must be in [0, {V.shape[0]}), "
                             f"got [{fv.min()}, {fv.max()}]")
        object.__setattr__(self, "vertices", V)
        object.__setattr__(self, "face_vertices", fv)
        object.__setattr__(self, "face_offsets", fo)

    @classmethod
    def from_faces(cls, vertices: np.ndarray, faces) -> "PolyMesh":
        """Build from a list of faces (sequences of vertex indices) or an (f,d) int array."""
        faces = [np.asarray(f, dtype=np.int64).ravel() for f in faces]
        sizes = np.array([f.size for f in faces], dtype=np.int64)
        offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
        flat = np.concatenate(faces) if faces else np.zeros(0, np.int64)
        return cls(vertices, flat, offsets)

    @property
    def n_vertices(self) -> int:
        return int(self.vertices.shape[0])

    @property
    def n_faces(self) -> int:
        return int(self.face_offsets.size - 1)

    @property
    def face_sizes(self) -> np.ndarray:
        """(f,) int64 number of vertices of each face."""
        return np.diff(self.face_offsets)

    def faces(self) -> list[np.ndarray]:
        """The faces as a list of (d,) int64 arrays (views)."""
        fo = self.face_offsets
        return [self.face_vertices[fo[i]:fo[i + 1]] for i in range(self.n_faces)]

    def with_vertices(self, vertices: np.ndarray) -> "PolyMesh":
        """The same faces with new positions (n,3)."""
        vertices = np.asarray(vertices, dtype=np.float64)
        if vertices.shape != self.vertices.shape:
            raise ObjError(f"vertices must be {self.vertices.shape}, got {vertices.shape}")
        return PolyMesh(vertices, self.face_vertices, self.face_offsets)


@dataclass(frozen=True)
class Topology:
    """Edges, adjacency and vertex classes of a manifold polygon mesh (positions not needed).

    Built by :meth:`build`, which rejects what Catmull-Clark cannot take (``ObjError``):
    non-manifold edges (more than two faces) and vertices (more than one fan of faces),
    inconsistently oriented neighbours, faces with a repeated vertex, unused vertices.

    Attributes
    ----------
    n : int, vertex count; fv, fo : the faces, as in :class:`PolyMesh`
    face_of_corner : (c,) int64; next_corner, prev_corner : (c,) int64 corner indices
    edges : (e,2) int64, sorted pairs ``a < b``
    corner_edge : (c,) int64, the edge from corner ``i`` to the next corner of its face
    edge_faces : (e,2) int64, the one or two faces of each edge (``-1`` when boundary)
    boundary_edge : (e,) bool; valence : (n,) int64 edges per vertex; vertex_faces : (n,) int64
    vertex_class : (n,) int8, 0 interior, 1 boundary, 2 corner (boundary, two edges)
    """

    n: int
    fv: np.ndarray
    fo: np.ndarray
    face_of_corner: np.ndarray
    next_corner: np.ndarray
    prev_corner: np.ndarray
    edges: np.ndarray
    corner_edge: np.ndarray
    edge_faces: np.ndarray
    boundary_edge: np.ndarray
    valence: np.ndarray
    vertex_faces: np.ndarray
    vertex_class: np.ndarray
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    INTERIOR = 0
    BOUNDARY = 1
    CORNER = 2

    @classmethod
    def build(cls, n: int, fv: np.ndarray, fo: np.ndarray) -> "Topology":
        """Topology of ``n`` vertices with faces ``fv``/``fo`` (see :class:`PolyMesh`).

        Cost O(c log c) for ``c`` corners. Raises ``ObjError`` naming the first bad element
        (0-based indices).
        """
        fv = np.asarray(fv, dtype=np.int64)
        fo = np.asarray(fo, dtype=np.int64)
        c = fv.size
        f = fo.size - 1
        sizes = np.diff(fo)
        face_of_corner = np.repeat(np.arange(f, dtype=np.int64), sizes)
        corner = np.arange(c, dtype=np.int64)
        next_corner = corner + 1
        next_corner[fo[1:] - 1] = fo[:-1]
        prev_corner = corner - 1
        prev_corner[fo[:-1]] = fo[1:] - 1

        # A face that visits a vertex twice has a zero-length or doubled edge: no valid CC rule.
        fk = face_of_corner * n + fv
        uniq, counts = np.unique(fk, return_counts=True)
        if np.any(counts > 1):
            bad = uniq[counts > 1][0]
            raise ObjError(f"face {bad // n} uses vertex {bad % n} more than once")
        used = np.bincount(fv, minlength=n)
        if np.any(used == 0):
            raise ObjError(f"vertex {int(np.flatnonzero(used == 0)[0])} is not used by any face "
                           f"({int(np.count_nonzero(used == 0))} unreferenced vertices)")

        a = fv
        b = fv[next_corner]
        lo = np.minimum(a, b)
        hi = np.maximum(a, b)
        keys, corner_edge, he_count = np.unique(lo * n + hi, return_inverse=True,
                                                return_counts=True)
        corner_edge = corner_edge.ravel().astype(np.int64)
        edges = np.stack([keys // n, keys % n], axis=1).astype(np.int64)
        e = edges.shape[0]
        if np.any(he_count > 2):
            bad = int(np.flatnonzero(he_count > 2)[0])
            raise ObjError(f"non-manifold edge ({edges[bad, 0]}, {edges[bad, 1]}) is shared by "
                           f"{he_count[bad]} faces (at most 2 allowed)")
        forward = np.bincount(corner_edge, weights=(a < b).astype(np.float64), minlength=e)
        same_dir = (he_count == 2) & (forward != 1)
        if np.any(same_dir):
            bad = int(np.flatnonzero(same_dir)[0])
            raise ObjError(f"edge ({edges[bad, 0]}, {edges[bad, 1]}) is traversed in the same "
                           "direction by both of its faces (inconsistent face orientation)")

        order = np.argsort(corner_edge, kind="stable")
        first = np.searchsorted(corner_edge[order], np.arange(e))
        edge_faces = np.full((e, 2), -1, dtype=np.int64)
        edge_faces[:, 0] = face_of_corner[order[first]]
        two = he_count == 2
        edge_faces[two, 1] = face_of_corner[order[first[two] + 1]]
        boundary_edge = he_count == 1

        valence = np.bincount(edges.ravel(), minlength=n).astype(np.int64)
        n_boundary = np.bincount(edges[boundary_edge].ravel(), minlength=n)
        if np.any(n_boundary > 2):
            bad = int(np.flatnonzero(n_boundary > 2)[0])
            raise ObjError(f"non-manifold vertex {bad}: it has {n_boundary[bad]} boundary edges "
                           "(two surface sheets touch there)")
        _check_single_fans(n, fv, next_corner, order, first, two)

        vertex_class = np.zeros(n, dtype=np.int8)
        vertex_class[n_boundary == 2] = cls.BOUNDARY
        vertex_class[(n_boundary == 2) & (valence == 2)] = cls.CORNER
        return cls(n, fv, fo, face_of_corner, next_corner, prev_corner, edges, corner_edge,
                   edge_faces, boundary_edge, valence, used.astype(np.int64), vertex_class)

    @property
    def n_edges(self) -> int:
        return int(self.edges.shape[0])

    @property
    def n_faces(self) -> int:
        return int(self.fo.size - 1)

    @property
    def is_all_quads(self) -> bool:
        return bool(np.all(np.diff(self.fo) == 4))

    def adjacency(self, boundary_only: bool = False) -> sp.csr_matrix:
        """(n,n) symmetric 0/1 vertex adjacency (over all edges or boundary edges only)."""
        key = ("adj", boundary_only)
        if key not in self._cache:
            E = self.edges[self.boundary_edge] if boundary_only else self.edges
            ones = np.ones(2 * E.shape[0])
            self._cache[key] = sp.csr_matrix(
                (ones, (np.concatenate([E[:, 0], E[:, 1]]), np.concatenate([E[:, 1], E[:, 0]]))),
                shape=(self.n, self.n))
        return self._cache[key]


def _check_single_fans(n, fv, next_corner, order, first, two) -> None:
    """Raise ``ObjError`` when the faces around a vertex form more than one fan.

    Corners (face, vertex) are linked when their faces share an edge at that vertex; a manifold
    vertex has all its corners in one connected component.
    """
    c = fv.size
    h1 = order[first[two]]           # the two corners whose outgoing edge is this edge
    h2 = order[first[two] + 1]
    # Opposite orientation: h1 runs a→b, h2 runs b→a. Corner of h1 at a is h1, at b its next;
    # corner of h2 at b is h2, at a its next.
    rows = np.concatenate([h1, next_corner[h1]])
    cols = np.concatenate([next_corner[h2], h2])
    graph = sp.csr_matrix((np.ones(rows.size), (rows, cols)), shape=(c, c))
    n_comp, labels = connected_components(graph, directed=False)
    if n_comp == n:
        return
    fans = np.zeros(n, dtype=np.int64)
    pairs = np.unique(fv * c + labels)
    np.add.at(fans, pairs // c, 1)
    bad = int(np.flatnonzero(fans > 1)[0])
    raise ObjError(f"non-manifold vertex {bad}: its faces form {fans[bad]} separate fans "
                   "(surfaces touch at a point)")


def _csr(rows, cols, vals, shape) -> sp.csr_matrix:
    return sp.csr_matrix((np.asarray(vals, dtype=np.float64), (rows, cols)), shape=shape)


def refine_step(topo: Topology) -> tuple[sp.csr_matrix, np.ndarray]:
    """One Catmull-Clark level as a sparse matrix and the refined quads.

    Parameters
    ----------
    topo : Topology of the coarse mesh (n vertices, e edges, f faces, c corners)

    Returns
    -------
    S : (n+e+f, n) csr_matrix, rows sum to 1 (vertex points, then edge points, then face points)
    quads : (c,4) int64 array, one quad per corner ``(v, edge point of the next edge,
        face point, edge point of the previous edge)``, orientation kept.

    Cost O(c) sparse assembly.
    """
    n, e, f = topo.n, topo.n_edges, topo.n_faces
    fv, foc = topo.fv, topo.face_of_corner
    sizes = np.diff(topo.fo)
    Fp = _csr(foc, fv, 1.0 / sizes[foc], (f, n))                            # face points

    E = topo.edges
    ends = _csr(np.repeat(np.arange(e), 2), E.ravel(), np.ones(2 * e), (e, n))
    interior_e = ~topo.boundary_edge
    ie = np.flatnonzero(interior_e)
    EF = _csr(np.repeat(ie, 2), topo.edge_faces[ie].ravel(), np.ones(2 * ie.size), (e, f))
    end_coef = np.where(topo.boundary_edge, 0.5, 0.25)
    edge_rows = sp.diags(end_coef) @ ends + 0.25 * (EF @ Fp)

    val = topo.valence.astype(np.float64)
    cls = topo.vertex_class
    inner = cls == Topology.INTERIOR
    bnd = cls == Topology.BOUNDARY
    corner = cls == Topology.CORNER
    nv = np.where(inner, val, 1.0)                  # avoid 0-division on non-interior rows
    VF = _csr(fv, foc, np.ones(fv.size), (n, f))
    self_coef = np.where(inner, (nv - 2.0) / nv, 0.0) + np.where(bnd, 0.75, 0.0) + corner
    vertex_rows = (sp.diags(self_coef)
                   + sp.diags(np.where(inner, 1.0 / nv ** 2, 0.0)) @ topo.adjacency()
                   + sp.diags(np.where(inner, 1.0 / (nv * np.maximum(topo.vertex_faces, 1)), 0.0))
                   @ (VF @ Fp)
                   + sp.diags(np.where(bnd, 0.125, 0.0)) @ topo.adjacency(boundary_only=True))

    S = sp.vstack([vertex_rows, edge_rows, Fp], format="csr")
    S.eliminate_zeros()
    quads = np.stack([fv, n + topo.corner_edge, n + e + foc, n + topo.corner_edge[topo.prev_corner]],
                     axis=1).astype(np.int64)
    return S, quads


def limit_mask(topo: Topology) -> sp.csr_matrix:
    """Limit-position masks of an all-quad mesh: (n,n) csr ``L`` with ``L P`` on the limit surface.

    Interior valence-n vertex ``(n² P + 4 Σ eᵢ + Σ dᵢ) / (n(n+5))``, boundary ``(a+4P+b)/6``,
    corner ``P``. Valid on any all-quad mesh, e.g. after one or more refinement levels.
    Raises ``ObjError`` when a face is not a quad.
    """
    if not topo.is_all_quads:
        raise ObjError("limit masks need an all-quad mesh (refine at least one level), got "
                         f"face sizes {sorted(set(np.diff(topo.fo).tolist()))}")
    n = topo.n
    val = topo.valence.astype(np.float64)
    cls = topo.vertex_class
    inner = cls == Topology.INTERIOR
    bnd = cls == Topology.BOUNDARY
    corner = cls == Topology.CORNER
    denom = np.where(inner, val * (val + 5.0), 1.0)
    opposite = topo.fv[topo.next_corner[topo.next_corner]]
    D = _csr(topo.fv, opposite, np.ones(topo.fv.size), (n, n))
    L = (sp.diags(np.where(inner, val ** 2 / denom, 0.0) + np.where(bnd, 4.0 / 6.0, 0.0) + corner)
         + sp.diags(np.where(inner, 4.0 / denom, 0.0)) @ topo.adjacency()
         + sp.diags(np.where(inner, 1.0 / denom, 0.0)) @ D
         + sp.diags(np.where(bnd, 1.0 / 6.0, 0.0)) @ topo.adjacency(boundary_only=True))
    L = L.tocsr()
    L.eliminate_zeros()
    return L


@dataclass(frozen=True)
class Refinement:
    """``levels`` Catmull-Clark levels of a mesh.

    Attributes
    ----------
    S : (n_k, n) csr_matrix, composed refinement ``S_k`` (identity for 0 levels)
    quads : (f_k,4) int64 faces of the refined mesh (the cage's own faces flattened when 0 levels
        and the cage is all quads)
    topology : Topology of the refined mesh
    steps : list of the per-level (n_{i+1}, n_i) matrices
    """

    S: sp.csr_matrix
    quads: np.ndarray
    topology: Topology
    steps: list


def refine(mesh: PolyMesh, levels: int, *, topology: Topology | None = None) -> Refinement:
    """Compose ``levels`` Catmull-Clark steps of ``mesh`` into one sparse matrix.

    Cost: each level multiplies the face count by about 4 (by the face size at the first level).
    Raises ``ObjError`` for a non-manifold mesh or ``levels`` outside [0, 6].
    """
    if not isinstance(levels, (int, np.integer)) or not 0 <= levels <= 6:
        raise ObjError(f"levels must be an int in [0, 6], got {levels!r}")
    topo = topology or Topology.build(mesh.n_vertices, mesh.face_vertices, mesh.face_offsets)
    S = sp.identity(mesh.n_vertices, format="csr")
    steps = []
    quads = None
    for _ in range(int(levels)):
        step, quads = refine_step(topo)
        steps.append(step)
        S = (step @ S).tocsr()
        fo = np.arange(0, quads.size + 1, 4, dtype=np.int64)
        topo = Topology.build(step.shape[0], quads.ravel(), fo)
    if quads is None:
        quads = (mesh.face_vertices.reshape(-1, 4) if topo.is_all_quads
                 else np.zeros((0, 4), np.int64))
    return Refinement(S, quads, topo, steps)


@dataclass(frozen=True)
class LimitSurface:
    """Samples of a Catmull-Clark limit surface as a linear map of the cage vertices.

    Attributes
    ----------
    M : (q,n) csr_matrix, ``M = L S_k``; ``M @ cage_vertices`` are limit points (q,3). The
        first ``n`` rows are the limit points of the cage vertices themselves.
    quads : (f_k,4) int64, faces of the refined mesh whose vertices are the samples
    levels : int
    refinement : Refinement; L : (q,q) csr_matrix, the limit masks
    timings : dict[str, float] seconds, ``refine`` and ``limit_masks``
    """

    M: sp.csr_matrix
    quads: np.ndarray
    levels: int
    refinement: Refinement
    L: sp.csr_matrix
    timings: dict

    @property
    def n_samples(self) -> int:
        return int(self.M.shape[0])


def limit_surface(mesh: PolyMesh, levels: int = 2, *,
                  topology: Topology | None = None) -> LimitSurface:
    """``levels`` refinement steps then limit masks: the operator ``M`` of Liu et al. 2014 §5.

    ``levels`` must be ≥ 1 unless every face of ``mesh`` is a quad. Cost: dominated by the
    sparse products, about 0.2 s per 10⁵ samples here.

    Examples
    --------
    >>> import numpy as np
    >>> quad = PolyMesh(np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float),
    ...                 np.arange(4), np.array([0, 4]))
    >>> s = limit_surface(quad, levels=1)
    >>> s.M.shape, float(abs(s.M.sum(axis=1) - 1).max()) < 1e-12
    ((9, 4), True)
    """
    t0 = time.perf_counter()
    ref = refine(mesh, levels, topology=topology)
    t1 = time.perf_counter()
    L = limit_mask(ref.topology)
    M = (L @ ref.S).tocsr()
    M.eliminate_zeros()
    t2 = time.perf_counter()
    return LimitSurface(M, ref.quads, int(levels), ref, L,
                        {"refine": t1 - t0, "limit_masks": t2 - t1})


def quad_areas(points: np.ndarray, quads: np.ndarray) -> np.ndarray:
    """Area of each quad from its vector area ``|(p₂−p₀) × (p₃−p₁)| / 2`` → (f,).

    Exact for planar quads, the usual estimate for slightly skew ones.
    """
    P = np.asarray(points, dtype=np.float64)
    Q = np.asarray(quads, dtype=np.int64)
    cross = np.cross(P[Q[:, 2]] - P[Q[:, 0]], P[Q[:, 3]] - P[Q[:, 1]])
    return 0.5 * np.linalg.norm(cross, axis=1)


def vertex_areas(points: np.ndarray, quads: np.ndarray) -> np.ndarray:
    """Area per vertex: a quarter of each adjacent quad's area → (q,). Sums to the total area."""
    P = np.asarray(points, dtype=np.float64)
    Q = np.asarray(quads, dtype=np.int64)
    a = np.repeat(0.25 * quad_areas(P, Q), 4)
    return np.bincount(Q.ravel(), weights=a, minlength=P.shape[0])


def triangulate_quads(quads: np.ndarray) -> np.ndarray:
    """Split each quad (v0,v1,v2,v3) into triangles (v0,v1,v2), (v0,v2,v3) → (2f,3) int64."""
    Q = np.asarray(quads, dtype=np.int64)
    return np.ascontiguousarray(np.concatenate([Q[:, [0, 1, 2]], Q[:, [0, 2, 3]]], axis=0))
