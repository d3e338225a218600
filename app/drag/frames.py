"""Drag frames of big drawings: most elements follow a drag by an affine map of their rest path.

Rebuilding every element's ``QPainterPath`` from the deformed points on every drag step is the
editor's slowest part on big drawings (100k curves: ~150 ms of the ~220 ms a step took), yet
with smooth weights a small element (a glyph) moves almost affinely. During a drag, an element
whose best affine map of its rest path draws it within :data:`DRAG_TOL_PX` screen pixels of its
deformed curves keeps its rest path under that map (one ``setTransform``; none while the map it
shows is still within the bound), and where one map draws a whole cluster of neighbouring
elements that well it goes on the cluster's parent item instead (``app/drag/clusters.py``); the
others get their exact path. The bound is a bound: see :class:`ElementAffines`. Straight
curves (:data:`STRAIGHT_REL`) are drawn as lines then. Heavy frames are painted without
antialiasing while the mouse is down (as Illustrator and Inkscape do); elements that stay
still are painted from cached images (``app/drag/layers.py``), and on heavy frames clusters
that move under one map from an image of their rest art (``app/drag/sprites.py``). On release
every element gets its exact path back and antialiasing returns; the settled view is the
export drawn by resvg (``app/canvas/exact.py``), as before.

On a big drawing with few handles a step does not even solve all of it: the document defers
a drag step's regular solve to the first read of its points (``EditorDocument.points``), the
elements' fit sums come straight from the transforms (the final operator's
:class:`~splineskin.core.skin2d.moments.GroupMoments`, built on a thread of their own once it
is in use; 100k curves, 4 handles: ~5 → ~3 ms a step with the fits' pass over the points
gone too) and only the elements drawn exactly have their curves solved
(``Deformer.solve_curves``). Whatever reads the points still gets them exact.

:class:`DragFramesMixin` is mixed into the Canvas (a QGraphicsView with ``doc``, ``_art``,
``_drag``, ``_ensure_builder``, ``user_to_view``). Thread: UI thread.
"""
from __future__ import annotations

import numpy as np
from PySide6.QtGui import QPainter, QTransform

from splineskin.app.drag import sums as dragsums
from splineskin.app.drag.clusters import IDENTITY, Clusters, moved, partition, set_maps
from splineskin.app.drag.layers import DragLayers
from splineskin.app.drag.sprites import Sprites
from splineskin.app.graphics.paths import PathBuilder
from splineskin.core import parallel
from splineskin.core.errors import SolverError
from splineskin.core.geometry.affine import max_scales
from splineskin.core.skin2d.moments import GroupMoments

#: During a drag an element may be drawn as its rest path under its best affine map when that
#: draws it within this many screen pixels of its exact deformed curves (a quarter pixel is
#: below what antialiasing shows); at rest every element is exact.
DRAG_TOL_PX = 0.25
#: While dragging, a curve whose inner control points lie within this fraction of the
#: drawing's size of its chord is drawn as that chord: the lines of an SVG are cubics here,
#: and as lines they rasterise faster (100k glyph page: paint ~20 -> ~17 ms). What a chord
#: misses is counted in its element's bound. (Straightening curves that are only nearly
#: straight, e.g. within 0.1 px, was slower: it leaves less of the tolerance to the maps, so
#: more elements need a new map on each step.)
STRAIGHT_REL = 1e-9
#: A drag draws the art without antialiasing once an antialiased drag frame took longer than
#: this to paint (ms; heavy drawings, as Illustrator and Inkscape do); full quality on release.
DRAG_AA_MS = 12.0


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
    offsets, element_of_spline, n_elements : as :class:`PathBuilder`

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
    the compiled group fits of app/dragsums_kernel apply the same test)."""
    tr = cov[:, 0, 0] + cov[:, 1, 1]
    det = cov[:, 0, 0] * cov[:, 1, 1] - cov[:, 0, 1] * cov[:, 1, 0]
    return (count >= 3) & (tr > 0) & (det > 1e-6 * tr ** 2)


def _segment_distance(P: np.ndarray, A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """(s,) distance of each point of ``P`` (s,2) to the segment ``A``–``B`` (s,2 each)."""
    d = B - A
    L2 = (d * d).sum(axis=1)
    t = np.clip(((P - A) * d).sum(axis=1) / np.where(L2 > 0, L2, 1.0), 0.0, 1.0)
    return np.hypot(*(A + t[:, None] * d - P).T)


class DragFramesMixin:
    """The canvas's drag frames (module docstring)."""

    def _init_drag_frames(self) -> None:
        old = getattr(self, "_layers", None)
        if old is not None:
            old.clear()
        self._layers = DragLayers(self)   # still elements painted from images (draglayers)
        old = getattr(self, "_sprites", None)
        if old is not None:
            old.clear()
        self._sprites = Sprites(self)     # whole clusters of heavy drags drawn from images
        old = getattr(self, "_clusters", None)
        if old is not None:
            old.remove()
        self._affines: ElementAffines | None = None
        self._clusters: Clusters | None = None   # cluster items of the art (dragclusters)
        self._rest_paths: list | None = None
        self._affine_mode: np.ndarray | None = None   # (e,) bool: item shows rest path + map
        self._rest_offsets: np.ndarray | None = None
        self._px_per_unit = 1.0
        self._shown = np.zeros((0, 2, 3))   # (e,2,3) the maps the items show
        self._aa_paint_ms = 0.0   # the last antialiased drag frame's paint (ms)
        self._lod_paths: list | None = None   # rest paths with straight curves as lines
        self._lod_units = np.zeros(0)         # (e,) what they miss the rest by, user units
        # (operator, fits, Future[GroupMoments]): the elements' moments of the final operator
        self._moments: tuple | None = None

    def _update_art_paths(self) -> None:
        """New points on the art items: exact paths, or during a drag affine maps where they
        draw within :data:`DRAG_TOL_PX`."""
        builder = self._ensure_builder()
        affine = self._drag_affines() if self._drag is not None else None
        heavy = self._drag is not None and self._aa_paint_ms > DRAG_AA_MS
        if heavy:
            self.setRenderHint(QPainter.Antialiasing, False)   # back on in end_drag_frames
        if affine is None:
            self._layers.clear()
            self._sprites.off()
            self._set_exact_paths(builder, range(len(self._art)))
        else:
            self._show_maps(builder, *affine)
            self._sprites.step(heavy)   # after the exact paths: their clusters paint live

    def _show_maps(self, builder: PathBuilder, A: np.ndarray, ok: np.ndarray,
                   miss_px: np.ndarray) -> None:
        """A drag step's maps (:meth:`_drag_affines`: the elements' fits ``A`` (e,2,3),
        ``ok`` (e,), ``miss_px`` (e,)) onto the items: a cluster that one map draws within
        :data:`DRAG_TOL_PX` gets it on its cluster item (``app/drag/clusters.py``); in the
        others each element gets its own map, or its exact path where no map is close."""
        art, mode, shown, cl = self._art, self._affine_mode, self._shown, self._clusters
        rest = self.drag_rest_paths()
        fits, px, tol = self._affines, self._px_per_unit, DRAG_TOL_PX
        lod = self._lod_units * px          # (e,) the chords' miss at rest (0: none)
        heads = cl.starts[:-1]

        def miss_under(D):   # (e,) px: bound on an element's miss drawn as rest under D
            return np.sqrt(fits.sse_under(D)) * px + lod * max_scales(D[:, :, :2])

        # a whole cluster keeps the map it shows while that map draws each of its elements
        # within the tolerance (far from the dragged handle most clusters barely move); else
        # its own fit, when that draws them all within it
        whole_was = cl.whole
        keep = whole_was & (np.maximum.reduceat(miss_under(cl.shown[cl.of]), heads) <= tol)
        C, usable = fits.group_fits(cl.starts)
        fine = usable & (np.maximum.reduceat(miss_under(C[cl.of]), heads) <= tol)
        whole = keep | fine
        refit, left = whole & ~keep, whole_was & ~whole     # (k,) bool
        cl.show_maps(np.flatnonzero(refit), C[refit])
        cl.reset(np.flatnonzero(left))
        cl.whole = whole
        in_whole = whole[cl.of]
        # elements of a cluster that just became whole: rest path at the identity
        enter = in_whole & ~whole_was[cl.of]
        for e in np.flatnonzero(enter & ~mode).tolist():
            art[e].setPath(rest[e])
        eye = QTransform()
        for e in np.flatnonzero(enter & mode & moved(shown)).tolist():
            art[e].setTransform(eye)
        shown[enter] = IDENTITY
        mode[enter] = True
        # elements of the other clusters (their cluster item at the identity): own maps
        loose = ~in_whole
        ok = ok & loose & (miss_px + lod * max_scales(A[:, :, :2]) <= tol)
        new = ok & ~mode
        for e in np.flatnonzero(new).tolist():
            art[e].setPath(rest[e])
        # an item keeps the map it shows while that map still draws it within the tolerance
        stale = miss_under(shown) > tol
        chosen = np.flatnonzero(new | (ok & stale))
        set_maps(art, chosen, A[chosen])
        shown[chosen] = A[chosen]
        mode[ok] = True
        exact = loose & ~ok
        changed = exact | enter
        changed[chosen] = True
        changed |= (refit | left)[cl.of]   # a cluster item's new map moves all its elements
        self._layers.step(changed)   # before the exact paths: their runs are dropped
        self._set_exact_paths(builder, np.flatnonzero(exact).tolist())

    def drag_rest_paths(self) -> list | None:
        """The rest paths that elements drawn by an affine map show during a drag (with
        straight curves as lines where there are some), one per element; None before the art
        is built."""
        return self._lod_paths if self._lod_paths is not None else self._rest_paths

    def _set_exact_paths(self, builder: PathBuilder, elements) -> None:
        """The exact deformed paths of ``elements`` (indices), without an affine map (the
        elements of a whole cluster all get theirs, and their cluster item the identity)."""
        if len(elements) == 0:
            return
        mode, cl = self._affine_mode, self._clusters
        if cl is not None and cl.whole.any():
            hit = np.unique(cl.of[np.asarray(elements, dtype=np.int64)])
            hit = hit[cl.whole[hit]]
            if len(hit):
                members = np.flatnonzero(np.isin(cl.of, hit))
                elements = np.union1d(np.asarray(elements, dtype=np.int64), members).tolist()
                cl.reset(hit)
        every = len(elements) == len(self._art)
        paths = builder.build(self.doc.points if every else self._points_of(elements),
                              None if every else elements)
        for e, path in zip(elements, paths):
            item = self._art[e]
            item.setPath(path)
            if mode is not None and mode[e]:
                item.setTransform(QTransform())
        if mode is not None:
            mode[np.asarray(elements, dtype=np.int64)] = False

    def _prepare_clusters(self, n_elements: int) -> list:
        """Before the art is built: the affine fits of the rest drawing and its cluster items
        (children of ``root``); returns each element's parent item (n_elements,)."""
        src = self.doc.source
        rest, offsets = src.rest_points(), src.spline_offsets()
        self._affines = fits = ElementAffines(rest, offsets, self.doc.element_of_spline,
                                              n_elements)
        self._rest_offsets = offsets
        self._clusters = cl = Clusters(partition(fits.box_lo, fits.box_hi), self.root)
        return [cl.items[k] for k in cl.of.tolist()]

    def art_transform(self, e: int) -> QTransform:
        """Element ``e``'s item → user coordinates (its own map after its cluster's)."""
        item = self._art[e]
        cl = self._clusters
        parent = cl.items[int(cl.of[e])].transform() if cl is not None else QTransform()
        return item.transform() * parent

    def _prepare_affines(self) -> None:
        """After the art is built: the rest paths that drag frames use (the items' own paths
        when they show the rest; else one more build)."""
        src = self.doc.source
        rest = src.rest_points()
        builder = self._ensure_builder()
        if self.doc.points.shape == rest.shape and np.array_equal(self.doc.points, rest):
            self._rest_paths = [item.path() for item in self._art]
        else:
            self._rest_paths = builder.build(rest) if builder.curve_count == len(rest) else None
        self._affine_mode = np.zeros(len(self._art), dtype=bool)
        self._shown = np.zeros((len(self._art), 2, 3))   # the maps the items show
        self._prepare_lines(rest)

    def _prepare_lines(self, rest: np.ndarray) -> None:
        """The rest paths with straight curves as lines (:data:`STRAIGHT_REL`), for drag
        frames; built once with the fits (about as long as building the art's paths)."""
        self._lod_paths = None
        self._lod_units = np.zeros(len(self._art))
        builder = self._ensure_builder()
        if self._rest_paths is None or builder.curve_count != len(rest) or len(rest) == 0:
            return
        P0, P1, P2, P3 = (rest[:, i] for i in range(4))
        d = np.maximum(_segment_distance(P1, P0, P3), _segment_distance(P2, P0, P3))
        flat_pts = rest.reshape(-1, 2)
        size = float(np.ptp(flat_pts, axis=0).max()) if len(flat_pts) else 0.0
        straight = d <= STRAIGHT_REL * max(size, 1e-300)
        if not straight.any():
            return
        self._lod_paths = builder.coarsened(straight).build(rest)
        np.maximum.at(self._lod_units, self._affines.curve_element[straight], d[straight])

    def _drag_affines(self):
        """(A (e,2,3), ok (e,), miss (e,) in screen px): :meth:`ElementAffines.fit` for the
        current points within :data:`DRAG_TOL_PX` on screen, or None when the points' curves
        are not the rest drawing's (an adaptive refinement split them)."""
        doc, fits = self.doc, self._affines
        if fits is None or self._rest_paths is None or \
                doc.curve_count * 4 != fits.n_points or \
                not np.array_equal(doc.offsets, self._rest_offsets):
            return None
        t = self.user_to_view()
        px_per_unit = max(float(max_scales(np.array([[[t.m11(), t.m21()],
                                                     [t.m12(), t.m22()]]]))[0]), 1e-12)
        self._px_per_unit = px_per_unit
        tol = DRAG_TOL_PX / px_per_unit
        gm = self._step_moments()
        if gm is None:
            A, ok, miss = fits.fit(doc.points, tol)
        else:   # the step's solve is deferred: its sums straight from the transforms
            A, ok, miss = fits.fit_sums(doc.solve_deferred(
                lambda _d, T: dragsums.moment_sums(gm, T)), tol)
        return A, ok, miss * px_per_unit

    # -- drag steps from the transforms (core/skin2d/moments.py) -----------------------
    def _prepare_moments(self) -> None:
        """The final operator is in use: build its elements' moments on a background thread
        where a drag step from them is cheaper than the regular solve and a pass over the
        points (:meth:`GroupMoments.worthwhile`: big drawings, a few handles)."""
        doc, fits = self.doc, self._affines
        op = getattr(doc.deformer, "operator", None) if doc.operator_ready else None
        if fits is None or getattr(op, "G", None) is None or op.n_curves * 4 != fits.n_points:
            return
        if self._moments is not None and self._moments[0] is op and self._moments[1] is fits:
            return
        self._moments = None
        if GroupMoments.worthwhile(op.n_curves, fits.n_elements, op.k):
            job = parallel.build_thread().submit(GroupMoments, op.G, op.z0, op.rest,
                                                 fits.curve_element, fits.centre)
            self._moments = (op, fits, job)

    def _step_moments(self):
        """The GroupMoments of this drag step's operator when its solve is deferred and they
        are built, else None (the step reads the points)."""
        deferred, m = self.doc.deferred(), self._moments
        if deferred is None or m is None or getattr(deferred[0], "operator", None) is not m[0] \
                or m[1] is not self._affines or not m[2].done():
            return None
        try:
            return m[2].result()
        except (SolverError, MemoryError):   # not for this drawing: drag from the points
            self._moments = None
            return None

    def _points_of(self, elements) -> np.ndarray:
        """(S,4,2) points for building the paths of ``elements``: the document's, or while a
        drag step's solve is deferred an array whose rows of those elements' curves alone
        hold it (solved for them only; the other rows are not set)."""
        deferred, fits = self.doc.deferred(), self._affines
        if deferred is None or fits is None or not hasattr(deferred[0], "solve_curves") or \
                deferred[0].n_curves * 4 != fits.n_points:
            return self.doc.points
        curves = fits.curves_of(elements)
        P = np.empty((deferred[0].n_curves, 4, 2))
        P[curves] = self.doc.solve_deferred(lambda d, T: d.solve_curves(T, curves))
        return P

    def end_drag_frames(self) -> None:
        """A drag ended: antialiasing back on, and elements still drawn by an affine map get
        their exact paths (usually the release's own solve has done it already)."""
        self.setRenderHint(QPainter.Antialiasing, True)
        self._layers.clear()
        self._sprites.off()
        mode = self._affine_mode
        if mode is not None and mode.any() and self._art:
            self._set_exact_paths(self._ensure_builder(), np.flatnonzero(mode).tolist())

    def _painted_drag_frame(self, ms: float) -> None:
        """A frame was painted in ``ms``: remember it when it was an antialiased drag frame
        (the next drag steps drop antialiasing when it was slow)."""
        if self._drag is not None and self.renderHints() & QPainter.Antialiasing:
            self._aa_paint_ms = ms

