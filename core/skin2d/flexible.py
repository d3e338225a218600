"""Flexible solve: G1 and fixed-angle (A) joints exact, handle lengths free.

With the parameterisation of :mod:`splineskin.core.skin2d.constraints`, a G1/A joint's eliminated tangent slot is
``x_e = J + σ ρ (J − x_ref)`` with ``ρ`` the rest rotation and ``σ > 0`` a free length ratio. Every
constraint holds for any value of the unknowns (complex points as real pairs, plus one ``σ`` per
G1/A joint), so the flexible solve is an *unconstrained* nonlinear least-squares problem,
bilinear in (points, σ). We solve it by Gauss–Newton with Levenberg damping and a backtracking
line search, starting from the regular solution for the same transforms (``σ`` = rest ratio),
so the result depends only on the transforms — never on the drag history.

Speed: the unknowns are ordered along the chains (cyclic ones zig-zagged), so the normal matrix
``Jᵀ H J`` is banded with a small, fixed band. Each iteration assembles it from per-curve dense
blocks in one vectorised pass and factorises it with LAPACK's banded Cholesky — O(n · band²),
the symbolic structure (ordering, band, scatter indices) computed once here.
"""
from __future__ import annotations

import warnings

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from splineskin.core.errors import SplineSkinWarning
from splineskin.core.geometry.affine import complex_coefficients

#: Band width above which the sparse LU path is used instead of banded Cholesky.
MAX_BAND = 400
#: Converged when no control point moved by more than this fraction of the drawing's size
#: (3e-6: 0.003 px on a 1000-px drawing; the reference stopped at 1 unit).
STEP_TOL = 3e-6


class FlexibleResult:
    """Outcome of :meth:`SkinningOperator.solve_flexible`.

    points : (S,4,2) control points; iterations : Gauss–Newton steps taken; converged : bool;
    energy : final L2 misfit (same units as :meth:`SkinningOperator.energy`); energy_regular :
    misfit of the regular solution it started from. The two energies are computed on first
    access (one pass over the quadrature nodes), so the drag path does not pay for them.
    """

    def __init__(self, points, iterations, converged, partial, partial_regular, offset):
        self.points = points
        self.iterations = int(iterations)
        self.converged = bool(converged)
        self._partial, self._partial_regular, self._offset_fn = partial, partial_regular, offset
        self._offset = None

    def _c(self) -> float:
        if self._offset is None:
            self._offset = float(self._offset_fn())
        return self._offset

    @property
    def energy(self) -> float:
        return self._partial + self._c()

    @property
    def energy_regular(self) -> float:
        return self._partial_regular + self._c()


class FlexibleSolver:
    """Symbolic part of the flexible solve for one :class:`splineskin.core.skin2d.operator.SkinningOperator`."""

    def __init__(self, op):
        self.op = op
        p = op.param
        self.S = op.n_curves
        flex = np.flatnonzero(p.e_flex)
        self.flex = flex                     # indices into the eliminated list
        nf = len(flex)
        self.nf = nf
        self.rho = p.e_s[flex] / np.abs(p.e_s[flex]) if nf else np.zeros(0, complex)
        self.sigma_rest = np.abs(p.e_s[flex])
        self.n_real = 2 * p.n_vars + nf
        self._order_unknowns()
        local_vars, terms, e_of_slot = self._slot_terms()
        self._local_blocks(local_vars, terms, e_of_slot)
        self._band_structure()
        self.var_slot = p.first_slot_of_var()
        self.gram_inv = np.linalg.inv(op.gram)      # (S,4,4): per-curve unconstrained optimum
        self.scale = float(np.ptp(op.rest.reshape(-1, 2), axis=0).max()) or 1.0

    def _order_unknowns(self) -> None:
        """``perm``: real unknowns ordered along the chains (key = owning curve position)."""
        p, n, nf = self.op.param, self.op.param.n_vars, self.nf
        key = np.concatenate([np.repeat(p.var_pos, 2), p.e_pos[self.flex]])
        tie = np.concatenate([np.arange(2 * n), 2 * n + np.arange(nf)])
        order = np.lexsort((tie, key))
        self.perm = np.empty(self.n_real, dtype=np.int64)
        self.perm[order] = np.arange(self.n_real)   # unpermuted index -> banded index

    def _slot_terms(self):
        """Terms of each slot: (slot, kind, real index of the unknown's first component) with
        kind 0 = base var, 1 = J var, 2 = ref var, 3 = sigma; and the real unknowns each curve
        touches, in first-seen order. Returns (local_vars, terms, e_of_slot)."""
        p, S, n = self.op.param, self.S, self.op.param.n_vars
        e_of_slot = np.full(4 * S, -1, dtype=np.int64)
        e_of_slot[p.e_slot] = np.arange(len(p.e_slot))
        flex_of_e = np.full(len(p.e_slot), -1, dtype=np.int64)
        flex_of_e[self.flex] = np.arange(self.nf)
        self.flex_of_e = flex_of_e
        local_vars: list[list[int]] = [[] for _ in range(S)]
        terms = []

        def add(c, *ridx):
            lv = local_vars[c]
            lv.extend(r for r in ridx if r not in lv)

        for slot in range(4 * S):
            c = slot // 4
            e = e_of_slot[slot]
            if e < 0:
                if p.var[slot] >= 0:
                    v = 2 * p.var[slot]
                    add(c, v, v + 1)
                    terms.append((slot, 0, v))
                continue
            for kind, v in ((1, p.e_jvar[e]), (2, p.e_rvar[e])):
                if v >= 0:
                    add(c, 2 * v, 2 * v + 1)
                    terms.append((slot, kind, 2 * v))
            if flex_of_e[e] >= 0:
                r = 2 * n + flex_of_e[e]
                add(c, r)
                terms.append((slot, 3, r))
        return local_vars, terms, e_of_slot

    def _local_blocks(self, local_vars, terms, e_of_slot) -> None:
        """Local columns of each curve's (8 × NL) Jacobian block and where each term's partial
        derivatives go in it."""
        S = self.S
        NL = max(1, max(len(lv) for lv in local_vars))
        self.NL = NL
        gidx = np.full((S, NL), -1, dtype=np.int64)   # banded index of each local column
        col_of = {}
        for c, lv in enumerate(local_vars):
            for j, r in enumerate(lv):
                gidx[c, j] = self.perm[r]
                col_of[(c, r)] = j
        self.gidx = gidx
        t = np.array(terms, dtype=np.int64).reshape(-1, 3)
        self.t_slot, self.t_kind, self.t_real = t[:, 0], t[:, 1], t[:, 2]
        self.t_curve = self.t_slot // 4
        self.t_row = 2 * (self.t_slot % 4)          # row of the x component in the local block
        self.t_col = np.array([col_of[(c, r)] for c, r in zip(self.t_curve, self.t_real)],
                              dtype=np.int64)
        self.t_e = e_of_slot[self.t_slot]
        # d x/d(re), d y/d(re) (or d/dσ), then d x/d(im), d y/d(im) for complex unknowns.
        base = (self.t_curve * 8 + self.t_row) * NL + self.t_col
        self.t_complex = self.t_kind != 3
        cx = self.t_complex
        self.jl_index = np.concatenate([base, base + NL, base[cx] + 1, base[cx] + NL + 1])

    def _band_structure(self) -> None:
        """Banded scatter indices for the upper triangle of every per-curve block."""
        S, NL, gidx = self.S, self.NL, self.gidx
        gi = gidx[:, :, None]
        gj = gidx[:, None, :]
        valid = (gi >= 0) & (gj >= 0) & (gi <= gj)
        self.pair_sel = np.flatnonzero(valid.ravel())
        bi = np.broadcast_to(gi, (S, NL, NL)).ravel()[self.pair_sel]
        bj = np.broadcast_to(gj, (S, NL, NL)).ravel()[self.pair_sel]
        self.band = int((bj - bi).max()) if len(bi) else 0
        self.pair_i, self.pair_j = bi, bj
        self.banded = self.band <= MAX_BAND
        self.band_index = (self.band + bi - bj) * self.n_real + bj
        gl = np.broadcast_to(gidx, (S, NL)).ravel()
        self.vec_sel = np.flatnonzero(gl >= 0)
        self.vec_index = gl[self.vec_sel]

    # -- state <-> slots ----------------------------------------------------------------
    def _similarities(self, sigma):
        s = self.op.param.e_s.copy()
        if self.nf:
            s[self.flex] = sigma * self.rho
        return s

    def _energy(self, x, Xs):
        """Σ_c (X−X*)ᴴ Gram_c (X−X*): the misfit up to a constant, in a form that keeps its
        precision (xᴴGx − 2Re xᴴr cancels catastrophically: 1e10 − 1e10 for a 0.1 misfit)."""
        D = x.reshape(-1, 4) - Xs
        GD = np.matmul(self.op.gram, D[:, :, None])[:, :, 0]
        return float(np.real(np.sum(np.conj(D) * GD)))

    def _assemble(self, y, sigma, x, Xs, lam):
        """Normal matrix (banded or sparse) and gradient of E at (y, σ)."""
        p = self.op.param
        S, NL = self.S, self.NL
        s = self._similarities(sigma)
        e = self.t_e
        coef = np.ones(len(self.t_slot), dtype=np.complex128)
        kind = self.t_kind
        m1, m2, m3 = kind == 1, kind == 2, kind == 3
        coef[m1] = 1.0 + s[e[m1]]
        coef[m2] = -s[e[m2]]
        if m3.any():
            e3 = e[m3]
            J = np.where(p.e_jvar[e3] >= 0, y[np.maximum(p.e_jvar[e3], 0)], p.e_jconst[e3])
            R = np.where(p.e_rvar[e3] >= 0, y[np.maximum(p.e_rvar[e3], 0)], p.e_rconst[e3])
            coef[m3] = self.rho[self.flex_of_e[e3]] * (J - R)
        cx = self.t_complex
        val = np.concatenate([coef.real, coef.imag, -coef.imag[cx], coef.real[cx]])
        Jl = np.bincount(self.jl_index, weights=val, minlength=S * 8 * NL).reshape(S, 8, NL)
        X = x.reshape(S, 4)
        gram = self.op.gram
        resid = np.matmul(gram, (X - Xs)[:, :, None])[:, :, 0]    # (S,4) complex, = ½ ∂E/∂x̄
        # H = Gram ⊗ I2: the x rows and the y rows of the local Jacobian decouple.
        Jx, Jy = Jl[:, 0::2], Jl[:, 1::2]                          # (S,4,NL)
        JxT, JyT = Jx.transpose(0, 2, 1), Jy.transpose(0, 2, 1)
        Nc = np.matmul(JxT, np.matmul(gram, Jx)) + np.matmul(JyT, np.matmul(gram, Jy))
        gc = (np.matmul(JxT, resid.real[:, :, None]) + np.matmul(JyT, resid.imag[:, :, None]))[:, :, 0]
        g = np.bincount(self.vec_index, weights=gc.ravel()[self.vec_sel], minlength=self.n_real)
        vals = Nc.ravel()[self.pair_sel]
        if self.banded:
            ab = np.bincount(self.band_index, weights=vals,
                             minlength=(self.band + 1) * self.n_real).reshape(self.band + 1, self.n_real)
            diag = ab[self.band]                       # the main diagonal is the last band row
            diag += lam * diag + 1e-14 * diag.max(initial=1.0)
            return ab, g
        diag = np.bincount(self.pair_i[self.pair_i == self.pair_j],
                           weights=vals[self.pair_i == self.pair_j], minlength=self.n_real)
        damp = lam * diag + 1e-14 * diag.max(initial=1.0)
        off = self.pair_i != self.pair_j
        N = sp.coo_matrix((np.concatenate([vals, vals[off], damp]),
                           (np.concatenate([self.pair_i, self.pair_j[off], np.arange(self.n_real)]),
                            np.concatenate([self.pair_j, self.pair_i[off], np.arange(self.n_real)]))),
                          shape=(self.n_real, self.n_real)).tocsc()
        return N, g

    def _step(self, A, g):
        if self.banded:
            return sla.solveh_banded(A, -g, lower=False, check_finite=False)
        return spla.splu(A).solve(-g)

    def solve(self, T, *, tol=1e-9, max_iter=30):

        op = self.op
        p = op.param
        Rc = (op.R @ complex_coefficients(T)).reshape(-1, 4)
        Xs = np.matmul(self.gram_inv, Rc[:, :, None])[:, :, 0]      # (S,4) unconstrained fit
        x = op.slots_complex(T)
        e_reg = self._energy(x, Xs)
        if self.nf == 0:
            pts = x.view(np.float64).reshape(-1, 4, 2).copy()
            return FlexibleResult(pts, 0, True, e_reg, e_reg, lambda: self._misfit_offset(T, Xs))
        y = x[self.var_slot]
        sigma = self.sigma_rest.copy()
        sigma_min = 1e-3 * self.sigma_rest
        E = e_reg
        lam = 1e-9
        converged = False
        it = 0
        for it in range(1, max_iter + 1):
            A, g = self._assemble(y, sigma, x, Xs, lam)
            try:
                d = self._step(A, g)
            except (np.linalg.LinAlgError, RuntimeError, ValueError):
                lam = max(lam * 100.0, 1e-6)   # not positive definite: damp harder
                continue
            d = d[self.perm]                          # banded order -> unknown order
            dy = d[0:2 * p.n_vars:2] + 1j * d[1:2 * p.n_vars:2]
            ds = d[2 * p.n_vars:]
            alpha = 1.0
            neg = sigma + ds < sigma_min
            if neg.any():  # keep every length ratio positive (the tangent must not flip)
                alpha = min(1.0, 0.9 * float(np.min((sigma[neg] - sigma_min[neg]) / -ds[neg])))
            accepted = False
            for _ in range(12):
                y_new = y + alpha * dy
                s_new = sigma + alpha * ds
                x_new = p.slots(y_new, self._similarities(s_new))
                E_new = self._energy(x_new, Xs)
                if E_new <= E:
                    accepted = True
                    break
                alpha *= 0.5
            if not accepted:
                lam = max(lam * 100.0, 1e-6)
                if lam > 1e6:
                    converged = True  # no descent direction left: a stationary point
                    break
                continue
            step = float(np.abs(x_new - x).max()) / self.scale   # largest control-point move
            decrease = E - E_new
            y, sigma, x, E = y_new, s_new, x_new, E_new
            lam = max(lam * 0.1, 1e-12)
            if step < STEP_TOL or decrease <= tol * E:
                converged = True
                break
        pts = x.view(np.float64).reshape(-1, 4, 2).copy()
        if not converged:
            warnings.warn(f"flexible solve stopped after {it} iterations without converging; "
                          "returning the best iterate", SplineSkinWarning)
        return FlexibleResult(pts, it, converged, E, e_reg, lambda: self._misfit_offset(T, Xs))

    def _misfit_offset(self, T, Xs):
        """L2 misfit of the unconstrained per-curve fit X*: E(X) = (X−X*)ᴴG(X−X*) + E(X*)."""
        return self.op.energy(Xs.view(np.float64).reshape(-1, 4, 2), T)
