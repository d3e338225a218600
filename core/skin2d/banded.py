"""Compiled kernels of the flexible solve: banded normal equations, banded Cholesky, misfits.

The flexible solve's Gauss–Newton step needs, per curve, the normal-matrix block ``Cᴴ Gram C``
of its complex slot coefficients ``C`` and the gradient ``Cᴴ Gram (X − X*)``. A curve's slots
hold only a few *terms* (a coefficient times one unknown: 4–8 per curve), so the block is the
sum over term pairs ``(p, q)`` of ``Gram[slot p, slot q] · conj(c_p) c_q`` — tens of complex
products per curve. Written as loops (numba) this is O(S) with a small constant and scatters
straight into the band, where numpy needed a dense per-curve product, gathers and a scatter
(~40 array passes per chunk of curves).

Storage: the normal matrix of the ``n`` real unknowns (banded order) is kept in LAPACK's upper
band layout ``ab[band + i - j, j] = A[i, j]`` for ``j − band ≤ i ≤ j``, Fortran-ordered so that
the banded Cholesky (:func:`_make_cholesky`, LAPACK's layout) factorises it in place, and the
columns of some whole chains side by side are again such a matrix.

Real unknowns of a complex variable ``u = a + i b``: ``∂x/∂a = c``, ``∂x/∂b = i c``, so with
``z = Gram · conj(c_p) c_q`` the four real entries are ``(a_p, a_q) = Re z``, ``(a_p, b_q) =
−Im z``, ``(b_p, a_q) = Im z``, ``(b_p, b_q) = Re z``; a length ratio σ is a real unknown with
a complex coefficient (its ``b`` index is −1).

Compiled on first use and cached on disk (``cache=True``: ~4 s the first time, ~0.5 s to load
after); the editor loads them with an operator's flexible structure on a background thread
(:func:`warm_up`, ``app/model/solving.py``), so a drag never waits for the compiler.
"""
from __future__ import annotations

import threading

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def _add_pair(ab, band, i, j, v):
    """A[i, j] += v and A[j, i] += v, kept in the upper triangle (twice on the diagonal: two
    terms of one curve on the same unknown)."""
    if i == j:
        ab[band, i] += 2.0 * v
    elif i < j:
        ab[band + i - j, j] += v
    else:
        ab[band + j - i, i] += v


#: Floating-point licence of the solve kernels: reassociation and fused multiply-adds (SIMD in
#: the Cholesky's inner loops), but not "no NaN / no infinity" — a NaN pivot must still fail.
FAST = {"reassoc", "contract", "arcp", "nsz"}

#: Columns of the per-term integer table ``t_int`` (T, 7).
SLOT, A, B, KIND, FLEX, JVAR, RVAR = range(7)
#: Columns of the per-term complex table ``t_cx`` (T, 3).
COEF0, JCONST, RCONST = range(3)


@njit(cache=True, nogil=True)
def _coefficient(t_int, t_cx, p, y, sigma, rho):
    """Term p's coefficient (its Jacobian entry) at (y, σ). Kinds: 0 a base variable (1),
    1 a joint's point (1 + s), 2 the reference point (−s), 3 a length ratio (ρ (J − R)), with
    ``s = σ ρ`` for a free ratio; a term whose coefficient does not depend on σ (FLEX = −1)
    has it folded into COEF0 (rest similarities of C1 joints)."""
    f = t_int[p, FLEX]
    if f < 0:
        return t_cx[p, COEF0]
    kind = t_int[p, KIND]
    s = sigma[f] * rho[f]
    if kind == 1:
        return 1.0 + s
    if kind == 2:
        return -s
    J = y[t_int[p, JVAR]] if t_int[p, JVAR] >= 0 else t_cx[p, JCONST]
    R = y[t_int[p, RVAR]] if t_int[p, RVAR] >= 0 else t_cx[p, RCONST]
    return rho[f] * (J - R)


@njit(cache=True, nogil=True)
def _assemble_range(t_int, t_cx, term_start, curves, c_lo, c_hi, col, y, sigma, rho, x, Xs,
                    gram, ab, g):
    """Gauss–Newton normal matrix ``Jᵀ H J`` (into ``ab``, zeroed by the caller) and gradient
    ``Jᵀ H (x − X*)`` (into ``g``) of the curves listed in ``curves``, in the columns ``col``
    gives their unknowns.

    t_int : (T,7) int — per term: its slot within the curve (0..3), the banded index of its
        unknown's real part (or of σ) and of its imaginary part (−1 for σ), its kind, its free
        length ratio (or −1) and, for a length ratio's term, the variables J and R (or −1)
    t_cx : (T,3) complex — the constant coefficient, and J's and R's constants
    term_start : (S+1,) int — the terms of curve c are term_start[c]:term_start[c+1]
    curves : (K,) int — the curves to assemble: ``curves[c_lo:c_hi]`` (indices, not a slice:
        a slice would be an array of unknown layout to the compiler, and slower)
    col : (n,) int — column of each banded unknown in ``ab`` / ``g``: the identity, or a
        compaction that keeps whole chains in order (chains do not couple, so the columns of
        several chains side by side are again a banded matrix of the same band)
    y : (n_vars,) complex; sigma, rho : (nf,) — the current point
    x, Xs : (S,4) complex — slot values and the unconstrained fit; gram : (S,4,4)
    ab : (band+1, n) float, Fortran order; g : (n,) float
    """
    band = ab.shape[0] - 1
    gd = np.empty(4, dtype=np.complex128)
    most = 0
    for i in range(c_lo, c_hi):
        c = curves[i]
        most = max(most, term_start[c + 1] - term_start[c])
    # the curve's terms, gathered once: coefficient, slot, columns of the real / imaginary part
    cf = np.empty(most, dtype=np.complex128)
    sl = np.empty(most, dtype=np.int64)
    ca = np.empty(most, dtype=np.int64)
    cb = np.empty(most, dtype=np.int64)
    for i0 in range(c_lo, c_hi):
        c = curves[i0]
        t0, t1 = term_start[c], term_start[c + 1]
        nt = t1 - t0
        for k in range(4):
            acc = 0j
            for m in range(4):
                acc += gram[c, k, m] * (x[c, m] - Xs[c, m])
            gd[k] = acc
        for i in range(nt):
            p = t0 + i
            cf[i] = _coefficient(t_int, t_cx, p, y, sigma, rho)
            sl[i] = t_int[p, SLOT]
            ca[i] = col[t_int[p, A]]
            cb[i] = col[t_int[p, B]] if t_int[p, B] >= 0 else -1
        for i in range(nt):
            cp = np.conj(cf[i])
            ap, bp, sp = ca[i], cb[i], sl[i]
            w = cp * gd[sp]
            g[ap] += w.real
            if bp >= 0:
                g[bp] += w.imag
            # the term with itself: z = Gram |c|² is real
            zz = gram[c, sp, sp] * (cp * cf[i]).real
            ab[band, ap] += zz
            if bp >= 0:
                ab[band, bp] += zz
            # each pair of different terms once; the pair (j, i) gives the mirrored entries
            for j in range(i + 1, nt):
                z = gram[c, sp, sl[j]] * cp * cf[j]
                aq, bq = ca[j], cb[j]
                _add_pair(ab, band, ap, aq, z.real)
                if bq >= 0:
                    _add_pair(ab, band, ap, bq, -z.imag)
                if bp >= 0:
                    _add_pair(ab, band, bp, aq, z.imag)
                    if bq >= 0:
                        _add_pair(ab, band, bp, bq, z.real)


_BY_BAND: dict = {}
_BY_BAND_LOCK = threading.Lock()


def chain_steps_for(band: int):
    """:func:`chain_steps` compiled for one band width (made once per width, then cached on
    disk like the other kernels): with the band a constant, the Cholesky's loops have fixed
    trip counts the compiler unrolls and vectorises — twice as fast as one kernel for any band,
    the same arithmetic (bitwise the same factor; the solves' sums may round differently)."""
    return _kernels_for(band)[0]


def cholesky_for(band: int):
    """The banded solve :func:`chain_steps_for` uses, alone (for tests)."""
    return _kernels_for(band)[1]


def _kernels_for(band: int):
    with _BY_BAND_LOCK:
        if band not in _BY_BAND:
            _BY_BAND[band] = _make_chain_steps(int(band))
        return _BY_BAND[band]


def _make_cholesky(b: int):
    """The banded Cholesky solve compiled for band width ``b`` (a constant of the closure)."""

    @njit(cache=True, nogil=True, fastmath=FAST)
    def cholesky(ab, rhs, lo, hi, u):
        """Solve ``A d = rhs`` on the columns ``lo:hi`` (a block that does not couple to the
        others) in place: there ``ab`` (upper band layout, Fortran order) becomes the Cholesky
        factor ``U`` (A = Uᵀ U, LAPACK ``dpbtrf``'s layout), ``rhs`` the solution; ``u`` (b+1,)
        scratch. Returns 0, or 1 + the column (from ``lo``) whose pivot was not positive.

        Right-looking, as LAPACK's unblocked ``dpbtf2``, with the pivot row copied to the small
        contiguous buffer ``u`` so that the rank-1 update of the trailing band window runs on
        contiguous memory; a full window (all but the last b columns) has constant loop bounds.
        """
        for j in range(lo, hi):
            ajj = ab[b, j]
            if not ajj > 0.0:
                return j - lo + 1
            ajj = np.sqrt(ajj)
            ab[b, j] = ajj
            inv = 1.0 / ajj
            if j + b < hi:
                for m in range(1, b + 1):          # row j of U, right of the diagonal
                    v = ab[b - m, j + m] * inv
                    ab[b - m, j + m] = v
                    u[m] = v
                for m2 in range(1, b + 1):         # A[j+1.., j+m2] −= u uᵀ, column by column
                    u2 = u[m2]
                    for m1 in range(1, m2 + 1):
                        ab[b - m2 + m1, j + m2] -= u[m1] * u2
            else:
                kn = hi - j - 1
                for m in range(1, kn + 1):
                    v = ab[b - m, j + m] * inv
                    ab[b - m, j + m] = v
                    u[m] = v
                for m2 in range(1, kn + 1):
                    u2 = u[m2]
                    for m1 in range(1, m2 + 1):
                        ab[b - m2 + m1, j + m2] -= u[m1] * u2
        for j in range(lo, hi):                    # Uᵀ z = rhs
            s = rhs[j]
            if j - b >= lo:
                for m in range(b):                 # k = j − b + m
                    s -= ab[m, j] * rhs[j - b + m]
            else:
                for k in range(lo, j):
                    s -= ab[b + k - j, j] * rhs[k]
            rhs[j] = s / ab[b, j]
        for j in range(hi - 1, lo - 1, -1):        # U d = z, by columns
            rhs[j] /= ab[b, j]
            dj = rhs[j]
            if j - b >= lo:
                for m in range(b):
                    rhs[j - b + m] -= ab[m, j] * dj
            else:
                for k in range(lo, j):
                    rhs[k] -= ab[b + k - j, j] * dj
        return 0

    return cholesky


def _make_chain_steps(b: int):
    """(chain_steps, cholesky) compiled for band width ``b``: the per-chain assembly, damping
    and solve, calling the banded Cholesky of :func:`_make_cholesky` (both jitted: the call is
    compiled into ``chain_steps``)."""
    cholesky = _make_cholesky(b)

    @njit(cache=True, nogil=True, fastmath=FAST)
    def chain_steps(t_int, t_cx, term_start, curves, curve_start, col, col_start, y, sigma, rho,
                    x, Xs, gram, lam, hold, ab, g, d, solve):
        """Chain by chain: assemble the normal matrix and gradient (:func:`_assemble_range`),
        damp it, hold the length ratios at their bound that the gradient pushes down, and —
        with ``solve`` — factorise it and write the Gauss–Newton step ``d`` = −N⁻¹ g. One
        chain's block is made and solved while it is in cache, so the cost grows with the
        unknowns only.

        Chain q has the curves ``curves[curve_start[q]:curve_start[q+1]]`` and the columns
        ``col_start[q]:col_start[q+1]`` (``col`` maps banded unknowns to columns); ``lam``
        (n,) the Levenberg factor of each column (diag += λ·diag + 1e-14·the chain's largest
        diagonal entry, at least 1e-14); ``hold`` (n,) bool: a length ratio at its bound —
        held (row and column the identity's, gradient 0) when its gradient is positive.
        ``ab`` (b+1, n), ``g``, ``d`` (n,) are written. Returns (chains,) int: 0, or the
        failed pivot + 1.
        """
        nq = curve_start.shape[0] - 1
        status = np.zeros(nq, dtype=np.int64)
        u = np.empty(b + 1)
        for q in range(nq):
            k0, k1 = col_start[q], col_start[q + 1]
            for k in range(k0, k1):
                g[k] = 0.0
                for r in range(b + 1):
                    ab[r, k] = 0.0
            _assemble_range(t_int, t_cx, term_start, curves, curve_start[q], curve_start[q + 1],
                            col, y, sigma, rho, x, Xs, gram, ab, g)
            top = 1.0
            for k in range(k0, k1):
                top = max(top, ab[b, k])
            for k in range(k0, k1):
                ab[b, k] += lam[k] * ab[b, k] + 1e-14 * top
            for k in range(k0, k1):
                if hold[k] and g[k] > 0.0:
                    for m in range(1, min(b, k1 - 1 - k) + 1):   # row k, right of the diagonal
                        ab[b - m, k + m] = 0.0
                    for r in range(b):                          # column k, above it
                        ab[r, k] = 0.0
                    ab[b, k] = 1.0
                    g[k] = 0.0
            if solve:
                for k in range(k0, k1):
                    d[k] = -g[k]
                status[q] = cholesky(ab, d, k0, k1, u)
        return status

    return chain_steps, cholesky


@njit(cache=True, nogil=True)
def _misfit(x, Xs, gram, c):
    """(x_c − X*_c)ᴴ Gram_c (x_c − X*_c) of curve c; x, Xs (S,4) complex."""
    acc = 0.0
    for k in range(4):
        dk = x[c, k] - Xs[c, k]
        s = 0j
        for m in range(4):
            s += gram[c, k, m] * (x[c, m] - Xs[c, m])
        acc += dk.real * s.real + dk.imag * s.imag
    return acc


@njit(cache=True, nogil=True)
def curve_energies(x, Xs, gram, out):
    """``out[c]`` = the misfit of every curve c; x, Xs (S,4) complex."""
    for c in range(x.shape[0]):
        out[c] = _misfit(x, Xs, gram, c)


@njit(cache=True, nogil=True)
def _trial_curve(c, y, sigma, rho, var, const, e_of_slot, e_jvar, e_jconst, e_rvar, e_rconst,
                 e_s, flex_of_e, Xs, gram, x, e_curve):
    """Curve c's slot values (into ``x``) and misfit (into ``e_curve``) at (y, σ): a slot is
    its variable (``var ≥ 0``), its constant, or an eliminated tangent slot ``J + s (J − R)``
    with ``s`` the rest similarity or, for a free length ratio, ``σ ρ`` (the rules of
    :meth:`~splineskin.core.skin2d.constraints.Parameterization.slots`)."""
    for k in range(4):
        slot = 4 * c + k
        e = e_of_slot[slot]
        if e < 0:
            v = var[slot]
            x[c, k] = y[v] if v >= 0 else const[slot]
        else:
            J = y[e_jvar[e]] if e_jvar[e] >= 0 else e_jconst[e]
            R = y[e_rvar[e]] if e_rvar[e] >= 0 else e_rconst[e]
            f = flex_of_e[e]
            s = sigma[f] * rho[f] if f >= 0 else e_s[e]
            x[c, k] = J + s * (J - R)
    e_curve[c] = _misfit(x, Xs, gram, c)


@njit(cache=True, nogil=True)
def line_search(q_lo, q_hi, chains, trying, curves, curve_start, vi, var_start, si, sig_start,
                dy, ds, y, sigma, sigma_min, E, halvings, y_try, s_try, x_try, x, e_curve,
                rho, var, const, e_of_slot, e_jvar, e_jconst, e_rvar, e_rconst, e_s, flex_of_e,
                Xs, gram, E_try, alpha, accepted, moved):
    """The line search of active chains ``q_lo:q_hi`` (chain ``chains[q]``, its curves
    ``curves[curve_start[q]:curve_start[q+1]]``, its variables ``vi[var_start[q]:…]`` with
    steps ``dy`` and length ratios ``si[sig_start[q]:…]`` with steps ``ds``): from α = 1,
    halved at most ``halvings`` − 1 times until the chain's misfit at (y + α dy, max(σ + α ds,
    σ_min)) is no more than ``E``. An accepted chain takes that point (``x``, ``y``, ``sigma``
    updated) and reports its largest slot move; the others keep theirs. Per chain (indexed by
    chain): ``E_try``, ``alpha``, ``accepted``, ``moved`` written; ``trying`` False: skipped.
    Bitwise what the same steps in numpy gave (the misfit summed over the curves in order)."""
    for q in range(q_lo, q_hi):
        ch = chains[q]
        if not trying[ch]:
            continue
        a = 1.0
        for _ in range(halvings):
            for t in range(var_start[q], var_start[q + 1]):
                y_try[vi[t]] = y[vi[t]] + a * dy[t]
            for t in range(sig_start[q], sig_start[q + 1]):
                f = si[t]
                s_try[f] = max(sigma[f] + a * ds[t], sigma_min[f])
            e = 0.0
            for i in range(curve_start[q], curve_start[q + 1]):
                c = curves[i]
                _trial_curve(c, y_try, s_try, rho, var, const, e_of_slot, e_jvar, e_jconst,
                             e_rvar, e_rconst, e_s, flex_of_e, Xs, gram, x_try, e_curve)
                e += e_curve[c]
            E_try[ch] = e
            if e <= E[ch]:
                accepted[ch] = True
                break
            a *= 0.5
        alpha[ch] = a
        if accepted[ch]:
            m = 0.0
            for i in range(curve_start[q], curve_start[q + 1]):
                c = curves[i]
                for k in range(4):
                    m = max(m, abs(x_try[c, k] - x[c, k]))
                    x[c, k] = x_try[c, k]
            moved[ch] = m
            for t in range(var_start[q], var_start[q + 1]):
                y[vi[t]] = y_try[vi[t]]
            for t in range(sig_start[q], sig_start[q + 1]):
                sigma[si[t]] = s_try[si[t]]


def warm_up(band: int = 1) -> None:
    """Compile (or load from the disk cache) every kernel, the step's for ``band``, on a tiny
    problem."""
    gram = np.eye(4)[None].copy()
    D = np.ones((1, 4), dtype=np.complex128)
    ints = np.zeros(1, dtype=np.int64)
    t_int = np.array([[0, 0, 1, 0, -1, -1, -1]], dtype=np.int64)
    t_cx = np.ones((1, 3), dtype=np.complex128)
    one = np.ones(1, dtype=np.complex128)
    curve_energies(D, D * 0, gram, np.zeros(1))
    two = np.array([0, 1])
    chain_steps_for(band)(t_int, t_cx, two, ints, two, np.arange(2), np.array([0, 2]), one,
                          np.ones(1), one, D, D * 0, gram, np.zeros(2),
                          np.zeros(2, dtype=np.bool_), np.zeros((band + 1, 2), order="F"),
                          np.zeros(2), np.zeros(2), True)
    slot_ints = np.array([0, -1, -1, -1], dtype=np.int64)
    flags = np.ones(1, dtype=np.bool_)
    line_search(0, 1, ints, flags, ints, two, ints, two, ints, two, one, np.ones(1), one.copy(),
                np.ones(1), np.zeros(1), np.ones(1), 1, one.copy(), np.ones(1), D.copy(), D.copy(),
                np.zeros(1), one, slot_ints, np.zeros(4, dtype=np.complex128), slot_ints, ints,
                one, ints, one, one, ints, D * 0, gram, np.zeros(1), np.zeros(1),
                np.zeros(1, dtype=np.bool_), np.zeros(1))
