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


# -- the normal equations against an independent reference -----------------------------------
def _reference_normal(fs, y, sigma, Xs):
    """(N, g) of the Gauss–Newton model in the *unpermuted* unknowns, built without the solver's
    block structure: the Jacobian column by column from differences of ``param.slots`` (exact up
    to rounding: the slots are affine in each unknown), H = Gram ⊗ I2 per curve."""
    import scipy.sparse as sp

    p, n2 = fs.op.param, 2 * fs.op.param.n_vars
    base = p.slots(y, fs._similarities(sigma))
    rows, cols, vals = [], [], []
    for k in range(fs.n_real):
        if k < n2:
            dy = np.zeros_like(y)
            dy[k // 2] = 1.0 if k % 2 == 0 else 1j
            col = p.slots(y + dy, fs._similarities(sigma)) - base
        else:
            ds = np.zeros_like(sigma)
            ds[k - n2] = 1.0
            col = p.slots(y, fs._similarities(sigma + ds)) - base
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
    x = op.param.slots(y, fs._similarities(sigma))
    ab, g = fs._assemble(y, sigma, x, Xs, 0.0)
    N_ref, g_ref = _reference_normal(fs, y, sigma, Xs)
    N = _banded_to_dense(fs, ab)
    scale = np.abs(N_ref).max()
    np.fill_diagonal(N, np.diag(N) - 1e-14 * np.diag(N).max())  # the solver's tiny regulariser
    np.testing.assert_allclose(N, N_ref, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(g[fs.perm], g_ref, rtol=0, atol=1e-12 * np.abs(g_ref).max())
    # the banded step solves the reference system
    d = fs._step(ab, g)[fs.perm]
    assert np.abs(N_ref @ d + g_ref).max() <= 1e-9 * np.abs(g_ref).max()


def test_assembly_is_the_same_by_chunks_and_with_repeated_terms(art, monkeypatch):
    """Chunks of 3 curves (every chunk boundary inside a chain) and the scatter path for
    repeated terms give the same normal matrix and gradient as the default path."""
    from splineskin.core.skin2d import flexible

    rest, offsets, closed = art
    field = field_for("bbw", rest)
    T = random_transforms(len(field.handles), seed=4, scale=0.5, shift=20)
    joints = _mixed_joints(offsets, closed)

    def assembled():
        op = skinning.precompute(rest, offsets, closed, joints, field)
        fs = flexible.FlexibleSolver(op)
        x = op.slots_complex(T)
        Xs = x.reshape(-1, 4) * 0.99
        return fs, fs._assemble(x[fs.var_slot], fs.sigma_rest * 1.2, x, Xs, 1e-3)

    fs, (ab, g) = assembled()
    monkeypatch.setattr(flexible, "CHUNK", 3)
    fs3, (ab3, g3) = assembled()
    assert len(fs3.chunks) > 5
    fs3.unique_terms = False
    ab4, g4 = fs3._assemble(*(a for a in (fs3.op.slots_complex(T)[fs3.var_slot],
                                          fs3.sigma_rest * 1.2, fs3.op.slots_complex(T),
                                          fs3.op.slots_complex(T).reshape(-1, 4) * 0.99, 1e-3)))
    for other, og in ((ab3, g3), (ab4, g4)):
        np.testing.assert_allclose(other, ab, rtol=0, atol=1e-12 * np.abs(ab).max())
        np.testing.assert_allclose(og, g, rtol=0, atol=1e-12 * np.abs(g).max())
