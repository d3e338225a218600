"""Onion skin: the previous and next frames' deformed curves, drawn faint under the art.

Two path items in the canvas's scene carrying the root's viewBox transform (so their paths
are in user coordinates), below the art and below the settled (exact) view: the frame before
the current one in :data:`BEFORE` and the frame after in :data:`AFTER`, each a thin outline
with a light fill at 25 % alpha. Their points are the regular solve of those frames' poses
(``deformer.solve``, microseconds; the preview operator of a new handle works too), drawn with
the art's own curves only (clip paths, masks and proxies are not). Shown only while the toggle
is on and the animation has keys; refreshed when the frame, the keys or the operator change.

Thread: UI thread only.
"""
from __future__ import annotations

import numpy as np
from PySide6.QtGui import QBrush, QColor
from PySide6.QtWidgets import QGraphicsPathItem

from splineskin.app.graphics.paths import PathBuilder, cosmetic_pen
from splineskin.core.errors import SplineSkinError

#: Tints of the frame before and after the current one (alpha 25 %).
BEFORE = QColor(220, 40, 60, 64)
AFTER = QColor(30, 150, 70, 64)
#: Scene stacking: above the page (-10) and the static backdrop (-5), below the exact view
#: (-4) and the root that carries the art (0).
Z = -4.5


class OnionSkin:
    """The two onion items of ``canvas`` (module docstring); ``items`` is (before, after)."""

    def __init__(self, canvas):
        self.canvas = canvas
        self.doc = doc = canvas.doc
        self.enabled = False
        self._built = (None, None, None)     # (offsets bytes, builder, curve mask)
        self.items = []
        for color in (BEFORE, AFTER):
            item = QGraphicsPathItem()
            canvas.scene().addItem(item)
            item.setPen(cosmetic_pen(QColor(color.red(), color.green(), color.blue(), 140), 1.2))
            item.setBrush(QBrush(color))
            item.setZValue(Z)
            item.setVisible(False)
            self.items.append(item)
        for sig in (doc.frameChanged, doc.keysChanged, doc.deformerChanged, doc.sourceChanged,
                    doc.handlesChanged):
            sig.connect(self.refresh)

    def set_enabled(self, on: bool) -> None:
        self.enabled = bool(on)
        self.refresh()

    def visible_items(self) -> list[QGraphicsPathItem]:
        return [i for i in self.items if i.isVisible()]

    def refresh(self, *_) -> None:
        d = self.doc
        d_solve = d.solver.usable() if d.source is not None and d.has_keys else None
        if not self.enabled or d_solve is None:
            for item in self.items:
                item.setVisible(False)
            return
        frames = (d.frame - 1, d.frame + 1)
        try:
            poses = d.poses_of(frames)
        except SplineSkinError:
            poses = [None, None]
        for item, f, T in zip(self.items, frames, poses):
            if not 0 <= f < d.frames or T is None:
                item.setVisible(False)
                continue
            try:
                X = np.asarray(d_solve.solve(T), dtype=np.float64)
            except SplineSkinError:
                item.setVisible(False)
                continue
            item.setTransform(self.canvas.root.transform())
            item.setPath(self._path(X, np.asarray(d_solve.offsets)))
            item.setVisible(True)

    def _path(self, X: np.ndarray, offsets: np.ndarray):
        """One path of the art's curves of ``X`` (S,4,2) (splines by ``offsets``)."""
        key = (self.doc.serial, offsets.tobytes())
        if self._built[0] != key:     # the builder is cached: playback refreshes every frame
            drawn = self.canvas.drawn_splines()
            counts = np.diff(offsets)
            if len(drawn) != len(counts):
                drawn = np.ones(len(counts), dtype=bool)
            keep = np.repeat(drawn, counts)
            o = np.concatenate([[0], np.cumsum(counts[drawn])])
            closed = np.asarray(self.doc.closed, dtype=bool)
            closed = closed[drawn] if len(closed) == len(drawn) else np.zeros(len(o) - 1, bool)
            builder = PathBuilder(o, closed, np.zeros(len(o) - 1, dtype=np.int64), 1, [False])
            self._built = (key, builder, keep)
        _, builder, keep = self._built
        return builder.build(X[keep])[0]
