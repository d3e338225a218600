"""Drag sprites: on heavy drags a cluster that follows under one map is drawn from an image.

On a big drawing most of a drag step's paint is filling the paths of the elements that move
(100k-curve glyph page: ~3,200 live glyphs in ~430 whole clusters, ~14 ms of the ~22 ms a step
takes; the still ones already come from images, ``app/drag/layers.py``). Yet an element of a
whole drag cluster (``app/drag/clusters.py``) shows its *rest* path under its cluster's one map:
what it draws is the same picture on every step, moved. So, as Flash's cached bitmaps and
Lottie players do, on heavy drags (the frames :data:`~app.drag.frames.DRAG_AA_MS` calls heavy,
those painted without antialiasing) such a cluster is painted once into an image — its *sprite*,
antialiased, at the view's resolution — and the image is drawn under the cluster's map
(bilinear) instead of its paths: one image draw for up to sixteen path fills (the same page:
~2.7 ms for its ~430 sprites against ~14–18 ms for their paths, measured offscreen).

* a sprite is a ``QGraphicsPixmapItem`` child of its cluster item, so the cluster's map moves
  it with no extra call; it ignores its parent's opacity, and the cluster item is set fully
  transparent while its sprite shows, which hides the cluster's own paths in one call (their
  items keep their visibility and opacity: a drag layer still paints them from their items).
* a cluster draws from its sprite only while it is whole and its map scales by at most
  :data:`MAX_SCALE` either way (a magnified image blurs); else it paints live, as before.
* sprites are painted under the view they were made for: a view change (zoom, pan, resize) or a
  new drawing drops them all; at the end of a drag every cluster paints live again (what shows
  at rest never comes from a sprite) and the sprites are kept for the next drag in that view.
* at most :data:`BUILD_BUDGET` elements are painted into new sprites per step, and clusters
  larger than :data:`MAX_SPRITE_PX` on screen, or out of view, get none (they paint live).

What a sprite shows differs from its live paths by resampling only (under a pixel of blur); the
geometry is the cluster map's, within the drag tolerance of the exact curves as before.
Thread: UI thread (the sprites are painted there, from the drawing's paints and rest paths).
"""
from __future__ import annotations

import numpy as np
from PySide6.QtCore import QRectF, Qt
from PySide6.QtGui import QPainter, QPixmap, QTransform
from PySide6.QtWidgets import QGraphicsItem, QGraphicsPixmapItem

from splineskin.app.drag.layers import root_to_view, same_transform
from splineskin.core.geometry.affine import max_scales

#: Largest sprite on screen, device pixels (a larger cluster paints live: at high zoom its few
#: large glyphs fill fast, and their image would cost more memory than it saves).
MAX_SPRITE_PX = 256 * 256
#: Most elements painted into new sprites on one step (a sprite costs painting its elements
#: once; about 30 µs each on the 100k page).
BUILD_BUDGET = 256
#: A cluster map that stretches or shrinks by more than this factor draws its cluster live.
MAX_SCALE = 1.25


def scale_range(maps: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """((k,), (k,)) the smallest and largest stretch of each of ``maps`` (k,2,3)."""
    L = maps[:, :, :2]
    hi = max_scales(L)
    det = np.abs(L[:, 0, 0] * L[:, 1, 1] - L[:, 0, 1] * L[:, 1, 0])
    return det / np.maximum(hi, 1e-300), hi


class Sprites:
    """The sprites of one canvas (module docstring), owned by its drag renderer ``owner``
    (:class:`app.drag.frames.DragRenderer`: ``clusters``, ``rest_paths()``); ``owner.view`` is
    the canvas, with ``paints``, ``root`` and a viewport."""

    def __init__(self, owner):
        self.owner = owner
        self.sprite: dict[int, QGraphicsPixmapItem] = {}   # cluster → its sprite (this view)
        self.none = np.zeros(0, dtype=bool)   # (k,) no sprite in this view (too big, unseen)
        self.on = np.zeros(0, dtype=bool)     # (k,) the cluster draws from its sprite now
        self._content: dict[int, tuple] = {}  # cluster → what its sprite shows (_content_of)
        self._key: QTransform | None = None

    @property
    def shown(self) -> int:
        """How many clusters draw from their sprites now."""
        return int(np.count_nonzero(self.on))

    def step(self, heavy: bool) -> None:
        """A drag step has put its maps on the cluster items: clusters that are whole (and
        ``heavy``: the frame is painted without antialiasing) draw from their sprites."""
        cl = self.owner.clusters
        if cl is None:
            return
        k = len(cl)
        key = root_to_view(self.owner.view)
        if len(self.on) != k or (self._key is not None and not same_transform(key, self._key)):
            self.clear()
            self.on = np.zeros(k, dtype=bool)
            self.none = np.zeros(k, dtype=bool)
        self._key = key
        if not heavy:
            self.off()
            return
        lo, hi = scale_range(cl.shown)
        want = cl.whole & (hi <= MAX_SCALE) & (lo >= 1.0 / MAX_SCALE) & ~self.none
        self._build(np.flatnonzero(want & ~self.on), key)
        has = np.zeros(k, dtype=bool)
        if self.sprite:
            has[np.fromiter(self.sprite, dtype=np.int64, count=len(self.sprite))] = True
        self._show(want & has)

    def off(self) -> None:
        """Every cluster paints live again (the sprites are kept for this view)."""
        self._show(np.zeros(len(self.on), dtype=bool))

    def clear(self) -> None:
        """Drop every sprite (a view change, a new drawing): every cluster paints live."""
        self.off()
        for item in self.sprite.values():
            scene = item.scene()
            if scene is not None:
                scene.removeItem(item)
        self.sprite = {}
        self.none[:] = False
        self._key = None

    def _show(self, want: np.ndarray) -> None:
        """Clusters ``want`` (k,) (each with a sprite) draw from their sprites, the others live."""
        if not self.on.any() and not want.any():
            return
        items = self.owner.clusters.items
        for k in np.flatnonzero(want & ~self.on).tolist():
            items[k].setOpacity(0.0)     # its paths hidden in one call; the sprite ignores it
            self.sprite[k].setVisible(True)
        for k in np.flatnonzero(self.on & ~want).tolist():
            items[k].setOpacity(1.0)
            self.sprite[k].setVisible(False)
        self.on = want.copy()

    def _build(self, clusters: np.ndarray, key: QTransform) -> None:
        """Sprites for ``clusters`` that have none yet, within :data:`BUILD_BUDGET`."""
        c = self.owner.view
        cl, rest = self.owner.clusters, self.owner.rest_paths()
        inv, invertible = key.inverted()
        if not invertible or rest is None:
            return
        view = QRectF(c.viewport().rect())
        dpr = max(1.0, c.devicePixelRatioF())
        budget = BUILD_BUDGET
        for k in clusters.tolist():
            if budget <= 0:
                return
            if k in self.sprite or not cl.items[k].isVisible():   # (in a drag layer now)
                continue
            a, b = int(cl.starts[k]), int(cl.starts[k + 1])
            budget -= b - a
            rect, pad, members = self._content_of(k, a, b, rest)
            dev = key.mapRect(rect).adjusted(-2 - pad, -2 - pad, 2 + pad, 2 + pad)
            if not members or not dev.intersects(view) or \
                    dev.width() * dev.height() > MAX_SPRITE_PX:
                self.none[k] = True
                continue
            x0, y0 = float(np.floor(dev.left())), float(np.floor(dev.top()))
            w, h = int(np.ceil(dev.right() - x0)), int(np.ceil(dev.bottom() - y0))
            pixmap = QPixmap(int(np.ceil(w * dpr)), int(np.ceil(h * dpr)))
            pixmap.setDevicePixelRatio(dpr)
            pixmap.fill(Qt.transparent)
            p = QPainter(pixmap)
            p.setRenderHint(QPainter.Antialiasing, True)
            p.setWorldTransform(key * QTransform.fromTranslate(-x0, -y0))
            for opacity, pen, brush, path in members:
                p.setOpacity(opacity)
                p.setPen(pen)
                p.setBrush(brush)
                p.drawPath(path)
            p.end()
            # made hidden and set up before it joins the scene (half the cost of the reverse)
            sprite = QGraphicsPixmapItem(pixmap)
            sprite.setVisible(False)
            sprite.setFlag(QGraphicsItem.ItemIgnoresParentOpacity, True)
            sprite.setTransformationMode(Qt.SmoothTransformation)
            sprite.setAcceptedMouseButtons(Qt.NoButton)
            sprite.setTransform(QTransform.fromTranslate(x0, y0) * inv)   # image px → root
            sprite.setParentItem(cl.items[k])
            self.sprite[k] = sprite

    def _content_of(self, k: int, a: int, b: int, rest: list) -> tuple:
        """(rest bounds in root coordinates, extra device pixels of cosmetic strokes, [(opacity,
        pen, brush, rest path)] of the painted elements) of cluster ``k`` = elements [a, b):
        what its sprite shows in any view, from the paints its items were made with
        (the canvas's ``paints``, fixed for the drawing: ``app.canvas.items.make_art_item``), once."""
        got = self._content.get(k)
        if got is None:
            rect, pad, members = QRectF(), 0.0, []
            for paint, path in zip(self.owner.view.paints[a:b], rest[a:b]):
                if paint.opacity <= 0.0:
                    continue
                pen = paint.pen if paint.pen is not None else Qt.NoPen
                r = path.boundingRect()
                if paint.pen is not None and pen.style() != Qt.NoPen:
                    # the stroke's reach past the path (miter joins reach the farthest)
                    m = 0.5 * pen.widthF() * (max(pen.miterLimit(), 1.0)
                                              if pen.joinStyle() == Qt.MiterJoin else 1.0)
                    if pen.isCosmetic():
                        pad = max(pad, m)
                    else:
                        r.adjust(-m, -m, m, m)
                rect |= r
                members.append((paint.opacity, pen,
                                paint.brush if paint.brush is not None else Qt.NoBrush, path))
            self._content[k] = got = (rect, pad, members)
        return got
