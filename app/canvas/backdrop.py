"""The static backdrop: what the canvas draws as it renders at rest, behind the art.

Text (unless exported as outlines, the exact view shows that), ``<use>`` copies and the
pictures that are not drawn live (``app/drag/pictures.py``) are drawn by Qt's SVG renderer from
a copy of the file with every deformed element hidden; the exact view (``exact.py``), shown
once a drag settles, draws them as the export does. Thread: UI thread.
"""
from __future__ import annotations

from PySide6.QtCore import QByteArray
from PySide6.QtGui import QTransform
from PySide6.QtSvg import QSvgRenderer
from PySide6.QtSvgWidgets import QGraphicsSvgItem

#: Drawable SVG content the solver does not deform (drawn as a static backdrop).
STATIC_TAGS = frozenset({"text", "image", "use", "foreignObject"})


def static_backdrop_svg(source, skip: set[int] = frozenset()) -> bytes | None:
    """The drawing with every deformable element hidden, or None if nothing else is drawn.

    Text, ``<use>`` copies and the pictures not drawn live are shown as they render at rest,
    from this variant of the file; ``skip``: ``id()`` of more elements to hide (the pictures
    the drag renderer draws bent, ``app/drag/pictures.py``). ``source`` is a loaded
    :class:`core.svgdoc.Document`; its tree is restored before returning.
    """
    from xml.etree import ElementTree as ET

    root = getattr(source, "root", None)
    if root is None:
        return None
    if not any(el.tag.rsplit("}", 1)[-1] in STATIC_TAGS for el in root.iter()
               if isinstance(el.tag, str) and id(el) not in skip):
        return None
    # hide the art (and what clones draw); text and images stay, their boxes are only proxies
    saved = [(ref.node, ref.node.get("display")) for ref in source.elements
             if ref.role in ("art", "clone")]
    saved += [(el, el.get("display")) for el in root.iter() if id(el) in skip]
    try:
        for node, _ in saved:
            node.set("display", "none")
        ET.register_namespace("", "http://www.w3.org/2000/svg")
        ET.register_namespace("xlink", "http://www.w3.org/1999/xlink")
        return ET.tostring(root, encoding="utf-8")
    finally:
        for node, old in saved:
            if old is None:
                node.attrib.pop("display", None)
            else:
                node.set("display", old)


def make_backdrop_item(source, skip: set[int] = frozenset()) -> tuple:
    """(item, renderer): the static backdrop of ``source`` (:func:`static_backdrop_svg`) as an
    SVG item over the page, behind the art, or (None, None) when there is none."""
    data = static_backdrop_svg(source, skip)
    if data is None:
        return None, None
    renderer = QSvgRenderer(QByteArray(data))
    if not renderer.isValid():
        return None, None
    item = QGraphicsSvgItem()
    item.setSharedRenderer(renderer)
    size = renderer.defaultSize()
    if size.width() > 0 and size.height() > 0:
        item.setTransform(QTransform.fromScale(source.width / size.width(),
                                               source.height / size.height()))
    item.setZValue(-5)  # above the page, below the art (the art always stays visible)
    return item, renderer


class Backdrop:
    """The canvas's static backdrop: its item (or None) and the renderer it draws with."""

    def __init__(self, scene):
        self.scene = scene
        self.item, self._renderer = None, None

    def rebuild(self, source, skip: set[int] = frozenset()) -> None:
        """A new drawing: the backdrop of ``source`` without the elements ``skip``."""
        if self.item is not None:
            self.scene.removeItem(self.item)
        self.item, self._renderer = make_backdrop_item(source, skip)
        if self.item is not None:
            self.scene.addItem(self.item)

    def set_visible(self, visible: bool) -> None:
        if self.item is not None:
            self.item.setVisible(visible)
