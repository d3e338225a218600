"""The compiled build of :class:`splineskin.core.skin2d.moments.GroupMoments` (imports numba:
loaded by the first build, on the thread that builds). One pass over the operator's rows,
without the GIL: a build beside the editor's UI thread never holds up a frame."""
from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def build(G, z0, group, centre, rest, upper, H):   # pragma: no cover - compiled
    """Add every slot's terms to its group's ``upper`` (g, m(m+1)/2) — the upper triangle of
    ``K = Σ conj(l) lᵀ`` row by row — and ``H`` (g,3,m) ``= Σ [q_x, q_y, 1] lᵀ``, with ``l``
    (m = 3k+1) the slot's local columns of ``G`` (4S,3k), ``z0`` (4S,) and ``q`` the slot's
    rest point ``rest`` (4S,2) minus its group's ``centre`` (g,2) (moments module docstring).
    Real arithmetic written out (numba's complex product checks for infinities)."""
    k = G.shape[1] // 3
    m = 3 * k + 1
    lr = np.empty(m)
    li = np.empty(m)
    for i in range(G.shape[0]):
        e = group[i]
        cx = centre[e, 0]
        cy = centre[e, 1]
        sr = 0.0
        si = 0.0
        for j in range(k):
            gr = G[i, 2 * k + j].real
            gi = G[i, 2 * k + j].imag
            # G_α − c G_γ, G_β − c̄ G_γ, G_γ
            lr[j] = G[i, j].real - (cx * gr - cy * gi)
            li[j] = G[i, j].imag - (cx * gi + cy * gr)
            lr[k + j] = G[i, k + j].real - (cx * gr + cy * gi)
            li[k + j] = G[i, k + j].imag - (cx * gi - cy * gr)
            lr[2 * k + j] = gr
            li[2 * k + j] = gi
            sr += gr
            si += gi
        sr -= 1.0            # z0 + c (Σ G_γ − 1)
        lr[3 * k] = z0[i].real + (cx * sr - cy * si)
        li[3 * k] = z0[i].imag + (cx * si + cy * sr)
        qx = rest[i, 0] - cx
        qy = rest[i, 1] - cy
        t = 0
        for a in range(m):
            ar = lr[a]
            ai = li[a]
            for b in range(a, m):       # conj(l_a) l_b
                upper[e, t] += complex(ar * lr[b] + ai * li[b], ar * li[b] - ai * lr[b])
                t += 1
            H[e, 0, a] += complex(qx * ar, qx * ai)
            H[e, 1, a] += complex(qy * ar, qy * ai)
            H[e, 2, a] += complex(ar, ai)
