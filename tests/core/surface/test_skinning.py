"""3D skinning of Catmull-Clark cages: invariants first, then the fit's quality."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from splineskin.core.errors import Cancelled, ObjError, SolverError, WeightsError
from splineskin.core.surface.obj import load_obj
from splineskin.core.surface.skinning import (compute_weights3d, farthest_point_handles, precompute,
                         shepard_weights)
from splineskin.core.surface.subdiv import PolyMesh, limit_surface

CAGES = Path(__file__).resolve().parents[3] / "resources" / "cages"


def cage(name: str) -> PolyMesh:
    return load_obj(CAGES / f"{name}.obj")


def identity(k: int) -> np.ndarray:
    return np.tile(np.eye(3, 4), (k, 1, 1))


def rotation(axis, angle: float) -> np.ndarray:
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def bend(handles: np.ndarray, angle: float = 0.6) -> np.ndarray:
    """Rotations about z growing with x, each about its own handle (a progressive bend)."""
    x = handles[:, 0]
    s = (x - x.min()) / max(np.ptp(x), 1e-12)
    T = []
    for h, si in zip(handles, s):
        R = rotation([0, 0, 1], angle * si)
        T.append(np.concatenate([R, (h - R @ h)[:, None] + [[0], [0.1 * si], [0]]], axis=1))
    return np.array(T)


@pytest.fixture(scope="module")
def creature_shepard():
    mesh = cage("creature")
    return precompute(mesh, farthest_point_handles(mesh.vertices, 6), levels=2,
                      weights="shepard")


@pytest.fixture(scope="module")
def torus_bbw():
    mesh = cage("torus")
    return precompute(mesh, farthest_point_handles(mesh.vertices, 4), levels=2, weights="bbw")


def test_shepard_weights_partition_unity_and_interpolate():
    rng = np.random.default_rng(0)
    H = rng.normal(size=(5, 3))
    X = np.concatenate([rng.normal(size=(50, 3)), H[[2, 4]]])
    W = shepard_weights(X, H)
    assert W.shape == (52, 5)
    assert W.min() >= 0 and W.max() <= 1
    assert np.abs(W.sum(axis=1) - 1).max() < 1e-14
    assert W[50].tolist() == [0, 0, 1, 0, 0] and W[51].tolist() == [0, 0, 0, 0, 1]
    # power 2: w_0/w_1 = d_1² / d_0²
    d2 = ((X[0] - H) ** 2).sum(axis=1)
    assert np.isclose(W[0, 0] / W[0, 1], d2[1] / d2[0])


def test_bbw_weights_are_bounded_and_one_at_their_vertex():
    mesh = cage("torus")
    surface = limit_surface(mesh, 1)
    H = farthest_point_handles(mesh.vertices, 3)
    field = compute_weights3d("bbw", H, mesh, surface, bbw_level=1)
    W = field.values
    assert W.min() >= 0 and W.max() <= 1 and np.abs(W.sum(axis=1) - 1).max() < 1e-12
    assert np.allclose(W[field.handle_vertices], np.eye(3), atol=1e-9)
    # carried from the cage (level 0) through the masks: still a partition of unity
    coarse = compute_weights3d("bbw", H, mesh, surface, bbw_level=0)
    assert coarse.values.min() >= 0 and np.abs(coarse.values.sum(axis=1) - 1).max() < 1e-12


@pytest.mark.parametrize("fixture", ["creature_shepard", "torus_bbw"])
def test_identity_reproduces_the_cage(fixture, request):
    op = request.getfixturevalue(fixture)
    C = op.cage.vertices
    out = op.solve(identity(op.n_handles))
    assert np.abs(out - C).max() <= 1e-9 * np.ptp(C)


@pytest.mark.parametrize("fixture", ["creature_shepard", "torus_bbw"])
def test_one_affine_map_gives_the_affine_image(fixture, request):
    op = request.getfixturevalue(fixture)
    rng = np.random.default_rng(4)
    A = np.eye(3) + 0.4 * rng.normal(size=(3, 3))
    t = rng.normal(size=3)
    T = np.tile(np.concatenate([A, t[:, None]], axis=1), (op.n_handles, 1, 1))
    C = op.cage.vertices
    expect = C @ A.T + t
    assert np.abs(op.solve(T) - expect).max() <= 1e-6 * np.ptp(expect)


def test_cube_with_a_limit_invisible_mode_still_works():
    # One CC step annihilates the cube's alternating ±1 mode (all vertices valence 3), so
    # K = MᵀAM is singular; the regularised solve must still be exact for affine maps.
    cube = cage("cube")
    op = precompute(cube, np.array([[-1.0, 0, 0], [1.0, 0.2, 0]]), levels=2, weights="shepard")
    assert np.abs(op.solve(identity(2)) - cube.vertices).max() < 1e-9 * 2
    R = rotation([1, 2, 3], 0.7)
    T = np.tile(np.concatenate([R, [[1], [2], [3]]], axis=1), (2, 1, 1))
    assert np.abs(op.solve(T) - (cube.vertices @ R.T + [1, 2, 3])).max() < 1e-6 * 2


@pytest.mark.parametrize("fixture", ["creature_shepard", "torus_bbw"])
def test_fit_beats_skinning_the_control_points(fixture, request):
    op = request.getfixturevalue(fixture)
    T = bend(op.field.handles)
    fitted = op.solve(T)
    e_fit = op.energy(fitted, T)
    e_lbs = op.energy(op.lbs_cage(T), T)
    assert e_fit < 0.5 * e_lbs
    # it is the least-squares minimiser: any perturbation raises the energy
    rng = np.random.default_rng(1)
    bumped = fitted + 1e-3 * rng.normal(size=fitted.shape)
    assert op.energy(bumped, T) > e_fit


def test_solve_matches_dense_least_squares():
    mesh = cage("pyramid")
    H = np.array([[-1.0, -1, 0], [1, 1, 0], [0, 0, 1.5]])
    op = precompute(mesh, H, levels=2, weights="shepard")
    T = bend(H, 0.9)
    M = op.surface.M.toarray()
    r = np.sqrt(op.areas)[:, None]
    X, *_ = np.linalg.lstsq(r * M, r * op.lbs_target(T), rcond=None)
    assert np.abs(op.solve(T) - X).max() < 1e-9


def test_fit_converges_as_levels_increase():
    mesh = cage("torus")
    H = farthest_point_handles(mesh.vertices, 4)
    T = bend(H, 0.8)
    fits = [precompute(mesh, H, levels=k, weights="shepard").solve(T) for k in (1, 2, 3, 4)]
    steps = [np.abs(b - a).max() for a, b in zip(fits, fits[1:])]
    assert steps[0] > steps[1] > steps[2]
    assert steps[2] < 0.35 * steps[0]


def test_progress_and_cancel():
    mesh = cage("pyramid")
    H = np.array([[-1.0, -1, 0], [1, 1, 0]])
    seen = []
    precompute(mesh, H, levels=1, weights="shepard", progress=lambda f, s: seen.append(f))
    assert seen[0] == 0.0 and seen[-1] == 1.0 and seen == sorted(seen)
    with pytest.raises(Cancelled):
        precompute(mesh, H, levels=1, weights="shepard", cancelled=lambda: True)


def test_bad_inputs():
    mesh = cage("torus")
    H = farthest_point_handles(mesh.vertices, 2)
    with pytest.raises(WeightsError, match="unknown 3D weight kind 'harmonic'"):
        precompute(mesh, H, weights="harmonic")
    with pytest.raises(WeightsError, match="snap to the same surface vertex"):
        precompute(mesh, np.array([H[0], H[0] + 1e-6]), weights="bbw")
    op = precompute(mesh, H, levels=1, weights="shepard")
    with pytest.raises(SolverError, match=r"transforms must be \(2,3,4\), got \(3, 3, 4\)"):
        op.solve(identity(3))
    flat = mesh.with_vertices(np.zeros_like(mesh.vertices))
    with pytest.raises(ObjError, match="zero area"):
        precompute(flat, H, weights="shepard")
    with pytest.raises(ObjError, match="levels must be >= 1"):
        precompute(cage("pyramid"), H, levels=0)


def test_farthest_point_handles_are_spread_and_deterministic():
    mesh = cage("creature")
    a = farthest_point_handles(mesh.vertices, 6)
    b = farthest_point_handles(mesh.vertices, 6)
    assert np.array_equal(a, b) and np.unique(a, axis=0).shape[0] == 6
    d = np.linalg.norm(a[:, None] - a[None], axis=2) + np.eye(6) * 1e9
    assert d.min() > 0.2 * np.ptp(mesh.vertices, axis=0).max()
