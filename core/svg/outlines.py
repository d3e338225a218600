"""Text as outlines: each ``<text>`` rewritten as paths of its glyph outlines, before loading.

DESIGN.md, "Pictures and text that bend": a text becomes ordinary geometry, so the skinning
bends its words with the art. :func:`convert` is a document transform on the SVG bytes — every
``<text>`` that :mod:`.textlayout` lays out (faces from :mod:`.fonts`) is replaced by

- one ``<path>`` when its characters share the text's paint: the text's start tag as written
  (id, class, style, paint, ``transform``) less its positioning attributes, with ``d`` (the
  glyphs in the text's user space) and ``aria-label`` (the string);
- else a ``<g>`` with those attributes holding one ``<path>`` per run of characters of one
  element, styled with what that ``tspan`` changes in the paint.

Rules of the stylesheet selected by ``text`` are written into ``style`` (the element is no
longer a text), and ``fill-rule`` is set to ``nonzero`` where the text inherits ``evenodd``
(glyphs are filled nonzero). Every other byte of the file stays as it was. A text that cannot
be laid out (no font, ``textPath``, vertical or bidirectional writing …) stays text, with one
warning naming it. :func:`load` is :func:`~.document.load` of the converted bytes.

Example
-------
>>> svg = b'<svg xmlns="http://www.w3.org/2000/svg"><text x="1" y="9">Hi</text></svg>'
>>> data, notes = convert(svg)                                          # doctest: +SKIP
>>> data[:46]                                                           # doctest: +SKIP
b'<svg xmlns="http://www.w3.org/2000/svg"><path '
"""
from __future__ import annotations

import hashlib

from fontTools.pens.svgPathPen import SVGPathPen
from fontTools.pens.transformPen import TransformPen

from splineskin.core.geometry import affine
from splineskin.core.svg import document, fonts, textlayout, transform
from splineskin.core.svg.follow import merge_style
from splineskin.core.svg.numbers import format_number
from splineskin.core.svg.style import DEFAULTS, INHERITED, compute_style
from splineskin.core.svg.tags import NAME_RE, escape_attribute, inline_rules, retag, splice
from splineskin.core.svg.xmltree import SVG_NS, parse_lenient, read_input, split_tag, to_utf8

#: Attributes of a text that only position its glyphs (left out of the outline's tag).
POSITIONAL = frozenset({"x", "y", "dx", "dy", "rotate", "textLength", "lengthAdjust",
                        "{http://www.w3.org/XML/1998/namespace}space", "xml:space"})
#: Properties a ``tspan`` may change that an outline path must keep.
PAINT = ("fill", "fill-opacity", "fill-rule", "stroke", "stroke-width", "stroke-opacity",
         "stroke-linecap", "stroke-linejoin", "stroke-miterlimit", "stroke-dasharray",
         "stroke-dashoffset", "opacity", "visibility", "display", "paint-order", "filter",
         "clip-path", "mask", "vector-effect")
#: What the warning of a text left as text says (after its element).
LEFT_AS_TEXT = "left as text"
#: Significant digits of glyph coordinates.
DIGITS = 7


def _fmt(v: float) -> str:
    return format_number(v, DIGITS)


def glyph_data(g: textlayout.Glyph) -> str:
    """Path data of one placed glyph in the text's user space (y down)."""
    face = g.span.face
    s = g.span.size / face.units_per_em
    m = affine.compose(affine.translate(g.x, g.y),
                       affine.compose(affine.rotate(g.rotate), affine.scale(s, -s)))
    pen = SVGPathPen(None, ntos=_fmt)
    face.outline(g.name).replay(TransformPen(pen, tuple(affine.to_abcdef(m))))
    return pen.getCommands()


def _label(node, text: str) -> str:
    el_id = node.get("id")
    return f"<text id={el_id!r}>" if el_id else f"<text> {text[:24]!r}"


def _runs(lay: textlayout.Layout) -> list[tuple[object, str]]:
    """(element, path data) of each run of consecutive glyphs of one element."""
    out: list[tuple[object, list[str]]] = []
    for g in lay.glyphs:
        d = glyph_data(g)
        if not d:
            continue
        if out and out[-1][0] is g.node:
            out[-1][1].append(d)
        else:
            out.append((g.node, [d]))
    return [(node, "".join(ds)) for node, ds in out]


def _start_tag(src: bytes, span: tuple, new_name: bytes, style: dict, attrs: dict, sheet,
               node) -> bytes:
    """The text's start tag renamed ``new_name`` (prefix kept), positional attributes left
    out, the stylesheet's ``text`` rules and ``style`` written into its style, ``attrs`` set."""
    tag = src[span[0]:span[1]]
    old = node.get("style")
    base = inline_rules(sheet, "text", node, old, new_tag=new_name.decode())
    if base is not None or style:
        attrs = {"style": escape_attribute(merge_style(base if base is not None else old,
                                                       style)).decode(), **attrs}
    out = retag(tag, {}, attrs, drop=POSITIONAL | {"aria-label"})
    raw = NAME_RE.match(out).group(1)
    prefix = raw.rsplit(b":", 1)[0] + b":" if b":" in raw else b""
    return b"<" + prefix + new_name + out[1 + len(raw):]


def _replacement(src: bytes, span: tuple, node, lay, spans, sheet) -> bytes | None:
    """The bytes that replace the text ``node`` (None: it draws no outline)."""
    runs = _runs(lay)
    if not runs:
        return None
    own = spans[id(node)].style
    extra = {"fill-rule": "nonzero"} if own.get("fill-rule", "").strip() == "evenodd" else {}
    label = escape_attribute(lay.text).decode()
    # what a run's element changes: an inherited property against the text's value, any
    # other against its initial value (the group applies the text's own once)
    changes = [{k: v for k, v in ((k, spans[id(n)].style.get(k)) for k in PAINT)
                if v is not None and v != (own.get(k) if k in INHERITED else DEFAULTS.get(k))}
               if n is not node else {} for n, _ in runs]
    if not any(changes):
        d = "".join(d for _, d in runs)
        tag = _start_tag(src, span, b"path", extra, {"d": d, "aria-label": label}, sheet, node)
        return tag[:-1].rstrip(b"/").rstrip() + b"/>"
    head = _start_tag(src, span, b"g", extra, {"aria-label": label}, sheet, node)
    if head.endswith(b"/>"):
        head = head[:-2] + b">"
    paths = []
    for (n, d), change in zip(runs, changes):
        el_id = f' id="{escape_attribute(n.get("id")).decode()}"' \
            if n is not node and n.get("id") else ""
        style = f' style="{escape_attribute(merge_style(None, change)).decode()}"' \
            if change else ""
        paths.append(f'<path{el_id} d="{d}"{style}/>'.encode())
    return head + b"".join(paths) + b"</g>"


def convert(data: bytes, label: str = "<bytes>") -> tuple[bytes, list[str]]:
    """``data`` (UTF-8 SVG bytes) with every ``<text>`` that can be laid out as outline paths
    (module docstring), and one warning per text left as text.

    Raises SvgError when ``data`` is not XML (as :func:`~.document.load`).
    Cost: one more parse of the document, a style cascade, ~20 µs a glyph.
    """
    parser, root, _ = parse_lenient(data, label)
    src = parser.data
    sheet, _ = document.read_stylesheet(root)
    vb = transform.parse_viewbox(root.get("viewBox"))
    percent = (vb[2], vb[3]) if vb else (100.0, 100.0)
    edits, notes = [], []
    todo = [(root, None, textlayout.DEFAULT_FONT_SIZE, 400)]
    while todo:
        node, parent, size, weight = todo.pop()
        ns, local = split_tag(node.tag)
        if ns not in (SVG_NS, ""):
            continue
        style = compute_style(local, node.attrib, parent, sheet)
        if local == "text":
            edit = _convert_text(parser, node, style, sheet, (size, weight), percent, notes)
            if edit is not None:
                edits.append(edit)
            continue
        own = compute_style(local, node.attrib, None, sheet)
        size = textlayout.font_size(own.get("font-size"), size)
        weight = fonts.css_weight(own.get("font-weight"), weight)
        todo.extend((c, style, size, weight) for c in reversed(node) if isinstance(c.tag, str))
    return (splice(src, edits) if edits else src), notes


def _convert_text(parser, node, style, sheet, inherited, percent, notes):
    """The (start, end, bytes) edit of one ``<text>``, or None (a warning when unsupported)."""
    span = parser.span(node)
    if len(span) != 4:
        return None
    spans = textlayout.text_spans(node, style, sheet, *inherited)
    try:
        lay = textlayout.layout(node, spans, percent)
    except textlayout.Unsupported as why:
        text = " ".join("".join(node.itertext()).split())
        notes.append(f"{_label(node, text)}: {LEFT_AS_TEXT} ({why})")
        return None
    new = _replacement(parser.data, span, node, lay, spans, sheet)
    return None if new is None else (span[0], span[3], new)


def load(path_or_bytes, name: str | None = None) -> document.Document:
    """:func:`~.document.load` of the drawing with its text as outlines (:func:`convert`).

    The document keeps the input's name, path and SHA-256 (a rig made for the file still
    names it); its :attr:`~.document.Document.source` is the converted bytes, which an identity
    export writes. Loader warnings follow the conversion's.
    """
    data, label, path = read_input(path_or_bytes, name, document.MAX_BYTES)
    utf8 = to_utf8(data, label)
    converted, notes = convert(utf8, label)
    if converted == utf8:   # no text converted: the file as it is
        doc = document.load(data, name=label)
    else:
        doc = document.load(converted, name=label)
        doc.sha256 = hashlib.sha256(data).hexdigest()
    doc.path = path
    doc.warnings[:0] = notes
    return doc
