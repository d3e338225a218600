"""Geometry that paints without being art: clip paths, masks, ``<use>`` clones and the boxes of
text and images, loaded as splines so the skinning operator deforms them with the art.

DESIGN.md, "Paint follows the deformation": the shapes inside ``<clipPath>`` and ``<mask>`` are
splines of the same operator, in the coordinates of the element they apply to (a clip path used
by two elements is loaded once per use); ``<use>`` clones of geometry are loaded as their own
copy of the referenced geometry; ``<text>``, ``<image>`` and ``<foreignObject>`` get a *proxy*:
their box as a closed spline, whose fit gives the element's local map. Each loaded element is an
:class:`~splineskin.core.svg.document.ElementRef` with a ``role``:

======== ============================================================ ======================
role     what                                                         ``owner``
======== ============================================================ ======================
art      drawn geometry (everything the loader read before this)      -1
clip     a shape inside a ``<clipPath>`` used by ``owner``            index into ``owners``
mask     a shape inside a ``<mask>`` used by ``owner``                index into ``owners``
clone    a shape of the geometry a ``<use>`` (``owner``) draws        index into ``owners``
proxy    the box of a text, image or foreignObject element            index into ``owners``
======== ============================================================ ======================

``owners`` (:class:`Owner`) are the elements that carry the reference (the clipped element or
group, the ``<use>``, the text) with their CTM and byte offset, which the writer needs to point
them at the deformed copy. The expansion is iterative (no recursion on document depth), cut at
:data:`MAX_EXPANSIONS` and at reference cycles.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from xml.etree import ElementTree as ET

import numpy as np

from splineskin.core.geometry import affine
from splineskin.core.svg import transform

#: Elements recorded during the walk for expansion afterwards (not walked as art themselves).
TAGS = ("use", "text", "image", "foreignObject")
#: At most this many clip, mask and clone expansions per document (a defence against
#: exponential ``<use>`` trees: each may reference a group of other uses).
MAX_EXPANSIONS = 10_000
XLINK_HREF = "{http://www.w3.org/1999/xlink}href"
_URL_RE = re.compile(r"^\s*url\(\s*['\"]?#([^)'\"]+)['\"]?\s*\)")
#: Average glyph advance and ascent of a text box, in font sizes (there are no font metrics
#: here: the box only has to move with the art, the renderer lays the glyphs out).
TEXT_ADVANCE, TEXT_ASCENT, TEXT_DESCENT = 0.55, 0.8, 0.2


@dataclass
class Owner:
    """An element that paints through companions: ``kind`` is ``clip``, ``mask``, ``clone`` or
    ``proxy``; ``node`` its element, ``ctm`` (2,3) its CTM (for a clip or mask: of the element
    it applies to), ``server`` the referenced id, ``start`` the byte offset of its start tag,
    ``box`` (4,) its rest bounding box in its own user space (clip and mask in bounding-box
    units), ``frame`` (2,3) the map from the server's content to the owner's user space."""

    kind: str
    node: ET.Element
    ctm: np.ndarray
    server: str | None
    start: int
    box: np.ndarray | None = None
    frame: np.ndarray = field(default_factory=lambda: affine.IDENTITY.copy())
    elements: list[int] = field(default_factory=list)   # its companion ElementRefs
    span: tuple = ()          # the owner's (start, end of start tag, start of end tag, end)
    server_span: tuple = ()   # the same for the server (clipPath, mask, the <use>'s target)
    clone: int = -1           # a proxy read inside a clone: that clone owner's index


@dataclass
class Pending:
    """An element met during the walk that may need companions (see :func:`expand`)."""

    local: str
    node: ET.Element
    ctm: np.ndarray
    style: dict
    hidden: bool
    depth: int = 0
    clone: int = -1    # read inside the clone owner of this index (its proxies are its copy's)


def wants(local: str, style: dict) -> bool:
    """Whether the walk should record this element for :func:`expand`."""
    return local in TAGS or bool(_url(style.get("clip-path"))) or bool(_url(style.get("mask")))


def _url(value: str | None) -> str | None:
    m = _URL_RE.match(value or "")
    return m.group(1) if m else None


def _href(node: ET.Element) -> str | None:
    ref = node.get(XLINK_HREF) or node.get("href") or ""
    return ref[1:] if ref.startswith("#") else None


def expand(loader, pending: list[Pending]) -> list[Owner]:
    """Load the companions of every pending element into ``loader`` → the owners.

    ``loader`` is the document reader (:class:`~splineskin.core.svg.document._Loader`): this
    function walks server content through its ``walk`` and ``shape`` with ``role`` and
    ``owner`` set, so companions are read exactly like art.
    """
    ids = {n.get("id"): n for n in loader.root.iter() if isinstance(n.tag, str) and n.get("id")}
    owners: list[Owner] = []
    queue = list(pending)
    done = 0
    while queue and done < MAX_EXPANSIONS:
        item = queue.pop(0)
        done += 1
        start = loader.parser.starts.get(id(item.node), -1)
        if item.local == "use":
            _clone(loader, item, ids, owners, start, queue)
        elif item.local in TAGS:
            _proxy(loader, item, owners, start)
        for kind in ("clip", "mask"):
            server = _url(item.style.get("clip-path" if kind == "clip" else "mask"))
            if server and server in ids:
                _clip_or_mask(loader, kind, item, ids[server], owners, start)
    if queue:
        loader.warnings.append(f"{len(queue)} clip, mask or <use> reference(s) left as they are "
                               f"(more than {MAX_EXPANSIONS} expansions)")
    return owners


def _run(loader, owner_index: int, role: str, fn) -> list[int]:
    """Call ``fn()`` with the loader reading companions of ``role``; their element indices."""
    first = len(loader.elements)
    saved = loader.role, loader.owner
    loader.role, loader.owner = role, owner_index
    try:
        fn()
    finally:
        loader.role, loader.owner = saved
    return list(range(first, len(loader.elements)))


def _clone(loader, item: Pending, ids: dict, owners: list[Owner], start: int, queue) -> None:
    target = ids.get(_href(item.node) or "")
    if target is None or item.depth > 32 or _is_ancestor(target, item.node):
        loader.uses_left += 1
        return
    label = f"<use href=#{_href(item.node)}>"
    x = loader.length(item.node.get("x"), "x", label)
    y = loader.length(item.node.get("y"), "y", label)
    ctm = affine.compose(item.ctm, affine.translate(x, y))
    owner = Owner("clone", item.node, item.ctm, _href(item.node), start,
                  frame=affine.translate(x, y), span=loader.span(item.node),
                  server_span=loader.span(target))
    owners.append(owner)
    index = len(owners) - 1
    local = target.tag.rsplit("}", 1)[-1]
    before = len(loader.pending)

    def read():
        if local == "symbol":
            inner = loader.symbol_viewport(target, item.node, label)
            for child in target:
                if isinstance(child.tag, str):
                    loader.walk(child, affine.compose(ctm, inner), item.style, item.hidden)
        else:
            loader.walk(target, ctm, item.style, item.hidden)

    owner.elements = _run(loader, index, "clone", read)
    # nested <use> inside the clone: expanded in turn, one level deeper
    for p in loader.pending[before:]:
        p.depth = item.depth + 1
        p.clone = index
        queue.append(p)
    del loader.pending[before:]


def _is_ancestor(target: ET.Element, node: ET.Element) -> bool:
    """True when ``node`` lies inside ``target`` (a ``<use>`` that clones its own ancestor)."""
    return any(n is node for n in target.iter())


def _proxy(loader, item: Pending, owners: list[Owner], start: int) -> None:
    box = _box(loader, item)
    if box is None:
        return
    x0, y0, w, h = box
    owner = Owner("proxy", item.node, item.ctm, None, start,
                  box=np.array([x0, y0, x0 + w, y0 + h]), span=loader.span(item.node),
                  clone=item.clone)
    owners.append(owner)
    subs = loader.box_subpaths(x0, y0, w, h)
    owner.elements = _run(loader, len(owners) - 1, "proxy",
                          lambda: loader.add_element(item.node, item.local, item.ctm, item.style,
                                                     item.hidden, subs))


def _box(loader, item: Pending) -> tuple[float, float, float, float] | None:
    """(x, y, width, height) of a text, image or foreignObject in its own user space."""
    node, label = item.node, f"<{item.local}>"
    if item.local == "text":
        text = "".join(node.itertext()).strip()
        if not text:
            return None
        size = loader.font_size(item.style)
        x = _first(node.get("x"))
        y = _first(node.get("y"))
        w = max(TEXT_ADVANCE * size * len(text), size)
        anchor = item.style.get("text-anchor", "start").strip()
        x -= {"middle": w / 2, "end": w}.get(anchor, 0.0)
        return x, y - TEXT_ASCENT * size, w, (TEXT_ASCENT + TEXT_DESCENT) * size
    w = loader.length(node.get("width"), "width", label, None)
    h = loader.length(node.get("height"), "height", label, None)
    if not w or not h or w <= 0 or h <= 0:
        return None
    return (loader.length(node.get("x"), "x", label), loader.length(node.get("y"), "y", label),
            w, h)


def _first(value: str | None) -> float:
    """The first number of a coordinate list attribute (``x="10 20 30"`` → 10)."""
    for part in re.split(r"[\s,]+", (value or "").strip()):
        try:
            return float(part)
        except ValueError:
            return 0.0
    return 0.0


def _clip_or_mask(loader, kind: str, item: Pending, server: ET.Element, owners: list[Owner],
                  start: int) -> None:
    local = server.tag.rsplit("}", 1)[-1]
    if local != ("clipPath" if kind == "clip" else "mask"):
        return
    units_attr = "clipPathUnits" if kind == "clip" else "maskContentUnits"
    frame = affine.IDENTITY.copy()
    box = None
    if (server.get(units_attr) or "userSpaceOnUse").strip() == "objectBoundingBox":
        box = loader.rest_box(item.node, item.ctm)
        if box is None:
            return
        x0, y0, x1, y1 = box
        frame = affine.matrix(x1 - x0, 0.0, 0.0, y1 - y0, x0, y0)
    if kind == "clip" and server.get("transform"):
        # the clip's own transform acts on the bounding-box frame (user ← T·B·content), as
        # resvg and browsers apply it
        frame = affine.compose(transform.parse_transform(server.get("transform")), frame)
    owner = Owner(kind, item.node, item.ctm, server.get("id"), start, box=box, frame=frame,
                  span=loader.span(item.node), server_span=loader.span(server))
    owners.append(owner)
    ctm = affine.compose(item.ctm, frame)

    def read():
        for child in server:
            if isinstance(child.tag, str):
                loader.walk(child, ctm, None, False)

    owner.elements = _run(loader, len(owners) - 1, kind, read)
    if not owner.elements:
        owners.pop()
