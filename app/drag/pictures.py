"""Live pictures: every ``<image>`` of the drawing drawn on the canvas as a textured triangle
mesh that follows the deformation on every drag step (DESIGN.md, "Pictures and text that bend").

The export warps a picture through the LBS field ``x ↦ Σ_j w_j(x) T_j [x; 1]`` — the field the
curves are fitted to — with a grid fine enough for half an output pixel
(:mod:`splineskin.core.svg.picture`). The canvas does the same at drag speed:

* **Built once per drawing** (:meth:`LivePictures.build`): each ``<image>`` the loader gave a
  proxy box is decoded (the export's readers and limits: data URIs and files beside the SVG,
  never the network), placed (``preserveAspectRatio``), and covered by a fixed grid of
  :func:`grid_cells` cells in rest document coordinates; its 8-bit :func:`pyramid
  <splineskin.core.raster.screen.pyramid>` is kept. The static backdrop then leaves that
  element out (it draws the text, ``<use>`` copies and the pictures that stay static).
* **Per frame** (:meth:`PictureItem.paint`): the grid's weights (evaluated once per weight
  field, then cached), its vertices through the current pose (one (n,k)·(k,6) product), mapped to
  device pixels, and the mesh drawn by :func:`splineskin.core.raster.screen.draw` into an image
  the size of the picture's part of the viewport, drawn with one ``drawImage``. A repaint under
  the same pose and view reuses that image.

Each picture is an item next to its proxy element's (the element that stands for it in paint
order, itself never drawn) under that element's drag cluster (``app/drag/clusters.py``), so it
paints between the elements before and after it. Its cluster is *pinned*: never drawn under one
map, into a drag layer or a sprite (those show rest paths moved rigidly; a picture bends inside
its box even where its outline barely moves — a pin in its middle). The picture follows the pose
the solver is given, including a preview operator's while the final weights compute.

What is not live: a picture's own clip path or mask, and pictures drawn through ``<use>`` or
inside patterns (those stay in the static backdrop); the exact view, shown once a drag settles,
draws all of them as the export does. A picture that cannot be read stays in the backdrop, with
one line to the Problems dock. Thread: UI thread (the kernel itself holds no GIL).
"""
from __future__ import annotations

import dataclasses
from xml.etree import ElementTree as ET

import numpy as np
from PySide6.QtCore import QPointF, QRectF, Qt
from PySide6.QtGui import QImage, QPainter, QTransform
from PySide6.QtWidgets import QGraphicsItem

from splineskin.app.graphics.paths import ART_Z_STEP
from splineskin.core.errors import SvgError
from splineskin.core.geometry import affine
from splineskin.core.raster import codec, screen
from splineskin.core.svg import picture
from splineskin.core.svg.paint import parse_opacity

#: A picture's grid: about this many source pixels a cell, and from MIN_CELLS to MAX_CELLS
#: cells along its longer side (a 1024-pixel picture: 32 × 32 cells, 2,048 triangles; the
#: kernel's cost is its pixels, not its triangles).
CELL_SOURCE_PX = 32
MIN_CELLS, MAX_CELLS = 8, 32
#: The live copy of a picture is at most this many pixels on its longer side (a bigger one is
#: kept from a level of its pyramid; the export always warps the original).
LIVE_MAX_SIDE = 4096


def grid_cells(width: float, height: float) -> tuple[int, int]:
    """(nx, ny) cells of the live grid over a crop of ``width`` × ``height`` source pixels."""
    longer = max(width, height, 1e-9)
    n = int(np.clip(np.ceil(longer / CELL_SOURCE_PX), MIN_CELLS, MAX_CELLS))
    return (max(1, int(np.ceil(n * width / longer))), max(1, int(np.ceil(n * height / longer))))


@dataclasses.dataclass
class LivePicture:
    """One picture drawn live: ``element`` the index of the art element it is painted before
    (its place in paint order; the element count when it comes last), ``node`` its ``<image>``; ``levels`` its pyramid (packed uint32, :func:`screen.packed`); ``uv``
    (n,2) the grid's vertices in source pixels, ``rest`` (n,2) the same in rest document
    coordinates, ``tris`` (m,3); ``opacity`` the element's."""

    element: int
    node: ET.Element
    levels: list
    uv: np.ndarray
    rest: np.ndarray
    tris: np.ndarray
    opacity: float
    _weights: tuple | None = None    # (field, (n,k) weights at ``rest``)
    _posed: tuple | None = None      # (field, pose bytes, (n,2) positions): the last pose

    def holder(self, count: int) -> int:
        """The element (of ``count``) whose drag cluster holds this picture's item."""
        return min(self.element, count - 1)

    def positions(self, field, T: np.ndarray | None) -> np.ndarray:
        """(n,2) the grid's vertices in document coordinates under the pose ``T`` (k,2,3) of the
        weight ``field`` (its rest when there is none); the last pose's are kept (a drag step
        asks for them twice: its bounding rect, then its paint)."""
        if field is None or T is None or len(T) == 0:
            return self.rest
        key = T.tobytes()
        if self._posed is not None and self._posed[0] is field and self._posed[1] == key:
            return self._posed[2]
        if self._weights is None or self._weights[0] is not field:
            W = np.asarray(field.evaluate(self.rest), dtype=np.float64)
            self._weights = (field, W)
        W = self._weights[1]
        if W.shape != (len(self.rest), len(T)):
            return self.rest
        X = picture.lbs(W, self.rest, T)
        # (a pose or field that is not finite draws the rest, as the solver refuses it)
        X = X if np.isfinite(X).all() else self.rest
        self._posed = (field, key, X)
        return X


def read_pictures(source, path) -> tuple[list[LivePicture], list[str]]:
    """The pictures of a loaded drawing (:class:`splineskin.core.svg.document.Document`) that
    can be drawn live, and one message for each that cannot be read (module docstring);
    ``path`` the drawing's file (linked pictures are read beside it), or None."""
    from pathlib import Path
    base = Path(path).parent if path else None
    cloned = _cloned_nodes(source)
    # art elements in document order with their byte offsets (companions come after the art
    # in the element list: a picture's own proxy element is not its place in paint order)
    art = [(ref._start, i) for i, ref in enumerate(source.elements) if ref.role == "art"]
    out, problems = [], []
    for owner in getattr(source, "owners", []):
        node = owner.node
        if owner.kind != "proxy" or owner.clone != -1 or owner.box is None or not owner.elements \
                or not isinstance(node.tag, str) or node.tag.rsplit("}", 1)[-1] != "image" \
                or id(node) in cloned:
            continue
        label, href = picture.label_of(node), picture.href_of(node)
        if not href:
            continue
        try:
            rgba = codec.decode(picture.picture_bytes(href, base, label), f"{label}'s picture")
        except SvgError as err:
            problems.append(f"{err} (it is drawn without bending while you drag)")
            continue
        after = [i for start, i in art if start > owner.start]
        slot = after[0] if after else (art[-1][1] + 1 if art else 0)
        out.append(_placed(source, owner, rgba, min(slot, len(source.elements))))
    return out, problems


def _placed(source, owner, rgba: np.ndarray, slot: int) -> LivePicture:
    """A :class:`LivePicture` of ``owner``'s decoded picture ``rgba`` (h,w,4) float32, painted
    before art element ``slot``."""
    ih, iw = rgba.shape[:2]
    P, crop = picture.placement(owner.box, iw, ih, owner.node.get("preserveAspectRatio"))
    nx, ny = grid_cells(crop[2] - crop[0], crop[3] - crop[1])
    uv = picture.grid(crop, nx, ny).reshape(-1, 2)
    rest = affine.apply(affine.compose(owner.ctm, P), uv)
    # premultiplied RGBA floats → premultiplied BGRA bytes (QImage's ARGB32 on little endian),
    # a band of rows at a time (a 50-megapixel picture's float temporaries are GBs)
    bgra = np.empty((ih, iw, 4), np.uint8)
    for y in range(0, ih, 512):
        band = rgba[y:y + 512, :, [2, 1, 0, 3]] * np.float32(255.0) + np.float32(0.5)
        bgra[y:y + 512] = np.clip(band, 0, 255)
    levels = screen.pyramid(bgra)
    # a huge picture is kept from the level whose longer side is at most LIVE_MAX_SIDE (the
    # screen never shows more at once; its uv stay in source pixels, scaled per level)
    first = next((i for i, lv in enumerate(levels) if max(lv.shape[:2]) <= LIVE_MAX_SIDE),
                 len(levels) - 1)
    # the element's opacity as the art items read theirs (percentages, clamping)
    opacity = parse_opacity(source.element_style(int(owner.elements[0])).get("opacity"))
    return LivePicture(slot, owner.node, [screen.packed(lv) for lv in levels[first:]],
                       uv / 2 ** first, rest, picture.grid_triangles(nx, ny), opacity)


def _cloned_nodes(source) -> set[int]:
    """ids (``id()``) of the elements a ``<use>`` draws (them and their descendants; the
    loader's clone owners name their targets): drawn live they would leave the copy behind, so
    they stay in the static backdrop."""
    root = getattr(source, "root", None)
    targets = {o.server for o in getattr(source, "owners", []) if o.kind == "clone"}
    if root is None or not targets:
        return set()
    out: set[int] = set()
    for el in root.iter():
        if el.get("id") in targets:
            out.update(id(n) for n in el.iter())
    return out


class PictureItem(QGraphicsItem):
    """A :class:`LivePicture` on the canvas (module docstring). ``pose()`` → (weight field,
    transforms (k,2,3)) of the solve the art shows, or None."""

    def __init__(self, parent: QGraphicsItem, live: LivePicture, pose):
        super().__init__(parent)
        self.live, self.pose = live, pose
        self.setZValue((live.element - 0.5) * ART_Z_STEP)   # just below the element after it
        self.setOpacity(live.opacity)
        self.setAcceptedMouseButtons(Qt.NoButton)
        self._key = None
        self._image: tuple | None = None     # (QImage, its numpy buffer, device origin)
        self._rect = QRectF()
        self.refresh()

    def refresh(self) -> None:
        """The pose may have changed: a new bounding rect (document coordinates)."""
        field, T = self.pose() or (None, None)
        X = self.live.positions(field, T)
        lo, hi = X.min(axis=0), X.max(axis=0)
        rect = QRectF(lo[0], lo[1], hi[0] - lo[0], hi[1] - lo[1])
        if rect != self._rect:
            self.prepareGeometryChange()
            self._rect = rect
        self.update()

    def boundingRect(self) -> QRectF:
        return self._rect

    def paint(self, painter: QPainter, option, widget=None) -> None:
        device = painter.device()
        if device is None:
            return
        # this item's coordinates are its parent's (a cluster item, at the identity while the
        # cluster is pinned): document coordinates → device pixels
        inv, _ok = self.parentItem().transform().inverted() if self.parentItem() else \
            (QTransform(), True)
        to_device = inv * painter.worldTransform()
        dpr = max(1.0, float(device.devicePixelRatioF()))
        size = (int(device.width() * dpr), int(device.height() * dpr))
        field, T = self.pose() or (None, None)
        key = (id(field), None if T is None else T.tobytes(), _matrix(to_device), size, dpr)
        if key != self._key:
            self._image = self._render(self.live.positions(field, T), to_device, dpr, size)
            self._key = key
        if self._image is None:
            return
        image, _buffer, origin = self._image
        painter.save()
        painter.setWorldTransform(QTransform())
        painter.drawImage(QPointF(*origin), image)
        painter.restore()

    def _render(self, X: np.ndarray, to_device: QTransform, dpr: float, size) -> tuple | None:
        """(QImage, buffer, logical origin) of the mesh at document positions ``X`` (n,2), or
        None when none of it is in the ``size`` (W, H) device pixels."""
        m = _matrix(to_device)
        D = np.column_stack([m[0] * X[:, 0] + m[2] * X[:, 1] + m[4],
                             m[1] * X[:, 0] + m[3] * X[:, 1] + m[5]]) * dpr
        lo = np.maximum(np.floor(D.min(axis=0)) - 1, 0).astype(int)
        hi = np.minimum(np.ceil(D.max(axis=0)) + 1, size).astype(int)
        w, h = int(hi[0] - lo[0]), int(hi[1] - lo[1])
        if w <= 0 or h <= 0 or not np.all(np.isfinite(D)):
            return None
        live = self.live
        level = screen.level_for(_density(live.uv, D, live.tris), len(live.levels))
        src = live.levels[level]
        buffer = np.zeros((h, w), np.uint32)
        screen.draw(src, live.uv / (2 ** level), D - lo, live.tris, buffer)
        image = QImage(buffer.data, w, h, 4 * w, QImage.Format_ARGB32_Premultiplied)
        image.setDevicePixelRatio(dpr)
        return image, buffer, (lo[0] / dpr, lo[1] / dpr)


def _matrix(t: QTransform) -> tuple:
    """(a, b, c, d, e, f) of an affine QTransform (x' = a x + c y + e, y' = b x + d y + f)."""
    return (t.m11(), t.m12(), t.m21(), t.m22(), t.dx(), t.dy())


def _density(uv: np.ndarray, xy: np.ndarray, tris: np.ndarray) -> float:
    """Source pixels per device pixel over the mesh (the root of the ratio of their areas)."""
    def area(P):
        a, b, c = P[tris[:, 0]], P[tris[:, 1]], P[tris[:, 2]]
        return np.abs((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1])
                      - (c[:, 0] - a[:, 0]) * (b[:, 1] - a[:, 1])).sum()
    return float(np.sqrt(area(uv) / max(area(xy), 1e-12)))


class LivePictures:
    """The live pictures of one canvas, owned by its drag renderer (module docstring)."""

    def __init__(self, pose):
        self.pose = pose
        self.items: list[PictureItem] = []

    @property
    def nodes(self) -> set[int]:
        """``id()`` of the ``<image>`` elements drawn live (the backdrop leaves them out)."""
        return {id(it.live.node) for it in self.items}

    def parents(self, count: int) -> np.ndarray:
        """(p,) the element whose drag cluster holds each live picture (``count`` elements)."""
        return np.array([it.live.holder(count) for it in self.items], dtype=np.int64)

    def clear(self) -> None:
        for it in self.items:
            if it.scene() is not None:
                it.scene().removeItem(it)
        self.items = []

    def build(self, source, path, parents: list) -> list[str]:
        """Items for the pictures of ``source`` under their elements' ``parents`` (the drag
        clusters' items, one per element) → the messages of the pictures left static."""
        self.clear()
        live, problems = read_pictures(source, path)
        self.items = [PictureItem(parents[p.holder(len(parents))], p, self.pose) for p in live]
        return problems

    def refresh(self) -> None:
        """The pose changed: each item repaints for it."""
        for it in self.items:
            it.refresh()

    def set_visible(self, visible: bool) -> None:
        for it in self.items:
            it.setVisible(visible)
