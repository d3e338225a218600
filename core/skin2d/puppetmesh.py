"""The puppet energy's mesh, rotation clusters and reduced terms (:mod:`.puppet` solves it).

FAST (Jacobson, Baran, Kavan, Popović, Sorkine, "Fast Automatic Skinning Transformations",
SIGGRAPH 2012) in 2D and complex notation: handle ``j`` maps ``z`` to ``α_j z + β_j z̄ + e_j``;
with ``c = (α_1..α_k, β_1..β_k, e_1..e_k)`` (3k,) complex, a mesh vertex ``v`` goes to
``M_v c`` with ``M_v = [w(v) v, w(v) v̄, w(v)]`` (:func:`lbs_rows`). The as-rigid-as-possible
energy of the mesh in that subspace is

    E(c, r) = Σ_e κ_e |D_e M c − r_g(e) d_e|² = cᴴ H c − 2 Re(cᴴ Q r) + E₀,   |r_g| = 1,

over the half-edges ``e`` of every triangle (``d_e`` the rest edge vector, ``κ_e`` half the
cotangent of the opposite angle, multiplied near starch handles), ``g(e)`` the rotation cluster
of the edge's triangle. ``H`` (3k,3k) and ``Q`` (3k,G) are all the solver keeps of the mesh:
its cost per iteration depends on the handles and the clusters, not on the art.

Complex numbers halve the bookkeeping here: the energy is a Hermitian form in ``c``.
Coordinates are normalised (centre ``origin``, unit ``scale``) so that the reduced matrices are
well conditioned whatever the drawing's units.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from splineskin.core.errors import WeightsError

#: How much stiffer the triangles under a starch handle are: κ × (1 + STARCH · w_starch).
STARCH = 40.0
#: Rotation clusters: about this many per handle, clamped to [MIN_CLUSTERS, MAX_CLUSTERS].
CLUSTERS_PER_HANDLE = 8
MIN_CLUSTERS, MAX_CLUSTERS = 50, 200
_KMEANS_ROUNDS = 12


@dataclass(frozen=True, eq=False)
class EnergyMesh:
    """The triangles the puppet energy lives on, with the weights at their vertices.

    Attributes: ``V`` (n,2) float64 vertices, ``F`` (m,3) int64 triangles, ``W`` (n,k) float64
    weights at ``V`` (rows sum to 1), ``source`` ("weights": the weight field's own mesh, or
    "shape": the shape region meshed for the energy).
    """

    V: np.ndarray
    F: np.ndarray
    W: np.ndarray
    source: str


def energy_mesh(field, shape_source=None, *, vertex_budget: int = 3000) -> EnergyMesh:
    """The mesh of the puppet energy for the weight field ``field``.

    BBW (shape or rectangle region): the weights' own mesh and vertex weights. Shepard and
    harmonic: the drawing's shape region (``shape_source``: a Document, ``(rest, offsets,
    closed)`` or a ShapeRegion) meshed for the energy alone (handles need not be vertices), its
    vertex weights looked up in ``field``. Raises WeightsError when there is nothing to mesh.
    Cost: none for BBW; Shepard/harmonic ≈ one shape mesh (~0.1–0.3 s at 3000 vertices).
    """
    if field.kind == "bbw" and field.mesh is not None and field.vertex_weights is not None:
        mesh = field.mesh
        return EnergyMesh(np.asarray(mesh.V, np.float64), np.asarray(mesh.F, np.int64),
                          np.asarray(field.vertex_weights, np.float64), "weights")
    if shape_source is None:
        raise WeightsError(f"{field.kind} weights have no mesh: the puppet energy needs the "
                           "drawing (shape_source) to mesh its shape region")
    # imported here: the shape region modules are heavy and only Shepard/harmonic need them
    from splineskin.core.weights.fields import shape_region
    from splineskin.core.weights.shapemesh import shape_mesh
    region = shape_region(shape_source)
    mesh, _part = shape_mesh(list(region.parts), np.zeros((0, 2)), vertex_budget=vertex_budget)
    V = np.asarray(mesh.V, np.float64)
    return EnergyMesh(V, np.asarray(mesh.F, np.int64), field.evaluate(V), "shape")


def cluster_count(k: int, n: int) -> int:
    """Rotation clusters for ``k`` handles on ``n`` vertices (more with more handles)."""
    return int(min(n, np.clip(CLUSTERS_PER_HANDLE * k, MIN_CLUSTERS, MAX_CLUSTERS)))


def kmeans(X: np.ndarray, g: int, rounds: int = _KMEANS_ROUNDS) -> np.ndarray:
    """Deterministic k-means labels (n,) int64 of the rows of ``X`` (n,d) into ``g`` clusters.

    Farthest-point seeding from the row nearest the mean (no randomness), then Lloyd rounds;
    empty clusters keep their centre. Cost O(rounds · n g d) (~10 ms for 3000×18, g = 150).
    """
    n = len(X)
    g = max(1, min(int(g), n))
    first = int(np.argmin(((X - X.mean(axis=0)) ** 2).sum(axis=1)))
    chosen = [first]
    d = ((X - X[first]) ** 2).sum(axis=1)
    for _ in range(1, g):
        nxt = int(np.argmax(d))
        chosen.append(nxt)
        d = np.minimum(d, ((X - X[nxt]) ** 2).sum(axis=1))
    C = X[chosen].copy()
    xx = (X * X).sum(axis=1)[:, None]
    labels = np.zeros(n, np.int64)
    for _ in range(rounds):
        dist = xx - 2.0 * X @ C.T + (C * C).sum(axis=1)[None, :]
        new = np.argmin(dist, axis=1)
        if np.array_equal(new, labels) and _ > 0:
            break
        labels = new
        count = np.bincount(labels, minlength=g).astype(np.float64)
        sums = np.zeros_like(C)
        np.add.at(sums, labels, X)
        full = count > 0
        C[full] = sums[full] / count[full, None]
    return labels


def lbs_rows(points: np.ndarray, W: np.ndarray) -> np.ndarray:
    """Complex LBS rows (q,3k) ``[w z, w z̄, w]`` of points ``points`` (q,) complex with
    weights ``W`` (q,k): ``rows @ c`` are the points' images under coefficients ``c`` (3k,)."""
    z = points[:, None]
    return np.concatenate([W * z, W * np.conj(z), W.astype(np.complex128)], axis=1)


@dataclass(frozen=True, eq=False)
class ReducedEnergy:
    """The energy's reduced terms (see the module docstring), in normalised coordinates.

    Attributes: ``H`` (3k,3k) Hermitian, ``Q`` (3k,G), ``P`` = Qᴴ (G,3k) (the local step's
    ``s = P c``), ``E0`` float (Σ κ |d|²), ``clusters`` int G, ``origin`` complex and
    ``scale`` float (``z_n = (z − origin) / scale``), ``triangle_cluster`` (m,) int64,
    ``kappa`` (m,3) float64 the half-edge weights (starch included).
    """

    H: np.ndarray
    Q: np.ndarray
    P: np.ndarray
    E0: float
    clusters: int
    origin: complex
    scale: float
    triangle_cluster: np.ndarray
    kappa: np.ndarray


def cotangent_weights(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """(m,3) half the cotangent of each triangle's angle at corner i (the weight of the edge
    opposite it: corner 0 ↔ edge (1,2), 1 ↔ (2,0), 2 ↔ (0,1))."""
    out = np.empty((len(F), 3))
    for i in range(3):
        a, b, c = V[F[:, i]], V[F[:, (i + 1) % 3]], V[F[:, (i + 2) % 3]]
        u, w = b - a, c - a
        cross = np.abs(u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0])
        out[:, i] = 0.5 * (u * w).sum(axis=1) / np.maximum(cross, 1e-300)
    return out


def reduce(mesh: EnergyMesh, starch=(), clusters: int | None = None) -> ReducedEnergy:
    """The reduced energy of ``mesh`` with the handles ``starch`` (indices) stiffening it.

    Parameters
    ----------
    mesh : EnergyMesh
    starch : sequence of int
        Starch handles: the half-edge weights of each triangle are multiplied by
        ``1 + STARCH · Σ_s w_s`` (their mean weight on the triangle).
    clusters : int, optional
        Rotation clusters (default :func:`cluster_count`): k-means of the vertex weights; a
        triangle takes the cluster of the centre nearest its mean weight vector.

    Cost: O(m k²) for H plus the k-means (~0.05–0.15 s at 3000 vertices, 18 handles).
    """
    V, F, W = mesh.V, mesh.F, mesh.W
    n, k = W.shape
    if len(F) == 0:
        raise WeightsError("the puppet energy's mesh has no triangles")
    lo, hi = V.min(axis=0), V.max(axis=0)
    origin = complex(*(0.5 * (lo + hi)))
    scale = float(max(0.5 * np.hypot(*(hi - lo)), 1e-12))
    z = ((V[:, 0] + 1j * V[:, 1]) - origin) / scale
    g = cluster_count(k, n) if clusters is None else int(clusters)
    labels = kmeans(W, g)
    g = int(labels.max()) + 1
    # a triangle's cluster: the centre nearest its mean weight vector
    count = np.bincount(labels, minlength=g).astype(np.float64)
    C = np.zeros((g, k))
    np.add.at(C, labels, W)
    C /= np.maximum(count, 1.0)[:, None]
    Wt = W[F].mean(axis=1)
    tri_cluster = np.argmin((Wt * Wt).sum(1)[:, None] - 2.0 * Wt @ C.T
                            + (C * C).sum(1)[None, :], axis=1)
    kappa = cotangent_weights(V, F)
    if len(starch):
        kappa = kappa * (1.0 + STARCH * Wt[:, list(starch)].sum(axis=1))[:, None]
    M = lbs_rows(z, W)
    H = np.zeros((3 * k, 3 * k), np.complex128)
    Q = np.zeros((3 * k, g), np.complex128)
    E0 = 0.0
    for i in range(3):
        a, b = F[:, (i + 1) % 3], F[:, (i + 2) % 3]
        DM = M[a] - M[b]
        d = z[a] - z[b]
        kap = kappa[:, i]
        H += (DM.conj().T * kap) @ DM
        Qe = DM.conj() * (kap * d)[:, None]                   # (m,3k) per half-edge column
        np.add.at(Q.T, tri_cluster, Qe)
        E0 += float((kap * np.abs(d) ** 2).sum())
    H = 0.5 * (H + H.conj().T)
    return ReducedEnergy(H, Q, np.ascontiguousarray(Q.conj().T), E0, g, origin, scale,
                         tri_cluster, kappa)
