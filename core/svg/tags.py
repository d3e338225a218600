"""Byte edits of SVG start tags: attributes as written, escaping, splicing edits into the source.

Owns the byte-level rules of the splice writer (:mod:`splineskin.core.svg.writer`) and of the
animation writer (:mod:`splineskin.core.anim.svganim`): the attribute and tag-name patterns
(:data:`ATTR_RE`, :data:`NAME_RE`, :data:`ROOT_RE`), attribute escaping
(:func:`escape_attribute` / :func:`unescape_attribute`), applying (start, end, text) edits to
the source (:func:`splice`), a start tag with attributes set, merged or left out (:func:`retag`)
and an element's tags rewritten as a ``path`` with new path data (:func:`rewrite_element`; a
shape loses its :data:`GEOMETRY_ATTRIBUTES`). Every attribute not named is kept byte for byte.

Example
-------
>>> retag(b'<rect id="r" width="2"/>', {"fill": "red"}, {"width": "3"})
b'<rect id="r" width="3" style="fill:red"/>'
>>> splice(b"<a><b/></a>", [(3, 7, b"<c/>")])
b'<a><c/></a>'
"""
from __future__ import annotations

import re

from splineskin.core.errors import SvgError
from splineskin.core.svg import follow
from splineskin.core.svg.inkscape_attrs import shape_parameter
from splineskin.core.svg.document import Document, ElementRef
from splineskin.core.svg.xmltree import tag_end

#: Attributes a shape loses when it is rewritten as a path.
GEOMETRY_ATTRIBUTES = frozenset({"x", "y", "width", "height", "rx", "ry", "cx", "cy", "r",
                                 "points", "x1", "y1", "x2", "y2"})

#: One attribute as written: (leading space, name, ``=`` with its spaces, quoted value).
ATTR_RE = re.compile(rb"""(\s+)([^\s=/>]+)(\s*=\s*)("[^"]*"|'[^']*')""")
#: A tag's name, prefix included (group 1).
NAME_RE = re.compile(rb"<([^\s/>]+)")
#: The start of the root ``<svg>`` tag (any namespace prefix).
ROOT_RE = re.compile(rb"<(?:[A-Za-z_][\w.-]*:)?svg[\s>/]")


def escape_attribute(text: str, quote: bytes = b'"') -> bytes:
    """``text`` as the UTF-8 value of an attribute quoted with ``quote`` (the inverse of
    :func:`unescape_attribute`)."""
    out = text.replace("&", "&amp;").replace("<", "&lt;")
    out = out.replace('"', "&quot;") if quote == b'"' else out.replace("'", "&apos;")
    return out.encode("utf-8")


def unescape_attribute(text: str) -> str:
    """The text of an attribute value as written in the source (entities of :func:`escape_attribute`)."""
    return text.replace("&quot;", '"').replace("&apos;", "'").replace("&lt;", "<") \
        .replace("&gt;", ">").replace("&amp;", "&")


def splice(src: bytes, edits: list[tuple[int, int, bytes]]) -> bytes:
    """``src`` with each (start, end, text) edit applied; edits must not overlap."""
    out, pos = [], 0
    for a, b_, text in sorted(edits, key=lambda e: (e[0], e[1])):
        out.append(src[pos:a])
        out.append(text)
        pos = b_
    out.append(src[pos:])
    return b"".join(out)


def start_tag_attrs(tag: bytes, drop: set[str]) -> bytes:
    """The attributes of start tag ``tag`` (as source text, leading spaces kept) less ``drop``."""
    m = NAME_RE.match(tag)
    body = 1 + len(m.group(1)) if m else 1
    kept = [a.group(0) for a in ATTR_RE.finditer(tag, body)
            if a.group(2).decode("utf-8", "replace") not in drop]
    return b"".join(kept)


def drop_first_id(copy: bytes) -> bytes:
    """``copy`` (an element's source) without the id of its outermost element."""
    end = tag_end(copy, 0)
    return retag(copy[:end], {}, {}, drop={"id"}) + copy[end:]


def retag(tag: bytes, style: dict[str, str], attrs: dict[str, str],
           drop: set[str] = frozenset()) -> bytes:
    """Start tag ``tag`` with ``style`` properties merged into its style attribute, ``attrs``
    set (replacing the same attributes) and the attributes in ``drop`` left out; every other
    attribute is kept as written."""
    m = NAME_RE.match(tag)
    found = list(ATTR_RE.finditer(tag, 1 + len(m.group(1))))
    tail = tag[found[-1].end():] if found else tag[1 + len(m.group(1)):]
    pieces = [b"<" + m.group(1)]
    old_style = None
    for a in found:
        name = a.group(2).decode("utf-8", "replace")
        if name == "style" and style:
            old_style = unescape_attribute(a.group(4)[1:-1].decode("utf-8"))
        elif name not in attrs and name not in drop:
            pieces.append(a.group(0))
    for name, value in attrs.items():
        pieces.append(f' {name}="{value}"'.encode())
    if style:
        pieces.append(b' style="' + escape_attribute(follow.merge_style(old_style, style)) + b'"')
    pieces.append(tail)
    return b"".join(pieces)


def inline_tag_rules(doc: Document, ref: ElementRef, old_style: str | None) -> str | None:
    """When a shape becomes a path, rules selected by its old tag name would stop (and
    ``path`` rules start) applying: write the old matching rules into ``style`` instead."""
    return inline_rules(doc.stylesheet, ref.tag, ref.node, old_style)


def inline_rules(sheet, tag: str, node, old_style: str | None,
                 new_tag: str = "path") -> str | None:
    """The ``style`` text of element ``node`` (``tag``) renamed ``new_tag`` that keeps what
    ``sheet``'s rules gave it (their declarations before ``old_style``); None when no rule
    names either tag, or none matches ``node``."""
    if sheet is None or not any(r.tag in (tag, new_tag) for r in sheet.rules):
        return None
    normal, _ = sheet.matching(tag, node.get("class"), node.get("id"))
    if not normal:
        return None
    decls = "; ".join(f"{k}: {v}" for k, v in normal.items())
    if old_style:
        return decls + "; " + old_style
    return decls


def rewrite_element(doc: Document, ref: ElementRef, d: str,
                     style: dict[str, str] | None = None, *, drop_id: bool = False,
                     set_attrs: dict[str, str] | None = None
                     ) -> list[tuple[int, int, bytes]]:
    """Edits that rewrite ``ref``'s tags with path data ``d`` and the ``style`` properties set
    (``drop_id``: for a copy of the element, which must not repeat its id; ``set_attrs``:
    attributes to set, replacing the element's own)."""
    src = doc.source
    start = ref._start
    if start < 0 or src[start:start + 1] != b"<":
        raise SvgError(f"{doc.name}: cannot locate {ref.label} in the source")
    end = tag_end(src, start)
    tag_text = src[start:end]
    raw_name = NAME_RE.match(tag_text).group(1)
    to_path = ref.tag != "path"
    if to_path:
        prefix = raw_name.rsplit(b":", 1)[0] + b":" if b":" in raw_name else b""
        new_name = prefix + b"path"
    else:
        new_name = raw_name
    body_start = 1 + len(raw_name)
    attrs = list(ATTR_RE.finditer(tag_text, body_start))
    tail_start = attrs[-1].end() if attrs else body_start
    pieces = [b"<" + new_name]
    wrote_d = False
    style_value = None
    new_style = None
    for m in attrs:
        if m.group(2) == b"style":
            style_value = unescape_attribute(m.group(4)[1:-1].decode("utf-8"))
    if to_path:
        new_style = inline_tag_rules(doc, ref, style_value)
    if style:
        base = new_style if new_style is not None else style_value
        new_style = follow.merge_style(base, style)
    for m in attrs:
        attr = m.group(2)
        if to_path and attr.decode("utf-8", "replace") in GEOMETRY_ATTRIBUTES:
            continue
        if (drop_id and attr == b"id") or shape_parameter(attr):   # Inkscape rebuilds from these
            continue
        if set_attrs and attr.decode("utf-8", "replace") in set_attrs:
            continue
        if attr == b"d":
            pieces.append(m.group(1) + b"d" + m.group(3) + b'"' + d.encode("ascii") + b'"')
            wrote_d = True
        elif attr == b"style" and new_style is not None:
            q = m.group(4)[:1]
            pieces.append(m.group(1) + b"style" + m.group(3) + q + escape_attribute(new_style, q) + q)
            new_style = None
        else:
            pieces.append(m.group(0))
    if new_style is not None:
        pieces.append(b' style="' + escape_attribute(new_style) + b'"')
    if not wrote_d:
        pieces.append(b' d="' + d.encode("ascii") + b'"')
    for name, value in (set_attrs or {}).items():
        pieces.append(f' {name}="{value}"'.encode("utf-8"))
    pieces.append(tag_text[tail_start:])
    edits = [(start, end, b"".join(pieces))]
    self_closing = tag_text.rstrip(b">").rstrip().endswith(b"/")
    if to_path and not self_closing:
        e0 = ref._end
        if e0 < 0 or src[e0:e0 + 2] != b"</":
            raise SvgError(f"{doc.name}: cannot locate the end tag of {ref.label}")
        e1 = src.index(b">", e0) + 1
        edits.append((e0, e1, b"</" + new_name + b">"))
    return edits
