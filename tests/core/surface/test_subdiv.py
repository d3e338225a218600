"""Catmull-Clark refinement and limit masks against known results."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from splineskin.core.errors import ObjError
from splineskin.core.surface.obj import load_obj
from splineskin.core.surface.subdiv import (PolyMesh, Topology, limit_mask, limit_surface, quad_areas, refine,
                         triangulate_quads, vertex_areas)

CAGES = Path(__file__).resolve().parents[3] / "resources" / "cages"
SMALL = ["cube", "pyramid", "prism6", "torus", "grid_patch"]


def cage(name: str) -> PolyMesh:
    return load_obj(CAGES / f"{name}.obj")


def grid(N: int, z: np.ndarray) -> PolyMesh:
    """(N+1)² control points (i, j, z[i, j]) with N² quads, counter-clockwise."""
    i, j = np.meshgrid(np.arange(N + 1.0), np.arange(N + 1.0), indexing="ij")
    V = np.stack([i, j, z], axis=-1).reshape(-1, 3)
    idx = lambda a, b: a * (N + 1) + b  # noqa: E731
    F = [[idx(a, b), idx(a + 1, b), idx(a + 1, b + 1), idx(a, b + 1)]
         for a in range(N) for b in range(N)]
    return PolyMesh.from_faces(V, F)


def bspline_basis(t: np.ndarray) -> np.ndarray:
    """Uniform cubic B-spline basis (q,4) on one span."""
    return np.stack([(1 - t) ** 3, 3 * t ** 3 - 6 * t ** 2 + 4, -3 * t ** 3 + 3 * t ** 2 + 3 * t + 1,
                     t ** 3], axis=1) / 6.0


@pytest.mark.parametrize("name", SMALL + ["creature"])
def test_masks_are_affine_non_negative_and_quads_are_consistent(name):
    mesh = cage(name)
    surface = limit_surface(mesh, levels=2)
    for A in (surface.refinement.S, surface.L, surface.M):
        assert np.abs(np.asarray(A.sum(axis=1)).ravel() - 1).max() < 1e-12
        assert A.min() >= 0.0
    # Refined faces are a valid manifold quad mesh (Topology.build raises otherwise).
    q = surface.quads
    Topology.build(surface.n_samples, q.ravel(), np.arange(0, q.size + 1, 4))


@pytest.mark.parametrize("name", SMALL)
def test_one_level_counts_and_euler_characteristic(name):
    mesh = cage(name)
    topo = Topology.build(mesh.n_vertices, mesh.face_vertices, mesh.face_offsets)
    ref = refine(mesh, 1)
    n, e, f = mesh.n_vertices, topo.n_edges, mesh.n_faces
    assert ref.S.shape == (n + e + f, n)
    t1 = ref.topology
    assert t1.n_faces == mesh.face_vertices.size            # one quad per corner
    assert n - e + f == t1.n - t1.n_edges + t1.n_faces       # topology kept


def test_face_and_edge_points_of_an_ngon():
    prism = cage("prism6")
    P = refine(prism, 1).S @ prism.vertices
    topo = Topology.build(prism.n_vertices, prism.face_vertices, prism.face_offsets)
    n, e = prism.n_vertices, topo.n_edges
    # face points are centroids: the hexagon caps' centres are (0, 0, ±1)
    assert np.allclose(P[n + e + 0], [0, 0, -1]) and np.allclose(P[n + e + 1], [0, 0, 1])
    # an interior edge point is the average of its ends and the two face points
    fp = P[n + e:]
    for k in range(e):
        a, b = topo.edges[k]
        f1, f2 = topo.edge_faces[k]
        assert np.allclose(P[n + k], (prism.vertices[a] + prism.vertices[b] + fp[f1] + fp[f2]) / 4)


def test_cube_corner_limit_has_the_closed_form():
    # Valence-3 corner (1,1,1) of [-1,1]³: mask (9 P + 4 Σ edge nbrs + Σ face diagonals)/24 with
    # Σ edge nbrs = (1,1,1) and Σ diagonals = (-1,-1,-1): (9 + 4 - 1)/24 = 1/2 per coordinate.
    cube = cage("cube")
    corners = np.sign(cube.vertices)
    for levels in (0, 1, 3):
        P = limit_surface(cube, levels).M @ cube.vertices
        assert np.allclose(P[:8], 0.5 * corners, atol=1e-12)
    # ... and plain refinement converges to it, geometrically.
    ref = refine(cube, 6)
    errs = []
    S = np.eye(8)
    for step in ref.steps:
        S = step @ S
        errs.append(np.abs((S @ cube.vertices)[:8] - 0.5 * corners).max())
    assert all(b < a for a, b in zip(errs, errs[1:]))
    assert errs[-1] < 0.02 * errs[0]


@pytest.mark.parametrize("name", SMALL + ["creature"])
def test_limit_points_agree_across_levels(name):
    mesh = cage(name)
    P1 = limit_surface(mesh, 1).M @ mesh.vertices
    P2 = limit_surface(mesh, 2).M @ mesh.vertices
    # level-1 vertices are the first rows of level 2 (old vertices keep their indices)
    assert np.abs(P2[:P1.shape[0]] - P1).max() < 1e-12 * np.ptp(mesh.vertices)


@pytest.mark.parametrize("name", ["pyramid", "prism6", "grid_patch"])
def test_refinement_converges_to_the_limit_mask(name):
    mesh = cage(name)
    target = limit_surface(mesh, 1).M @ mesh.vertices
    ref = refine(mesh, 6)
    Sj = ref.steps[0]
    errs = []
    for step in ref.steps[1:]:
        Sj = step @ Sj
        errs.append(np.abs((Sj @ mesh.vertices)[:target.shape[0]] - target).max())
    assert all(b <= a for a, b in zip(errs, errs[1:]))
    assert errs[-1] < 0.05 * errs[0]


def test_regular_grid_limit_is_the_bicubic_bspline():
    N = 10
    rng = np.random.default_rng(11)
    z = rng.normal(size=(N + 1, N + 1))
    mesh = grid(N, z)
    for levels in (0, 1, 2):
        P = limit_surface(mesh, levels).M @ mesh.vertices
        # Patches whose 4×4 control support avoids the boundary rows are the uniform bicubic
        # B-spline; x, y reproduce the parameters (linear precision), so u = x, v = y.
        inside = (P[:, 0] >= 2 - 1e-9) & (P[:, 0] <= N - 2 + 1e-9) & \
                 (P[:, 1] >= 2 - 1e-9) & (P[:, 1] <= N - 2 + 1e-9)
        assert inside.sum() == ((N - 4) * 2 ** levels + 1) ** 2
        u, v = P[inside, 0], P[inside, 1]
        iu = np.minimum(np.floor(u + 1e-12), N - 3).astype(int)
        iv = np.minimum(np.floor(v + 1e-12), N - 3).astype(int)
        Bu, Bv = bspline_basis(u - iu), bspline_basis(v - iv)
        expect = np.zeros(u.size)
        for a in range(4):
            for b in range(4):
                expect += Bu[:, a] * Bv[:, b] * z[iu - 1 + a, iv - 1 + b]
        assert np.abs(P[inside, 2] - expect).max() < 1e-12


def test_open_patch_boundary_is_the_cubic_bspline_of_the_boundary_polygon():
    N = 8
    rng = np.random.default_rng(5)
    z = rng.normal(size=(N + 1, N + 1))
    mesh = grid(N, z)
    s = limit_surface(mesh, 3)
    P = s.M @ mesh.vertices
    cls = s.refinement.topology.vertex_class
    bottom = (cls != Topology.INTERIOR) & (np.abs(P[:, 1]) < 1e-12)
    # boundary polygon z[:, 0] with phantom ends 2P0 − P1 (the fixed-corner rule)
    poly = np.concatenate([[2 * z[0, 0] - z[1, 0]], z[:, 0], [2 * z[N, 0] - z[N - 1, 0]]])
    u = P[bottom, 0]
    i = np.minimum(np.floor(u + 1e-12), N - 1).astype(int)
    B = bspline_basis(u - i)
    expect = sum(B[:, a] * poly[i + a] for a in range(4))
    assert bottom.sum() == N * 2 ** 3 + 1
    assert np.abs(P[bottom, 2] - expect).max() < 1e-12
    # corners interpolate their control point; interior controls do not move the boundary
    corners = np.flatnonzero(s.refinement.topology.vertex_class == Topology.CORNER)
    assert np.array_equal(np.sort(corners), [0, N, N * (N + 1), (N + 1) ** 2 - 1])
    assert np.allclose(P[corners], mesh.vertices[corners], atol=1e-14)
    z2 = z.copy()
    z2[1:-1, 1:-1] += 1.0
    P2 = s.M @ grid(N, z2).vertices
    assert np.abs(P2[bottom] - P[bottom]).max() < 1e-12


def test_areas_of_a_flat_patch_are_exact():
    N = 6
    mesh = grid(N, np.zeros((N + 1, N + 1)))
    s = limit_surface(mesh, 2)
    P = s.M @ mesh.vertices
    a = vertex_areas(P, s.quads)
    assert a.min() > 0
    assert abs(a.sum() - N * N) < 1e-12          # flat, linear precision: the square [0,N]²
    assert abs(quad_areas(P, s.quads).sum() - N * N) < 1e-12
    T = triangulate_quads(s.quads)
    assert T.shape == (2 * s.quads.shape[0], 3)


def test_limit_mask_needs_quads_and_levels_are_checked():
    pyr = cage("pyramid")
    topo = Topology.build(pyr.n_vertices, pyr.face_vertices, pyr.face_offsets)
    with pytest.raises(ObjError, match="all-quad mesh"):
        limit_mask(topo)
    with pytest.raises(ObjError, match="levels must be an int"):
        refine(pyr, 7)
    with pytest.raises(ObjError, match="vertices must be"):
        PolyMesh(np.zeros((3, 2)), np.arange(3), np.array([0, 3]))


def test_rigid_motion_commutes_with_the_limit_map():
    mesh = cage("creature")
    s = limit_surface(mesh, 1)
    rng = np.random.default_rng(2)
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    t = rng.normal(size=3)
    moved = s.M @ (mesh.vertices @ Q.T + t)
    assert np.abs(moved - ((s.M @ mesh.vertices) @ Q.T + t)).max() < 1e-12
