"""Flexible solve: G1 and fixed-angle (A) joints exact, handle lengths free.

With the parameterisation of :mod:`splineskin.core.skin2d.constraints`, a G1/A joint's eliminated tangent slot is
``x_e = J + σ ρ (J − x_ref)`` with ``ρ`` the rest rotation and ``σ > 0`` a free length ratio. Every
constraint holds for any value of the unknowns (complex points as real pairs, plus one ``σ`` per
G1/A joint), so the flexible solve is an *unconstrained* nonlinear least-squares problem,
bilinear in (points, σ). We solve it by Gauss–Newton with Levenberg damping and a backtracking
line search, starting from the regular solution for the same transforms (``σ`` = rest ratio),
so the result depends only on the transforms — never on the drag history.

Speed: the unknowns are ordered along the chains (cyclic ones zig-zagged), each keyed by the
last chain position of the curves that touch it, so the normal matrix ``Jᵀ H J`` is banded with
a small, fixed band (~13–19). Each iteration assembles it from per-curve blocks in one vectorised
pass — the blocks in complex form, ``Cᴴ Gram C`` with ``C`` a curve's complex slot
coefficients, from one batched real product — and factorises it with LAPACK's banded Cholesky:
O(n · band²), the symbolic structure (ordering, band, gather and scatter indices) computed once
here. Complex numbers: a complex unknown ``u`` enters a slot as ``c u``; its real and imaginary
parts' normal entries are the real and imaginary parts of ``Cᴴ Gram C`` (H = Gram ⊗ I2).
"""
from __future__ import annotations

import warnings

import numpy as np
from scipy.linalg.lapack import dpbsv as _pbsv
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from splineskin.core.errors import SplineSkinWarning
from splineskin.core.geometry.affine import complex_coefficients
from splineskin.core.skin2d.constraints import chain_positions

#: Curves per assembly chunk: a chunk's per-curve blocks stay in cache (the whole page's do not,
#: which made the assembly grow faster than the curve count).
CHUNK = 1024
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
        local_vars, terms, e_of_slot = self._slot_terms()
        self._order_unknowns(local_vars)
        self._local_blocks(local_vars, terms, e_of_slot)
        self._band_structure()
        self.var_slot = p.first_slot_of_var()
        self.gram_inv = np.linalg.inv(op.gram)      # (S,4,4): per-curve unconstrained optimum
        self.scale = float(np.ptp(op.rest.reshape(-1, 2), axis=0).max()) or 1.0

    def _order_unknowns(self, local_vars) -> None:
        """``perm``: real unknowns ordered along the chains (unpermuted index -> banded index).

        Each unknown's key is the *last* chain position (cyclic chains zig-zagged, see
        :func:`~splineskin.core.skin2d.constraints.chain_positions`) of the curves that touch it,
        so a joint's point, its free length ratio and the tangent handle its eliminated slot
        refers to share one key, and a curve touches the keys of its own position and the next
        one only: the band is about two joints' unknowns (~9) on open chains and three (~14) on
        zig-zagged cyclic ones, instead of ~26 when keyed by the owning curve.
        """
        pos = chain_positions(self.op.offsets, self.op.closed)
        counts = np.array([len(lv) for lv in local_vars], dtype=np.int64)
        touched = np.fromiter((r for lv in local_vars for r in lv), dtype=np.int64,
                              count=int(counts.sum()))
        at = np.repeat(pos, counts)
        key = np.full(self.n_real, -1, dtype=np.int64)
        np.maximum.at(key, touched, at)
        first = np.full(self.n_real, np.iinfo(np.int64).max, dtype=np.int64)
        np.minimum.at(first, touched, at)
        order = np.lexsort((np.arange(self.n_real), first, key))
        self.perm = np.empty(self.n_real, dtype=np.int64)
        self.perm[order] = np.arange(self.n_real)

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
        """Complex local columns of each curve and where each term's coefficient goes.

        A curve's slots are ``x = C u`` with ``C`` (4 × NC) complex and ``u`` its local unknowns:
        complex variables, and length ratios σ (real unknowns with a complex coefficient).
        Column ``NC`` of the per-curve block is reserved for the misfit ``X − X*``, so one
        batched product gives the normal matrix and the gradient together (see
        :meth:`_assemble`).
        """
        S, n = self.S, self.op.param.n_vars
        t = np.array(terms, dtype=np.int64).reshape(-1, 3)
        t_slot, t_kind, t_real = t[:, 0], t[:, 1], t[:, 2]
        t_curve = t_slot // 4
        # local unknown id: the complex variable's first real index, or σ's real index
        cols: list[dict] = [{} for _ in range(S)]
        t_col = np.empty(len(t), dtype=np.int64)
        for i, (c, r) in enumerate(zip(t_curve.tolist(), t_real.tolist())):
            t_col[i] = cols[c].setdefault(r, len(cols[c]))
        NC = max(1, max(len(cc) for cc in cols))
        self.NC = NC
        W = NC + 1                                          # with the misfit column
        ucol = np.full((S, NC), -1, dtype=np.int64)         # unpermuted real index of each column
        for c, cc in enumerate(cols):
            for r, j in cc.items():
                ucol[c, j] = r
        self.ucol = ucol
        e = e_of_slot[t_slot]
        self.t_e = e
        self.t_kind = t_kind
        self.t_ridx = (t_curve * 4 + t_slot % 4) * 2 * W + t_col   # flat index into (S,4,2W)
        self.unique_terms = len(np.unique(self.t_ridx)) == len(self.t_ridx)
        # coefficient kinds: 0 = 1, 1 = 1 + s_e, 2 = −s_e, 3 = ρ (J − R) (σ's column)
        self.k1 = np.flatnonzero(t_kind == 1)
        self.k2 = np.flatnonzero(t_kind == 2)
        self.k3 = np.flatnonzero(t_kind == 3)
        self.coef0 = np.where(t_kind == 0, 1.0 + 0j, 0j)
        # variable coefficients only where s is the free σ ρ: constant C1 ones are folded in
        s_rest = self.op.param.e_s
        self.coef0[self.k1] = 1.0 + s_rest[e[self.k1]]
        self.coef0[self.k2] = -s_rest[e[self.k2]]
        fe = self.flex_of_e
        self.k1 = self.k1[fe[e[self.k1]] >= 0]
        self.k2 = self.k2[fe[e[self.k2]] >= 0]
        self.coef0[self.k1] = 1.0
        self.coef0[self.k2] = 0.0
        self.k1_f = fe[e[self.k1]]
        self.k2_f = fe[e[self.k2]]
        p = self.op.param
        e3 = e[self.k3]
        self.k3_f = fe[e3]
        self.k3_j, self.k3_r = p.e_jvar[e3], p.e_rvar[e3]
        self.k3_jc = np.where(self.k3_j >= 0, 0j, p.e_jconst[e3])
        self.k3_rc = np.where(self.k3_r >= 0, 0j, p.e_rconst[e3])
        self.k3_jm, self.k3_rm = self.k3_j >= 0, self.k3_r >= 0
        self.k3_j, self.k3_r = np.maximum(self.k3_j, 0), np.maximum(self.k3_r, 0)
        self.n_complex_real = 2 * n

    def _band_structure(self) -> None:
        """Banded scatter indices of every curve's real unknowns (upper triangle) and of the
        gradient, as gathers from the per-curve complex block ``Wc = Cᴴ Gram C``.

        A real unknown is ``(column a, φ)`` with ``φ = 1`` (real part, or σ) or ``i`` (imaginary
        part); its entry with ``(b, ψ)`` is ``Re(conj φ ψ Wc[a,b])``: ``Re Wc[a,b]`` for equal
        parts, ``Im Wc[a,b]`` for (i, 1) and ``Im Wc[b,a]`` for (1, i) (Wc is Hermitian).
        """
        S, NC, n2 = self.S, self.NC, self.n_complex_real
        W = NC + 1
        uc = self.ucol
        is_cx = (uc >= 0) & (uc < n2)
        # real unknowns of each curve: (S, 2NC) = columns' real part / σ, then imaginary parts
        ureal = np.concatenate([uc, np.where(is_cx, uc + 1, -1)], axis=1)
        part = np.concatenate([np.zeros((S, NC), np.int64), np.ones((S, NC), np.int64)], axis=1)
        colj = np.concatenate([np.arange(NC), np.arange(NC)])
        g_of = np.where(ureal >= 0, self.perm[np.maximum(ureal, 0)], -1)      # banded index
        NR = 2 * NC
        gi = np.broadcast_to(g_of[:, :, None], (S, NR, NR))
        gj = np.broadcast_to(g_of[:, None, :], (S, NR, NR))
        valid = (gi >= 0) & (gj >= 0) & (gi <= gj)
        cc, pi, pj = np.nonzero(valid)
        bi, bj = g_of[cc, pi], g_of[cc, pj]
        a, b = colj[pi], colj[pj]
        fa, fb = part[cc, pi], part[cc, pj]
        re_src = (cc * W + a) * W + b
        im_ab = S * W * W + (cc * W + a) * W + b
        im_ba = S * W * W + (cc * W + b) * W + a
        self.pair_src = np.where(fa == fb, re_src, np.where(fa == 1, im_ab, im_ba))
        self.band = int((bj - bi).max()) if len(bi) else 0
        self.pair_i, self.pair_j = bi, bj
        self.banded = self.band <= MAX_BAND
        self.band_index = (self.band + bi - bj) * self.n_real + bj
        cv, pv = np.nonzero(g_of >= 0)
        av = colj[pv]
        vec_src = np.where(part[cv, pv] == 0, (cv * W + av) * W + NC,
                           S * W * W + (cv * W + av) * W + NC)
        self.vec_index = g_of[cv, pv]
        # per chunk of curves: its pairs and gradient entries (both sorted by curve) and their
        # sources in the chunk's own (2, Sc, W, W) block array
        self.chunks = []
        for c0 in range(0, S, CHUNK):
            c1 = min(S, c0 + CHUNK)
            p0, p1 = np.searchsorted(cc, [c0, c1])
            v0, v1 = np.searchsorted(cv, [c0, c1])

            def local(src, c0=c0, c1=c1):
                part_, rest = np.divmod(src, S * W * W)
                return part_ * ((c1 - c0) * W * W) + rest - c0 * W * W

            self.chunks.append((c0, c1, p0, p1, local(self.pair_src[p0:p1]), v0, v1,
                                local(vec_src[v0:v1])))

    # -- state <-> slots ----------------------------------------------------------------
    def _similarities(self, sigma):
        s = self.op.param.e_s.copy()
        if self.nf:
            s[self.flex] = sigma * self.rho
        return s

    def _energy(self, x, Xs):
        """Σ_c (X−X*)ᴴ Gram_c (X−X*): the misfit up to a constant, in a form that keeps its
        precision (xᴴGx − 2Re xᴴr cancels catastrophically: 1e10 − 1e10 for a 0.1 misfit)."""
        D = (x.reshape(-1, 4) - Xs).view(np.float64).reshape(-1, 4, 2)   # x and y columns
        return float(np.vdot(D, np.matmul(self.op.gram, D)))

    def _assemble(self, y, sigma, x, Xs, lam):
        """Normal matrix (banded or sparse) and gradient of E at (y, σ).

        Per curve, ``P = [C | X − X*]`` (4 × NC+1 complex, stored as its real parts then its
        imaginary parts: 4 × 2NC+2 real) and one batched real product ``Q = Pᵀ Gram P``;
        ``Re``/``Im`` of ``Cᴴ Gram C`` are sums of Q's blocks (H = Gram ⊗ I2: x and y
        decouple), and its last column is ``Cᴴ Gram (X − X*)``, the gradient. Then two gathers
        and one scatter into the band. Done by chunks of :data:`CHUNK` curves (cache-sized).
        Cost: O(S) with ~40 numpy calls per chunk.
        """
        S, NC = self.S, self.NC
        W = NC + 1
        coef = self.coef0.copy()
        if self.nf:
            s = sigma * self.rho
            coef[self.k1] += s[self.k1_f]
            coef[self.k2] -= s[self.k2_f]
            J = np.where(self.k3_jm, y[self.k3_j], self.k3_jc)
            R = np.where(self.k3_rm, y[self.k3_r], self.k3_rc)
            coef[self.k3] = self.rho[self.k3_f] * (J - R)
        # real layout: per curve 4 × 2W, the real parts of the W columns, then their imaginary
        # parts (the last column of each half: the misfit X − X*)
        Pr = np.zeros((S, 4, 2 * W))
        flat = Pr.reshape(-1)
        if self.unique_terms:
            flat[self.t_ridx] = coef.real
            flat[self.t_ridx + W] = coef.imag
        else:
            flat += np.bincount(self.t_ridx, coef.real, minlength=flat.size)
            flat += np.bincount(self.t_ridx + W, coef.imag, minlength=flat.size)
        D = x.reshape(S, 4) - Xs
        Pr[:, :, NC] = D.real
        Pr[:, :, W + NC] = D.imag
        gram = self.op.gram
        vals = np.empty(len(self.pair_src))
        gvals = np.empty(len(self.vec_index))
        for c0, c1, p0, p1, psrc, v0, v1, vsrc in self.chunks:
            Pc = Pr[c0:c1]
            Q = np.matmul(np.ascontiguousarray(Pc.transpose(0, 2, 1)), np.matmul(gram[c0:c1], Pc))
            V = np.empty((2, c1 - c0, W, W))
            np.add(Q[:, :W, :W], Q[:, W:, W:], out=V[0])           # Re Cᴴ G C
            np.subtract(Q[:, :W, W:], Q[:, W:, :W], out=V[1])      # Im Cᴴ G C
            V = V.reshape(-1)
            vals[p0:p1] = V[psrc]
            gvals[v0:v1] = V[vsrc]
        g = np.bincount(self.vec_index, weights=gvals, minlength=self.n_real)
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
        """Gauss–Newton step ``−N⁻¹ g`` in banded order. The banded ``A`` is freshly assembled
        for this step, so LAPACK factorises it in place (no copy)."""
        if self.banded:
            _, d, info = _pbsv(A, -g, lower=0, overwrite_ab=1, overwrite_b=1)
            if info != 0:
                raise np.linalg.LinAlgError(f"normal matrix not positive definite (info {info})")
            return d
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
