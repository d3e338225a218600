"""The spline-skinning solver (constraints + operator): properties first (identity, affine,
constraints), then energies. The flexible solve: test_flexible.py."""
from __future__ import annotations

import numpy as np
import pytest

from splineskin.core.geometry import affine
from splineskin.core.skin2d import baselines
from splineskin.core.geometry import bezier
from splineskin.core.skin2d import operator as skinning
from splineskin.core.errors import SolverError
from splineskin.core.skin2d.joints import Joint
from splineskin.core.weights.fields import compute_weights
from tests.core.skin2d.solver_cases import (
    IDENTITY,
    all_joints,
    circle_spline,
    drawing,
    field_for,
    handles_for,
    random_transforms,
    square_spline,
    tangents,
)

KINDS = ["free", "C0", "C1", "G1", "A"]


@pytest.fixture(scope="module")
def art():
    return drawing()


@pytest.fixture(scope="module", params=["shepard", "bbw", "harmonic"])
def field(request, art):
    return field_for(request.param, art[0])


def rel_err(X, Y):
    return np.abs(X - Y).max() / np.abs(Y).max()


@pytest.mark.parametrize("kind", KINDS)
def test_identity_reproduces_input(art, field, kind):
    rest, offsets, closed = art
    op = skinning.precompute(rest, offsets, closed, all_joints(offsets, closed, kind, 3), field)
    T = np.tile(IDENTITY, (len(field.handles), 1, 1))
    assert rel_err(op.solve(T), rest) <= 1e-9
    assert rel_err(op.solve_flexible(T).points, rest) <= 1e-9


SHEAR = np.array([[1.3, -0.4, 12.0], [0.25, 0.8, -7.0]])
SIMILARITY = np.array([[0.9, -0.5, 12.0], [0.5, 0.9, -7.0]])


@pytest.mark.parametrize("kind", KINDS)
def test_one_affine_on_all_handles_gives_the_affine_image(art, field, kind):
    # Any affine map preserves C0 and free joints; a joint that keeps its rest angle (C1, G1,
    # A) can only follow a map that preserves angles — a similarity — unless its tangents are
    # collinear (tested below).
    rest, offsets, closed = art
    op = skinning.precompute(rest, offsets, closed, all_joints(offsets, closed, kind), field)
    A = SHEAR if kind in ("free", "C0") else SIMILARITY
    T = np.tile(A, (len(field.handles), 1, 1))
    image = affine.apply(A, rest)
    assert rel_err(op.solve(T), image) <= 1e-6
    assert rel_err(op.solve_flexible(T).points, image) <= 1e-6


@pytest.mark.parametrize("kind", ["C1", "G1"])
def test_general_affine_image_with_collinear_smooth_joints(field, kind):
    rest = circle_spline(8, wobble=0.2)          # tangents exactly collinear at every joint
    op = skinning.precompute(rest, [0, 8], [True], [[Joint(kind)] * 8], field)
    T = np.tile(SHEAR, (len(field.handles), 1, 1))
    image = affine.apply(SHEAR, rest)
    assert rel_err(op.solve(T), image) <= 1e-6
    assert rel_err(op.solve_flexible(T).points, image) <= 1e-6


def _check_constraints(X, rest, offsets, closed, kinds, exact_angle):
    for (sp, j, u, v, p3, q0), (_, _, u0, v0, _, _) in zip(tangents(X, offsets, closed),
                                                           tangents(rest, offsets, closed)):
        kind = kinds[sp][j]
        if kind == "free":
            continue
        assert np.abs(p3 - q0).max() <= 1e-9 * 200, (sp, j)          # C0 exactly
        cu, cv, cu0, cv0 = (complex(*w) for w in (u, v, u0, v0))
        if kind == "C1" or (kind in ("G1", "A") and not exact_angle):
            assert abs(cv / cu - cv0 / cu0) <= 1e-8 * abs(cv0 / cu0), (sp, j)   # rest similarity
        elif kind in ("G1", "A"):
            dang = np.angle((cv / cu) / (cv0 / cu0))
            assert abs(dang) <= 1e-6, (sp, j, dang)                  # rest angle, any length


@pytest.mark.parametrize("kind", ["C0", "C1", "G1", "A"])
def test_constraints_hold_after_a_solve(art, kind):
    rest, offsets, closed = art
    field = field_for("shepard", rest)
    joints = all_joints(offsets, closed, kind, pinned_every=4)
    op = skinning.precompute(rest, offsets, closed, joints, field)
    T = random_transforms(len(field.handles), seed=3)
    kinds = [[j.kind for j in js] for js in joints]
    # a large random deformation: Gauss–Newton converges linearly here (~120 steps)
    for X, exact in ((op.solve(T), False), (op.solve_flexible(T, max_iter=300).points, True)):
        _check_constraints(X, rest, offsets, closed, kinds, exact)
        for i in range(len(offsets) - 1):   # pinned joints stay at rest
            a, b = offsets[i], offsets[i + 1]
            for j, jt in enumerate(joints[i]):
                if jt.pinned:
                    c = a + j if j < b - a else b - 1
                    idx = 0 if j < b - a else 3
                    assert np.abs(X[c, idx] - rest[c, idx]).max() <= 1e-9


def test_energy_ordering_flexible_regular_naive(art):
    rest, offsets, closed = art
    field = field_for("shepard", rest)
    op = skinning.precompute(rest, offsets, closed, all_joints(offsets, closed, "G1"), field)
    T = random_transforms(len(field.handles), seed=11, scale=0.7, shift=20)
    e_flex = op.solve_flexible(T).energy
    e_reg = op.energy(op.solve(T), T)
    e_four = op.energy(baselines.run("fourcontrols", rest, field, T), T)
    e_two = op.energy(baselines.run("twoendpoints", rest, field, T), T)
    assert e_flex <= e_reg <= min(e_four, e_two)


@pytest.mark.parametrize("kind", ["bbw", "shepard"])
def test_quadrature_converges(art, kind):
    # doubling the quadrature points changes the result by < 1e-6 relative (default mesh)
    rest, offsets, closed = art
    field = compute_weights(kind, handles_for(rest, 4, 0), rest.reshape(-1, 2))
    joints = all_joints(offsets, closed, "C1")
    T = random_transforms(len(field.handles), seed=2, scale=0.5, shift=20)
    X1 = skinning.precompute(rest, offsets, closed, joints, field).solve(T)
    X2 = skinning.precompute(rest, offsets, closed, joints, field, quad_density=12.0).solve(T)
    assert rel_err(X1, X2) < 1e-6


def test_arclength_measure_identity_and_affine(art):
    rest, offsets, closed = art
    field = field_for("shepard", rest)
    op = skinning.precompute(rest, offsets, closed, all_joints(offsets, closed, "C1"), field,
                             measure="arclength")
    A = np.array([[0.9, 0.3, 5.0], [-0.3, 0.9, 2.0]])
    assert rel_err(op.solve(np.tile(IDENTITY, (4, 1, 1))), rest) <= 1e-9
    assert rel_err(op.solve(np.tile(A, (4, 1, 1))), affine.apply(A, rest)) <= 1e-6
    T = random_transforms(4, seed=4)
    lengths = skinning.precompute(rest, offsets, closed, all_joints(offsets, closed, "C1"), field)
    assert np.abs(op.solve(T) - lengths.solve(T)).max() > 1e-6   # the measure matters


def test_single_cubic_closed_spline_keeps_its_start():
    # a teardrop: one cubic from P0 back to P0 (the reference collapsed its start to (0,0))
    rest = np.array([[[50.0, 50.0], [90.0, 0.0], [90.0, 100.0], [50.0, 50.0]]])
    field = compute_weights("shepard", np.array([[40.0, 50.0], [90.0, 50.0]]), rest.reshape(-1, 2))
    for kind in ("C0", "C1", "G1"):
        op = skinning.precompute(rest, [0, 1], [True], [[Joint(kind)]], field)
        T = np.tile(IDENTITY, (2, 1, 1))
        np.testing.assert_allclose(op.solve(T), rest, atol=1e-9)
        T[1, :, 2] = [10.0, 0.0]
        X = op.solve(T)
        assert np.abs(X[0, 0] - X[0, 3]).max() < 1e-9          # still closed
        assert np.abs(X[0, 0] - rest[0, 0]).max() < 10.0        # start moved with the art, not to 0
        assert np.linalg.norm(X[0, 0]) > 40


def test_zero_length_handles_are_not_singular():
    # cubics with P2 == P3 and Q1 == Q0 (Illustrator-style corner points) joined smoothly
    rest = np.array([[[0.0, 0.0], [30.0, 0.0], [60.0, 0.0], [60.0, 0.0]],
                     [[60.0, 0.0], [60.0, 0.0], [90.0, 0.0], [120.0, 10.0]],
                     [[120.0, 10.0], [130.0, 13.0], [140.0, 20.0], [140.0, 20.0]]])
    field = compute_weights("shepard", np.array([[0.0, 0.0], [120.0, 0.0]]), rest.reshape(-1, 2))
    joints = [[Joint("free"), Joint("C1"), Joint("G1"), Joint("free")]]
    op = skinning.precompute(rest, [0, 3], [False], joints, field)
    T = np.tile(IDENTITY, (2, 1, 1))
    np.testing.assert_allclose(op.solve(T), rest, atol=1e-9)
    T[1] = [[0.8, -0.6, 30.0], [0.6, 0.8, -50.0]]
    for X in (op.solve(T), op.solve_flexible(T).points):
        assert np.isfinite(X).all()
        assert np.abs(X[0, 2] - X[0, 3]).max() < 1e-9   # degenerate handles stay degenerate
        assert np.abs(X[1, 1] - X[1, 0]).max() < 1e-9
        u, v = X[0, 3] - X[0, 1], X[1, 2] - X[1, 0]     # tangents from the next distinct points
        assert abs(u[0] * v[1] - u[1] * v[0]) <= 1e-9 * np.linalg.norm(u) * np.linalg.norm(v)


def test_fixed_angle_at_45_degrees():
    # an open polyline-like spline with a 45° corner marked A
    a, b, c = np.array([0.0, 0.0]), np.array([50.0, 0.0]), np.array([50.0 + 35.36, 35.36])
    rest = np.array([bezier.line_to_cubic(a, b), bezier.line_to_cubic(b, c)])
    field = compute_weights("shepard", np.array([[0.0, 0.0], [85.0, 35.0], [50.0, -10.0]]),
                            rest.reshape(-1, 2))
    joints = [[Joint("free"), Joint("A"), Joint("free")]]
    op = skinning.precompute(rest, [0, 2], [False], joints, field)
    T = np.tile(IDENTITY, (3, 1, 1))
    T[1] = [[0.7, -0.7, 40.0], [0.7, 0.7, -20.0]]
    T[2, :, 2] = [0.0, -15.0]
    X = op.solve_flexible(T).points
    u, v = X[0, 3] - X[0, 2], X[1, 1] - X[1, 0]
    ang = np.degrees(np.arctan2(u[0] * v[1] - u[1] * v[0], u @ v))
    assert abs(ang - 45.0) <= 1e-6 * 180 / np.pi


def test_pinned_open_ends_stay():
    rest = circle_spline(6)[:4]   # an open arc of four cubics
    field = compute_weights("bbw", np.array([[10.0, 50.0], [110.0, 50.0], [60.0, 100.0]]),
                            rest.reshape(-1, 2), vertex_budget=800)
    joints = [[Joint("free", True), Joint("C1"), Joint("C1"), Joint("C1"), Joint("free", True)]]
    op = skinning.precompute(rest, [0, 4], [False], joints, field)
    T = random_transforms(3, seed=6, scale=0.5, shift=30)
    for X in (op.solve(T), op.solve_flexible(T).points):
        np.testing.assert_allclose(X[0, 0], rest[0, 0], atol=1e-9)
        np.testing.assert_allclose(X[-1, 3], rest[-1, 3], atol=1e-9)
        assert np.abs(X - rest).max() > 1.0       # the rest of it did move


def test_bad_inputs():
    rest, offsets, closed = drawing()
    field = field_for("shepard", rest)
    op = skinning.precompute(rest, offsets, closed, all_joints(offsets, closed, "C1"), field)
    with pytest.raises(SolverError, match=r"\(4,2,3\)"):
        op.solve(np.zeros((3, 2, 3)))
    with pytest.raises(SolverError, match="NaN"):
        op.solve(np.full((4, 2, 3), np.nan))
    with pytest.raises(SolverError, match="measure"):
        skinning.precompute(rest, offsets, closed, all_joints(offsets, closed, "C1"), field,
                            measure="area")
    with pytest.raises(SolverError, match="joints"):
        skinning.precompute(rest, offsets, closed, all_joints(offsets, closed, "C1")[:2], field)
    bad = rest.copy()
    bad[0, 1, 0] = np.nan
    with pytest.raises(SolverError, match="NaN"):
        skinning.precompute(bad, offsets, closed, all_joints(offsets, closed, "C1"), field)


def test_lbs_target_and_errors(art):
    rest, offsets, closed = art
    field = field_for("shepard", rest)
    op = skinning.precompute(rest, offsets, closed, all_joints(offsets, closed, "C1"), field)
    A = SIMILARITY   # the square's C1 corners can only follow an angle-preserving map
    T = np.tile(A, (4, 1, 1))
    target = op.lbs_target(T, samples=16)
    np.testing.assert_allclose(target, bezier.evaluate(affine.apply(A, rest),
                                                       np.linspace(0, 1, 16)), atol=1e-9)
    assert op.curve_errors(op.solve(T), T).max() < 1e-9
    T2 = random_transforms(4, seed=12, scale=0.8, shift=30)
    err = op.curve_errors(op.solve(T2), T2)
    assert err.shape == (len(rest),) and err.max() > 0


@pytest.mark.parametrize("measure", ["length", "arclength"])
def test_an_operator_reuses_the_weight_free_parts_of_another(art, measure):
    rest, offsets, closed = art
    joints = all_joints(offsets, closed, "G1")
    first = skinning.precompute(rest, offsets, closed, joints, field_for("bbw", rest, k=3),
                                measure=measure)
    field = field_for("bbw", rest, k=4, seed=5)
    fresh = skinning.precompute(rest, offsets, closed, joints, field, measure=measure)
    reused = skinning.precompute(rest, offsets, closed, joints, field, measure=measure,
                                 reuse=first)
    assert reused.param is first.param
    # K = Bᴴ H B holds no weights for "length"; for "arclength" H is the quadrature's Gram
    # matrix, taken over only where it is the same
    assert (reused.lu is first.lu) == (measure == "length"
                                       or np.array_equal(first.gram, fresh.gram))
    T = random_transforms(4, seed=3)
    np.testing.assert_allclose(reused.solve(T), fresh.solve(T), rtol=0, atol=1e-9)


def test_an_operator_of_other_joints_or_curves_is_not_reused(art):
    rest, offsets, closed = art
    field = field_for("shepard", rest)
    g1 = skinning.precompute(rest, offsets, closed, all_joints(offsets, closed, "G1"), field)
    c0 = skinning.precompute(rest, offsets, closed, all_joints(offsets, closed, "C0"), field,
                             reuse=g1)
    assert c0.param is not g1.param
    moved = rest + np.array([0.0, 1e-6])
    other = skinning.precompute(moved, offsets, closed, all_joints(offsets, closed, "G1"),
                                field, reuse=g1)
    assert other.param is not g1.param


def test_curve_integrals_match_a_sum_per_curve(art):
    from splineskin.core.skin2d import integrals
    rest = art[0]
    ci = integrals.curve_integrals(rest, field_for("bbw", rest, k=3))
    q = ci.quad
    z = q.points[:, 0] + 1j * q.points[:, 1]
    for c in range(len(rest)):
        n = slice(q.starts[c], q.starts[c + 1] if c + 1 < len(rest) else q.size)
        muW = ci.mu[n, None] * ci.W[n]
        want = np.hstack([q.basis[n].T @ (muW * z[n, None]), q.basis[n].T @ (muW * np.conj(z[n, None])),
                          q.basis[n].T @ muW])
        np.testing.assert_allclose(ci.R[c], want, rtol=1e-12, atol=1e-12 * np.abs(want).max())


def test_the_weight_free_structure_made_apart_is_taken_over(art):
    # the pipeline makes it on a second thread while the weights are computed
    rest, offsets, closed = art
    joints = all_joints(offsets, closed, "A")
    made = skinning.structure(rest, offsets, closed, joints)
    field = field_for("bbw", rest, k=3)
    op = skinning.precompute(rest, offsets, closed, joints, field, reuse=made)
    fresh = skinning.precompute(rest, offsets, closed, joints, field)
    assert op.param is made.param and op.lu is made.system.lu
    T = random_transforms(3, seed=9)
    np.testing.assert_allclose(op.solve(T), fresh.solve(T), rtol=0, atol=1e-9)
    other = skinning.precompute(rest, offsets, closed, all_joints(offsets, closed, "C0"), field,
                                reuse=made)
    assert other.param is not made.param


def test_a_regular_solve_split_between_two_threads_is_the_same(art, monkeypatch):
    rest, offsets, closed = art
    op = skinning.precompute(rest, offsets, closed, all_joints(offsets, closed, "C1"),
                             field_for("shepard", rest))
    T = random_transforms(len(op.field.handles), seed=4)
    one = op.solve(T)
    monkeypatch.setattr(skinning, "SPLIT_ENTRIES", 0)          # every operator is "large"
    np.testing.assert_array_equal(op.solve(T), one)


class _CountingField:
    """A weight field that records how many points it was asked for."""

    def __init__(self, field):
        self._field, self.asked = field, []

    def __getattr__(self, name):
        return getattr(self._field, name)

    def evaluate(self, P):
        self.asked.append(len(P))
        return self._field.evaluate(P)


def test_stacked_copies_of_curves_are_integrated_once_and_repeated(art):
    # an element duplicated in place: its curves again, after the others
    from splineskin.core.skin2d import integrals
    rest = art[0]
    stacked = np.concatenate([rest, rest[2:5], rest[2:5]])
    base = field_for("bbw", rest, k=3)
    alone = integrals.curve_integrals(rest, base, diag=integrals.drawing_scale(rest))
    field = _CountingField(base)
    ci = integrals.curve_integrals(stacked, field)
    assert field.asked == [alone.quad.size]          # the copies' nodes were not evaluated
    assert ci.n_curves == len(stacked)
    np.testing.assert_array_equal(ci.R[:len(rest)], alone.R)
    np.testing.assert_array_equal(ci.R[len(rest):], np.concatenate([alone.R[2:5]] * 2))
    np.testing.assert_array_equal(ci.gram[len(rest):], np.concatenate([alone.gram[2:5]] * 2))
    counts = np.diff(np.append(ci.quad.starts, ci.quad.size))
    assert (counts[len(rest):] == np.tile(counts[2:5], 2)).all()
    np.testing.assert_array_equal(ci.quad.curve, np.repeat(np.arange(len(stacked)), counts))
    offsets, closed = np.r_[art[1], len(rest) + 3, len(rest) + 6], np.r_[art[2], False, False]
    op = skinning.precompute(stacked, offsets, closed, all_joints(offsets, closed, "C1"), base)
    assert rel_err(op.solve(np.tile(IDENTITY, (3, 1, 1))), stacked) <= 1e-9
