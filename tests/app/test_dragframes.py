"""app.drag.frames: the affine maps that draw elements during a drag, and their bound."""
from __future__ import annotations

import numpy as np

from splineskin.app.drag.frames import ElementAffines


def _element_curves(rng, n_curves, centre):
    """(n,4,2) random cubics around ``centre`` (2,), spread in both directions."""
    return centre + rng.normal(scale=5.0, size=(n_curves, 4, 2))


def test_element_affines_reproduce_affine_motions_and_bound_the_miss():
    rng = np.random.default_rng(7)
    # three elements: 3, 2 and 4 curves (one spline each), far apart on the page
    parts = [_element_curves(rng, n, c) for n, c in ((3, (0, 0)), (2, (100, 40)), (4, (-60, 300)))]
    rest = np.concatenate(parts)
    offsets = np.array([0, 3, 5, 9])
    fits = ElementAffines(rest, offsets, [0, 1, 2], 3)
    maps = [np.array([[1.1, -0.3, 5.0], [0.2, 0.9, -2.0]]),
            np.array([[0.7, 0.0, 40.0], [0.0, 1.4, 3.0]]),
            np.array([[-1.0, 0.5, 0.0], [0.1, -1.0, 9.0]])]
    moved = np.concatenate([p @ T[:, :2].T + T[:, 2] for p, T in zip(parts, maps)])
    A, ok, miss = fits.fit(moved, tol=1e-3)   # (the bound keeps a rounding allowance)
    np.testing.assert_allclose(A, np.stack(maps), atol=1e-9)   # each element's own affine
    assert ok.all() and np.all(miss < 1e-3)
    # a non-affine change of element 1: the reported miss bounds every control point's miss
    bent = moved.copy()
    bent[3, 1] += (1.5, -0.5)
    A, ok, miss = fits.fit(bent, tol=0.1)
    rest1, bent1 = rest[3:5].reshape(-1, 2), bent[3:5].reshape(-1, 2)
    worst = np.linalg.norm(rest1 @ A[1, :, :2].T + A[1, :, 2] - bent1, axis=1).max()
    assert 0.1 < worst <= miss[1] + 1e-12 and not ok[1]
    assert ok[0] and ok[2]


def test_element_affines_never_map_a_straight_element():
    t = np.linspace(0, 1, 8).reshape(2, 4)
    line = np.stack([t * 100, np.zeros_like(t)], axis=-1)    # two cubics on the x axis
    fits = ElementAffines(line, np.array([0, 2]), [0], 1)
    A, ok, miss = fits.fit(line * 2.0, tol=1.0)
    assert not ok[0] and not fits.usable[0]    # no unique map: drawn from its exact path


def test_compiled_sums_give_the_numpy_fit():
    from splineskin.app.drag import sums as dragsums
    dragsums.warm_up(wait=True)
    rng = np.random.default_rng(3)
    parts = [_element_curves(rng, n, c) for n, c in ((5, (0, 0)), (1, (50, 9)), (7, (-9, 80)))]
    rest = np.concatenate(parts)
    # element 0 has two splines (contiguous), elements 1 and 2 one each
    fits = ElementAffines(rest, np.array([0, 3, 5, 6, 13]), [0, 0, 1, 2], 3)
    moved = rest + rng.normal(scale=0.3, size=rest.shape) + (4.0, -2.0)
    A, ok, miss = fits.fit(moved, tol=0.5)
    sums = fits._sums.copy()
    sums0 = fits._sums_numpy(moved.reshape(-1, 2))
    A0, sse0 = fits._fits_numpy(sums0)
    np.testing.assert_allclose(A, A0, atol=1e-12)
    np.testing.assert_allclose(sums, sums0, rtol=1e-12, atol=1e-9)
    sse0 = np.maximum(sse0, 0.0) + 16 * np.finfo(float).eps * sums0[:, 6]
    np.testing.assert_allclose(miss, np.sqrt(sse0), rtol=1e-9)
    assert np.array_equal(ok, miss <= 0.5)


def test_the_map_stretch_bound_is_the_largest_singular_value():
    from splineskin.core.geometry.affine import max_scale, max_scales
    M = np.random.default_rng(5).normal(size=(50, 2, 2))
    np.testing.assert_allclose(max_scales(M), np.linalg.norm(M, 2, axis=(1, 2)), rtol=1e-12)
    assert max_scale(np.c_[M[0], [3.0, 4.0]]) == max_scales(M[:1])[0]


def test_the_compiled_sums_split_between_two_threads_give_the_same_sums(monkeypatch):
    from splineskin.app.drag import sums as dragsums
    dragsums.warm_up(wait=True)
    rng = np.random.default_rng(8)
    rest = rng.normal(scale=20.0, size=(300, 4, 2))
    fits = ElementAffines(rest, np.arange(0, 301, 3), np.arange(100), 100)
    moved = rest + rng.normal(scale=0.3, size=rest.shape)
    A1, ok1, miss1 = fits.fit(moved, 0.5)
    one = fits._sums.copy()
    monkeypatch.setattr(dragsums, "SPLIT_POINTS", 10)     # 1,200 points: split in two
    calls = []
    real = dragsums.in_halves
    monkeypatch.setattr(dragsums, "in_halves",
                        lambda *a: calls.append(len(r := real(*a))) or r)
    A2, ok2, miss2 = fits.fit(moved, 0.5)
    assert calls == [2]
    np.testing.assert_array_equal(fits._sums, one)
    np.testing.assert_array_equal(A1, A2)
    np.testing.assert_array_equal(miss1, miss2)


def test_compiled_moment_sums_equal_numpys_whole_or_in_halves(monkeypatch):
    from splineskin.app.drag import sums as dragsums
    from splineskin.core.skin2d import operator as skinning
    from splineskin.core.skin2d.moments import GroupMoments
    from tests.core.skin2d.solver_cases import (all_joints, drawing, field_for,
                                                random_transforms)
    dragsums.warm_up(wait=True)
    rest, offsets, closed = drawing()
    op = skinning.precompute(rest, offsets, closed, all_joints(offsets, closed, "C1"),
                             field_for("bbw", rest))
    fits = ElementAffines(rest, offsets, np.arange(len(offsets) - 1), len(offsets) - 1)
    gm = GroupMoments(op.G, op.z0, rest, fits.curve_element, fits.centre)
    T = random_transforms(op.k, seed=5)
    want = gm.sums(T)
    np.testing.assert_allclose(dragsums.moment_sums(gm, T), want, rtol=1e-12,
                               atol=1e-9 * np.abs(want).max())
    monkeypatch.setattr(dragsums, "SPLIT_POINTS", 1)     # three elements: split in two
    calls = []
    real = dragsums.in_halves
    monkeypatch.setattr(dragsums, "in_halves", lambda *a: calls.append(len(r := real(*a))) or r)
    np.testing.assert_allclose(dragsums.moment_sums(gm, T), want, rtol=1e-12,
                               atol=1e-9 * np.abs(want).max())
    assert calls == [2]
    # the fit from these sums is the fit from the solved points, to rounding
    A1, ok1, miss1 = fits.fit_sums(dragsums.moment_sums(gm, T), 0.5)
    A2, ok2, miss2 = fits.fit(op.solve(T), 0.5)
    np.testing.assert_allclose(A1, A2, rtol=0, atol=1e-9)
    np.testing.assert_allclose(miss1, miss2, rtol=1e-6, atol=1e-9)
    assert np.all(miss1 >= miss2 * (1 - 1e-9))           # the bound stays a bound


def test_curves_of_lists_each_elements_curves_in_order():
    rest = np.zeros((10, 4, 2))
    fits = ElementAffines(rest, np.array([0, 2, 3, 7, 10]), [0, 0, 1, 2], 3)
    assert fits.curves_of([2, 0]).tolist() == [7, 8, 9, 0, 1, 2]
    assert fits.curves_of([]).tolist() == []
    # elements whose curves are not in element order: found by membership
    odd = ElementAffines(rest, np.array([0, 2, 3, 7, 10]), [1, 0, 1, 2], 3)
    assert odd.curves_of([1]).tolist() == [0, 1, 3, 4, 5, 6]
