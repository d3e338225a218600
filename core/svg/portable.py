"""What the writer does so that every SVG client draws an export alike (issue 26).

resvg, librsvg and browsers draw the writer's plain SVG the same; Inkscape 1.2 reads some of it
otherwise, and rebuilds some shapes from parameters of its own. The rules, each where the
writer (:mod:`splineskin.core.svg.writer`, :mod:`splineskin.core.svg.tags`) asks for them:

- Inkscape's shape parameters (``sodipodi:type="arc|star|spiral"``, ``sodipodi:cx`` …) are
  dropped from an element whose geometry is rewritten: :mod:`.inkscape_attrs`;
- :func:`frame_on_children`: a written ``<clipPath>`` carries no ``transform`` (Inkscape 1.2
  ignores it there): its children carry it instead;
- :func:`reference`: a clip path or mask copy is referenced by a presentation attribute, not
  inside ``style`` (Inkscape warns "given as CSS"), unless a style sheet rule sets it;
- :func:`symbol_clip`: a ``<use>`` of a ``<symbol viewBox=…>`` expanded into a group keeps the
  symbol's viewport clip, moved by the clone's best-fit local map.
(Paint server copies are self-contained, without ``href`` inheritance: :mod:`.follow`.)

Example
-------
>>> frame_on_children(b'<path d="M0 0"/><path transform="scale(2)" d="M1 1"/>', "translate(1)")
b'<path d="M0 0" transform="translate(1)"/><path d="M1 1" transform="translate(1) scale(2)"/>'
"""
from __future__ import annotations

import numpy as np

from splineskin.core.geometry import affine
from splineskin.core.svg import follow, numbers, transform
from splineskin.core.svg.style import parse_declarations
from splineskin.core.svg.tags import ATTR_RE, retag
from splineskin.core.svg.xmltree import SVG_NS, TOKEN_RE

def frame_on_children(inner: bytes, frame: str) -> bytes:
    """The content ``inner`` (source bytes) of a ``<clipPath>`` with transform ``frame`` (text)
    put first in the ``transform`` of each of its top-level elements: the same drawing without
    a transform on the clip path itself."""
    out, pos, depth = [], 0, 0
    for m in TOKEN_RE.finditer(inner):
        if not m.group(2):
            continue
        if m.group(1):
            depth -= 1
            continue
        if depth == 0:
            tag = inner[m.start():m.end()]
            own = next((a.group(4)[1:-1].decode("utf-8") for a in ATTR_RE.finditer(tag)
                        if a.group(2) == b"transform"), "").strip()
            out += [inner[pos:m.start()],
                    retag(tag, {}, {"transform": f"{frame} {own}" if own else frame})]
            pos = m.end()
        if not m.group(4):
            depth += 1
    out.append(inner[pos:])
    return b"".join(out)


def reference(node, prop: str, value: str, stylesheet=None) -> tuple[dict, dict]:
    """How to point element ``node`` at a new clip path or mask: (style properties, attributes)
    to set. ``prop`` (``clip-path`` or ``mask``) becomes a presentation attribute; a declaration
    of it in the element's ``style`` is removed (``None``: see :func:`follow.merge_style`). When a
    style sheet rule sets it, which outranks attributes, it stays in ``style``."""
    if stylesheet is not None:
        local = node.tag.rsplit("}", 1)[-1] if isinstance(node.tag, str) else ""
        normal, important = stylesheet.matching(local, node.get("class"), node.get("id"))
        if prop in normal or prop in important:
            return {prop: value}, {}
    normal, important = parse_declarations(node.get("style"))
    style = {prop: None} if prop in normal or prop in important else {}
    return style, {prop: value}


def symbol_clip(doc, per: list[np.ndarray], owner, refs, fresh_id) -> tuple[bytes, str] | None:
    """The viewport clip of an expanded ``<use>`` (``owner``) of a ``<symbol viewBox=…>``:
    (a ``<clipPath>`` to write inside the expansion, its id) for the group placed by the
    clone's frame, or None when the symbol has no viewBox or shows its overflow.

    The viewport (0, 0, w, h) in that group's space is moved by the clone's best-fit local map
    (:func:`follow.local_map`, fitted over its companions' rest splines and ``per``), so it
    follows the deformed content as its paint does."""
    symbol = next((n for n in doc.root.iter() if n.get("id") == owner.server), None)
    vb = transform.parse_viewbox(symbol.get("viewBox")) if symbol is not None else None
    if vb is None or _overflows(symbol):
        return None
    w = _length(owner.node.get("width") or symbol.get("width"), vb[2])
    h = _length(owner.node.get("height") or symbol.get("height"), vb[3])
    idx = [i for r in refs for i in range(r.first_spline, r.first_spline + len(r.subpaths))]
    if not idx or w <= 0 or h <= 0:
        return None
    L = follow.local_map([doc.splines[i].points for i in idx], [per[i] for i in idx],
                         affine.compose(owner.ctm, owner.frame))
    new_id = fresh_id(f"{owner.server}-viewport")
    clip = (f'<clipPath xmlns="{SVG_NS}" id="{new_id}" clipPathUnits="userSpaceOnUse">'
            f'<rect width="{numbers.format_number(w)}" height="{numbers.format_number(h)}" '
            f'transform="{follow.matrix_text(L)}"/></clipPath>')
    return clip.encode("utf-8"), new_id


def _overflows(symbol) -> bool:
    """Whether a symbol shows what lies outside its viewport (``overflow: visible | auto``)."""
    normal, important = parse_declarations(symbol.get("style"))
    value = {**normal, **important}.get("overflow", symbol.get("overflow", "hidden"))
    return str(value).strip() in ("visible", "auto")


def _length(text: str | None, default: float) -> float:
    v = numbers.parse_length(text) if text and not text.strip().endswith("%") else None
    return default if v is None or not np.isfinite(v) else v
