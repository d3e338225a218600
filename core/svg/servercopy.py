"""Copies of paint servers as SVG text: self-contained (no ``href``), ids inside kept apart.

:mod:`splineskin.core.svg.follow` decides what a copy of a gradient, pattern or filter holds
(its transform, units, resolved coordinates); this module writes it: :func:`self_contained`
gathers what the server's ``href`` chain gives it — every attribute and the stops (a pattern's
content) of the first server that has them — because Inkscape 1.2 inherits no geometry through
``href`` and Chromium draws nothing for an animated pattern copy that is only an ``href``;
:func:`content_attrs` keeps the copy's inner ids from repeating the original's;
:func:`serialise` writes the element tree as text in the default SVG namespace.

Example
-------
>>> from xml.etree import ElementTree as ET
>>> g = ET.fromstring('<linearGradient xmlns="http://www.w3.org/2000/svg" id="g" x2="0" '
...                   'y2="1"><stop id="s" offset="0"/></linearGradient>')
>>> c = self_contained([g], "linearGradient", {"gradientTransform": "scale(2)"})
>>> serialise(c, {"id": "g-ss0", **c.attrib}, content_attrs(c, lambda i: i + "-ss0")).decode()
'<linearGradient xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" id="g-ss0" x2="0" y2="1" gradientTransform="scale(2)"><stop offset="0"/></linearGradient>'
"""
from __future__ import annotations

import re
from xml.etree import ElementTree as ET

from splineskin.core.svg.xmltree import SVG_NS

#: What a server's copy takes over from its ``href`` chain (SVG 1.1 §13.2.4, §13.3): every
#: attribute of these, from a server of its own kind, or of any kind for :data:`_ANY_KIND`.
_INHERITED = {
    "linearGradient": ("x1", "y1", "x2", "y2", "gradientUnits", "gradientTransform",
                       "spreadMethod"),
    "radialGradient": ("cx", "cy", "r", "fx", "fy", "fr", "gradientUnits", "gradientTransform",
                       "spreadMethod"),
    "pattern": ("x", "y", "width", "height", "patternUnits", "patternContentUnits",
                "patternTransform", "viewBox", "preserveAspectRatio"),
}
_ANY_KIND = frozenset({"gradientUnits", "gradientTransform", "spreadMethod"})
#: A reference to an element by id inside an attribute value (``#id``, ``url(#id)``).
_REF_RE = re.compile(r"#([^\s)'\";,]+)")


def local(tag) -> str:
    """An element tag without its namespace ('' for a comment or processing instruction)."""
    return tag.rsplit("}", 1)[-1] if isinstance(tag, str) else ""


def inherited(chain: list[ET.Element], attr: str) -> str | None:
    """An attribute's value along an ``href`` chain: the first server that sets it."""
    for node in chain:
        v = node.get(attr)
        if v is not None and v.strip():
            return v
    return None


def self_contained(chain: list[ET.Element], tag: str, attrs: dict[str, str]) -> ET.Element:
    """A copy of the server ``chain[0]`` that needs no ``href``: its own presentation
    attributes, every attribute its chain gives it (``attrs`` first: the copy's units, transform
    and resolved coordinates), and the children of the first server of the chain that has any
    (stops, a pattern's content). Inkscape 1.2 inherits no geometry through ``href`` and Chromium
    draws nothing for an animated pattern copy that is only an ``href``."""
    own = [n for n in chain if local(n.tag) == tag]   # geometry inherits within one kind
    out = {k: v for k, v in chain[0].attrib.items()
           if not k.startswith("{") and k not in ("id", "href")}
    for attr in _INHERITED[tag]:
        v = inherited(chain if attr in _ANY_KIND else own, attr)
        if v is not None:
            out[attr] = v
    out.update(attrs)
    copy = ET.Element(chain[0].tag, out)
    want = "stop" if tag != "pattern" else None
    for node in chain:
        kids = [c for c in node if isinstance(c.tag, str)
                and (c.tag.startswith(f"{{{SVG_NS}}}") or not c.tag.startswith("{"))
                and (want is None or local(c.tag) == want)]
        if kids:
            copy.extend(kids)
            break
    return copy


def content_attrs(copy: ET.Element, fresh_id):
    """``attrs_of`` for :func:`serialise` of a copied server's content: ids nobody inside
    refers to left out (they would repeat the original's), the others renamed, with the
    references to them; attributes in other namespaces than SVG's and XLink's left out."""
    refs = {m.group(1) for el in copy.iter() if el is not copy
            for v in el.attrib.values() for m in _REF_RE.finditer(v)}
    rename = {i: fresh_id(i) for el in copy.iter() if el is not copy
              if (i := el.get("id")) and i in refs}

    def attrs_of(el: ET.Element) -> dict[str, str]:
        out = {}
        for k, v in el.attrib.items():
            if k.startswith("{") and not k.startswith(("{http://www.w3.org/1999/xlink}",
                                                       "{http://www.w3.org/XML/1998/")):
                continue
            if k == "id":
                if v in rename:
                    out[k] = rename[v]
                continue
            out[k] = _REF_RE.sub(lambda m: "#" + rename.get(m.group(1), m.group(1)), v) \
                if rename else v
        return out
    return attrs_of


def serialise(node: ET.Element, root_attrs: dict, attrs_of) -> bytes:
    """``node``'s subtree as SVG text in the default namespace: ``root_attrs`` on the root,
    ``attrs_of(el)`` on every other element. Iterative (no recursion on depth)."""
    out: list[str] = []
    stack: list = [node]
    while stack:
        el = stack.pop()
        if isinstance(el, str):
            out.append(el)             # a closing tag or a tail text
            continue
        tag = local(el.tag)
        attrs = root_attrs if el is node else attrs_of(el)
        body = "".join(f' {_attr_name(k)}="{_escape(v)}"' for k, v in attrs.items())
        ns = f' xmlns="{SVG_NS}" xmlns:xlink="http://www.w3.org/1999/xlink"' if el is node else ""
        children = [c for c in el if isinstance(c.tag, str)]
        text = _escape(el.text or "")
        if not children and not text.strip():
            out.append(f"<{tag}{ns}{body}/>")
        else:
            out.append(f"<{tag}{ns}{body}>{text}")
            stack.append(f"</{tag}>")
            for c in reversed(children):
                stack.append(_escape(c.tail or ""))
                stack.append(c)
    return "".join(out).encode("utf-8")


def _attr_name(key: str) -> str:
    if key.startswith("{http://www.w3.org/XML/1998/namespace}"):
        return "xml:" + key.split("}", 1)[1]
    return "xlink:" + key.split("}", 1)[1] if key.startswith("{http://www.w3.org/1999/xlink}") \
        else key.rsplit("}", 1)[-1]


def _escape(v: str) -> str:
    return v.replace("&", "&amp;").replace("<", "&lt;").replace('"', "&quot;")
