"""Computed presentation style of SVG elements (the subset a vector editor needs).

Cascade, lowest to highest priority (SVG 1.1 §6.4, CSS 2.1 §6.4):

1. inherited values from the parent (only for inheritable properties, :data:`INHERITED`);
2. presentation attributes (``fill="red"``);
3. rules of ``<style>`` elements whose selector is simple — ``*``, ``tag``, ``.class``,
   ``#id`` or a compound of them (``path.leaf``, ``.a.b``), comma lists allowed — ordered by
   specificity then document order; other selectors (descendant, child, attribute, pseudo)
   are ignored and reported by :meth:`StyleSheet.unsupported`;
4. the ``style`` attribute;
5. ``!important`` declarations (rules, then ``style``).

``inherit`` takes the parent's value; ``currentColor`` resolves to the computed ``color``.

Example
-------
>>> sheet = StyleSheet()
>>> sheet.add_css(".leaf { fill: green; stroke: red !important }")
>>> parent = compute_style("g", {"stroke-width": "3"}, None)
>>> s = compute_style("path", {"class": "leaf", "style": "fill: blue; stroke: blue"}, parent, sheet)
>>> s["fill"], s["stroke"], s["stroke-width"]     # style beats rules, !important beats style
('blue', 'red', '3')
"""
from __future__ import annotations

import re
from dataclasses import dataclass

#: Properties that inherit by default (SVG 1.1 property index).
INHERITED = frozenset({
    "fill", "fill-opacity", "fill-rule", "stroke", "stroke-width", "stroke-opacity",
    "stroke-linecap", "stroke-linejoin", "stroke-miterlimit", "stroke-dasharray",
    "stroke-dashoffset", "visibility", "color", "font-family", "font-size", "font-style",
    "font-weight", "font-variant", "font-stretch", "text-anchor", "clip-rule", "paint-order",
    "marker-start", "marker-mid", "marker-end", "vector-effect", "direction", "letter-spacing",
    "word-spacing", "writing-mode", "image-rendering", "shape-rendering", "text-rendering",
    "color-interpolation", "color-rendering", "pointer-events", "cursor",
})

#: Properties that can be written as presentation attributes.
PRESENTATION = INHERITED | frozenset({
    "opacity", "display", "clip-path", "mask", "filter", "stop-color", "stop-opacity",
    "overflow", "flood-color", "flood-opacity", "lighting-color", "transform-origin",
    "dominant-baseline", "alignment-baseline", "baseline-shift", "text-decoration",
    "unicode-bidi", "color-profile", "enable-background", "solid-color", "solid-opacity",
})

#: Initial values of the properties the editor draws with.
DEFAULTS = {
    "fill": "black", "fill-opacity": "1", "fill-rule": "nonzero", "stroke": "none",
    "stroke-width": "1", "stroke-opacity": "1", "stroke-linecap": "butt",
    "stroke-linejoin": "miter", "stroke-miterlimit": "4", "stroke-dasharray": "none",
    "stroke-dashoffset": "0", "opacity": "1", "display": "inline", "visibility": "visible",
    "color": "black",
}

_COMMENT_RE = re.compile(r"/\*.*?\*/", re.S)
_SIMPLE_SELECTOR_RE = re.compile(r"^(\*|[A-Za-z][\w-]*)?((?:[.#][\w-]+)*)$")


def parse_declarations(text: str | None) -> tuple[dict[str, str], dict[str, str]]:
    """``"fill: red; stroke: blue !important"`` → (normal, important) property dicts."""
    normal: dict[str, str] = {}
    important: dict[str, str] = {}
    if not text:
        return normal, important
    for decl in _COMMENT_RE.sub("", text).split(";"):
        if ":" not in decl:
            continue
        name, value = decl.split(":", 1)
        name = name.strip().lower()
        value = value.strip()
        if not name or not value:
            continue
        if value.lower().endswith("!important"):
            important[name] = value[: -len("!important")].strip()
        else:
            normal[name] = value
    return normal, important


@dataclass(frozen=True)
class _Rule:
    tag: str | None
    classes: tuple[str, ...]
    id: str | None
    specificity: tuple[int, int, int]
    order: int
    normal: dict
    important: dict

    def matches(self, tag: str, classes: set[str], element_id: str | None) -> bool:
        if self.tag is not None and self.tag != tag:
            return False
        if self.id is not None and self.id != element_id:
            return False
        return all(c in classes for c in self.classes)


class StyleSheet:
    """Simple CSS rules collected from every ``<style>`` element of a document."""

    def __init__(self) -> None:
        self.rules: list[_Rule] = []
        self._unsupported: list[str] = []

    def unsupported(self) -> list[str]:
        """Selectors that were ignored because they are not simple."""
        return list(self._unsupported)

    def add_css(self, css: str) -> None:
        """Add the rules of one stylesheet text; at-rules (``@media`` …) are skipped."""
        css = _COMMENT_RE.sub("", css or "").replace("<![CDATA[", "").replace("]]>", "")
        pos = 0
        while pos < len(css):
            brace = css.find("{", pos)
            if brace < 0:
                break
            prelude = css[pos:brace].strip()
            end, depth = brace + 1, 1
            while end < len(css) and depth:  # skip nested blocks of at-rules
                depth += {"{": 1, "}": -1}.get(css[end], 0)
                end += 1
            body = css[brace + 1:end - 1]
            pos = end
            while prelude.startswith("@") and ";" in prelude:  # @import ...; before a rule
                prelude = prelude.split(";", 1)[1].strip()
            if not prelude or prelude.startswith("@"):
                continue
            normal, important = parse_declarations(body)
            for selector in prelude.split(","):
                self._add_selector(selector.strip(), normal, important)

    def _add_selector(self, selector: str, normal: dict, important: dict) -> None:
        m = _SIMPLE_SELECTOR_RE.match(selector)
        if not selector or not m:
            self._unsupported.append(selector)
            return
        tag = m.group(1)
        tag = None if tag in (None, "*") else tag
        parts = re.findall(r"[.#][\w-]+", m.group(2))
        ids = [p[1:] for p in parts if p[0] == "#"]
        classes = tuple(p[1:] for p in parts if p[0] == ".")
        if len(ids) > 1:
            return  # #a#b never matches
        spec = (len(ids), len(classes), 0 if tag is None else 1)
        self.rules.append(_Rule(tag, classes, ids[0] if ids else None, spec, len(self.rules),
                                normal, important))

    def matching(self, tag: str, class_attr: str | None, element_id: str | None):
        """Declarations (normal, important) of matching rules, lowest priority first."""
        classes = set((class_attr or "").split())
        hits = [r for r in self.rules if r.matches(tag, classes, element_id)]
        hits.sort(key=lambda r: (r.specificity, r.order))
        normal: dict[str, str] = {}
        important: dict[str, str] = {}
        for r in hits:
            normal.update(r.normal)
            important.update(r.important)
        return normal, important


def compute_style(local_tag: str, attrib: dict[str, str], parent: dict[str, str] | None,
                  sheet: StyleSheet | None = None) -> dict[str, str]:
    """Computed style of one element given its parent's computed style.

    Parameters
    ----------
    local_tag : str
        Tag without namespace (``"path"``).
    attrib : dict
        The element's attributes (ElementTree ``attrib``; namespaced keys are ignored).
    parent : dict or None
        The parent's computed style (``None`` for the root: :data:`DEFAULTS`).
    sheet : StyleSheet, optional
        Document stylesheet rules.

    Returns
    -------
    dict[str, str]
        All of :data:`DEFAULTS` plus every property set on the element or inherited.
    """
    parent = DEFAULTS if parent is None else parent
    out = {k: v for k, v in parent.items() if k in INHERITED}
    for k, v in DEFAULTS.items():
        out.setdefault(k, v)
    specified: dict[str, str] = {}
    for k, v in attrib.items():
        if k in PRESENTATION:
            specified[k] = v.strip()
    rule_imp: dict[str, str] = {}
    if sheet is not None and sheet.rules:
        rule_norm, rule_imp = sheet.matching(local_tag, attrib.get("class"), attrib.get("id"))
        specified.update(rule_norm)
    style_norm, style_imp = parse_declarations(attrib.get("style"))
    specified.update(style_norm)
    specified.update(rule_imp)
    specified.update(style_imp)
    for k, v in specified.items():
        if v == "inherit":
            if k in parent:
                out[k] = parent[k]
            continue
        out[k] = v
    color = out.get("color", "black")
    for k in ("fill", "stroke", "stop-color", "flood-color"):
        if out.get(k, "").lower() == "currentcolor":
            out[k] = color
    return out
