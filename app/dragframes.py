"""Drag frames of big drawings: most elements follow a drag by an affine map of their rest path.

Rebuilding every element's ``QPainterPath`` from the deformed points on every drag step is the
editor's slowest part on big drawings (100k curves: ~150 ms of the ~220 ms a step took), yet
with smooth weights a small element (a glyph) moves almost affinely. During a drag, an element
whose best affine map of its rest path draws it within :data:`DRAG_TOL_PX` screen pixels of its
deformed curves keeps its rest path under that map (one ``setTransform``; none while the map it
shows is still within the bound); the others get their exact path. The bound is a bound: see
:class:`ElementAffines`. Straight curves (:data:`STRAIGHT_REL`) are drawn as lines then. Heavy frames are painted without antialiasing while the mouse is down (as Illustrator
and Inkscape do); elements that stay still are painted from cached images
(``app/draglayers.py``). On release every element gets its exact path back and
antialiasing returns; the settled view is the export drawn by resvg (``app/exact.py``), as
before.

:class:`DragFramesMixin` is mixed into the Canvas (a QGraphicsView with ``doc``, ``_art``,
``_drag``, ``_ensure_builder``, ``user_to_view``). Thread: UI thread.
"""
from __future__ import annotations

import numpy as np
from PySide6.QtGui import QPainter, QTransform
from PySide6.QtWidgets import QGraphicsItem

from splineskin.app import dragsums
from splineskin.app.draglayers import DragLayers
from splineskin.app.items import PathBuilder
from splineskin.core.geometry.affine import max_scales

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
    :mod:`app.dragsums` (loaded on a thread when the fits are built), ~10 ms in numpy until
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
        #: (e,) how far an element's rest control points reach from its centre
        self.radius = np.zeros(self.n_elements)
        if len(pe):
            np.maximum.at(self.radius, pe, np.hypot(q[:, 0], q[:, 1]))
        M = np.zeros((self.n_elements, 3, 3))               # Σ [q;1][q;1]ᵀ per element
        for i, a in enumerate((self._qx, self._qy, np.ones(len(pe)))):
            for j, b in enumerate((self._qx, self._qy, np.ones(len(pe)))):
                M[:, i, j] = np.bincount(pe, a * b, self.n_elements)
        cov = M[:, :2, :2]
        tr = cov[:, 0, 0] + cov[:, 1, 1]
        det = cov[:, 0, 0] * cov[:, 1, 1] - cov[:, 0, 1] ** 2
        # an element whose rest points (nearly) lie on a line has no unique affine map (a
        # degenerate one would draw its stroke with zero width): always drawn exactly
        self.usable = (cnt >= 3) & (det > 1e-6 * tr ** 2) & (tr > 0)
        M[~self.usable] = np.eye(3)
        self._Minv = np.linalg.inv(M)
        self._G = np.empty((7, len(pe)))
        self._bounds = np.r_[self._runs, len(pe)].astype(np.int64)
        dragsums.warm_up()    # the compiled sums, loaded off the UI thread

    def fit(self, points: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(A (e,2,3) maps rest → deformed in SVG matrix order [[a,c,e],[b,d,f]], ok (e,) bool:
        the element's mapped rest curves lie within ``tol`` (user units) of ``points``,
        miss (e,): a bound on how far they lie from them, user units)."""
        X = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        if len(X) != self.n_points:
            raise ValueError(f"points must be ({self.n_points // 4},4,2), got {points.shape}")
        if len(X) == 0:
            return np.zeros((self.n_elements, 2, 3)), np.zeros(self.n_elements, dtype=bool), \
                np.full(self.n_elements, np.inf)
        # deformed points relative to their element's rest centre too: smaller sums, less
        # rounding in the residual below
        S = dragsums.element_sums(X, self._bounds, self._run_elem, self._qx, self._qy,
                                  self.centre, self.n_elements)
        fitted = dragsums.element_fits(S, self._Minv, self.centre) if S is not None else None
        if fitted is not None:
            A, sse = fitted
            total = S[:, 6]
        else:   # the compiled loops are not loaded yet: the same values in numpy
            A, sse, total = self._fit_numpy(X)
        # the subtraction in sse loses ~eps·Σ|x|²: added back so that the bound stays a bound
        sse = np.maximum(sse, 0.0) + 16 * np.finfo(float).eps * total
        miss = np.where(self.usable, np.sqrt(sse), np.inf)
        ok = miss <= tol
        return A, ok, miss

    def _fit_numpy(self, X: np.ndarray):
        """:meth:`fit`'s (A, sse, Σ|x|²) in numpy (~10 ms at 100k curves)."""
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
        B = sums[:6].T.reshape(-1, 2, 3)                    # Σ x [q;1]ᵀ
        Ac = B @ self._Minv                                 # x ≈ Ac [q;1]
        sse = sums[6] - np.einsum("eij,eij->e", Ac, B)      # Σ|Ac [q;1] − x|² (least squares)
        A = np.empty_like(Ac)
        L = Ac[:, :, :2]
        A[:, :, :2] = L               # in rest coordinates: q = p − centre, x = p' − centre
        A[:, :, 2] = Ac[:, :, 2] + self.centre - np.einsum("eij,ej->ei", L, self.centre)
        return A, sse, sums[6]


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
        self._affines: ElementAffines | None = None
        self._rest_paths: list | None = None
        self._affine_mode: np.ndarray | None = None   # (e,) bool: item shows rest path + map
        self._rest_offsets: np.ndarray | None = None
        self._px_per_unit = 1.0
        self._shown = np.zeros((0, 2, 3))   # (e,2,3) the maps the items show
        self._aa_paint_ms = 0.0   # the last antialiased drag frame's paint (ms)
        self._lod_paths: list | None = None   # rest paths with straight curves as lines
        self._lod_units = np.zeros(0)         # (e,) what they miss the rest by, user units

    def _update_art_paths(self) -> None:
        """New points on the art items: exact paths, or during a drag affine maps where they
        draw within :data:`DRAG_TOL_PX`."""
        builder = self._ensure_builder()
        affine = self._drag_affines() if self._drag is not None else None
        if self._drag is not None and self._aa_paint_ms > DRAG_AA_MS:
            self.setRenderHint(QPainter.Antialiasing, False)   # back on in end_drag_frames
        if affine is None:
            self._layers.clear()
            self._set_exact_paths(builder, range(len(self._art)))
        else:
            A, ok, miss_px = affine
            art, mode, shown = self._art, self._affine_mode, self._shown
            rest = self._lod_paths if self._lod_paths is not None else self._rest_paths
            fits, dA = self._affines, A - shown
            px = self._px_per_unit
            dL, sA = max_scales(dA[:, :, :2]), max_scales(A[:, :, :2])
            lod = self._lod_units * px          # (e,) the chords' miss at rest (0: none)
            ok &= miss_px + lod * sA <= DRAG_TOL_PX     # ... under the new map
            new = ok & ~mode
            for e in np.flatnonzero(new).tolist():
                art[e].setPath(rest[e])
            # an item keeps the map it shows while that map still draws it within DRAG_TOL_PX:
            # its miss is at most the fit's plus how far the new map moves its points (far
            # from the dragged handles most elements barely move; each skip saves a
            # setTransform), plus its chords' miss under the map it shows (|L − ΔL| ≤ |L| + |ΔL|)
            lag = dL * fits.radius + \
                np.hypot(*(np.einsum("eij,ej->ie", dA[:, :, :2], fits.centre) + dA[:, :, 2].T))
            stale = lag * px + miss_px + lod * (sA + dL) > DRAG_TOL_PX
            chosen = np.flatnonzero(new | (ok & stale))
            # one QTransform refilled (setMatrix) costs half of constructing one per item
            q = QTransform()
            fill, put = q.setMatrix, QGraphicsItem.setTransform
            for e, (a, c, tx, b, d, ty) in zip(chosen.tolist(),
                                               A[chosen].reshape(-1, 6).tolist()):
                fill(a, b, 0.0, c, d, 0.0, tx, ty, 1.0)
                put(art[e], q)
            shown[chosen] = A[chosen]
            mode[ok] = True
            changed = ~ok
            changed[chosen] = True
            self._layers.step(changed)   # before the exact paths: their runs are dropped
            self._set_exact_paths(builder, np.flatnonzero(~ok).tolist())

    def _set_exact_paths(self, builder: PathBuilder, elements) -> None:
        """The exact deformed paths of ``elements`` (indices), without an affine map."""
        if len(elements) == 0:
            return
        mode = self._affine_mode
        paths = builder.build(self.doc.points, None if len(elements) == len(self._art)
                              else elements)
        for e, path in zip(elements, paths):
            item = self._art[e]
            item.setPath(path)
            if mode is not None and mode[e]:
                item.setTransform(QTransform())
        if mode is not None:
            mode[np.asarray(elements, dtype=np.int64)] = False

    def _prepare_affines(self) -> None:
        """After the art is built: the rest paths and affine fits that drag frames use (the
        items' own paths when they show the rest; else one more build)."""
        src = self.doc.source
        rest, offsets = src.rest_points(), src.spline_offsets()
        self._affines = ElementAffines(rest, offsets, self.doc.element_of_spline,
                                       len(self._art))
        self._rest_offsets = offsets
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
                doc.points.shape[0] * 4 != fits.n_points or \
                not np.array_equal(doc.offsets, self._rest_offsets):
            return None
        t = self.user_to_view()
        px_per_unit = max(float(np.linalg.norm([[t.m11(), t.m12()], [t.m21(), t.m22()]], 2)),
                          1e-12)
        self._px_per_unit = px_per_unit
        A, ok, miss = fits.fit(doc.points, DRAG_TOL_PX / px_per_unit)
        return A, ok, miss * px_per_unit

    def end_drag_frames(self) -> None:
        """A drag ended: antialiasing back on, and elements still drawn by an affine map get
        their exact paths (usually the release's own solve has done it already)."""
        self.setRenderHint(QPainter.Antialiasing, True)
        self._layers.clear()
        mode = self._affine_mode
        if mode is not None and mode.any() and self._art:
            self._set_exact_paths(self._ensure_builder(), np.flatnonzero(mode).tolist())

    def _painted_drag_frame(self, ms: float) -> None:
        """A frame was painted in ``ms``: remember it when it was an antialiased drag frame
        (the next drag steps drop antialiasing when it was slow)."""
        if self._drag is not None and self.renderHints() & QPainter.Antialiasing:
            self._aa_paint_ms = ms
