"""The compiled iterations of :meth:`splineskin.core.skin2d.puppet.Puppet.solve_info` (imports
numba: compiled on first use and cached on disk; :func:`warm` compiles it in the precompute's
worker). Real arithmetic written out (numba's complex product checks for infinities); no GIL,
so a solve beside the editor's UI thread holds nothing up.

One round from coefficients ``c`` (3k,) complex, ``y = [P; H] c``: the energy
``Re(cᴴ H c) − 2 Σ_g |s_g| + E₀`` with ``s = P c``, each cluster's rotation ``r_g = s_g/|s_g|``
and the plain next iterate ``G r + g₀``. Anderson mixing (type II, real coefficients, a window
of the last residual differences) proposes a combination; it is taken only where its energy is
no higher than the current one, else the plain round (which never raises it) and the history
restarts. Stops when one round changes no coefficient by more than ``tol``.
"""
from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def _evaluate(PHr, PHi, Gr, Gi, g0r, g0i, E0, ncl, cr, ci, outr, outi):  # pragma: no cover
    """Energy of ``c`` (returned) and the plain round from it into ``out`` (3k,)."""
    rows, n = PHr.shape
    e = E0
    rr = np.empty(ncl)
    ri = np.empty(ncl)
    for i in range(rows):
        yr = 0.0
        yi = 0.0
        for j in range(n):
            yr += PHr[i, j] * cr[j] - PHi[i, j] * ci[j]
            yi += PHr[i, j] * ci[j] + PHi[i, j] * cr[j]
        if i < ncl:
            mag = np.sqrt(yr * yr + yi * yi)
            e -= 2.0 * mag
            if mag > 0.0:
                rr[i] = yr / mag
                ri[i] = yi / mag
            else:                       # a cluster with no preference keeps the identity
                rr[i] = 1.0
                ri[i] = 0.0
        else:
            e += cr[i - ncl] * yr + ci[i - ncl] * yi
    for i in range(n):
        ar = g0r[i]
        ai = g0i[i]
        for j in range(ncl):
            ar += Gr[i, j] * rr[j] - Gi[i, j] * ri[j]
            ai += Gr[i, j] * ri[j] + Gi[i, j] * rr[j]
        outr[i] = ar
        outi[i] = ai
    return e


@njit(cache=True, nogil=True)
def _mix(fr, fi, gxr, gxi, dFr, dFi, dGr, dGi, m, outr, outi):  # pragma: no cover
    """Anderson's combination into ``out``: ``gx − dG θ``, θ the least-squares coefficients of
    the residual ``f`` on the ``m`` stored differences ``dF`` (normal equations, a tiny ridge,
    Gaussian elimination with partial pivoting)."""
    n = fr.shape[0]
    A = np.empty((m, m + 1))
    for a in range(m):
        for b in range(a, m):
            v = 0.0
            for j in range(n):
                v += dFr[a, j] * dFr[b, j] + dFi[a, j] * dFi[b, j]
            A[a, b] = v
            A[b, a] = v
        v = 0.0
        for j in range(n):
            v += dFr[a, j] * fr[j] + dFi[a, j] * fi[j]
        A[a, m] = v
    tr = 0.0
    for a in range(m):
        tr += A[a, a]
    for a in range(m):
        A[a, a] += 1e-12 * tr + 1e-300
    for col in range(m):
        piv = col
        for row in range(col + 1, m):
            if abs(A[row, col]) > abs(A[piv, col]):
                piv = row
        if piv != col:
            for j in range(m + 1):
                A[col, j], A[piv, j] = A[piv, j], A[col, j]
        for row in range(col + 1, m):
            fac = A[row, col] / A[col, col]
            for j in range(col, m + 1):
                A[row, j] -= fac * A[col, j]
    theta = np.empty(m)
    for a in range(m - 1, -1, -1):
        v = A[a, m]
        for b in range(a + 1, m):
            v -= A[a, b] * theta[b]
        theta[a] = v / A[a, a]
    for j in range(n):
        vr = gxr[j]
        vi = gxi[j]
        for a in range(m):
            vr -= theta[a] * dGr[a, j]
            vi -= theta[a] * dGi[a, j]
        outr[j] = vr
        outi[j] = vi


@njit(cache=True, nogil=True)
def _push(dFr, dFi, dGr, dGi, m, window, ar, ai, br, bi):  # pragma: no cover
    """Append the differences ``a`` (to dF) and ``b`` (to dG), dropping the oldest when the
    window is full; returns the new count."""
    if m == window:
        for a in range(window - 1):
            dFr[a] = dFr[a + 1]
            dFi[a] = dFi[a + 1]
            dGr[a] = dGr[a + 1]
            dGi[a] = dGi[a + 1]
        m -= 1
    dFr[m] = ar
    dFi[m] = ai
    dGr[m] = br
    dGi[m] = bi
    return m + 1


@njit(cache=True, nogil=True)
def iterate(PHr, PHi, Gr, Gi, g0r, g0i, E0, ncl, xr, xi, budget, tol, window,
            energies):  # pragma: no cover - compiled
    """Rounds from the feasible ``x`` (3k,) (overwritten with the result); ``energies``
    (budget+1,) receives the energy of each iterate. Returns (rounds, converged, mixed)."""
    n = xr.shape[0]
    gxr = np.empty(n)
    gxi = np.empty(n)
    cr = np.empty(n)
    ci = np.empty(n)
    gcr = np.empty(n)
    gci = np.empty(n)
    dFr = np.zeros((window, n))
    dFi = np.zeros((window, n))
    dGr = np.zeros((window, n))
    dGi = np.zeros((window, n))
    ex = _evaluate(PHr, PHi, Gr, Gi, g0r, g0i, E0, ncl, xr, xi, gxr, gxi)
    energies[0] = ex
    fr = gxr - xr
    fi = gxi - xi
    m = 0
    it = 0
    taken = 0
    converged = False
    while True:
        step = 0.0
        for j in range(n):
            step = max(step, np.sqrt(fr[j] * fr[j] + fi[j] * fi[j]))
        if step <= tol:
            converged = True
            break
        if it >= budget:
            break
        it += 1
        mixed = False
        if m > 0:
            _mix(fr, fi, gxr, gxi, dFr, dFi, dGr, dGi, m, cr, ci)
            ec = _evaluate(PHr, PHi, Gr, Gi, g0r, g0i, E0, ncl, cr, ci, gcr, gci)
            if ec <= ex:
                mixed = True
                taken += 1
            else:
                m = 0
        if not mixed:
            cr[:] = gxr
            ci[:] = gxi
            ec = _evaluate(PHr, PHi, Gr, Gi, g0r, g0i, E0, ncl, cr, ci, gcr, gci)
        xr[:] = cr
        xi[:] = ci
        ex = ec
        energies[it] = ex
        nfr = gcr - cr
        nfi = gci - ci
        m = _push(dFr, dFi, dGr, dGi, m, window, nfr - fr, nfi - fi, gcr - gxr, gci - gxi)
        fr = nfr
        fi = nfi
        gxr[:] = gcr
        gxi[:] = gci
    return it, converged, taken


def warm() -> None:
    """Compile (or load from the disk cache) :func:`iterate` now, on the calling thread."""
    z1, z2 = np.zeros(3), np.zeros((2, 3))
    PH = np.zeros((2 + 3, 3))
    iterate(PH, PH, z2.T.copy(), z2.T.copy(), z1, z1, 0.0, 2, z1.copy(), z1.copy(), 1, 1.0, 2,
            np.zeros(2))
