"""core.skin2d.moments: per-group moment sums straight from the transforms equal the sums of
the regular solve's points (identity, one affine everywhere, random drags), Σ|x|² comes as an
upper bound, and ``solve_curves`` is the regular solve of a few curves."""
from __future__ import annotations

import numpy as np
import pytest

from splineskin.core.errors import SolverError
from splineskin.core.skin2d import operator as skinning
from splineskin.core.skin2d.moments import GroupMoments
from tests.core.skin2d.solver_cases import (
    IDENTITY,
    all_joints,
    drawing,
    field_for,
    random_transforms,
)


@pytest.fixture(scope="module", params=["bbw", "shepard"])
def case(request):
    rest, offsets, closed = drawing()
    field = field_for(request.param, rest)
    op = skinning.precompute(rest, offsets, closed, all_joints(offsets, closed, "C1"), field)
    # groups of consecutive curves of uneven sizes (an element's curves are contiguous)
    group = np.repeat(np.arange(5), [3, 5, 4, 2, len(rest) - 14])
    return op, group


def _direct_sums(X, rest, group, centre):
    """The seven sums of points X (S,4,2) per group, in plain numpy (their definition)."""
    g = len(centre)
    pe = np.repeat(group, 4)
    x = X.reshape(-1, 2) - centre[pe]
    q = rest.reshape(-1, 2) - centre[pe]
    cols = [x[:, 0] * q[:, 0], x[:, 0] * q[:, 1], x[:, 0], x[:, 1] * q[:, 0], x[:, 1] * q[:, 1],
            x[:, 1], (x * x).sum(axis=1)]
    return np.stack([np.bincount(pe, c, g) for c in cols], axis=1)


def _centres(rest, group):
    pe = np.repeat(group, 4)
    R = rest.reshape(-1, 2)
    n = np.bincount(pe)
    return np.stack([np.bincount(pe, R[:, 0]), np.bincount(pe, R[:, 1])], axis=1) / n[:, None]


def _check(S, want):
    scale = np.abs(want).max(axis=1, keepdims=True)
    assert np.all(np.abs(S[:, :6] - want[:, :6]) <= 1e-10 * scale)
    # Σ|x|² is an upper bound, and a tight one
    assert np.all(S[:, 6] >= want[:, 6] * (1 - 1e-14))
    assert np.all(S[:, 6] - want[:, 6] <= 1e-9 * np.maximum(want[:, 6], 1.0))


def test_identity_gives_the_rest_drawings_sums(case):
    op, group = case
    centre = _centres(op.rest, group)
    gm = GroupMoments(op.G, op.z0, op.rest, group, centre)
    T = np.tile(IDENTITY, (op.k, 1, 1))
    _check(gm.sums(T), _direct_sums(op.rest, op.rest, group, centre))


def test_one_affine_on_all_handles_gives_the_affine_images_sums(case):
    op, group = case
    centre = _centres(op.rest, group)
    gm = GroupMoments(op.G, op.z0, op.rest, group, centre)
    A = np.array([[0.9, -0.5, 12.0], [0.5, 0.9, -7.0]])
    image = op.rest @ A[:, :2].T + A[:, 2]
    _check(gm.sums(np.tile(A, (op.k, 1, 1))), _direct_sums(image, op.rest, group, centre))


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_any_transforms_give_the_sums_of_the_regular_solve(case, seed):
    op, group = case
    centre = _centres(op.rest, group)
    gm = GroupMoments(op.G, op.z0, op.rest, group, centre)
    T = random_transforms(op.k, seed=seed, scale=0.4, shift=60.0)
    _check(gm.sums(T), _direct_sums(op.solve(T), op.rest, group, centre))
    # the pieces the compiled kernel computes give the same sums
    np.testing.assert_array_equal(gm.assemble(*gm.parts(gm.local_coefficients(T))), gm.sums(T))


def test_a_drawing_far_from_the_origin_keeps_its_precision():
    # the local frame: the sums' terms are as large as an element, not as its coordinates
    rest, offsets, closed = drawing()
    far = rest + 1e6
    field = field_for("shepard", far)
    op = skinning.precompute(far, offsets, closed, all_joints(offsets, closed, "C1"), field)
    group = np.repeat(np.arange(3), np.diff(offsets))
    centre = _centres(far, group)
    gm = GroupMoments(op.G, op.z0, far, group, centre)
    T = random_transforms(op.k, seed=4, scale=0.2, shift=30.0)
    c = np.array([1e6, 1e6])
    T[:, :, 2] += c - np.einsum("kij,j->ki", T[:, :, :2], c)     # the same moves about c
    want = _direct_sums(op.solve(T), far, group, centre)
    S = gm.sums(T)
    np.testing.assert_allclose(S[:, :6], want[:, :6], rtol=0, atol=1e-6 * np.abs(want).max())
    assert np.all(S[:, 6] >= want[:, 6] - 1e-9 * want[:, 6])
    assert np.all(S[:, 6] <= want[:, 6] * (1 + 1e-6))


def test_worthwhile_for_few_handles_on_many_curves_only():
    assert GroupMoments.worthwhile(100_000, 5_600, 4)
    assert not GroupMoments.worthwhile(100_000, 5_600, 18)
    assert not GroupMoments.worthwhile(100, 100, 4)     # one group per curve: no saving
    assert not GroupMoments.worthwhile(10_000, 50, 4)   # a small solve: nothing to save


def test_bad_transforms_and_operators_are_refused(case):
    op, group = case
    centre = _centres(op.rest, group)
    gm = GroupMoments(op.G, op.z0, op.rest, group, centre)
    with pytest.raises(SolverError, match="transforms"):
        gm.sums(np.zeros((op.k + 1, 2, 3)))
    T = np.tile(IDENTITY, (op.k, 1, 1))
    T[0, 0, 0] = np.nan
    with pytest.raises(SolverError, match="finite"):
        gm.sums(T)
    with pytest.raises(SolverError, match="operator"):
        GroupMoments(op.G[:-4], op.z0[:-4], op.rest, group, centre)


def test_solve_curves_is_the_regular_solve_of_those_curves(case):
    op, _group = case
    T = random_transforms(op.k, seed=7)
    curves = np.array([5, 0, 11, 3])
    np.testing.assert_allclose(op.solve_curves(T, curves), op.solve(T)[curves], rtol=0,
                               atol=1e-12 * np.abs(op.rest).max())
    assert op.solve_curves(T, []).shape == (0, 4, 2)
