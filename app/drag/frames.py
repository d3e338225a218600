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

:class:`DragRenderer` is the canvas's drag renderer, an object the canvas owns. It owns the
drag state of the art: the per-element fits (:class:`~app.drag.affines.ElementAffines`), the
cluster items (:class:`~app.drag.clusters.Clusters`), the drag layers and sprites, the rest paths
the maps draw, what map each item shows, the last antialiased frame's paint time and the moments
of the final operator. It reads the canvas (``view``: ``doc``, ``art``, ``paints``, ``root``,
``ensure_builder()``, ``user_to_view()``, its viewport and render hints) and sets the art items'
paths and maps; the canvas tells it when the drawing, the points, the operator or the view
change and when a drag ends. It never imports the canvas (``app.drag`` sits below
``app.canvas``). Thread: UI thread.
"""
from __future__ import annotations

import warnings

import numpy as np
from PySide6.QtGui import QPainter, QTransform

from splineskin.app.drag import sums as dragsums
from splineskin.app.drag.affines import ElementAffines, segment_distance
from splineskin.app.drag.clusters import IDENTITY, Clusters, moved, partition, set_maps
from splineskin.app.drag.layers import DragLayers
from splineskin.app.drag.pictures import LivePictures
from splineskin.app.drag.sprites import Sprites
from splineskin.app.graphics.paths import PathBuilder
from splineskin.core import parallel
from splineskin.core.errors import SolverError, SplineSkinWarning
from splineskin.core.geometry.affine import max_scales
from splineskin.core.svg import picture
from splineskin.core.skin2d.moments import GroupMoments

__all__ = ["DRAG_TOL_PX", "STRAIGHT_REL", "DRAG_AA_MS", "DragRenderer", "ElementAffines"]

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



class DragRenderer:
    """The drag rendering of one canvas (module docstring). ``view`` is the canvas: a
    QGraphicsView with ``doc``, ``art`` (path items, one per element, in paint order),
    ``paints``, ``root``, ``ensure_builder()`` and ``user_to_view()``.

    Public state, read by the drag layers and sprites it owns and by tests: ``clusters``,
    ``layers``, ``sprites``, ``moments`` and ``aa_paint_ms``."""

    def __init__(self, view):
        self.view = view
        self.layers = DragLayers(self)   # still elements painted from images (layers.py)
        self.sprites = Sprites(self)     # whole clusters of heavy drags drawn from images
        self.pictures = LivePictures(self.picture_pose)   # <image>s as bent meshes
        self.clusters: Clusters | None = None   # cluster items of the art (clusters.py)
        self.reset()

    def reset(self) -> None:
        """A new drawing (or none): every drag structure of the old one is dropped."""
        self.layers.clear()
        self.layers = DragLayers(self)
        self.sprites.clear()
        self.sprites = Sprites(self)
        self.pictures.clear()
        if self.clusters is not None:
            self.clusters.remove()
        self.clusters = None
        self._affines: ElementAffines | None = None
        self._rest_paths: list | None = None
        self._affine_mode: np.ndarray | None = None   # (e,) bool: item shows rest path + map
        self._rest_offsets: np.ndarray | None = None
        self._px_per_unit = 1.0
        self._shown = np.zeros((0, 2, 3))   # (e,2,3) the maps the items show
        self.aa_paint_ms = 0.0   # the last antialiased drag frame's paint (ms)
        self._lod_paths: list | None = None   # rest paths with straight curves as lines
        self._lod_units = np.zeros(0)         # (e,) what they miss the rest by, user units
        # (operator, fits, Future[GroupMoments]): the elements' moments of the final operator
        self.moments: tuple | None = None

    def update_art_paths(self, dragging: bool) -> None:
        """New points on the art items: exact paths, or during a drag (``dragging``) affine
        maps where they draw within :data:`DRAG_TOL_PX`."""
        view = self.view
        builder = view.ensure_builder()
        affine = self._drag_affines() if dragging else None
        heavy = dragging and self.aa_paint_ms > DRAG_AA_MS
        if heavy:
            view.setRenderHint(QPainter.Antialiasing, False)   # back on in end_drag
        if affine is None:
            self.layers.clear()
            self.sprites.off()
            self._set_exact_paths(builder, range(len(view.art)))
        else:
            self._show_maps(builder, *affine)
            self.sprites.step(heavy)   # after the exact paths: their clusters paint live
        self.pictures.refresh()

    def _show_maps(self, builder: PathBuilder, A: np.ndarray, ok: np.ndarray,
                   miss_px: np.ndarray) -> None:
        """A drag step's maps (:meth:`_drag_affines`: the elements' fits ``A`` (e,2,3),
        ``ok`` (e,), ``miss_px`` (e,)) onto the items: a cluster that one map draws within
        :data:`DRAG_TOL_PX` gets it on its cluster item (``app/drag/clusters.py``); in the
        others each element gets its own map, or its exact path where no map is close."""
        art, mode, shown, cl = self.view.art, self._affine_mode, self._shown, self.clusters
        rest = self.rest_paths()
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
        fine = usable & ~cl.pinned & (np.maximum.reduceat(miss_under(C[cl.of]), heads) <= tol)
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
        self.layers.step(changed)   # before the exact paths: their runs are dropped
        self._set_exact_paths(builder, np.flatnonzero(exact).tolist())

    def rest_paths(self) -> list | None:
        """The rest paths that elements drawn by an affine map show during a drag (with
        straight curves as lines where there are some), one per element; None before the art
        is built."""
        return self._lod_paths if self._lod_paths is not None else self._rest_paths

    def _set_exact_paths(self, builder: PathBuilder, elements) -> None:
        """The exact deformed paths of ``elements`` (indices), without an affine map (the
        elements of a whole cluster all get theirs, and their cluster item the identity)."""
        if len(elements) == 0:
            return
        mode, cl, art = self._affine_mode, self.clusters, self.view.art
        if cl is not None and cl.whole.any():
            hit = np.unique(cl.of[np.asarray(elements, dtype=np.int64)])
            hit = hit[cl.whole[hit]]
            if len(hit):
                members = np.flatnonzero(np.isin(cl.of, hit))
                elements = np.union1d(np.asarray(elements, dtype=np.int64), members).tolist()
                cl.reset(hit)
        every = len(elements) == len(art)
        paths = builder.build(self.view.doc.points if every else self._points_of(elements),
                              None if every else elements)
        for e, path in zip(elements, paths):
            item = art[e]
            item.setPath(path)
            if mode is not None and mode[e]:
                item.setTransform(QTransform())
        if mode is not None:
            mode[np.asarray(elements, dtype=np.int64)] = False

    def prepare_clusters(self, n_elements: int) -> list:
        """Before the art is built: the affine fits of the rest drawing and its cluster items
        (children of the canvas's ``root``); returns each element's parent item (n_elements,)."""
        doc = self.view.doc
        src = doc.source
        rest, offsets = src.rest_points(), src.spline_offsets()
        self._affines = fits = ElementAffines(rest, offsets, doc.element_of_spline, n_elements)
        self._rest_offsets = offsets
        self.clusters = cl = Clusters(partition(fits.box_lo, fits.box_hi), self.view.root)
        parents = [cl.items[k] for k in cl.of.tolist()]
        for message in self.pictures.build(src, doc.path, parents):   # (the Problems dock)
            warnings.warn(SplineSkinWarning(message), stacklevel=2)
        cl.pinned[cl.of[self.pictures.parents(n_elements)]] = True
        return parents

    def picture_pose(self):
        """(weight field, transforms (k,2,3)) of the solve the art shows, or None (the live
        pictures' pose: ``app/drag/pictures.py``)."""
        doc = self.view.doc
        field = picture.field_for(doc.solver.usable(), len(doc.transforms)) \
            if doc.handle_count else None
        return None if field is None else (field, doc.transforms)

    def art_transform(self, e: int) -> QTransform:
        """Element ``e``'s item → user coordinates (its own map after its cluster's)."""
        item = self.view.art[e]
        cl = self.clusters
        parent = cl.items[int(cl.of[e])].transform() if cl is not None else QTransform()
        return item.transform() * parent

    def prepare_affines(self) -> None:
        """After the art is built: the rest paths that drag frames use (the items' own paths
        when they show the rest; else one more build)."""
        view = self.view
        rest = view.doc.source.rest_points()
        builder, art, points = view.ensure_builder(), view.art, view.doc.points
        if points.shape == rest.shape and np.array_equal(points, rest):
            self._rest_paths = [item.path() for item in art]
        else:
            self._rest_paths = builder.build(rest) if builder.curve_count == len(rest) else None
        self._affine_mode = np.zeros(len(art), dtype=bool)
        self._shown = np.zeros((len(art), 2, 3))   # the maps the items show
        self._prepare_lines(rest)

    def _prepare_lines(self, rest: np.ndarray) -> None:
        """The rest paths with straight curves as lines (:data:`STRAIGHT_REL`), for drag
        frames; built once with the fits (about as long as building the art's paths)."""
        self._lod_paths = None
        self._lod_units = np.zeros(len(self.view.art))
        builder = self.view.ensure_builder()
        if self._rest_paths is None or builder.curve_count != len(rest) or len(rest) == 0:
            return
        P0, P1, P2, P3 = (rest[:, i] for i in range(4))
        d = np.maximum(segment_distance(P1, P0, P3), segment_distance(P2, P0, P3))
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
        doc, fits = self.view.doc, self._affines
        if fits is None or self._rest_paths is None or \
                doc.curve_count * 4 != fits.n_points or \
                not np.array_equal(doc.offsets, self._rest_offsets):
            return None
        t = self.view.user_to_view()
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
    def prepare_moments(self) -> None:
        """The final operator is in use: build its elements' moments on a background thread
        where a drag step from them is cheaper than the regular solve and a pass over the
        points (:meth:`GroupMoments.worthwhile`: big drawings, a few handles)."""
        doc, fits = self.view.doc, self._affines
        op = getattr(doc.deformer, "operator", None) if doc.operator_ready else None
        if fits is None or getattr(op, "G", None) is None or op.n_curves * 4 != fits.n_points:
            return
        if self.moments is not None and self.moments[0] is op and self.moments[1] is fits:
            return
        self.moments = None
        if GroupMoments.worthwhile(op.n_curves, fits.n_elements, op.k):
            job = parallel.build_thread().submit(GroupMoments, op.G, op.z0, op.rest,
                                                 fits.curve_element, fits.centre)
            self.moments = (op, fits, job)

    def _step_moments(self):
        """The GroupMoments of this drag step's operator when its solve is deferred and they
        are built, else None (the step reads the points)."""
        deferred, m = self.view.doc.deferred(), self.moments
        if deferred is None or m is None or getattr(deferred[0], "operator", None) is not m[0] \
                or m[1] is not self._affines or not m[2].done():
            return None
        try:
            return m[2].result()
        except (SolverError, MemoryError):   # not for this drawing: drag from the points
            self.moments = None
            return None

    def _points_of(self, elements) -> np.ndarray:
        """(S,4,2) points for building the paths of ``elements``: the document's, or while a
        drag step's solve is deferred an array whose rows of those elements' curves alone
        hold it (solved for them only; the other rows are not set)."""
        doc = self.view.doc
        deferred, fits = doc.deferred(), self._affines
        if deferred is None or fits is None or not hasattr(deferred[0], "solve_curves") or \
                deferred[0].n_curves * 4 != fits.n_points:
            return doc.points
        curves = fits.curves_of(elements)
        P = np.empty((deferred[0].n_curves, 4, 2))
        P[curves] = doc.solve_deferred(lambda d, T: d.solve_curves(T, curves))
        return P

    def end_drag(self) -> None:
        """A drag ended: antialiasing back on, and elements still drawn by an affine map get
        their exact paths (usually the release's own solve has done it already)."""
        view = self.view
        view.setRenderHint(QPainter.Antialiasing, True)
        self.layers.clear()
        self.sprites.off()
        mode = self._affine_mode
        if mode is not None and mode.any() and view.art:
            self._set_exact_paths(view.ensure_builder(), np.flatnonzero(mode).tolist())

    def drop_layers(self) -> None:
        """The exact view shows: the drag layers never show at rest."""
        self.layers.clear()

    def view_changed(self) -> None:
        """Zoom, pan or resize: the drag layers and sprites, painted for the old view, are
        dropped."""
        self.layers.clear()
        self.sprites.clear()

    def painted(self, ms: float, dragging: bool) -> None:
        """A frame was painted in ``ms``: remember it when it was an antialiased drag frame
        (``dragging``; the next drag steps drop antialiasing when it was slow)."""
        if dragging and self.view.renderHints() & QPainter.Antialiasing:
            self.aa_paint_ms = ms

