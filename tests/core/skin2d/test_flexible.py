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


def _similarities(fs, sigma):
    """(E,) the eliminated slots' similarities for length ratios ``sigma``: σ ρ where the
    ratio is free, the rest similarity elsewhere (the rule the solver's kernels apply)."""
    s = fs.op.param.e_s.copy()
    s[fs.flex] = sigma * fs.rho
    return s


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


# -- the normal equations against an independent reference -----------------------------------
def _reference_normal(fs, y, sigma, Xs):
    """(N, g) of the Gauss–Newton model in the *unpermuted* unknowns, built without the solver's
    block structure: the Jacobian column by column from differences of ``param.slots`` (exact up
    to rounding: the slots are affine in each unknown), H = Gram ⊗ I2 per curve."""
    import scipy.sparse as sp

    p, n2 = fs.op.param, 2 * fs.op.param.n_vars
    base = p.slots(y, _similarities(fs, sigma))
    rows, cols, vals = [], [], []
    for k in range(fs.n_real):
        if k < n2:
            dy = np.zeros_like(y)
            dy[k // 2] = 1.0 if k % 2 == 0 else 1j
            col = p.slots(y + dy, _similarities(fs, sigma)) - base
        else:
            ds = np.zeros_like(sigma)
            ds[k - n2] = 1.0
            col = p.slots(y, _similarities(fs, sigma + ds)) - base
        r = col.view(np.float64)
        nz = np.flatnonzero(r)
        rows.append(nz)
        cols.append(np.full(len(nz), k))
        vals.append(r[nz])
    S = fs.S
    J = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                      shape=(8 * S, fs.n_real))
    H = sp.block_diag([np.kron(G, np.eye(2)) for G in fs.op.gram], format="csr")
    resid = (base.reshape(S, 4) - Xs).reshape(-1).view(np.float64)
    return (J.T @ H @ J).toarray(), J.T @ (H @ resid)


def _banded_to_dense(fs, ab):
    """Symmetric dense matrix of LAPACK upper banded storage, back in the unpermuted order."""
    n, b = fs.n_real, fs.band
    M = np.zeros((n, n))
    for k in range(b + 1):
        off = b - k
        j = np.arange(off, n)
        M[j - off, j] = ab[k, off:]
    M = np.triu(M) + np.triu(M, 1).T
    return M[np.ix_(fs.perm, fs.perm)]


def _mixed_joints(offsets, closed):
    """G1 everywhere but a C0 joint, an A joint and a pinned G1 on the closed blob."""
    joints = all_joints(offsets, closed, "G1")
    joints[0][2] = Joint("C0")
    joints[0][5] = Joint("A")
    joints[0][6] = Joint("G1", True)
    return joints


@pytest.mark.parametrize("joints_of", [
    lambda o, c: all_joints(o, c, "G1"),          # G1 everywhere (square corners stay G1)
    _mixed_joints,                                 # C0, A and a pinned G1 in one cyclic chain
    lambda o, c: all_joints(o, c, "G1", pinned_every=3),
])
def test_normal_equations_match_a_dense_reference(art, joints_of):
    rest, offsets, closed = art
    field = field_for("shepard", rest)
    op = skinning.precompute(rest, offsets, closed, joints_of(offsets, closed), field)
    op.solve_flexible(IDENTITY[None].repeat(len(field.handles), 0))
    fs = op._flex
    T = random_transforms(len(field.handles), seed=3, scale=0.6, shift=20)
    from splineskin.core.geometry.affine import complex_coefficients
    Rc = (op.R @ complex_coefficients(T)).reshape(-1, 4)
    Xs = np.matmul(fs.gram_inv, Rc[:, :, None])[:, :, 0]
    x = op.slots_complex(T)
    y = x[fs.var_slot]
    sigma = fs.sigma_rest * np.linspace(0.7, 1.4, fs.nf)      # away from the rest ratios
    x = op.param.slots(y, _similarities(fs, sigma))
    ab, g, _ = fs._system(y, sigma, x, Xs, 0.0)
    N_ref, g_ref = _reference_normal(fs, y, sigma, Xs)
    N = _banded_to_dense(fs, ab)
    scale = np.abs(N_ref).max()
    np.fill_diagonal(N, np.diag(N) - 1e-14 * np.diag(N).max())  # the solver's tiny regulariser
    np.testing.assert_allclose(N, N_ref, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(g[fs.perm], g_ref, rtol=0, atol=1e-12 * np.abs(g_ref).max())
    # the banded step solves the reference system
    d = fs._system(y, sigma, x, Xs, 0.0, solve=True)[2][fs.perm]
    assert np.abs(N_ref @ d + g_ref).max() <= 1e-9 * np.abs(g_ref).max()


def _dense_banded(ab):
    """Symmetric dense matrix of LAPACK upper banded storage, in banded order."""
    b, n = ab.shape[0] - 1, ab.shape[1]
    M = np.zeros((n, n))
    for k in range(b + 1):
        off = b - k
        j = np.arange(off, n)
        M[j - off, j] = ab[k, off:]
    return np.triu(M) + np.triu(M, 1).T


def _assembly_point(art, seed=4):
    rest, offsets, closed = art
    field = field_for("bbw", rest)
    op = skinning.precompute(rest, offsets, closed, _mixed_joints(offsets, closed), field)
    op.solve_flexible(IDENTITY[None].repeat(len(field.handles), 0))
    fs = op._flex
    x = op.slots_complex(random_transforms(len(field.handles), seed=seed, scale=0.5, shift=20))
    Xs = x.reshape(-1, 4) * 0.99
    sigma = fs.sigma_rest * np.linspace(0.5, 1.5, fs.nf)
    return fs, (x[fs.var_slot], sigma, x, Xs)


def _without_regulariser(ab):
    """Dense matrix of ``ab`` less the solver's tiny regulariser (1e-14 of the largest
    assembled diagonal entry; ``lam`` = 0 here)."""
    M = _dense_banded(ab)
    np.fill_diagonal(M, np.diag(M) - 1e-14 * ab[-1].max() / (1 + 1e-14))
    return M


def test_assembly_of_some_chains_is_the_full_system_restricted_to_them(art):
    """The solve assembles only the chains still moving, their columns side by side: the same
    matrix and gradient as the whole system's rows and columns of those chains."""
    fs, point = _assembly_point(art)
    ab, g, _ = fs._system(*point, 0.0)
    full = _without_regulariser(ab)
    scale = np.abs(full).max()
    for keep in ([True, False, True], [False, True, False], [False, False, True]):
        active = np.array(keep)
        curves = np.flatnonzero(active[fs.curve_chain])
        cols = np.flatnonzero(active[fs.chain_b])
        ab_s, g_s, _ = fs._system(*point, 0.0, curves, cols)
        np.testing.assert_allclose(_without_regulariser(ab_s), full[np.ix_(cols, cols)],
                                   rtol=0, atol=1e-12 * scale)
        np.testing.assert_allclose(g_s, g[cols], rtol=0, atol=1e-12 * np.abs(g).max())


def test_a_held_length_ratio_does_not_move(art):
    """A length ratio at its bound that the gradient pushes further down is held: its row and
    column are the identity's and its step is 0; the other unknowns solve the rest."""
    fs, point = _assembly_point(art)
    ab, g, _ = fs._system(*point, 0.0)
    N = _dense_banded(ab)
    down = np.flatnonzero(g[fs.sigma_b] > 0)          # ratios whose descent is downwards
    up = np.flatnonzero(g[fs.sigma_b] < 0)
    assert len(down) >= 2 and len(up) >= 1
    _, _, d = fs._system(*point, 0.0, hold=np.concatenate([down[:2], up[:1]]), solve=True)
    held = fs.sigma_b[down[:2]]
    assert np.all(d[held] == 0.0)
    assert d[fs.sigma_b[up[0]]] != 0.0                 # pushed up: not held
    free = np.setdiff1d(np.arange(fs.n_real), held)    # the others: the system without them
    np.testing.assert_allclose(N[np.ix_(free, free)] @ d[free], -g[free],
                               rtol=0, atol=1e-8 * np.abs(g).max())


def test_each_chain_is_solved_as_its_own_problem(art):
    """A chain's flexible result does not depend on the rest of the drawing (chains share no
    unknown; each has its own damping, line search and stopping rule): the blob solved alone
    gives the same points as the blob within the whole drawing (with the same stopping
    length: a fraction of the drawing's size)."""
    rest, offsets, closed = art
    field = field_for("shepard", rest)
    T = random_transforms(len(field.handles), seed=5, scale=0.5, shift=20)
    whole = skinning.precompute(rest, offsets, closed, all_joints(offsets, closed, "G1"), field)
    n = offsets[1]
    alone = skinning.precompute(rest[:n], offsets[:2], closed[:1],
                                all_joints(offsets[:2], closed[:1], "G1"), field)
    expected = whole.solve_flexible(T).points[:n]
    alone.solve_flexible(T)
    alone._flex.scale = whole._flex.scale
    np.testing.assert_allclose(alone.solve_flexible(T).points, expected, rtol=0, atol=1e-9)


def test_the_compiled_trial_point_is_the_parameterisation_s_slots(art):
    """The line search's compiled slot values (banded.line_search) follow the same rule as
    Parameterization.slots, and its misfits sum to the chains' energies: a zero step from
    (y, σ) with no bound on the energy is accepted at once, at that very point."""
    fs, (y, sigma, x, Xs) = _assembly_point(art)
    want = fs.op.param.slots(y, _similarities(fs, sigma)).reshape(-1, 4)
    active = fs.chain_flexible.copy()
    act = fs._active_sets(active, fs.all_curves, fs.all_columns)
    n = fs.n_chains
    got, E_try, alpha, accepted, moved = (np.zeros_like(want), np.zeros(n), np.zeros(n),
                                          np.zeros(n, bool), np.zeros(n))
    fs._line_search(act, active, np.zeros(len(act.vars), complex), np.zeros(len(act.sigmas)),
                    y.copy(), sigma.copy(), 1e-3 * fs.sigma_rest, np.full(n, np.inf), y.copy(),
                    sigma.copy(), np.zeros_like(want), got, np.empty(fs.S), Xs, E_try, alpha,
                    accepted, moved)
    assert (accepted == active).all() and (alpha[active] == 1.0).all()
    rows = np.isin(fs.curve_chain, np.flatnonzero(active))
    np.testing.assert_allclose(got[rows], want[rows], rtol=0, atol=1e-12 * np.abs(want).max())
    np.testing.assert_allclose(E_try[active], fs._chain_energies(want, Xs, np.empty(fs.S))[active],
                               rtol=1e-12)


@pytest.mark.parametrize("band", [1, 2, 7, 15])
def test_the_banded_solve_of_every_width_matches_a_dense_one(band):
    """The Cholesky compiled per band width (constant loop bounds) solves like a dense solve, on
    blocks shorter and longer than the band, and reports the first pivot that is not positive."""
    from splineskin.core.skin2d import banded

    rng = np.random.default_rng(band)
    solve = banded.cholesky_for(band)
    for n in (1, band, band + 1, 5 * band + 3):
        ab = np.zeros((band + 1, n), order="F")
        ab[:band] = rng.normal(size=(band, n)) * 0.3
        ab[band] = 2.0 + band
        for m in range(1, band + 1):          # entries outside the matrix stay zero
            ab[band - m, :m] = 0.0
        rhs = rng.normal(size=n)
        A = np.zeros((n, n))
        for j in range(n):                    # LAPACK's upper band layout: ab[b + i − j, j]
            for i in range(max(0, j - band), j + 1):
                A[i, j] = A[j, i] = ab[band + i - j, j]
        want = np.linalg.solve(A, rhs)
        got, work = rhs.copy(), ab.copy(order="F")
        assert solve(work, got, 0, n, np.empty(band + 1)) == 0
        np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-12)
        # a block inside a bigger matrix: columns lo:hi only
        big = np.zeros((band + 1, n + 4), order="F")
        big[:, 2:n + 2] = ab
        big[band, :2] = big[band, n + 2:] = 1.0
        r = np.concatenate([[7.0, 7.0], rhs, [7.0, 7.0]])
        assert solve(big, r, 2, n + 2, np.empty(band + 1)) == 0
        np.testing.assert_allclose(r[2:n + 2], want, rtol=1e-10, atol=1e-12)
        assert (r[:2] == 7.0).all() and (r[n + 2:] == 7.0).all()
    bad = np.zeros((band + 1, 4), order="F")
    bad[band] = [1.0, 1.0, -1.0, 1.0]
    assert solve(bad, np.ones(4), 0, 4, np.empty(band + 1)) == 3
