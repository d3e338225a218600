"""Tests of core/region.py: rectangle and cage meshes, point location, polygon helpers."""
from __future__ import annotations

import numpy as np
import pytest

from splineskin.core.weights import mesh as region
from splineskin.core.weights import cage as cagemod
from splineskin.core.errors import WeightsError


def signed_areas(V, F):
    A, B, C = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    return 0.5 * ((B[:, 0] - A[:, 0]) * (C[:, 1] - A[:, 1]) - (B[:, 1] - A[:, 1]) * (C[:, 0] - A[:, 0]))


def check_valid(mesh, handles, budget=None):
    """Properties every region mesh must have."""
    V, F = mesh.V, mesh.F
    assert V.dtype == np.float64 and F.dtype == np.int64
    assert V.ndim == 2 and V.shape[1] == 2 and F.shape[1] == 3
    # Handles are vertices exactly, at the advertised indices.
    np.testing.assert_array_equal(V[mesh.handle_vertices], handles)
    # Counter-clockwise, non-degenerate, every vertex used.
    assert (signed_areas(V, F) > 0).all()
    assert len(np.unique(F)) == len(V)
    assert region.triangle_min_angles(V, F).min() >= 20.0
    if budget is not None:
        assert len(V) <= budget


def check_covers_rectangle(mesh):
    x0, y0, x1, y1 = mesh.bounds
    assert signed_areas(mesh.V, mesh.F).sum() == pytest.approx((x1 - x0) * (y1 - y0), rel=1e-9)
    assert (mesh.V >= mesh.bounds[:2] - 1e-12).all() and (mesh.V <= mesh.bounds[2:] + 1e-12).all()


@pytest.mark.parametrize("seed,k", [(0, 1), (1, 3), (2, 4), (3, 8), (4, 20)])
def test_random_handles_quality_containment(seed, k):
    rng = np.random.default_rng(seed)
    art = rng.normal(size=(400, 2)) * [80, 30] + [200, 100]
    handles = art[rng.choice(len(art), k, replace=False)] + rng.normal(size=(k, 2))
    mesh = region.rectangle_mesh(handles, art, vertex_budget=800)
    check_valid(mesh, handles, budget=800)
    check_covers_rectangle(mesh)
    # Every art point and handle is inside the mesh (located in a triangle).
    faces, _ = mesh.locate(np.vstack([art, handles]))
    assert (faces >= 0).all()


def test_default_budget_is_used():
    rng = np.random.default_rng(5)
    handles = rng.random((4, 2)) * 100
    mesh = region.rectangle_mesh(handles, rng.random((100, 2)) * 100)
    assert 2500 <= len(mesh.V) <= 3000
    check_valid(mesh, handles)


def test_padding_and_far_handles_grow_region():
    art = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]])
    b = region.region_bounds(np.array([[5.0, 5.0]]), art)
    pad = 0.1 * np.hypot(10, 10)
    np.testing.assert_allclose(b, [-pad, -pad, 10 + pad, 10 + pad])
    far = np.array([[5.0, 5.0], [100.0, 5.0]])
    mesh = region.rectangle_mesh(far, art, vertex_budget=300)
    check_valid(mesh, far, budget=300)
    assert mesh.bounds[2] > 100.0


def test_degenerate_art_point_and_line():
    # A single point with the only handle on it: a MIN_SIZE square around it.
    h = np.array([[3.0, 4.0]])
    mesh = region.rectangle_mesh(h, np.array([[3.0, 4.0]]), vertex_budget=200)
    check_valid(mesh, h, budget=200)
    np.testing.assert_allclose(mesh.bounds[2:] - mesh.bounds[:2], [region.MIN_SIZE] * 2)
    # A straight horizontal line: a band of nonzero height.
    line = np.column_stack([np.linspace(0, 50, 20), np.zeros(20)])
    hs = np.array([[0.0, 0.0], [50.0, 0.0]])
    mesh = region.rectangle_mesh(hs, line, vertex_budget=300)
    check_valid(mesh, hs, budget=300)
    check_covers_rectangle(mesh)
    assert mesh.bounds[3] - mesh.bounds[1] == pytest.approx(2 * 0.1 * 50)


def test_close_handles_still_quality():
    # Handles 1e-3 of the drawing apart need strong local grading; angles must stay ≥ 20°.
    hs = np.array([[0.0, 0.0], [0.1, 0.0], [60.0, 80.0]])
    mesh = region.rectangle_mesh(hs, np.zeros((0, 2)), vertex_budget=1000)
    check_valid(mesh, hs, budget=1000)


def test_graded_is_finer_near_handles():
    hs = np.array([[0.0, 0.0], [100.0, 50.0]])
    graded = region.rectangle_mesh(hs, np.zeros((0, 2)), vertex_budget=1000)
    flat = region.rectangle_mesh(hs, np.zeros((0, 2)), vertex_budget=1000, graded=False)
    check_valid(flat, hs)

    def shortest_at_handle(m):
        E = np.vstack([m.F[:, [0, 1]], m.F[:, [1, 2]], m.F[:, [2, 0]]])
        at = np.isin(E, m.handle_vertices).any(axis=1)
        return np.hypot(*(m.V[E[at, 0]] - m.V[E[at, 1]]).T).max()

    assert shortest_at_handle(graded) < 0.6 * shortest_at_handle(flat)


def test_deterministic():
    rng = np.random.default_rng(9)
    hs, art = rng.random((6, 2)), rng.random((50, 2))
    a = region.rectangle_mesh(hs, art, vertex_budget=500)
    b = region.rectangle_mesh(hs.copy(), art.copy(), vertex_budget=500)
    np.testing.assert_array_equal(a.V, b.V)
    np.testing.assert_array_equal(a.F, b.F)


def test_locate_reproduces_points():
    rng = np.random.default_rng(2)
    hs = rng.random((3, 2)) * 10
    mesh = region.rectangle_mesh(hs, np.zeros((0, 2)), vertex_budget=400)
    lo, hi = mesh.bounds[:2], mesh.bounds[2:]
    P = lo + rng.random((5000, 2)) * (hi - lo)
    P = np.vstack([P, mesh.V, [[lo[0], lo[1]], [hi[0], hi[1]]]])     # vertices and corners too
    faces, bary = mesh.locate(P)
    assert (faces >= 0).all()
    assert (bary >= 0).all() and np.allclose(bary.sum(axis=1), 1.0, atol=1e-12)
    recon = np.einsum("qi,qid->qd", bary, mesh.V[mesh.F[faces]])
    np.testing.assert_allclose(recon, P, atol=1e-9)
    # Outside the rectangle: not found.
    faces, _ = mesh.locate(hi[None] + 1.0)
    assert faces[0] == -1


# --- cage polygons -------------------------------------------------------------------------

L_SHAPE = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 1.0], [1.0, 1.0], [1.0, 3.0], [0.0, 3.0]])


@pytest.mark.parametrize("cage", [
    L_SHAPE,                                                       # concave, counter-clockwise
    L_SHAPE[::-1].copy(),                                          # clockwise
    np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [5.0, 1.0], [0.0, 10.0]]),  # sharp reflex
    np.array([[0.0, 0.0], [1.0, 0.0], [0.5, 0.05]]),               # thin triangle
])
def test_cage_mesh_conforms(cage):
    mesh, values = cagemod.cage_mesh(cage, vertex_budget=600)
    k = len(cage)
    np.testing.assert_array_equal(mesh.V[:k], cage)
    assert (signed_areas(mesh.V, mesh.F) > 0).all()
    assert len(np.unique(mesh.F)) == len(mesh.V)
    # The triangles tile the polygon exactly.
    assert signed_areas(mesh.V, mesh.F).sum() == pytest.approx(abs(cagemod.polygon_area(cage)), rel=1e-9)
    # Every boundary piece is a mesh edge.
    E = {tuple(sorted(e)) for e in np.vstack([mesh.F[:, [0, 1]], mesh.F[:, [1, 2]], mesh.F[:, [2, 0]]])}
    bnd = mesh.boundary
    assert all(tuple(sorted((a, b))) in E for a, b in zip(bnd, np.roll(bnd, -1)))
    # Boundary values: a partition of unity, linear precision along the cage (Σ v_j h_j = x).
    np.testing.assert_allclose(values.sum(axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(values @ cage, mesh.V[bnd], atol=1e-9)
    np.testing.assert_array_equal(values[np.isin(bnd, np.arange(k))], np.eye(k))


@pytest.mark.parametrize("cage,message", [
    (np.array([[0.0, 0.0], [1.0, 0.0]]), "at least 3"),
    (np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]), "folds back"),     # collinear
    (np.array([[0.0, 0.0], [1.0, 0.0], [0.5, 1e-12]]), "zero area"),
    (np.array([[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]]), "self-intersecting"),  # bow tie
    (np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [1.0, 0.0], [0.0, 2.0]]), "self-intersecting"),  # touches
])
def test_invalid_cages(cage, message):
    with pytest.raises(WeightsError, match=message):
        cagemod.cage_mesh(cage)


def test_polygon_helpers():
    sq = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]])
    assert cagemod.polygon_area(sq) == 4.0 and cagemod.polygon_area(sq[::-1]) == -4.0
    inside = cagemod.inside_polygon(np.array([[1.0, 1.0], [3.0, 1.0], [1.0, -0.5]]), sq)
    assert inside.tolist() == [True, False, False]
    edge, t, dist = cagemod.nearest_on_polygon(np.array([[3.0, 1.0], [1.0, -0.5], [-1.0, -1.0]]), sq)
    assert edge.tolist() == [1, 0, 0]
    np.testing.assert_allclose(t, [0.5, 0.5, 0.0])
    np.testing.assert_allclose(dist, [1.0, 0.5, np.sqrt(2)])


def test_min_angles_golden():
    V = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, np.sqrt(3) / 2], [0.0, 1.0]])
    F = np.array([[0, 1, 2], [0, 1, 3]])
    np.testing.assert_allclose(region.triangle_min_angles(V, F), [60.0, 45.0])


def test_triangulate_reports_the_points_it_leaves_out():
    from splineskin.core.weights.mesh import triangulate
    P = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.5, 0.4]])
    d, dropped = triangulate(P)
    assert dropped.tolist() in ([1], [4])            # one of the two copies of (1, 0)
    assert len(d.simplices) == 4 and set(d.simplices.ravel()) == set(range(6)) - set(dropped)
