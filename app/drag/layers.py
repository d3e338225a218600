"""Drag layers: runs of art elements that stay still during a drag, painted from one image.

Painting is the largest part of a drag step on big drawings (100k curves: ~20 ms of raster
work for every element, even non-antialiased), yet with local weights a large share of the
elements does not change what it shows from one step to the next (far from the dragged
handle their map stays within :data:`app.drag.frames.DRAG_TOL_PX` of the one they show, so
they get no new map). As Illustrator and Inkscape do, such elements are painted once into an
image and the image is drawn instead of them on the following steps:

* a *run* is a range ``[a, b)`` of consecutive elements in paint order (document order, the
  items' z) made of whole drag clusters (``app/drag/clusters.py``), each element unchanged for
  :data:`STILL_STEPS` steps; it is painted into an image in device pixels (the same painter
  calls as ``QGraphicsPathItem.paint``: pen, brush, opacity, the item's map after its
  cluster's; antialiased even on the heavy frames whose live paths are not), its cluster
  items are hidden and a :class:`LayerItem` at the run's z draws the image. Paint order is
  kept exactly: elements above or below the run still paint above or below it, and
  compositing a run's image ("source over", premultiplied) equals painting its elements there
  one after the other.
* an element of a run that must change on a step (a new map, its exact path) drops the whole
  run first: its items are shown again and paint live; the run forms again once still.
* at most :data:`FORM_BUDGET` elements are painted into new runs per step (the cost of a
  run is painting its elements once), so no step pays for caching the whole drawing.
* a view change (zoom, pan, resize), the exact view, the end of a drag or a new drawing drops
  every run: what shows at rest never comes from a run.

Thread: UI thread (the images are painted there: QImage painting is allowed on any thread,
but the items it reads are the scene's).
"""
from __future__ import annotations

import numpy as np
from PySide6.QtCore import QPointF, QRectF, Qt
from PySide6.QtGui import QImage, QPainter, QTransform
from PySide6.QtWidgets import QGraphicsItem

from splineskin.app.graphics.paths import ART_Z_STEP

#: Steps an element must show the same thing before it may join a run.
STILL_STEPS = 3
#: Fewest elements in a run (smaller ones are not worth an image).
MIN_RUN = 8
#: Most elements in one run (a change drops at most this many back to live painting).
MAX_RUN = 256
#: Most elements painted into new runs on one step.
FORM_BUDGET = 768


class LayerItem(QGraphicsItem):
    """One run's image, drawn in device pixels at the run's place in paint order.

    ``image`` was painted under the view transform ``key`` (item → viewport of the root);
    painted under another transform (the view changed before the run was dropped) it draws
    the run's items live instead, so nothing is ever drawn stale."""

    def __init__(self, parent: QGraphicsItem, image: QImage, origin: QPointF, rect: QRectF,
                 key: QTransform, items: list):
        super().__init__(parent)
        self.image, self.origin, self._rect, self.key, self.items = image, origin, rect, key, \
            items
        self.setAcceptedMouseButtons(Qt.NoButton)

    def boundingRect(self) -> QRectF:
        return self._rect

    def paint(self, painter: QPainter, option, widget=None) -> None:
        world = painter.worldTransform()
        if not same_transform(world, self.key):
            paint_items(painter, self.items, world)   # pragma: no cover - view changed
            painter.setWorldTransform(world)
            return
        painter.setWorldTransform(QTransform())
        painter.drawImage(self.origin, self.image)
        painter.setWorldTransform(world)


def paint_items(painter: QPainter, items, base: QTransform) -> None:
    """Paint path ``items`` (children of cluster items that are children of the item whose
    device transform is ``base``) as ``QGraphicsPathItem.paint`` does, skipping fully
    transparent ones."""
    for item in items:
        op = item.opacity()
        if op <= 0.0:
            continue
        painter.setWorldTransform(item.transform() * item.parentItem().transform() * base)
        painter.setOpacity(op)
        painter.setPen(item.pen())
        painter.setBrush(item.brush())
        painter.drawPath(item.path())
    painter.setOpacity(1.0)


def same_transform(a: QTransform, b: QTransform) -> bool:
    """Whether two transforms are equal up to rounding."""
    return all(abs(x - y) <= 1e-9 * max(1.0, abs(y)) for x, y in
               zip((a.m11(), a.m12(), a.m21(), a.m22(), a.dx(), a.dy(), a.m13(), a.m23()),
                   (b.m11(), b.m12(), b.m21(), b.m22(), b.dx(), b.dy(), b.m13(), b.m23())))


def root_to_view(canvas) -> QTransform:
    """The canvas's map from its root item's coordinates to viewport pixels (what drag
    layers and sprites are painted under)."""
    return canvas.user_to_view()


class DragLayers:
    """The runs of one canvas (module docstring), owned by its drag renderer ``owner``
    (:class:`app.drag.frames.DragRenderer`): ``owner.clusters`` are the cluster items, and
    ``owner.view`` is the canvas, with ``art`` (path items in paint order, children of the
    cluster items, which are children of ``root``) and ``root``."""

    def __init__(self, owner):
        self.owner = owner
        self.layer_of = np.zeros(0, dtype=np.int64)   # (e,) run id of each element, -1 live
        self.still = np.zeros(0, dtype=np.int64)      # (e,) steps since it last changed
        self.runs: dict[int, tuple[int, int, LayerItem]] = {}
        self._next = 0
        self._key: QTransform | None = None

    @property
    def cached(self) -> int:
        """How many elements are drawn from runs now."""
        return int(np.count_nonzero(self.layer_of >= 0))

    def step(self, changed: np.ndarray) -> None:
        """A drag step: ``changed`` (e,) bool marks the elements that show something new."""
        n = len(self.owner.view.art)
        changed = np.asarray(changed, dtype=bool)
        if len(self.layer_of) != n:
            self.clear()
            self.layer_of = np.full(n, -1, dtype=np.int64)
            self.still = np.zeros(n, dtype=np.int64)
        key = root_to_view(self.owner.view)
        if self._key is not None and not same_transform(key, self._key):
            self.clear()
        self._key = key
        self.still += 1
        self.still[changed] = 0
        hit = np.unique(self.layer_of[changed])
        for rid in hit[hit >= 0].tolist():
            self._drop(rid)
        self._form(key)

    def clear(self) -> None:
        """Drop every run: all items paint live again."""
        for rid in list(self.runs):
            self._drop(rid)
        self.still[:] = 0
        self._key = None

    def _drop(self, rid: int) -> None:
        a, b, item = self.runs.pop(rid)
        scene = item.scene()
        if scene is not None:
            scene.removeItem(item)
        for parent in self._parents(a, b):
            parent.setVisible(True)   # (items hidden on their own, e.g. by the exact view, stay)
        self.layer_of[a:b] = -1

    def _parents(self, a: int, b: int) -> list:
        """The cluster items of elements [a, b) (a run is made of whole clusters)."""
        cl = self.owner.clusters
        ka, kb = int(cl.of[a]), int(cl.of[b - 1]) + 1
        return cl.items[ka:kb]

    def _form(self, key: QTransform) -> None:
        ready = (self.still >= STILL_STEPS) & (self.layer_of < 0)
        if np.count_nonzero(ready) < MIN_RUN:
            return
        # runs are made of whole clusters (app/drag/clusters.py): a cluster is ready when all
        # its elements are
        bounds = self.owner.clusters.starts
        if len(bounds) < 2:
            return
        ready_k = np.minimum.reduceat(ready.astype(np.int8), bounds[:-1]).astype(bool)
        edges = np.diff(np.r_[0, ready_k.astype(np.int8), 0])
        first, last = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
        budget = FORM_BUDGET
        for ka, kb in zip(first.tolist(), last.tolist()):
            # split the clusters ka..kb-1 into runs of at most MAX_RUN elements (a cluster
            # larger than that is a run of its own)
            lo = ka
            while lo < kb and budget > 0:
                hi = lo + 1
                while hi < kb and bounds[hi + 1] - bounds[lo] <= MAX_RUN:
                    hi += 1
                a, b = int(bounds[lo]), int(bounds[hi])
                if b - a >= MIN_RUN:
                    self._make(a, b, key)
                    budget -= b - a
                lo = hi
            if budget <= 0:
                return

    def _make(self, a: int, b: int, key: QTransform) -> None:
        """Paint elements [a, b) into one image and show it in their place."""
        c = self.owner.view
        items = [it for it in c.art[a:b] if it.isVisible()]
        rid = self._next
        self._next += 1
        self.layer_of[a:b] = rid
        rect = QRectF()
        for it in items:
            rect |= (it.transform() * it.parentItem().transform()).mapRect(it.boundingRect())
        vp = QRectF(c.viewport().rect())
        dev = key.mapRect(rect).adjusted(-2, -2, 2, 2).intersected(vp)
        x0, y0 = np.floor(dev.left()), np.floor(dev.top())
        w, h = int(np.ceil(dev.right() - x0)), int(np.ceil(dev.bottom() - y0))
        dpr = max(1.0, c.devicePixelRatioF())
        if w > 0 and h > 0 and not dev.isEmpty():
            image = QImage(int(np.ceil(w * dpr)), int(np.ceil(h * dpr)),
                           QImage.Format_ARGB32_Premultiplied)
            image.setDevicePixelRatio(dpr)
            image.fill(0)
            p = QPainter(image)
            # antialiased even on heavy frames (whose live paths are not): painted once, the
            # run then looks as at rest (measured: no cost per step on the 100k page)
            p.setRenderHints(c.renderHints() | QPainter.Antialiasing)
            paint_items(p, items, key * QTransform.fromTranslate(-x0, -y0))
            p.end()
        else:   # nothing of the run is in view
            image = QImage(1, 1, QImage.Format_ARGB32_Premultiplied)
            image.fill(0)
        layer = LayerItem(c.root, image, QPointF(x0, y0), rect, key, items)
        layer.setZValue((a - 0.5) * ART_Z_STEP)   # just below element a (items.ART_Z_STEP)
        for parent in self._parents(a, b):
            parent.setVisible(False)
        self.runs[rid] = (a, b, layer)
