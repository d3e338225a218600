"""The compiled loop of :mod:`app.dragsums` (imports numba: load it through
:func:`app.dragsums.warm_up`, never on the UI thread)."""
from __future__ import annotations

from numba import njit


@njit(cache=True, nogil=True)
def sums(X, bounds, run_elem, qx, qy, centre, out):   # pragma: no cover - compiled
    """Add to ``out`` (e,7) the sums of :func:`app.dragsums.element_sums`: points
    ``bounds[r]:bounds[r+1]`` are a run of element ``run_elem[r]`` (sums kept in registers
    along a run, one write per run)."""
    for r in range(run_elem.shape[0]):
        e = run_elem[r]
        cx = centre[e, 0]
        cy = centre[e, 1]
        s0 = s1 = s2 = s3 = s4 = s5 = s6 = 0.0
        for i in range(bounds[r], bounds[r + 1]):
            x = X[i, 0] - cx
            y = X[i, 1] - cy
            a = qx[i]
            b = qy[i]
            s0 += x * a
            s1 += x * b
            s2 += x
            s3 += y * a
            s4 += y * b
            s5 += y
            s6 += x * x + y * y
        out[e, 0] += s0
        out[e, 1] += s1
        out[e, 2] += s2
        out[e, 3] += s3
        out[e, 4] += s4
        out[e, 5] += s5
        out[e, 6] += s6


@njit(cache=True, nogil=True)
def solve(S, Minv, centre, A, sse):   # pragma: no cover - compiled
    """Per element from its sums ``S`` (e,7): the fit ``A`` (e,2,3) in rest coordinates and
    its sum of squared misses ``sse`` (e,) (see ``ElementAffines.fit``)."""
    for e in range(S.shape[0]):
        cx = centre[e, 0]
        cy = centre[e, 1]
        r = 0.0
        for i in range(2):
            b0 = S[e, 3 * i]
            b1 = S[e, 3 * i + 1]
            b2 = S[e, 3 * i + 2]
            a0 = b0 * Minv[e, 0, 0] + b1 * Minv[e, 1, 0] + b2 * Minv[e, 2, 0]
            a1 = b0 * Minv[e, 0, 1] + b1 * Minv[e, 1, 1] + b2 * Minv[e, 2, 1]
            a2 = b0 * Minv[e, 0, 2] + b1 * Minv[e, 1, 2] + b2 * Minv[e, 2, 2]
            r += a0 * b0 + a1 * b1 + a2 * b2
            A[e, i, 0] = a0
            A[e, i, 1] = a1
            A[e, i, 2] = a2 + (cx if i == 0 else cy) - a0 * cx - a1 * cy
        sse[e] = S[e, 6] - r
