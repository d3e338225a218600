"""Per-element affine fits of a drag: the best affine map of each element's rest control points
onto its deformed ones, with a bound on how far the map draws it from its deformed curves.

:class:`ElementAffines` is built once per drawing by the drag renderer
(``app/drag/frames.py``), which asks it for the fits on every drag step; it owns only the rest
drawing's moments and the last fit's sums (no Qt). Thread: UI thread.
"""
from __future__ import annotations

import numpy as np

from splineskin.app.drag import sums as dragsums
from splineskin.app.drag.clusters import IDENTITY

__all__ = ["ElementAffines", "segment_distance"]


class ElementAffines:
    """Per element, the least-squares affine map of its rest control points onto the deformed
    ones, and whether that map draws the element within a tolerance of its deformed curves.

    Why: on big drawings rebuilding every element's path on every drag step is the editor's
    slowest part (100k curves: ~150 ms), yet with smooth weights a small element (a glyph)
    moves almost affinely. Drawing its *rest* path under its best affine map costs one
    ``setTransform``. The map is used only where it is provably close: with ``q_i`` an
    element's rest control points, ``x_i`` its deformed ones and ``A`` the fit, the sum of
    squared misses ``Σ|A q_i − x_i|²`` bounds the largest miss, and by the convex-hull property
    of Bézier curves the largest control-point miss bounds the distance between the mapped rest
    curve and the deformed curve everywhere.

    Parameters
    ----------
    rest : (s,4,2) float array — rest control points (the topology of the deformed points)
    offsets, element_of_spline, n_elements : as :class:`app.graphics.paths.PathBuilder`

    Cost per :meth:`fit` at 100k curves: ~1.5 ms with the compiled sums of
    :mod:`app.drag.sums` (loaded on a thread when the fits are built), ~10 ms in numpy until
    then; UI thread.
    """

    def __init__(self, rest, offsets, element_of_spline, n_elements: int):
        R = np.asarray(rest, dtype=np.float64).reshape(-1, 2)
        o = np.asarray(offsets, dtype=np.int64)
        curve_elem = np.repeat(np.asarray(element_of_spline, dtype=np.int64), np.diff(o))
        self.curve_element = curve_elem                     # (S,) element of each curve
        pe = np.repeat(curve_elem, 4)                       # element of each control point
        self.n_points, self.n_elements = len(pe), int(n_elements)
        cnt = np.bincount(pe, minlength=self.n_elements).astype(np.float64)
        centre = np.stack([np.bincount(pe, R[:, 0], self.n_elements),
                           np.bincount(pe, R[:, 1], self.n_elements)], 1)
        centre /= np.maximum(cnt, 1.0)[:, None]
        q = R - centre[pe] if len(pe) else R                # centred: well-conditioned sums
        self._qx, self._qy = np.ascontiguousarray(q[:, 0]), np.ascontiguousarray(q[:, 1])
        cp = centre[pe] if len(pe) else R
        self._cx, self._cy = np.ascontiguousarray(cp[:, 0]), np.ascontiguousarray(cp[:, 1])
        # runs of points of one element (an element's splines are contiguous)
        self._runs = np.flatnonzero(np.r_[True, pe[1:] != pe[:-1]]) if len(pe) else \
            np.zeros(0, dtype=np.int64)
        self._run_elem = pe[self._runs] if len(pe) else self._runs
        self.centre = centre   # (e,2)
        #: (e,2) each element's rest box (lo > hi for an element without points)
        self.box_lo = np.full((self.n_elements, 2), np.inf)
        self.box_hi = np.full((self.n_elements, 2), -np.inf)
        if len(pe):
            np.minimum.at(self.box_lo, pe, R)
            np.maximum.at(self.box_hi, pe, R)
        M = np.zeros((self.n_elements, 3, 3))               # Σ [q;1][q;1]ᵀ per element
        for i, a in enumerate((self._qx, self._qy, np.ones(len(pe)))):
            for j, b in enumerate((self._qx, self._qy, np.ones(len(pe)))):
                M[:, i, j] = np.bincount(pe, a * b, self.n_elements)
        self._M = M.copy()   # (e,3,3) the moments themselves (maps other than the fit)
        self._sums: np.ndarray | None = None   # (e,7) the last fit's sums (fit)
        # an element whose rest points (nearly) lie on a line has no unique affine map (a
        # degenerate one would draw its stroke with zero width): always drawn exactly
        self.usable = _spread(cnt, M[:, :2, :2])
        M[~self.usable] = np.eye(3)
        self._Minv = np.linalg.inv(M)
        self._G = np.empty((7, len(pe)))
        self._bounds = np.r_[self._runs, len(pe)].astype(np.int64)
        # each element's curves, as a range when the elements' curves come in element order
        self._curve_start = np.searchsorted(curve_elem, np.arange(self.n_elements + 1)) \
            if np.all(np.diff(curve_elem) >= 0) else None
        dragsums.warm_up()    # the compiled sums, loaded off the UI thread

    def curves_of(self, elements) -> np.ndarray:
        """(n,) int64: the curves of ``elements`` (indices), element by element."""
        elements = np.asarray(elements, dtype=np.int64).reshape(-1)
        st = self._curve_start
        if st is None:
            return np.flatnonzero(np.isin(self.curve_element, elements))
        lo, hi = st[elements], st[elements + 1]
        n = hi - lo
        return np.repeat(lo - np.cumsum(n) + n, n) + np.arange(int(n.sum()))

    def fit(self, points: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(A (e,2,3) maps rest → deformed in SVG matrix order [[a,c,e],[b,d,f]], ok (e,) bool:
        the element's mapped rest curves lie within ``tol`` (user units) of ``points``,
        miss (e,): a bound on how far they lie from them, user units)."""
        X = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        if len(X) != self.n_points:
            raise ValueError(f"points must be ({self.n_points // 4},4,2), got {points.shape}")
        if len(X) == 0:
            self._sums = np.zeros((self.n_elements, 7))
            return np.zeros((self.n_elements, 2, 3)), np.zeros(self.n_elements, dtype=bool), \
                np.full(self.n_elements, np.inf)
        # deformed points relative to their element's rest centre too: smaller sums, less
        # rounding in the residual below
        S = dragsums.element_sums(X, self._bounds, self._run_elem, self._qx, self._qy,
                                  self.centre, self.n_elements)
        if S is None:   # the compiled loops are not loaded yet: the same values in numpy
            S = self._sums_numpy(X)
        return self.fit_sums(S, tol)

    def fit_sums(self, S: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`fit` from the element sums ``S`` (e,7) of the deformed points (what
        :func:`app.drag.sums.element_sums` computes from them, or
        :class:`splineskin.core.skin2d.moments.GroupMoments` from the transforms, with
        ``Σ|x|²`` as an upper bound)."""
        fitted = dragsums.element_fits(S, self._Minv, self.centre)
        A, sse = fitted if fitted is not None else self._fits_numpy(S)
        self._sums = S
        total = S[:, 6]
        # the subtraction in sse loses ~eps·Σ|x|²: added back so that the bound stays a bound
        sse = np.maximum(sse, 0.0) + 16 * np.finfo(float).eps * total
        miss = np.where(self.usable, np.sqrt(sse), np.inf)
        ok = miss <= tol
        return A, ok, miss

    def _sums_numpy(self, X: np.ndarray) -> np.ndarray:
        """:func:`app.drag.sums.element_sums` in numpy (e,7) (~10 ms at 100k curves)."""
        x, y, G = X[:, 0] - self._cx, X[:, 1] - self._cy, self._G
        np.multiply(x, self._qx, out=G[0])
        np.multiply(x, self._qy, out=G[1])
        G[2] = x
        np.multiply(y, self._qx, out=G[3])
        np.multiply(y, self._qy, out=G[4])
        G[5] = y
        np.multiply(x, x, out=G[6])
        G[6] += y * y
        sums = np.zeros((7, self.n_elements))
        np.add.at(sums.T, self._run_elem, np.add.reduceat(G, self._runs, axis=1).T)
        return np.ascontiguousarray(sums.T)

    def _fits_numpy(self, S: np.ndarray):
        """:func:`app.drag.sums.element_fits` in numpy: (A (e,2,3), sse (e,))."""
        B = S[:, :6].reshape(-1, 2, 3)                      # Σ x [q;1]ᵀ
        Ac = B @ self._Minv                                 # x ≈ Ac [q;1]
        sse = S[:, 6] - np.einsum("eij,eij->e", Ac, B)      # Σ|Ac [q;1] − x|² (least squares)
        A = np.empty_like(Ac)
        L = Ac[:, :, :2]
        A[:, :, :2] = L               # in rest coordinates: q = p − centre, x = p' − centre
        A[:, :, 2] = Ac[:, :, 2] + self.centre - np.einsum("eij,ej->ei", L, self.centre)
        return A, sse

    def sse_under(self, maps: np.ndarray) -> np.ndarray:
        """(e,) for the points of the last :meth:`fit`: each element's sum of squared misses
        ``Σ|D p − x|²`` when its rest points ``p`` are drawn under its map ``D`` of ``maps``
        (e,2,3) (rest → drawn, SVG matrix order) instead of its fit; rounding accounted for,
        so its square root bounds the largest control-point miss (as in :meth:`fit`).
        Compiled (:func:`app.drag.sums.sse_under`), with this numpy twin until it is loaded."""
        S, M = self._sums, self._M
        done = dragsums.sse_under(S, M, self.centre, maps)
        sse, quad = done if done is not None else self._sse_numpy(maps)
        return np.maximum(sse, 0.0) + 32 * np.finfo(float).eps * (S[:, 6] + quad)

    def _sse_numpy(self, maps: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`sse_under`'s (sse, |quad|) before the rounding slack, in numpy."""
        S, M, cx, cy = self._sums, self._M, self.centre[:, 0], self.centre[:, 1]
        m00, m01, m02 = M[:, 0, 0], M[:, 0, 1], M[:, 0, 2]
        m11, m12, m22 = M[:, 1, 1], M[:, 1, 2], M[:, 2, 2]
        dot = quad = 0.0
        for i, c in ((0, cx), (1, cy)):
            # row i of the map in the element's centred coordinates: [L_i | L_i c + t_i − c_i]
            r0, r1 = maps[:, i, 0], maps[:, i, 1]
            r2 = r0 * cx + r1 * cy + maps[:, i, 2] - c
            dot = dot + r0 * S[:, 3 * i] + r1 * S[:, 3 * i + 1] + r2 * S[:, 3 * i + 2]
            quad = quad + m00 * r0 * r0 + m11 * r1 * r1 + m22 * r2 * r2 + \
                2.0 * (m01 * r0 * r1 + m02 * r0 * r2 + m12 * r1 * r2)
        # Σ|x|² − 2 Σ x·C[q;1] + Σ|C[q;1]|²
        return S[:, 6] - 2.0 * dot + quad, np.abs(quad)

    def group_fits(self, starts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(C (k,2,3), usable (k,) bool) for the points of the last :meth:`fit`: the least
        squares map of the rest points of each run ``starts[i]:starts[i+1]`` of elements
        (``starts`` (k+1,), runs not empty) onto their points, from the elements' sums (no
        pass over the points). A run whose rest points lie on a line is not usable (its C is
        the identity)."""
        S, M = self._sums, self._M
        starts = np.asarray(starts, dtype=np.int64)
        k = len(starts) - 1
        C = np.tile(IDENTITY, (k, 1, 1))
        if k == 0 or self.n_elements == 0:
            return C, np.zeros(k, dtype=bool)
        done = dragsums.group_fits(S, M, self.centre, starts)
        if done is not None:
            return done
        Q, m, XQ, x, nk, ck = self._group_sums(starts)
        # least squares in closed form (Schur complement of the count): L = Bc cov⁻¹
        w = 1.0 / np.maximum(nk, 1.0)
        cov = Q - m[:, :, None] * m[:, None, :] * w[:, None, None]
        Bc = XQ - x[:, :, None] * m[:, None, :] * w[:, None, None]
        usable = _spread(nk, cov)
        det = np.where(usable, cov[:, 0, 0] * cov[:, 1, 1] - cov[:, 0, 1] * cov[:, 1, 0], 1.0)
        inv = np.stack([np.stack([cov[:, 1, 1], -cov[:, 0, 1]], 1),
                        np.stack([-cov[:, 1, 0], cov[:, 0, 0]], 1)], 1) / det[:, None, None]
        L = Bc @ inv
        tc = (x - np.einsum("kij,kj->ki", L, m)) * w[:, None]     # about the group's centre
        t = tc + ck - np.einsum("kij,kj->ki", L, ck)
        C[usable, :, :2] = L[usable]
        C[usable, :, 2] = t[usable]
        return C, usable

    def _group_sums(self, starts: np.ndarray):
        """:meth:`group_fits`' moments in numpy (what runs until the compiled
        :func:`app.drag.sums.group_fits` is loaded)."""
        S, M = self._sums, self._M
        k = len(starts) - 1
        heads = starts[:-1]
        group = np.repeat(np.arange(k), np.diff(starts))
        n = M[:, 2, 2]
        nk = np.add.reduceat(n, heads)
        ck = np.add.reduceat(n[:, None] * self.centre, heads) / np.maximum(nk, 1.0)[:, None]
        d = self.centre - ck[group]                          # element centre − group centre
        s = M[:, :2, 2]                                      # Σ q (0 up to rounding)
        nd = n[:, None] * d
        X = S[:, [2, 5]]                                     # Σ x (centred on the element)
        # moments and sums about the group's centre (q → q + d, x → x + d), summed per group:
        # Σ (q+d)(q+d)ᵀ, Σ (q+d), Σ (x+d)(q+d)ᵀ, Σ (x+d)
        sd = s[:, :, None] * d[:, None, :]
        Q = np.add.reduceat(M[:, :2, :2] + sd + np.swapaxes(sd, 1, 2) +
                            nd[:, :, None] * d[:, None, :], heads)
        m = np.add.reduceat(s + nd, heads)
        B = S[:, [0, 1, 3, 4]].reshape(-1, 2, 2)
        XQ = np.add.reduceat(B + X[:, :, None] * d[:, None, :] + d[:, :, None] * s[:, None, :]
                             + nd[:, :, None] * d[:, None, :], heads)
        x = np.add.reduceat(X + nd, heads)
        return Q, m, XQ, x, nk, ck


def _spread(count: np.ndarray, cov: np.ndarray) -> np.ndarray:
    """(n,) bool: point sets of ``count`` (n,) points with centred second moments ``cov``
    (n,2,2) that span the plane well enough for a unique affine map (not (nearly) on a line;
    the compiled group fits of app/drag/sums_kernel.py apply the same test)."""
    tr = cov[:, 0, 0] + cov[:, 1, 1]
    det = cov[:, 0, 0] * cov[:, 1, 1] - cov[:, 0, 1] * cov[:, 1, 0]
    return (count >= 3) & (tr > 0) & (det > 1e-6 * tr ** 2)


def segment_distance(P: np.ndarray, A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """(s,) distance of each point of ``P`` (s,2) to the segment ``A``–``B`` (s,2 each)."""
    d = B - A
    L2 = (d * d).sum(axis=1)
    t = np.clip(((P - A) * d).sum(axis=1) / np.where(L2 > 0, L2, 1.0), 0.0, 1.0)
    return np.hypot(*(A + t[:, None] * d - P).T)
