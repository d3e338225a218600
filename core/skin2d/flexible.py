"""Flexible solve: G1 and fixed-angle (A) joints exact, handle lengths free.

With the parameterisation of :mod:`splineskin.core.skin2d.constraints`, a G1/A joint's eliminated tangent slot is
``x_e = J + σ ρ (J − x_ref)`` with ``ρ`` the rest rotation and ``σ > 0`` a free length ratio. Every
constraint holds for any value of the unknowns (complex points as real pairs, plus one ``σ`` per
G1/A joint), so the flexible solve is an *unconstrained* nonlinear least-squares problem,
bilinear in (points, σ). We solve it by Gauss–Newton with Levenberg damping and a backtracking
line search, starting from the regular solution for the same transforms (``σ`` = rest ratio),
so the result depends only on the transforms — never on the drag history. A ratio that reaches
its bound (1/1000 of the rest length) is projected onto it and held while the gradient pushes
it further down.

Chains (splines) share no unknown and the misfit is a sum over curves, so the problem is one
independent problem per chain: each chain has its own damping, line search and stopping rule
(its result does not depend on the rest of the drawing), and a chain that has converged leaves
the assembly and the factorisation — the work of a round shrinks as chains settle. Chains
without a free ratio are linear: the regular solution is already their optimum.

Speed: the unknowns are ordered along the chains (cyclic ones zig-zagged), each keyed by the
last chain position of the curves that touch it, so the normal matrix ``Jᵀ H J`` is banded with
a small, fixed band (~13–19), and the columns of any set of whole chains side by side are again
such a banded matrix. Each round assembles it from the moving chains' curves and factorises it
with compiled loops (:mod:`~splineskin.core.skin2d.banded`): O(unknowns · band²).
"""
from __future__ import annotations

import threading
import warnings

import numpy as np
from splineskin.core.errors import SplineSkinWarning
from splineskin.core.parallel import in_halves
from splineskin.core.geometry.affine import complex_coefficients
from splineskin.core.skin2d.constraints import chain_positions

#: Converged when no control point moved by more than this fraction of the drawing's size
#: (3e-6: 0.003 px on a 1000-px drawing; the reference stopped at 1 unit).
STEP_TOL = 3e-6
#: A chain whose full step moved at most this fraction of its previous full step converges
#: fast enough that a move below STEP_TOL / FAST_RATE leaves less than STEP_TOL to go.
FAST_RATE = 0.1
#: Trial points of a line search at most (α = 1, ½, … 1/2048).
HALVINGS = 12
#: Columns (curves, for the line search) from which a round's chains are shared between two threads (the compiled kernels
#: release the GIL; chains share no unknown, so each thread writes its own columns). Below it
#: the hand-off (~0.1 ms) costs more than it saves.
SPLIT_COLUMNS = 4000


class FlexibleResult:
    """Outcome of :meth:`SkinningOperator.solve_flexible`.

    points : (S,4,2) control points; iterations : Gauss–Newton rounds taken (the most any chain
    took); converged : bool; full_steps : the work done, in steps of the whole system (the
    unknowns of every round's moving chains, over all unknowns); energy : final L2 misfit (same
    units as :meth:`SkinningOperator.energy`); energy_regular : misfit of the regular solution
    it started from. The two energies are computed on first access (one pass over the
    quadrature nodes), so the drag path does not pay for them.
    """

    def __init__(self, points, iterations, converged, partial, partial_regular, offset,
                 full_steps=0.0):
        self.points = points
        self.iterations = int(iterations)
        self.converged = bool(converged)
        self.full_steps = float(full_steps)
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


class _ActiveSets:
    """Index sets of the chains still moving (see :meth:`FlexibleSolver._active_sets`)."""

    __slots__ = ("curves", "cols", "re", "sig", "vars", "sigmas", "curve_ch", "col_ch", "var_ch",
                 "sig_ch", "chains", "curve_start", "col_start", "var_start", "sig_start")


class FlexibleSolver:
    """Symbolic part of the flexible solve for one :class:`splineskin.core.skin2d.operator.SkinningOperator`."""

    def __init__(self, op):
        # imported here: numba (~0.5 s) loads only for a flexible solve, never for a regular one
        from splineskin.core.skin2d import banded
        self._kernels = banded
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
        self._band_structure(*self._local_blocks(terms, e_of_slot))
        self._steps = self._kernels.chain_steps_for(self.band)   # compiled on first call
        self.var_slot = p.first_slot_of_var()
        self._chains()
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
        self.e_of_slot = e_of_slot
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

    def _local_blocks(self, terms, e_of_slot) -> tuple:
        """Each term's slot, kind and unknown, and how its coefficient is computed: sets the
        complex table ``t_cx`` and returns the integer columns (slot, real index of the
        unknown, kind, free ratio or −1, J and R variables of a ratio's term or −1), (T,) each.

        A curve's slots are ``x = C u`` with ``C`` (4 × its unknowns) complex: complex
        variables, and length ratios σ (real unknowns with a complex coefficient). Coefficient
        kinds: 0 = 1 (a base variable), 1 = 1 + s_e (a joint's point), 2 = −s_e (the reference
        point), 3 = ρ (J − R) (σ); only the terms where ``s_e = σ ρ`` is free change per step.
        """
        t = np.array(terms, dtype=np.int64).reshape(-1, 3)
        t_slot, t_kind, t_real = t[:, 0], t[:, 1], t[:, 2]
        e = e_of_slot[t_slot]
        fe = self.flex_of_e
        p = self.op.param
        # per eliminated slot, padded with one entry that terms without one (e = −1) pick
        def of_e(a, fill):
            return np.concatenate([a, np.array([fill], dtype=a.dtype)])[e]

        k3 = t_kind == 3
        t_flex = np.where(t_kind == 0, -1, of_e(fe, -1))
        # constant coefficients (base variables, and the rest similarity of C1 joints)
        s_rest = of_e(p.e_s, 0j)
        coef0 = np.where(t_kind == 1, 1.0 + s_rest, np.where(t_kind == 2, -s_rest, 1.0 + 0j))
        self.t_cx = np.stack([coef0, np.where(k3, of_e(p.e_jconst, 0j), 0j),
                              np.where(k3, of_e(p.e_rconst, 0j), 0j)], axis=1)
        return (t_slot, t_real, t_kind, t_flex, np.where(k3, of_e(p.e_jvar, -1), -1),
                np.where(k3, of_e(p.e_rvar, -1), -1))

    def _band_structure(self, t_slot, t_real, t_kind, t_flex, t_jvar, t_rvar) -> None:
        """Per-term data of the compiled assembly (:mod:`~splineskin.core.skin2d.banded`):
        banded indices of each term's unknown (real part or σ; imaginary part or −1), its slot
        within the curve, the curves' term ranges, and the band — the widest spread of banded
        indices one curve touches (structurally small: a curve touches the unknowns of its own
        chain position and the next one)."""
        t_curve = t_slot // 4
        t_a = self.perm[t_real]
        t_b = np.where(t_kind == 3, -1, self.perm[np.minimum(t_real + 1, self.n_real - 1)])
        self.t_int = np.ascontiguousarray(np.stack(
            [t_slot % 4, t_a, t_b, t_kind, t_flex, t_jvar, t_rvar], axis=1).astype(np.int64))
        self.term_start = np.searchsorted(t_curve, np.arange(self.S + 1)).astype(np.int64)
        both = np.concatenate([t_a, t_b[t_b >= 0]])
        owner = np.concatenate([t_curve, t_curve[t_b >= 0]])
        hi = np.full(self.S, -1, dtype=np.int64)
        lo = np.full(self.S, np.iinfo(np.int64).max, dtype=np.int64)
        np.maximum.at(hi, owner, both)
        np.minimum.at(lo, owner, both)
        has = hi >= 0
        self.band = int((hi[has] - lo[has]).max()) if has.any() else 0
        self.all_curves = np.arange(self.S, dtype=np.int64)
        self.all_columns = np.arange(self.n_real, dtype=np.int64)
        self._tls = threading.local()

    def _chains(self) -> None:
        """Which chain (spline) each curve, slot, variable, length ratio and banded unknown
        belongs to. Chains share no unknown and the energy is a sum over curves, so the flexible
        problem is one independent problem per chain (:meth:`solve`)."""
        op, p = self.op, self.op.param
        self.n_chains = len(op.offsets) - 1
        self.curve_chain = np.repeat(np.arange(self.n_chains), np.diff(op.offsets))
        self.slot_chain = np.repeat(self.curve_chain, 4)
        self.var_chain = self.slot_chain[self.var_slot]
        self.sigma_chain = self.slot_chain[p.e_slot[self.flex]]
        real_chain = np.concatenate([np.repeat(self.var_chain, 2), self.sigma_chain])
        self.chain_b = np.empty(self.n_real, dtype=np.int64)
        self.chain_b[self.perm] = real_chain                  # chain of each banded unknown
        self.sigma_b = self.perm[2 * p.n_vars + np.arange(self.nf)]   # banded index of each σ
        self.iperm = np.argsort(self.perm)                    # banded index -> unknown
        # a variable's imaginary part follows its real part in banded order (same key)
        if p.n_vars and not np.array_equal(self.perm[1:2 * p.n_vars:2], self.perm[0:2 * p.n_vars:2] + 1):
            raise AssertionError("real and imaginary parts of a variable are not adjacent")
        self.nv2 = 2 * p.n_vars
        # a chain without a free length ratio is linear: its regular solution is its optimum
        self.chain_flexible = np.bincount(self.sigma_chain, minlength=self.n_chains) > 0
        self._chain_counts = tuple(np.bincount(of, minlength=self.n_chains) for of in (
            self.curve_chain, self.chain_b, self.var_chain, self.sigma_chain))

    def _system(self, y, sigma, x, Xs, lam, curves=None, cols=None, hold=None, solve=False):
        """The damped normal matrix and gradient of E at (y, σ) in banded order, as the solve
        makes them (:meth:`_chain_steps`), for tests and benchmarks: (ab in LAPACK's upper band
        layout, Fortran order — with ``solve`` its Cholesky factor —, g, and with ``solve`` the
        step d = −N⁻¹ g, else zeros). ``lam``: the Levenberg factor, a number or one per column.
        ``ab`` is this thread's workspace: valid until the next call.

        ``curves``, ``cols``: the curves and the (sorted) banded unknowns of some whole chains,
        their columns side by side (chains share no unknown, so that is the same banded system
        restricted to them); None: all. ``hold``: length ratios (indices) at their lower bound;
        those the gradient pushes further down are held — their row and column become the
        identity's, gradient 0 — so the step moves the other unknowns only (a projected,
        active-set step).
        """
        if curves is None:
            curves, cols = self.all_curves, self.all_columns
        at_bound = np.zeros(self.n_real, dtype=bool)
        if hold is not None:
            at_bound[self.sigma_b[hold]] = True
        ab, g, d, status = self._chain_steps(
            y, sigma, x, Xs, np.broadcast_to(lam, len(cols)), curves,
            self._starts(self.curve_chain[curves]), cols, self._starts(self.chain_b[cols]),
            at_bound[cols], solve)
        if status.any():
            raise np.linalg.LinAlgError("normal matrix not positive definite")
        return ab, g, d

    @staticmethod
    def _starts(chain_of) -> np.ndarray:
        """Where each chain's run starts in a list sorted by chain, and its end: (runs+1,)."""
        return np.append(np.flatnonzero(np.diff(chain_of, prepend=-1)), len(chain_of))

    def _chain_steps(self, y, sigma, x, Xs, lam, curves, curve_start, cols, col_start, hold,
                     solve=True):
        """The Gauss–Newton step of the chains whose curves and (sorted) banded unknowns are
        ``curves``, ``cols`` (chain runs at ``curve_start``, ``col_start``), each chain's
        system made and solved while in cache
        (:func:`~splineskin.core.skin2d.banded.chain_steps`). Returns (band matrix, gradient,
        step, per-chain status: 0 or a failed pivot)."""
        work = self._workspace()
        n = len(cols)
        col = work.col
        col[cols] = np.arange(n)
        ab = work.ab[:, :n]
        g, d = np.empty(n), np.zeros(n)
        lam = np.ascontiguousarray(lam, dtype=np.float64)
        hold = np.ascontiguousarray(hold)
        xs = x.reshape(self.S, 4)

        def run(lo, hi):            # chains lo:hi (their columns are theirs alone)
            return self._steps(
                self.t_int, self.t_cx, self.term_start, curves, curve_start[lo:hi + 1], col,
                col_start[lo:hi + 1], y, sigma, self.rho, xs, Xs, self.op.gram, lam, hold, ab, g,
                d, solve)

        return ab, g, d, np.concatenate(in_halves(run, col_start, SPLIT_COLUMNS))

    def warm_up(self) -> None:
        """Compile the kernels, or load them from the disk cache (first use ~4 s, then ~0.5 s)."""
        self._kernels.warm_up(self.band)

    def _workspace(self):
        """This thread's scratch arrays (the editor may solve on two threads at once): the
        column map (n_real,) and the band (band+1, n_real), allocated once — a fresh band
        costs its page faults on every step."""
        work = self._tls
        if getattr(work, "ab", None) is None:
            work.col = np.zeros(self.n_real, dtype=np.int64)
            work.ab = np.zeros((self.band + 1, self.n_real), order="F")
        return work

    def solve(self, T, *, tol=1e-9, max_iter=30):
        """Flexible solve for transforms ``T`` (k,2,3), from the regular solution.

        Gauss–Newton with Levenberg damping, run on every chain as its own problem (they share
        no unknown): each chain has its own damping, its own line search and its own stopping
        rule, and a chain that has converged drops out of the assembly and the factorisation.
        So a chain's result does not depend on the rest of the drawing, one chain's overshoot
        does not shorten every other chain's step, and the work of a step shrinks as chains
        settle. Chains without a free length ratio are linear and start converged.
        """
        op = self.op
        p = op.param
        Rc = (op.R @ complex_coefficients(T)).reshape(-1, 4)
        Xs = np.matmul(self.gram_inv, Rc[:, :, None])[:, :, 0]      # (S,4) unconstrained fit
        x = op.slots_complex(T)
        e_curve = np.empty(self.S)
        E = self._chain_energies(x, Xs, e_curve)
        e_reg = float(E.sum())
        if self.nf == 0:
            pts = x.view(np.float64).reshape(-1, 4, 2).copy()
            return FlexibleResult(pts, 0, True, e_reg, e_reg, lambda: self._misfit_offset(T, Xs))
        y = x[self.var_slot]
        x = x.reshape(self.S, 4)
        sigma = self.sigma_rest.copy()
        it, left, E, work = self._descend(x, y, sigma, Xs, E, e_curve, tol, max_iter)
        left = int(left.sum())
        pts = x.reshape(-1).view(np.float64).reshape(-1, 4, 2).copy()
        if left:
            warnings.warn(f"flexible solve stopped after {it} iterations without converging on "
                          f"{left} of {self.n_chains} chains; returning the best iterate",
                          SplineSkinWarning)
        return FlexibleResult(pts, it, not left, float(E.sum()), e_reg,
                              lambda: self._misfit_offset(T, Xs), work / self.n_real)

    def _descend(self, x, y, sigma, Xs, E, e_curve, tol, max_iter):
        """Gauss–Newton on every flexible chain, each as its own problem (see :meth:`solve`),
        from slot values ``x`` (S,4), variables ``y`` and length ratios ``sigma``, updated in
        place; ``E`` the chains' misfits there, ``e_curve`` (S,) scratch. Returns (rounds, the
        chains not converged (nchains,) bool, the chains' misfits, unknowns stepped)."""
        sigma_min = 1e-3 * self.sigma_rest
        x_try, y_try, s_try = x.copy(), y.copy(), sigma.copy()
        lam = np.full(self.n_chains, 1e-9)
        active = self.chain_flexible.copy()
        act = self._active_sets(active, self.all_curves, self.all_columns)
        prev = np.full(self.n_chains, np.inf)      # each chain's last full step's move
        it = work = 0
        for it in range(1, max_iter + 1):
            if not len(act.curves):
                break
            curves, si = act.curves, act.sigmas
            work += len(act.cols)
            hold = np.zeros(len(act.cols), dtype=bool)          # ratios at their bound
            hold[act.sig] = sigma[si] <= sigma_min[si]
            _, _, d, status = self._chain_steps(y, sigma, x, Xs, lam[act.col_ch], curves,
                                                act.curve_start, act.cols, act.col_start, hold)
            # a chain whose matrix was not positive definite takes no step this round
            broken = np.zeros(self.n_chains, dtype=bool)
            broken[act.chains[status != 0]] = True
            if broken.any():
                d[broken[act.col_ch]] = 0.0
            dy = d[act.re] + 1j * d[act.re + 1]
            ds = d[act.sig]
            # per chain: the step, halved until the chain's energy does not grow; length ratios
            # projected onto their bound (a tangent shrinks to 1/1000 of its rest length at
            # most, never flips); an accepted chain takes its trial point
            trying = active & ~broken
            accepted = np.zeros(self.n_chains, dtype=bool)
            E_try, alpha, moved = (np.zeros(self.n_chains) for _ in range(3))
            self._line_search(act, trying, dy, ds, y, sigma, sigma_min, E, y_try, s_try, x_try,
                              x, e_curve, Xs, E_try, alpha, accepted, moved)
            failed = active & ~accepted                # no descent, or no step: damp harder
            lam[failed] = np.maximum(lam[failed] * 100.0, 1e-6)
            stuck = failed & (lam > 1e6)               # no descent direction left: stationary
            decrease = np.where(accepted, E - E_try, np.inf)
            E = np.where(accepted, E_try, E)
            # Levenberg–Marquardt: a full step trusts the model more, a shortened one less (the
            # damping grows by 1/α: a step cut to 1/1000 means the model is far off)
            full = accepted & (alpha >= 1.0)
            cut = accepted & (alpha < 1.0)
            lam[full] = np.maximum(lam[full] * 0.1, 1e-12)
            lam[cut] = np.maximum(lam[cut], 1e-4) / alpha[cut]
            # converged: the move is below the tolerance, or — after two full steps converging
            # fast (rate ≤ 0.1) — the rest of the way, ≤ rate / (1 − rate) of this move, is
            # (saves the round that would only confirm it)
            step = moved / self.scale
            fast = full & (prev < np.inf) & (moved <= FAST_RATE * prev) & (step < STEP_TOL / FAST_RATE)
            prev = np.where(full, moved, np.inf)
            done = stuck | (accepted & ((step < STEP_TOL) | fast | (decrease <= tol * E)))
            if done.any():
                active &= ~done
                act = self._active_sets(active, act.curves, act.cols)
        return it, active, E, work

    def _active_sets(self, active, curves, cols):
        """The curves and banded unknowns of the ``active`` chains, filtered from a superset
        (work proportional to what is still active), and what each round needs of them: the
        step's entries ``re`` (a variable's real part; its imaginary part is the next column,
        see :meth:`_order_unknowns`) and ``sig``, the variables ``vars`` and length ratios
        ``sigmas`` they move, the chain of each curve / column / variable / ratio, the active
        ``chains`` and where their runs of curves, columns, variables and ratios start
        (``curve_start``, ``col_start``, ``var_start``, ``sig_start``, as :meth:`_starts`)."""
        act = _ActiveSets()
        act.curves = curves[active[self.curve_chain[curves]]]
        act.cols = cols[active[self.chain_b[cols]]]
        u = self.iperm[act.cols]                       # compact column -> unknown
        is_var = u < self.nv2
        act.re = np.flatnonzero(is_var & (u % 2 == 0))
        act.vars = u[act.re] // 2
        act.sig = np.flatnonzero(~is_var)
        act.sigmas = u[act.sig] - self.nv2
        act.curve_ch = self.curve_chain[act.curves]
        act.col_ch = self.chain_b[act.cols]
        act.var_ch = self.var_chain[act.vars]
        act.sig_ch = self.sigma_chain[act.sigmas]
        # every list is sorted by chain (banded order follows the chains), so each run's start
        # is the running sum of the active chains' counts (a chain may have no variable)
        act.chains = np.flatnonzero(active)
        act.curve_start, act.col_start, act.var_start, act.sig_start = (
            np.concatenate([[0], np.cumsum(n[act.chains])]) for n in self._chain_counts)
        return act

    def _line_search(self, act, trying, dy, ds, y, sigma, sigma_min, E, y_try, s_try, x_try, x,
                     e_curve, Xs, E_try, alpha, accepted, moved):
        """The line search of every active chain (:func:`~splineskin.core.skin2d.banded.line_search`),
        its chains shared between two threads when there are many curves."""
        p = self.op.param

        def run(lo, hi):
            self._kernels.line_search(
                lo, hi, act.chains, trying, act.curves, act.curve_start, act.vars, act.var_start,
                act.sigmas, act.sig_start, dy, ds, y, sigma, sigma_min, E, HALVINGS, y_try, s_try,
                x_try, x, e_curve, self.rho, p.var, p.const, self.e_of_slot, p.e_jvar, p.e_jconst,
                p.e_rvar, p.e_rconst, p.e_s, self.flex_of_e, Xs, self.op.gram, E_try, alpha,
                accepted, moved)

        in_halves(run, act.curve_start, SPLIT_COLUMNS)

    def _chain_energies(self, x, Xs, out):
        """(nchains,) each chain's misfit Σ_c (X−X*)ᴴ Gram_c (X−X*) — the energy up to a
        constant, in a form that keeps its precision (xᴴGx − 2Re xᴴr cancels catastrophically:
        1e10 − 1e10 for a 0.1 misfit); ``out`` (S,) scratch."""
        self._kernels.curve_energies(x.reshape(-1, 4), Xs, self.op.gram, out)
        return np.bincount(self.curve_chain, weights=out, minlength=self.n_chains)

    def _misfit_offset(self, T, Xs):
        """L2 misfit of the unconstrained per-curve fit X*: E(X) = (X−X*)ᴴG(X−X*) + E(X*)."""
        return self.op.energy(Xs.view(np.float64).reshape(-1, 4, 2), T)
