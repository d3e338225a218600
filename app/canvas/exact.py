"""Window = export: the canvas's exact view of the settled drawing.

While the deformed points change, the canvas draws the art fast (one path item per element);
:data:`SETTLE_MS` after the last change the export itself (:func:`splineskin.core.svg.writer.save`
with the same paint options) is drawn by resvg for the part of the page in view
(:mod:`splineskin.app.graphics.render`) and replaces the fast items — clip paths, masks, patterns,
filters, opacity, text and paint order exactly as the exported file renders. Zoom, pan and
resize redraw it once they settle. The writing and rendering run on the export thread
(seconds on a big drawing); the UI thread only shows the result.

The window's :class:`~splineskin.app.model.values.ExportSettings` shape it as they shape the
export (:meth:`ExactView.set_export_settings`): pictures that bend at their ``image_dpi``, and
with ``text_outlines`` the text as glyph outlines bent with the art — the outlines' own
precompute (:func:`splineskin.core.pipeline.text_outlines`, seconds) made on the export thread
once per rest state (:class:`OutlinedText`), each pose then one solve there.

:class:`ExactView` is the canvas's exact view, an object the canvas owns: it owns the exact
render's pixmap item, the export's bytes of the current pose, the render tokens, the settle
timer, the export's paint options and a copy of the export settings (the window owns them);
it reads the canvas through its public methods (``doc``, ``page``, ``scene()``, the view's
transform) and hides or shows the fast art through ``Canvas.show_art``. Signals: ``shown`` (a
render replaced the fast view), ``errorRaised``.
Thread: UI thread; the job it submits runs on :func:`core.parallel.export_thread`.
"""
from __future__ import annotations

from PySide6.QtCore import QObject, QTimer, Qt, Signal
from PySide6.QtGui import QPixmap, QTransform
from PySide6.QtWidgets import QGraphicsPixmapItem

from splineskin.app.graphics.render import generic_families, render_image
from splineskin.app.model.values import ExportSettings
from splineskin.core import parallel, pipeline
from splineskin.core.errors import Cancelled, SplineSkinError
from splineskin.core.geometry import affine
from splineskin.core.svg import picture, writer as svgwriter

#: Milliseconds without a change of the deformed points after which the window shows the
#: exact export (DESIGN.md: "within 100 ms of the last move").
SETTLE_MS = 80


class _Relay(QObject):
    """Lives on the UI thread; ``done`` emitted from the export thread is queued to it."""

    done = Signal(int, object)


def _deliver(relay: _Relay, token: int, future) -> None:
    """The export thread's done callback: hand the result to the UI thread (nothing when the
    canvas is gone)."""
    try:
        relay.done.emit(token, future)
    except RuntimeError:   # pragma: no cover - the window closed while it rendered
        pass


class OutlinedText:
    """The exact view's text as outlines: a one-slot cache of
    :func:`splineskin.core.pipeline.text_outlines` for the document's rest state.

    :meth:`request` (UI thread) copies what a render needs and returns ``make()``,
    which runs on the export thread: the outlined drawing and its points at the pose, or None
    when the drawing has no text to outline. The slot is read and written by the export thread
    only (one job at a time); a precompute stops once the UI asks for another rest state."""

    def __init__(self):
        self._slot: tuple = (None, None)     # (rest key, TextOutlines | None): export thread
        self._wanted = [None]                # the newest rest key asked for: UI thread writes

    def request(self, doc):
        key, src = doc.rest_key(), doc.source
        rig = doc.to_rig() if doc.handle_count else None
        self._wanted[0] = key
        wanted = self._wanted

        def make():      # on the export thread
            if self._slot[0] != key:
                made = pipeline.text_outlines(src, rig, cancelled=lambda: wanted[0] != key)
                self._slot = (key, made)
            made = self._slot[1]
            return None if made is None else (made.drawing, made.points(rig))

        return make


class ExactView(QObject):
    """The exact view of one canvas (module docstring). ``view`` is the canvas: a
    QGraphicsView with ``doc``, ``page``, ``art`` and ``show_art(visible)``."""

    #: a render replaced the fast view
    shown = Signal()
    #: an export refused (the reason, for the status line)
    errorRaised = Signal(str)

    def __init__(self, view):
        super().__init__(view)
        self.view = view
        self.item: QGraphicsPixmapItem | None = None   # the render, made on the first one
        self.data = None               # the export's bytes of the current pose (or None)
        self.latest = [0]              # the newest render's token (read by the export thread)
        self.pending = None            # (token, view rect, w, h, dpr) of the render running
        self._relay = _Relay()         # brings the export thread's results to the UI thread
        self._relay.done.connect(self._done)
        #: the writer's paint options
        self.export_options = {"scale_strokes": True, "expand_clones": True}
        #: the window's export settings, as last given (set_export_settings)
        self.export_settings = ExportSettings()
        self._outlined = OutlinedText()
        self.settle = QTimer(self)
        self.settle.setSingleShot(True)
        self.settle.setInterval(SETTLE_MS)
        self.settle.timeout.connect(self.show)

    def hide(self) -> None:
        """A new drawing: the old render no longer shows."""
        if self.item is not None:
            self.item.setVisible(False)

    def points_changed(self) -> None:
        """The deformed points changed: fast view now, exact view once they settle."""
        self.data = None
        self._stale()
        self._show_fast()
        self.settle.start()

    def _show_fast(self) -> None:
        """Points are changing: the fast path items replace the exact render."""
        if self.item is not None and self.item.isVisible():
            self.item.setVisible(False)
            self.view.show_art(True)

    def show(self) -> bool:
        """Draw the visible page exactly as the export renders: ``writer.save``'s bytes drawn
        by resvg (a standards renderer; QtSvg drops attributes inherited through gradient
        ``href`` chains, which Inkscape writes for every gradient) for the part of the page in
        view, at screen resolution.

        The export is written and rendered on :func:`core.parallel.export_thread` (seconds on
        a big drawing: 100k curves ~0.5 s of resvg alone), so the editor stays responsive:
        the fast view shows meanwhile and the exact one replaces it when ready
        (``shown``: the canvas's ``exactShown``), unless the points or the view changed in between — then the job
        stops at its next element and the result is dropped. True when a render was started;
        False when there is nothing to draw. The written bytes are kept for the next view
        change of the same pose."""
        v = self.view
        src = v.doc.source
        if src is None or not v.art:
            return False
        page = v.page.sceneBoundingRect()
        vis = v.mapToScene(v.viewport().rect()).boundingRect().intersected(page)
        zoom = abs(v.transform().m11())
        dpr = max(1.0, v.devicePixelRatioF())
        w, h = int(round(vis.width() * zoom * dpr)), int(round(vis.height() * zoom * dpr))
        if vis.isEmpty() or w < 1 or h < 1:
            return False
        inv = affine.invert(src.viewbox_transform)
        (ux0, uy0), (ux1, uy1) = affine.apply(inv, [[vis.left(), vis.top()],
                                                    [vis.right(), vis.bottom()]])
        box = (ux0, uy0, ux1 - ux0, uy1 - uy0)
        token = self._stale()
        latest, written, families = self.latest, self.data, generic_families()
        per = None if written is not None else [P.copy() for P in v.doc.per_spline()]
        outlined = self._outlined.request(v.doc) \
            if written is None and self.export_settings.text_outlines else None
        options = dict(self.export_options)   # pictures bend as in the export (a pose copy)
        options["pictures"] = picture.for_pose(v.doc.deformer, v.doc.transforms, v.doc.path,
                                               dpi=self.export_settings.image_dpi)

        def job():   # on the export thread: no Qt object but the QImage it makes
            cancelled = lambda: latest[0] != token   # noqa: E731 - superseded meanwhile
            if cancelled():
                return None
            data = written
            if data is None:
                drawing, points = (outlined and outlined()) or (src, per)
                data = svgwriter.save(drawing, points, cancelled=cancelled, **options)
            image = render_image(svgwriter.with_viewport(data, box, w, h), w, h, families)
            return data, image

        relay = self._relay
        future = parallel.export_thread().submit(job)
        future.add_done_callback(lambda f: _deliver(relay, token, f))
        self.pending = (token, vis, w, h, dpr)
        return True

    def _stale(self) -> int:
        """What the exact view shows (or is being rendered) is out of date: a new token;
        a render still running for an older one stops at its next element and is dropped."""
        self.pending = None
        self.latest[0] += 1
        return self.latest[0]

    def make_way(self) -> None:
        """A gesture starts: stop a render still running (its writing runs in Python and would
        share the interpreter with the gesture: a click adding a handle on a 100k-curve page
        took 2–3× as long beside one); it starts again once things settle."""
        if self.pending is not None:
            self._stale()
            self.settle.start()

    def _done(self, token: int, future) -> None:
        """A render finished (UI thread, through the relay): show it if it is still the
        latest; a refused export keeps the fast view, with the reason in the status."""
        pending = self.pending
        if pending is None or pending[0] != token:   # (stale: _stale dropped it)
            return
        self.pending = None
        _token, vis, w, h, dpr = pending
        try:
            result = future.result()
        except Cancelled:
            return
        except (SplineSkinError, ValueError) as err:   # (the writer refuses bad points)
            self.errorRaised.emit(f"exact view: {str(err).splitlines()[0]}")
            return
        if result is None or result[1] is None:
            return
        self.data, image = result
        pixmap = QPixmap.fromImage(image)
        pixmap.setDevicePixelRatio(dpr)
        item = self.item
        if item is None:
            self.item = item = QGraphicsPixmapItem()
            item.setTransformationMode(Qt.SmoothTransformation)
            item.setZValue(-4)  # above the page and backdrop, below handles/overlays
            self.view.scene().addItem(item)
        item.setPixmap(pixmap)
        item.setPos(vis.topLeft())
        item.setTransform(QTransform.fromScale(vis.width() * dpr / w, vis.height() * dpr / h))
        item.setVisible(True)
        self.view.show_art(False)   # (the canvas drops its drag layers: never shown at rest)
        self.shown.emit()

    def set_export_options(self, **options) -> None:
        """Paint options of the export (``scale_strokes``, ``expand_clones``): the exact view
        is redrawn with them."""
        self.export_options.update(options)
        self.data = None
        self._stale()
        self.settle.start()

    def set_export_settings(self, value: ExportSettings) -> None:
        """The window's export settings changed (picture resolution, text as outlines): the
        exact view is redrawn with them."""
        if value == self.export_settings:
            return
        self.export_settings = value
        self.data = None
        self._stale()
        self.settle.start()

    def view_changed(self) -> None:
        """Zoom, pan or resize: the exact render is redone for the new view once it settles."""
        pending = self.pending is not None
        self._stale()
        if pending or (self.item is not None and self.item.isVisible()):
            self.settle.start()
