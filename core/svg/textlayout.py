"""Where the glyphs of a ``<text>`` go: the layout resvg and Inkscape make of SVG 1.1 text.

:func:`layout` places every addressable character of a ``<text>`` element (its own text, its
``tspan``\\ s and ``a``\\ s, nested) as a :class:`Glyph` in the text's user space:

- white space as SVG 1.1 §10.15 (``xml:space``): newlines dropped, tabs as spaces, runs of
  spaces collapsed and the text's ends trimmed; with ``preserve`` each newline and tab is a
  space and nothing collapses;
- ``x``, ``y``, ``dx``, ``dy`` and ``rotate`` lists, the innermost element that gives a value
  for a character winning (``rotate``'s last value repeats); an absolute ``x`` or ``y`` starts
  a new text chunk, which ``text-anchor`` (of the element holding its first character) aligns;
- ``font-family``, ``font-size``, ``font-weight``, ``font-style`` per element (faces from
  :mod:`.fonts`), advances and pair kerning within a chunk, ``letter-spacing`` after every
  character and ``word-spacing`` after every space (lengths in px, ``em`` or ``%``).

Not laid out (:class:`Unsupported`, naming what): ``textPath``, ``tref``, vertical writing,
right-to-left or bidirectional text, ``textLength``, ``baseline-shift`` and baseline
alignment, text decoration, and text whose font fontconfig cannot find. Ligatures and other
shaping beyond pair kerning are not applied (Latin text in the usual fonts lays out as resvg's
harfbuzz port does, to a fraction of a pixel).

Thread: any. Cost: linear in the characters; the faces' tables are read once.
"""
from __future__ import annotations

import math
import re
import unicodedata
from dataclasses import dataclass, field

from splineskin.core.svg import fonts
from splineskin.core.svg.numbers import parse_length
from splineskin.core.svg.style import compute_style
from splineskin.core.svg.xmltree import split_tag

#: The font size of text that sets none (user units), as resvg's default options.
DEFAULT_FONT_SIZE = 12.0
XML_SPACE = "{http://www.w3.org/XML/1998/namespace}space"
_INLINE = ("tspan", "a")
_SKIPPED = ("title", "desc", "metadata")
_KEYWORD_SIZES = {"xx-small": 9.0, "x-small": 10.0, "small": 13.0, "medium": 16.0,
                  "large": 18.0, "x-large": 24.0, "xx-large": 32.0}
_TOKEN_RE = re.compile(r"[^\s,]+")
_LENGTH_RE = re.compile(r"\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(em|ex|%)\s*$")
_VERTICAL = ("tb", "tb-rl", "vertical-rl", "vertical-lr")


class Unsupported(Exception):
    """The text uses something :func:`layout` does not lay out (the message says what)."""


@dataclass
class Span:
    """The computed text properties of one element of a text: ``style`` (its computed
    style), ``size`` (font size, user units), ``weight`` (100–900), ``letter`` and ``word``
    spacing (user units), ``face`` (None when fontconfig has none of its families)."""

    style: dict
    size: float
    weight: int
    letter: float = 0.0
    word: float = 0.0
    face: fonts.Face | None = None


@dataclass
class Glyph:
    """One placed glyph: ``name`` in ``span.face`` at pen position ``(x, y)`` (baseline, user
    units), turned by ``rotate`` degrees about it; ``node`` is the innermost element holding
    its character."""

    name: str
    x: float
    y: float
    span: Span
    node: object
    rotate: float = 0.0


@dataclass
class Layout:
    """A laid-out text: its glyphs and its string (the addressable characters)."""

    glyphs: list[Glyph] = field(default_factory=list)
    text: str = ""


def _relative(value: str | None, em: float, percent_of: float):
    """A length in user units where ``em``/``ex``/``%`` are relative (None: not a length)."""
    if value is None:
        return None
    m = _LENGTH_RE.match(value)
    if m:
        v, unit = float(m.group(1)), m.group(2)
        return v * (em if unit == "em" else em / 2.0 if unit == "ex" else percent_of / 100.0)
    return parse_length(value)


def font_size(value: str | None, parent: float) -> float:
    """A CSS ``font-size`` in user units (keywords, ``em``, ``%`` of ``parent``; ``parent``
    when absent or bad)."""
    v = (value or "").strip().lower()
    if not v:
        return parent
    if v in _KEYWORD_SIZES:
        return _KEYWORD_SIZES[v]
    if v in ("larger", "smaller"):
        return parent * (1.2 if v == "larger" else 1 / 1.2)
    size = _relative(v, parent, parent)
    return size if size is not None and math.isfinite(size) and size >= 0 else parent


def _spacing(value: str | None, size: float) -> float:
    v = (value or "").strip().lower()
    if v in ("", "normal"):
        return 0.0
    s = _relative(v, size, size)
    return s if s is not None and math.isfinite(s) else 0.0


def text_spans(node, style: dict, sheet, parent_size: float = DEFAULT_FONT_SIZE,
               parent_weight: int = 400) -> dict[int, Span]:
    """The :class:`Span` of ``node`` (a ``<text>`` with computed ``style``) and of every
    element inside it, by ``id(element)``; ``sheet`` is the document's stylesheet."""
    out: dict[int, Span] = {}
    todo = [(node, style, parent_size, parent_weight)]
    while todo:
        el, st, psize, pweight = todo.pop()
        local = split_tag(el.tag)[1]
        own = compute_style(local, el.attrib, None, sheet)   # what the element itself sets
        size = font_size(own.get("font-size"), psize)
        weight = fonts.css_weight(own.get("font-weight"), pweight)
        face = fonts.resolve(st.get("font-family") or "serif", weight,
                             (st.get("font-style") or "normal").strip().lower())
        face = face if face is not None and face.usable() else None
        out[id(el)] = Span(st, size, weight, _spacing(st.get("letter-spacing"), size),
                           _spacing(st.get("word-spacing"), size), face)
        for child in el:
            if isinstance(child.tag, str) and split_tag(child.tag)[1] in _INLINE:
                todo.append((child, compute_style(split_tag(child.tag)[1], child.attrib, st,
                                                  sheet), size, weight))
    return out


def _check(el, span: Span) -> None:
    """Unsupported when element ``el`` asks for what :func:`layout` does not lay out."""
    st, local = span.style, split_tag(el.tag)[1]
    if st.get("writing-mode", "").strip() in _VERTICAL:
        raise Unsupported("vertical writing")
    if st.get("direction", "ltr").strip() == "rtl" or \
            st.get("unicode-bidi", "normal").strip() not in ("normal", ""):
        raise Unsupported("right-to-left or bidirectional text")
    if el.get("textLength") is not None:
        raise Unsupported("textLength")
    if st.get("baseline-shift", "baseline").strip() not in ("baseline", "0") or \
            st.get("dominant-baseline", "auto").strip() not in ("auto", "alphabetic") or \
            st.get("alignment-baseline", "auto").strip() not in ("auto", "baseline",
                                                                  "alphabetic"):
        raise Unsupported("baseline shift or alignment")
    if st.get("text-decoration", "none").strip() not in ("none", ""):
        raise Unsupported("text-decoration")
    if span.face is None:
        raise Unsupported(f"no font for font-family {st.get('font-family') or 'serif'!r} "
                          f"(fontconfig has none of its families) in <{local}>")


@dataclass
class _Char:
    char: str
    node: object
    chain: tuple          # the open elements' frames, outermost first


class _Collector:
    """The addressable characters of a text (white space handled), with their elements."""

    def __init__(self, spans: dict[int, Span], percent: tuple[float, float]):
        self.spans, self.percent = spans, percent
        self.chars: list[_Char] = []

    def visit(self, el, chain: tuple, preserve: bool) -> None:
        space = el.get(XML_SPACE)
        preserve = preserve if space is None else space.strip() == "preserve"
        span = self.spans[id(el)]
        _check(el, span)
        chain = chain + ((len(self.chars), self._lists(el, span)),)
        self._add(el.text, el, chain, preserve)
        for child in el:
            if not isinstance(child.tag, str):
                continue
            local = split_tag(child.tag)[1]
            if local in _INLINE:
                self.visit(child, chain, preserve)
            elif local in ("textPath", "tref"):
                raise Unsupported(local)
            self._add(child.tail, el, chain, preserve)

    def _lists(self, el, span: Span) -> dict[str, list[float]]:
        w, h = self.percent
        out = {}
        for attr, ref in (("x", w), ("y", h), ("dx", w), ("dy", h), ("rotate", 0.0)):
            values = []
            for tok in _TOKEN_RE.findall(el.get(attr) or ""):
                v = _relative(tok, span.size, ref) if attr != "rotate" else _number(tok)
                values.append(v if v is not None and math.isfinite(v) else 0.0)
            if values:
                out[attr] = values
        return out

    def _add(self, text: str | None, el, chain: tuple, preserve: bool) -> None:
        if not text:
            return
        if preserve:
            text = text.replace("\r\n", " ").replace("\n", " ").replace("\r", " ")
        else:
            text = text.replace("\r", "").replace("\n", "")
        for c in text.replace("\t", " "):
            if not preserve and c == " " and (not self.chars or self.chars[-1].char == " "):
                continue
            if unicodedata.bidirectional(c) in ("R", "AL", "RLE", "RLO", "RLI"):
                raise Unsupported("right-to-left or bidirectional text")
            self.chars.append(_Char(c, el, chain))

    def finish(self, preserve: bool) -> list[_Char]:
        while not preserve and self.chars and self.chars[-1].char == " ":
            self.chars.pop()
        return self.chars


def _number(tok: str) -> float | None:
    try:
        return float(tok)
    except ValueError:
        return None


def _value(ch: _Char, index: int, attr: str) -> float | None:
    """The ``attr`` of character ``index`` from the innermost element that gives one."""
    for first, lists in reversed(ch.chain):
        values = lists.get(attr)
        if values is None:
            continue
        k = index - first
        if k < len(values):
            return values[k]
        if attr == "rotate":
            return values[-1]
    return None


def layout(node, spans: dict[int, Span], percent: tuple[float, float] = (100.0, 100.0)
           ) -> Layout:
    """The glyphs of ``<text>`` ``node`` (see the module docstring) in its user space.

    Parameters
    ----------
    node : xml.etree.ElementTree.Element
        The ``<text>``.
    spans : dict
        :func:`text_spans` of it.
    percent : (2,) floats
        What 100% of ``x`` / ``y`` is (the viewport's width and height).

    Raises
    ------
    Unsupported
        Naming what is not laid out (module docstring).
    """
    space = node.get(XML_SPACE)
    preserve = space is not None and space.strip() == "preserve"
    col = _Collector(spans, percent)
    col.visit(node, (), preserve)
    chars = col.finish(preserve)
    out = Layout(text="".join(c.char for c in chars))
    pen_x = pen_y = 0.0
    chunk: list[Glyph] = []
    start = 0.0
    anchor = "start"
    previous = None   # (span, glyph name) of the last glyph of the chunk
    for i, ch in enumerate(chars):
        x, y = _value(ch, i, "x"), _value(ch, i, "y")
        if i == 0 or x is not None or y is not None:
            _align(chunk, anchor, pen_x - start)
            chunk, previous = [], None
            pen_x = x if x is not None else pen_x
            pen_y = y if y is not None else pen_y
            start = pen_x
            anchor = spans[id(ch.node)].style.get("text-anchor", "start").strip()
        pen_x += _value(ch, i, "dx") or 0.0
        pen_y += _value(ch, i, "dy") or 0.0
        span = spans[id(ch.node)]
        name = span.face.glyph(ch.char)
        if name is None:
            if not ch.char.isspace():
                raise Unsupported(f"no glyph for {ch.char!r} in {span.face.family}")
            name = span.face.glyph(" ") or ".notdef"
        scale = span.size / span.face.units_per_em
        if previous is not None and previous[0].face is span.face and \
                previous[0].size == span.size:
            pen_x += span.face.kerning(previous[1], name) * scale
        g = Glyph(name, pen_x, pen_y, span, ch.node, _value(ch, i, "rotate") or 0.0)
        chunk.append(g)
        out.glyphs.append(g)
        pen_x += span.face.advance(name) * scale + span.letter
        if ch.char == " ":
            pen_x += span.word
        previous = (span, name)
    _align(chunk, anchor, pen_x - start)
    return out


def _align(chunk: list[Glyph], anchor: str, width: float) -> None:
    """Shift a text chunk for ``text-anchor`` (``start`` / ``middle`` / ``end``)."""
    shift = {"middle": -width / 2.0, "end": -width}.get(anchor, 0.0)
    if shift:
        for g in chunk:
            g.x += shift
