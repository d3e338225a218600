"""Window = export: the canvas's exact view of the settled drawing.

While the deformed points change, the canvas draws the art fast (one path item per element);
:data:`SETTLE_MS` after the last change the export itself (:func:`splineskin.core.svg.writer.save`
with the same paint options) is drawn by resvg for the part of the page in view
(:mod:`splineskin.app.render`) and replaces the fast items — clip paths, masks, patterns,
filters, opacity, text and paint order exactly as the exported file renders. Zoom, pan and
resize redraw it once they settle. UI thread; tens of ms per settle.
"""
from __future__ import annotations

from PySide6.QtCore import QTimer, Qt
from PySide6.QtGui import QTransform
from PySide6.QtWidgets import QGraphicsPixmapItem

from splineskin.app.render import render_pixmap
from splineskin.core.errors import SplineSkinError
from splineskin.core.geometry import affine
from splineskin.core.svg import writer as svgwriter

#: Milliseconds without a change of the deformed points after which the window shows the
#: exact export (DESIGN.md: "within 100 ms of the last move").
SETTLE_MS = 80


class ExactViewMixin:
    """Mixed into the Canvas (a QGraphicsView with ``doc``, ``page``, ``_art``, ``_backdrop``);
    signal ``exactShown`` is the Canvas's. ``export_options`` are the writer's paint options."""

    def _init_exact_view(self) -> None:
        self._exact, self._exact_data = None, None
        self.export_options = {"scale_strokes": True, "expand_clones": True}
        self._settle = QTimer(self)
        self._settle.setSingleShot(True)
        self._settle.setInterval(SETTLE_MS)
        self._settle.timeout.connect(self.show_exact)

    def _points_changed_exact(self) -> None:
        """The deformed points changed: fast view now, exact view once they settle."""
        self._exact_data = None
        self._show_fast()
        self._settle.start()

    def _show_fast(self) -> None:
        """Points are changing: the fast path items replace the exact render."""
        if self._exact is not None and self._exact.isVisible():
            self._exact.setVisible(False)
            for item in self._art:
                item.setVisible(True)
            if self._backdrop is not None:
                self._backdrop.setVisible(True)

    def show_exact(self) -> bool:
        """Draw the visible page exactly as the export renders: ``writer.save``'s bytes drawn
        by resvg (a standards renderer; QtSvg drops attributes inherited through gradient
        ``href`` chains, which Inkscape writes for every gradient) for the part of the page in
        view, at screen resolution. False (the fast view stays) when the export cannot be
        written or rendered. UI thread, once per settle or view change: tens of ms."""
        src = self.doc.source
        if src is None or not self._art:
            return False
        page = self.page.sceneBoundingRect()
        vis = self.mapToScene(self.viewport().rect()).boundingRect().intersected(page)
        zoom = abs(self.transform().m11())
        dpr = max(1.0, self.devicePixelRatioF())
        w, h = int(round(vis.width() * zoom * dpr)), int(round(vis.height() * zoom * dpr))
        if vis.isEmpty() or w < 1 or h < 1:
            return False
        try:
            if self._exact_data is None:
                self._exact_data = svgwriter.save(src, self.doc.per_spline(),
                                                  **self.export_options)
            inv = affine.invert(src.viewbox_transform)
            (ux0, uy0), (ux1, uy1) = affine.apply(inv, [[vis.left(), vis.top()],
                                                        [vis.right(), vis.bottom()]])
            data = svgwriter.with_viewport(self._exact_data, (ux0, uy0, ux1 - ux0, uy1 - uy0),
                                           w, h)
        except SplineSkinError:
            return False
        pixmap = render_pixmap(data, w, h)
        if pixmap is None:
            return False
        pixmap.setDevicePixelRatio(dpr)
        if self._exact is None:
            self._exact = QGraphicsPixmapItem()
            self._exact.setTransformationMode(Qt.SmoothTransformation)
            self._exact.setZValue(-4)  # above the page and backdrop, below handles/overlays
            self.scene().addItem(self._exact)
        self._exact.setPixmap(pixmap)
        self._exact.setPos(vis.topLeft())
        self._exact.setTransform(QTransform.fromScale(vis.width() * dpr / w,
                                                      vis.height() * dpr / h))
        self._exact.setVisible(True)
        self._layers.clear()   # the drag layers (app/draglayers.py) never show at rest
        for item in self._art:
            item.setVisible(False)
        if self._backdrop is not None:
            self._backdrop.setVisible(False)
        self.exactShown.emit()
        return True

    def set_export_options(self, **options) -> None:
        """Paint options of the export (``scale_strokes``, ``expand_clones``): the exact view
        is redrawn with them."""
        self.export_options.update(options)
        self._exact_data = None
        self._settle.start()

    def _view_changed(self) -> None:
        """Zoom, pan or resize: the exact render is redone for the new view once it settles;
        the drag layers and sprites, painted for the old view, are dropped."""
        self._layers.clear()
        self._sprites.clear()
        if self._exact is not None and self._exact.isVisible():
            self._settle.start()

    def scrollContentsBy(self, dx: int, dy: int) -> None:
        super().scrollContentsBy(dx, dy)
        self._view_changed()

    def resizeEvent(self, event) -> None:
        super().resizeEvent(event)
        self._view_changed()

