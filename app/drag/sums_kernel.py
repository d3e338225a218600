"""The compiled loop of :mod:`app.drag.sums` (imports numba: load it through
:func:`app.drag.sums.warm_up`, never on the UI thread)."""
from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def sums(X, bounds, run_elem, qx, qy, centre, out):   # pragma: no cover - compiled
    """Add to ``out`` (e,7) the sums of :func:`app.drag.sums.element_sums`: points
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


@njit(cache=True, nogil=True)
def sse_under(S, M, centre, maps, out):   # pragma: no cover - compiled
    """Per element the sum of squared misses of its rest points drawn under ``maps[e]``
    (see ``ElementAffines.sse_under``; rounding slack added there)."""
    for e in range(S.shape[0]):
        cx = centre[e, 0]
        cy = centre[e, 1]
        dot = 0.0
        quad = 0.0
        for i in range(2):
            r0 = maps[e, i, 0]
            r1 = maps[e, i, 1]
            r2 = r0 * cx + r1 * cy + maps[e, i, 2] - (cx if i == 0 else cy)
            dot += r0 * S[e, 3 * i] + r1 * S[e, 3 * i + 1] + r2 * S[e, 3 * i + 2]
            quad += M[e, 0, 0] * r0 * r0 + M[e, 1, 1] * r1 * r1 + M[e, 2, 2] * r2 * r2 + \
                2.0 * (M[e, 0, 1] * r0 * r1 + M[e, 0, 2] * r0 * r2 + M[e, 1, 2] * r1 * r2)
        out[e, 0] = S[e, 6] - 2.0 * dot + quad
        out[e, 1] = abs(quad)


@njit(cache=True, nogil=True)
def group_fits(S, M, centre, starts, C, usable):   # pragma: no cover - compiled
    """Per run ``starts[k]:starts[k+1]`` of elements the least squares map ``C`` (k,2,3) of
    its rest points onto its points and whether it is ``usable`` (see
    ``ElementAffines.group_fits``: the same moments about the run's centre, the same closed
    form)."""
    for k in range(starts.shape[0] - 1):
        nk = 0.0
        sx = 0.0
        sy = 0.0
        for e in range(starts[k], starts[k + 1]):
            w = M[e, 2, 2]
            nk += w
            sx += w * centre[e, 0]
            sy += w * centre[e, 1]
        inv = 1.0 / max(nk, 1.0)
        gx = sx * inv
        gy = sy * inv
        q00 = q01 = q11 = m0 = m1 = 0.0
        b00 = b01 = b10 = b11 = x0 = x1 = 0.0
        for e in range(starts[k], starts[k + 1]):
            w = M[e, 2, 2]
            d0 = centre[e, 0] - gx
            d1 = centre[e, 1] - gy
            s0 = M[e, 0, 2]
            s1 = M[e, 1, 2]
            X0 = S[e, 2]
            X1 = S[e, 5]
            q00 += M[e, 0, 0] + 2.0 * s0 * d0 + w * d0 * d0
            q01 += M[e, 0, 1] + s0 * d1 + d0 * s1 + w * d0 * d1
            q11 += M[e, 1, 1] + 2.0 * s1 * d1 + w * d1 * d1
            m0 += s0 + w * d0
            m1 += s1 + w * d1
            b00 += S[e, 0] + X0 * d0 + d0 * s0 + w * d0 * d0
            b01 += S[e, 1] + X0 * d1 + d0 * s1 + w * d0 * d1
            b10 += S[e, 3] + X1 * d0 + d1 * s0 + w * d1 * d0
            b11 += S[e, 4] + X1 * d1 + d1 * s1 + w * d1 * d1
            x0 += X0 + w * d0
            x1 += X1 + w * d1
        c00 = q00 - m0 * m0 * inv
        c01 = q01 - m0 * m1 * inv
        c11 = q11 - m1 * m1 * inv
        tr = c00 + c11
        det = c00 * c11 - c01 * c01
        ok = nk >= 3 and tr > 0 and det > 1e-6 * tr * tr
        usable[k] = ok
        if not ok:
            C[k, 0, 0] = 1.0
            C[k, 0, 1] = 0.0
            C[k, 0, 2] = 0.0
            C[k, 1, 0] = 0.0
            C[k, 1, 1] = 1.0
            C[k, 1, 2] = 0.0
            continue
        e00 = b00 - x0 * m0 * inv
        e01 = b01 - x0 * m1 * inv
        e10 = b10 - x1 * m0 * inv
        e11 = b11 - x1 * m1 * inv
        l00 = (e00 * c11 - e01 * c01) / det
        l01 = (e01 * c00 - e00 * c01) / det
        l10 = (e10 * c11 - e11 * c01) / det
        l11 = (e11 * c00 - e10 * c01) / det
        t0 = (x0 - l00 * m0 - l01 * m1) * inv
        t1 = (x1 - l10 * m0 - l11 * m1) * inv
        C[k, 0, 0] = l00
        C[k, 0, 1] = l01
        C[k, 0, 2] = t0 + gx - l00 * gx - l01 * gy
        C[k, 1, 0] = l10
        C[k, 1, 1] = l11
        C[k, 1, 2] = t1 + gy - l10 * gx - l11 * gy


@njit(cache=True, nogil=True)
def moment_parts(upper, H, root_diag, u, lo, hi, Z, quad, size):   # pragma: no cover - compiled
    """Groups ``lo:hi`` of ``GroupMoments.parts``: ``Z = H u``, ``quad = Re uᴴ K u`` from
    the upper triangle of the Hermitian ``K`` (row by row) and ``size = Σ_a |u_a| √K_aa`` per
    group (``core/skin2d/moments.py``); real arithmetic written out (numba's complex product
    checks for infinities: 2× slower)."""
    m = u.shape[1]
    for g in range(lo, hi):
        q = 0.0
        s = 0.0
        i = 0
        for a in range(m):
            ar = 0.0     # Σ_{b ≥ a} K_ab u_b, the diagonal term halved
            ai = 0.0
            for b in range(a, m):
                kr = upper[g, i].real
                ki = upper[g, i].imag
                i += 1
                ur = u[g, b].real
                ui = u[g, b].imag
                w = 0.5 if b == a else 1.0
                ar += w * (kr * ur - ki * ui)
                ai += w * (kr * ui + ki * ur)
            ur = u[g, a].real
            ui = u[g, a].imag
            q += 2.0 * (ur * ar + ui * ai)
            s += np.sqrt(ur * ur + ui * ui) * root_diag[g, a]
        quad[g] = q
        size[g] = s
        for f in range(3):
            ar = 0.0
            ai = 0.0
            for a in range(m):
                hr = H[g, f, a].real
                hi_ = H[g, f, a].imag
                ur = u[g, a].real
                ui = u[g, a].imag
                ar += hr * ur - hi_ * ui
                ai += hr * ui + hi_ * ur
            Z[g, f] = complex(ar, ai)
