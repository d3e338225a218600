"""The flexible solve (:mod:`splineskin.core.skin2d.flexible`): G1/A angles exact, lengths
free, lower energy than the regular solve, a pure function of the transforms."""
from __future__ import annotations

import numpy as np
import pytest

from splineskin.core.skin2d import operator as skinning
from splineskin.core.skin2d.joints import Joint
from splineskin.core.weights.fields import compute_weights
from tests.core.skin2d.solver_cases import (
    IDENTITY,
    all_joints,
    drawing,
    field_for,
    random_transforms,
    square_spline,
    tangents,
)


@pytest.fixture(scope="module")
def art():
    return drawing()


def test_flexible_lengths_actually_change_and_lower_the_energy(art):
    rest, offsets, closed = art
    field = field_for("shepard", rest)
    op = skinning.precompute(rest, offsets, closed, all_joints(offsets, closed, "G1"), field)
    T = random_transforms(len(field.handles), seed=5, scale=0.8, shift=30)
    reg = op.solve(T)
    res = op.solve_flexible(T)
    assert res.converged
    assert res.energy < res.energy_regular
    assert np.isclose(res.energy, op.energy(res.points, T), rtol=1e-6, atol=1e-12)
    assert np.isclose(res.energy_regular, op.energy(reg, T), rtol=1e-6, atol=1e-12)
    assert np.abs(res.points - reg).max() > 1e-3   # the extra freedom is used


def test_flexible_depends_only_on_the_current_transforms(art):
    rest, offsets, closed = art
    field = field_for("bbw", rest)
    op = skinning.precompute(rest, offsets, closed, all_joints(offsets, closed, "G1"), field)
    T = random_transforms(len(field.handles), seed=7, scale=0.6, shift=25)
    direct = op.solve_flexible(T).points
    for seed in (8, 9):  # two different drag histories before reaching T
        for step in np.linspace(0, 1, 4):
            op.solve_flexible(IDENTITY + step * (random_transforms(len(field.handles), seed) - IDENTITY))
        np.testing.assert_array_equal(op.solve_flexible(T).points, direct)


def test_square_corners_keep_their_angle_in_flexible():
    rest = square_spline()
    field = compute_weights("shepard", np.array([[0.0, 0.0], [40.0, 40.0]]), rest.reshape(-1, 2))
    op = skinning.precompute(rest, [0, 4], [True], [[Joint("A")] * 4], field)
    T = np.tile(IDENTITY, (2, 1, 1))
    T[1] = [[1.2, 0.3, 10.0], [-0.2, 0.9, 5.0]]
    X = op.solve_flexible(T).points
    for (_s, _j, u, v, _p, _q) in tangents(X, [0, 4], [True]):
        assert abs(u @ v) <= 1e-6 * np.linalg.norm(u) * np.linalg.norm(v)
