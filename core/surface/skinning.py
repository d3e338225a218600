"""Skinning Catmull-Clark subdivision surfaces: 3D weights, precompute, cheap solve.

Liu, Jacobson & Gingold 2014, §5: find the new cage ``C'`` whose limit surface best fits, in
the least-squares sense over the rest surface, the linear blend skinning (LBS) of the rest
limit surface::

    E(C') = ∫ ‖M C' − Σ_j w_j(p) T_j [p; 1]‖² dA,   p = (M C)(sample)

With ``M = L S_k`` (:mod:`splineskin.core.surface.subdiv`) and ``A`` the diagonal of per-sample areas, the normal
equations give ``C' = Σ_j X_j T_jᵀ`` with ``X_j = K⁻¹ MᵀA diag(w_j) [M C, 1]`` (n,4) and
``K = MᵀAM`` (n,n) sparse. :func:`precompute` factorises ``K`` once and stacks the ``X_j`` into
one (n,4k) matrix, so :meth:`SubdivSkinning.solve` is a single dense product.

Because the masks are affine and the weights sum to 1, identity transforms reproduce the cage
and one affine map on all handles gives the exact affine image of the cage. ``K`` itself can be
singular for valid cages (the cube's alternating mode never reaches the limit surface), so a
tiny Tikhonov term toward the LBS of the cage vertices plus proximal steps keeps it definite
without changing the answer elsewhere (:data:`REGULARISATION`, :data:`PROXIMAL_STEPS`).

Example
-------
>>> import numpy as np
>>> from splineskin.core.surface.obj import parse_obj
>>> cube = parse_obj("v -1 -1 -1\\nv -1 -1 1\\nv -1 1 -1\\nv -1 1 1\\nv 1 -1 -1\\nv 1 -1 1\\n"
...                  "v 1 1 -1\\nv 1 1 1\\nf 1 2 4 3\\nf 5 7 8 6\\nf 1 5 6 2\\nf 3 4 8 7\\n"
...                  "f 1 3 7 5\\nf 2 6 8 4\\n")
>>> op = precompute(cube, np.array([[-1.0, 0, 0], [1.0, 0, 0]]), levels=2, weights="shepard")
>>> T = np.tile(np.eye(3, 4), (2, 1, 1))
>>> bool(np.allclose(op.solve(T), cube.vertices))
True
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.spatial import cKDTree

from splineskin.core.errors import ObjError, SolverError, WeightsError
from splineskin.core.progress import IsCancelled, Progress, checkpoint
from splineskin.core.surface.subdiv import (LimitSurface, PolyMesh, limit_surface, refine,
                                            triangulate_quads, vertex_areas)
from splineskin.core.weights import rules

WEIGHT_KINDS_3D = ("bbw", "shepard")
#: Tikhonov weight relative to mean(diag K); see :func:`precompute`.
REGULARISATION = 1e-6
#: Proximal iterations ``X ← (K+εI)⁻¹(B + εX)``; each shrinks the regulariser's bias on a mode
#: of eigenvalue λ by ε/(λ+ε) (≤ 1e-4 on the bundled cages), so 3 steps leave ≤ 1e-12.
PROXIMAL_STEPS = 3

def shepard_weights(points: np.ndarray, handles: np.ndarray, power: float = 2.0) -> np.ndarray:
    """Shepard weights at points (q,3) for handles (k,3): :func:`core.weights.rules.shepard_weights`."""
    X = np.asarray(points, dtype=np.float64)
    H = np.asarray(handles, dtype=np.float64)
    if X.ndim != 2 or X.shape[1] != 3:
        raise ValueError(f"points must be (q,3), got {X.shape}")
    if H.ndim != 2 or H.shape[1] != 3 or H.shape[0] == 0:
        raise ValueError(f"handles must be (k,3) with k >= 1, got {H.shape}")
    return rules.shepard_weights(X, H, power)


def _fan_triangles(mesh: PolyMesh) -> np.ndarray:
    """Triangulate every face as a fan from its first vertex → (m,3) int64."""
    fv, fo = mesh.face_vertices, mesh.face_offsets
    sizes = np.diff(fo)
    face = np.repeat(np.arange(mesh.n_faces), sizes - 2)
    local = np.arange(face.size) - np.repeat(np.cumsum(sizes - 2) - (sizes - 2), sizes - 2)
    start = fo[face]
    return np.stack([fv[start], fv[start + local + 1], fv[start + local + 2]], axis=1)


@dataclass(frozen=True)
class WeightField3D:
    """Skinning weights at the samples of a limit surface.

    Attributes
    ----------
    kind : "bbw" | "shepard"
    handles : (k,3) float64 rest handle positions
    values : (q,k) float64 weights at the surface samples, in [0,1], rows sum to 1
    handle_vertices : (k,) int64 | None, BBW only: the domain vertex each handle was snapped to
    domain_level : int | None, BBW only: refinement level of the mesh BBW was solved on
    timings : dict[str, float]
    """

    kind: str
    handles: np.ndarray
    values: np.ndarray
    handle_vertices: np.ndarray | None
    domain_level: int | None
    timings: dict


def compute_weights3d(kind: str, handles: np.ndarray, cage: PolyMesh, surface: LimitSurface, *,
                      bbw_level: int = 0) -> WeightField3D:
    """Weights of ``handles`` (k,3) at the samples of ``surface`` (the limit surface of ``cage``).

    ``shepard``: evaluated at each rest limit point (exact).
    ``bbw``: ``igl.bbw`` on the triangulated level-``bbw_level`` mesh placed on the limit
    surface (level 0: the cage's own faces at its vertices' limit points), handles snapped to
    the nearest vertex; when ``bbw_level`` is below the surface's level the weights are carried
    to the samples through the same subdivision and limit masks (non-negative, affine), so they
    stay in [0,1] and sum to 1. Cost: the biharmonic QP dominates, about 2.5 s for a 4k-vertex
    domain and 6 handles here, and about 70 s at 16k vertices — hence the default level 0.

    Raises ``WeightsError`` (unknown kind, two handles on one vertex, solver failure).
    """
    H = np.asarray(handles, dtype=np.float64)
    if H.ndim != 2 or H.shape[1] != 3 or H.shape[0] == 0:
        raise ValueError(f"handles must be (k,3) with k >= 1, got {H.shape}")
    if not np.isfinite(H).all():
        raise WeightsError("handle positions must be finite numbers")
    if kind not in WEIGHT_KINDS_3D:
        raise WeightsError(f"unknown 3D weight kind {kind!r}; expected one of "
                           f"{', '.join(WEIGHT_KINDS_3D)}")
    t0 = time.perf_counter()
    rest = surface.M @ cage.vertices
    if kind == "shepard":
        W = shepard_weights(rest, H)
        return WeightField3D(kind, H, W, None, None, {"weights": time.perf_counter() - t0})

    from splineskin.core.weights import iglwrap  # igl is imported only when BBW is asked for

    if not isinstance(bbw_level, (int, np.integer)) or not 0 <= bbw_level <= surface.levels:
        raise ValueError(f"bbw_level must be an int in [0, {surface.levels}], got {bbw_level!r}")
    ref = surface.refinement
    n_dom = cage.n_vertices
    for step in ref.steps[:bbw_level]:
        n_dom = step.shape[0]
    if bbw_level == surface.levels:
        V_dom, F_dom, carry = rest, triangulate_quads(surface.quads), None
    else:
        # Rows of the level-`bbw_level` vertices inside the level-k sample order: the vertex
        # order keeps old vertices first, so they are the first n_dom samples.
        V_dom = rest[:n_dom]
        if bbw_level == 0:
            F_dom = _fan_triangles(cage)
        else:
            F_dom = triangulate_quads(_quads_at_level(cage, bbw_level))
        carry = surface.L
        for step in reversed(ref.steps[bbw_level:]):
            carry = carry @ step
    tree = cKDTree(V_dom)
    _, snapped = tree.query(H)
    snapped = np.asarray(snapped, dtype=np.int64)
    if np.unique(snapped).size != snapped.size:
        i, j = _first_duplicate(snapped)
        raise WeightsError(f"handles {i} and {j} snap to the same surface vertex; move them "
                           "apart or use more refinement levels")
    k = H.shape[0]
    if k == 1:
        W_dom = np.ones((V_dom.shape[0], 1))
    else:
        W_dom = iglwrap.bbw(V_dom, F_dom, snapped, np.eye(k))
    W_dom, _ = rules.normalise_weights(W_dom, "BBW solver", hint=" (a part of the surface "
                                       "not connected to any handle?)")
    W = W_dom if carry is None else np.asarray(carry @ W_dom)
    return WeightField3D(kind, H, np.ascontiguousarray(W), snapped, int(bbw_level),
                         {"weights": time.perf_counter() - t0})


def _quads_at_level(cage: PolyMesh, level: int) -> np.ndarray:
    return refine(cage, level).quads


def _first_duplicate(a: np.ndarray) -> tuple[int, int]:
    seen: dict[int, int] = {}
    for i, v in enumerate(a.tolist()):
        if v in seen:
            return seen[v], i
        seen[v] = i
    raise AssertionError("no duplicate")


def check_transforms(T: np.ndarray, k: int) -> np.ndarray:
    """``T`` as a (k,3,4) float64 array of affine maps ``x' = T[:, :3] x + T[:, 3]``."""
    T = np.asarray(T, dtype=np.float64)
    if T.shape != (k, 3, 4):
        raise SolverError(f"transforms must be ({k},3,4), got {T.shape}")
    return T


@dataclass
class SubdivSkinning:
    """Precomputed skinning of one cage (immutable after :func:`precompute`; thread-safe reads).

    Attributes
    ----------
    cage : PolyMesh, rest cage (n vertices)
    surface : LimitSurface, ``M`` (q,n), refined quads
    field : WeightField3D, weights at the q samples
    rest_samples : (q,3) rest limit points ``M C``
    areas : (q,) per-sample area (quarter of adjacent limit quads)
    X : (n,4k) float64, the stacked ``X_j``
    timings : dict[str, float] seconds: refine, limit_masks, areas, assemble_K, factorise, X_j,
        precompute (their sum), weights (apart)
    """

    cage: PolyMesh
    surface: LimitSurface
    field: WeightField3D
    rest_samples: np.ndarray
    areas: np.ndarray
    X: np.ndarray
    timings: dict = field(default_factory=dict)

    @property
    def n_handles(self) -> int:
        return int(self.field.handles.shape[0])

    def solve(self, T: np.ndarray) -> np.ndarray:
        """New cage vertices (n,3) for handle transforms ``T`` (k,3,4).

        Cost: one (n,4k)×(4k,3) dense product — about 0.1 ms for n = 4k, k = 6. Any thread.
        """
        T = check_transforms(T, self.n_handles)
        return self.X @ T.transpose(0, 2, 1).reshape(-1, 3)

    def limit_points(self, cage_vertices: np.ndarray) -> np.ndarray:
        """Limit-surface samples (q,3) of a cage with the rest faces and these vertices (n,3)."""
        return self.surface.M @ np.asarray(cage_vertices, dtype=np.float64)

    def lbs_target(self, T: np.ndarray) -> np.ndarray:
        """LBS of the rest limit samples, ``Σ_j w_j T_j [p;1]`` → (q,3)."""
        T = check_transforms(T, self.n_handles)
        moved = np.einsum("jdc,qc->qjd", T[:, :, :3], self.rest_samples) + T[None, :, :, 3]
        return np.einsum("qj,qjd->qd", self.field.values, moved)

    def lbs_cage(self, T: np.ndarray) -> np.ndarray:
        """The naive baseline: LBS applied to the cage vertices themselves → (n,3).

        Each cage vertex takes the weights of its own limit point (the first n samples).
        """
        T = check_transforms(T, self.n_handles)
        C = self.cage.vertices
        W = self.field.values[:C.shape[0]]
        moved = np.einsum("jdc,nc->njd", T[:, :, :3], C) + T[None, :, :, 3]
        return np.einsum("nj,njd->nd", W, moved)

    def energy(self, cage_vertices: np.ndarray, T: np.ndarray) -> float:
        """Area-weighted squared misfit ``Σ a_s ‖(M C')_s − target_s‖²`` of a cage (n,3)."""
        diff = self.limit_points(cage_vertices) - self.lbs_target(T)
        return float(np.einsum("q,qd,qd->", self.areas, diff, diff))


def precompute(cage: PolyMesh, handles: np.ndarray, *, levels: int = 2, weights: str = "bbw",
               bbw_level: int = 0, progress: Progress | None = None,
               cancelled: IsCancelled | None = None) -> SubdivSkinning:
    """Everything slow: refinement, limit masks, weights, ``K = MᵀAM``, its factorisation, ``X_j``.

    Parameters
    ----------
    cage : PolyMesh, the rest cage (n vertices)
    handles : (k,3) rest handle positions
    levels : refinement levels before the limit masks (≥ 1 when the cage has non-quads)
    weights : "bbw" | "shepard"; bbw_level : see :func:`compute_weights3d`
    progress, cancelled : see :mod:`splineskin.core.progress`; raises ``Cancelled`` between stages

    Cost (4,058-vertex cage, 2 levels, 65k samples, this machine): about 0.3 s without weights
    (BBW weights about 3 s more).
    Worker thread. Raises ``ObjError`` (no faces, zero-area surface, levels 0 on a cage with
    non-quads), ``WeightsError``, ``SolverError`` (handles not (k,3), singular system).
    """
    H = np.asarray(handles, dtype=np.float64)
    if H.ndim != 2 or H.shape[1] != 3 or H.shape[0] == 0:
        raise SolverError(f"handles must be (k,3) with k >= 1, got {H.shape}")
    if not cage.face_sizes.size:
        raise ObjError("the cage has no faces")
    if levels == 0 and np.any(cage.face_sizes != 4):
        raise ObjError("levels must be >= 1 for a cage with non-quad faces")

    checkpoint(progress, cancelled, 0.0, "refine", "3D precompute")
    surface = limit_surface(cage, levels)
    timings = dict(surface.timings)
    t = time.perf_counter()
    rest = surface.M @ cage.vertices
    areas = _sample_areas(rest, surface.quads, cage)
    timings["areas"] = time.perf_counter() - t

    checkpoint(progress, cancelled, 0.2, "weights", "3D precompute")
    field3d = compute_weights3d(weights, H, cage, surface, bbw_level=bbw_level)
    timings["weights"] = field3d.timings["weights"]

    checkpoint(progress, cancelled, 0.7, "assemble", "3D precompute")
    t = time.perf_counter()
    K = (surface.M.T @ (sp.diags(areas) @ surface.M)).tocsc()
    timings["assemble_K"] = time.perf_counter() - t

    checkpoint(progress, cancelled, 0.75, "factorise", "3D precompute")
    t = time.perf_counter()
    system = _factorise(K)
    timings["factorise"] = time.perf_counter() - t

    checkpoint(progress, cancelled, 0.85, "X_j", "3D precompute")
    t = time.perf_counter()
    X = _fit_operators(system, surface.M, areas, rest, field3d.values, cage)
    timings["X_j"] = time.perf_counter() - t
    timings["precompute"] = sum(timings[key] for key in
                                ("refine", "limit_masks", "areas", "assemble_K", "factorise",
                                 "X_j"))
    checkpoint(progress, cancelled, 1.0, "done", "3D precompute")
    return SubdivSkinning(cage, surface, field3d, rest, areas, X, timings)


def _sample_areas(rest: np.ndarray, quads: np.ndarray, cage: PolyMesh) -> np.ndarray:
    """(q,) area of each limit sample; ObjError when the surface has (almost) no area."""
    areas = vertex_areas(rest, quads)
    total = float(areas.sum())
    scale = _cage_scale(cage)
    if not np.isfinite(total) or total <= 1e-14 * max(scale, 1e-300) ** 2:
        raise ObjError(f"the cage's limit surface has zero area ({total:.3g}): degenerate cage")
    return areas


def _cage_scale(cage: PolyMesh) -> float:
    return float(np.ptp(cage.vertices, axis=0).max())


@dataclass(frozen=True)
class _Factorised:
    """``K + eps I`` factorised (``lu``) and the Tikhonov weight ``eps`` it carries."""

    lu: object
    eps: float


def _factorise(K: sp.csc_matrix) -> _Factorised:
    # K can be exactly singular for a valid cage: on the cube (all vertices of valence 3) the
    # alternating "checkerboard" displacement is annihilated by one Catmull-Clark step, so it
    # never reaches the limit surface. A Tikhonov term eps‖C' − C'_LBS‖² toward the LBS of the
    # cage vertices keeps K + eps I definite; it changes nothing for identity and affine maps
    # (both minimisers agree there), and the proximal steps of _fit_operators remove its bias
    # elsewhere.
    eps = REGULARISATION * float(K.diagonal().mean())
    Kr = (K + eps * sp.identity(K.shape[0], format="csc")).tocsc()
    try:
        # Kr is symmetric positive definite: symmetric ordering, no pivoting (scipy has no
        # sparse Cholesky; SuperLU in symmetric mode is close to it).
        lu = spla.splu(Kr, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                       options={"SymmetricMode": True})
    except RuntimeError as err:
        raise SolverError(f"the cage's fitting system K = MᵀAM is singular ({err}); the cage "
                          "is probably degenerate (collapsed faces or coincident vertices)") from err
    return _Factorised(lu, eps)


def _fit_operators(system: _Factorised, M: sp.csr_matrix, areas: np.ndarray, rest: np.ndarray,
                   W: np.ndarray, cage: PolyMesh) -> np.ndarray:
    """The stacked ``X_j`` (n,4k): proximal steps ``X ← (K+εI)⁻¹(B + εX)`` from the LBS of the
    cage, ``B = MᵀA diag(w_j) [M C, 1]``; then the identity self-check."""
    q, k = W.shape
    n = cage.n_vertices
    Hbar = np.concatenate([rest, np.ones((q, 1))], axis=1)                  # (q,4)
    rhs = (areas[:, None, None] * W[:, :, None] * Hbar[:, None, :]).reshape(q, 4 * k)
    B = np.asarray(M.T @ rhs)                                               # (n,4k)
    Cbar = np.concatenate([cage.vertices, np.ones((n, 1))], axis=1)
    X = (W[:n, :, None] * Cbar[:, None, :]).reshape(n, 4 * k)               # LBS of the cage
    for _ in range(PROXIMAL_STEPS):
        X = system.lu.solve(B + system.eps * X)
    X = np.ascontiguousarray(X)
    if not np.isfinite(X).all():
        raise SolverError("the fitting system produced NaN/inf: degenerate cage")
    # Cheap self-check: Σ_j X_j [I 0]ᵀ must give back the cage (weights sum to 1).
    ident = X @ np.tile(np.eye(3, 4), (k, 1, 1)).transpose(0, 2, 1).reshape(-1, 3)
    err = np.abs(ident - cage.vertices).max() / max(_cage_scale(cage), 1e-300)
    if not err < 1e-6:
        raise SolverError(f"the fitting system is ill-conditioned (identity reproduces the cage "
                          f"only to {err:.2g} relative): degenerate cage")
    return X


def farthest_point_handles(points: np.ndarray, k: int) -> np.ndarray:
    """``k`` points (k,3) spread over ``points`` (p,3) by farthest-point sampling.

    Deterministic: starts from the point farthest from the centroid, then repeatedly takes the
    point farthest from those chosen (ties: lowest index). Cost O(p k).
    """
    P = np.asarray(points, dtype=np.float64)
    if P.ndim != 2 or P.shape[1] != 3 or P.shape[0] == 0:
        raise SolverError(f"points must be (p,3) with p >= 1, got {P.shape}")
    if not isinstance(k, (int, np.integer)) or not 1 <= k <= P.shape[0]:
        raise SolverError(f"k must be an int in [1, {P.shape[0]}], got {k!r}")
    chosen = [int(np.argmax(((P - P.mean(axis=0)) ** 2).sum(axis=1)))]
    d = ((P - P[chosen[0]]) ** 2).sum(axis=1)
    for _ in range(k - 1):
        i = int(np.argmax(d))
        chosen.append(i)
        d = np.minimum(d, ((P - P[i]) ** 2).sum(axis=1))
    return P[chosen].copy()
