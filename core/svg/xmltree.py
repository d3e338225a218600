"""Safe XML reading for the SVG loader: input limits, encodings, an expat tree builder.

Expat runs with DTD loading off and parameter entities never parsed; a DOCTYPE internal subset
may only declare short plain-text general entities (Illustrator's namespace entities). External
or parameter entities, entities containing markup or references, and documents whose entity
expansion grows beyond twice their size are refused with an :class:`~splineskin.core.errors.SvgError`.
The builder records every element's byte offsets, which the writer uses to splice changes into
the original bytes.
"""
from __future__ import annotations

import codecs
import os
import re
import zlib
from pathlib import Path
from xml.etree import ElementTree as ET
from xml.parsers import expat

from splineskin.core.errors import SvgError
from splineskin.core import limits

SVG_NS = "http://www.w3.org/2000/svg"
XLINK_NS = "http://www.w3.org/1999/xlink"

#: The first bytes of a gzip stream (``.svgz``).
GZIP_MAGIC = b"\x1f\x8b"
_MAX_ENTITY_CHARS = 1024
_MAX_ENTITIES = 256


def split_tag(tag) -> tuple[str, str]:
    """ElementTree tag ``"{uri}local"`` → ``(uri, local)``; ``("", "")`` for comments and
    processing instructions (whose tag is not a string)."""
    if not isinstance(tag, str):
        return "", ""
    if tag.startswith("{"):
        uri, local = tag[1:].split("}", 1)
        return uri, local
    return "", tag


def read_input(path_or_bytes, name: str | None, max_bytes: int) -> tuple[bytes, str, Path | None]:
    """(data, label, path) of an SVG given as a path or bytes; SvgError when unreadable or
    larger than ``max_bytes``.

    Gzip-compressed input (``.svgz``, recognised by its magic bytes whatever the name) is
    decompressed under the same ``max_bytes`` limit on the *decompressed* size, by a bounded
    reader that stops at ``max_bytes + 1`` bytes (a gzip bomb is refused, never inflated).
    """
    if isinstance(path_or_bytes, (bytes, bytearray, memoryview)):
        data = bytes(path_or_bytes)
        if len(data) > max_bytes:
            raise SvgError(f"{name or 'SVG data'}: {len(data)} bytes is over the "
                           f"{max_bytes // 2**20} MiB limit")
        return gunzip_bounded(data, name or "<bytes>", max_bytes), name or "<bytes>", None
    if not isinstance(path_or_bytes, (str, os.PathLike)):
        raise TypeError(f"load expects a path or bytes, got {type(path_or_bytes).__name__}")
    path = Path(path_or_bytes)
    label = name or path.name
    try:
        size = path.stat().st_size
        if path.is_dir():
            raise SvgError(f"cannot read {path}: it is a folder")
        if size > max_bytes:
            raise SvgError(f"cannot read {path}: {size} bytes is over the "
                           f"{max_bytes // 2**20} MiB limit")
        with open(path, "rb") as fh:
            data = fh.read(max_bytes + 1)
    except FileNotFoundError:
        raise SvgError(f"cannot read {path}: no such file") from None
    except PermissionError:
        raise SvgError(f"cannot read {path}: permission denied") from None
    except OSError as err:
        raise SvgError(f"cannot read {path}: {err.strerror or err}") from None
    if len(data) > max_bytes:
        raise SvgError(f"cannot read {path}: over the {max_bytes // 2**20} MiB limit")
    return gunzip_bounded(data, label, max_bytes), label, path


def gunzip_bounded(data: bytes, label: str, max_bytes: int) -> bytes:
    """``data`` itself, or its gzip-decompressed content when it starts with
    :data:`GZIP_MAGIC`; SvgError when the stream is broken or inflates past ``max_bytes``.

    Never allocates more than ``max_bytes + 1`` bytes of output (``zlib`` ``max_length``).

    >>> import gzip
    >>> gunzip_bounded(gzip.compress(b"<svg/>"), "x.svgz", 100)
    b'<svg/>'
    >>> gunzip_bounded(b"<svg/>", "x.svg", 100)
    b'<svg/>'
    """
    if not data.startswith(GZIP_MAGIC):
        return data
    inflater = zlib.decompressobj(wbits=16 + zlib.MAX_WBITS)
    try:
        out = inflater.decompress(data, max_bytes + 1)
    except zlib.error as err:
        raise SvgError(f"{label}: not a readable gzip (.svgz) file ({err})") from None
    if len(out) > max_bytes or inflater.unconsumed_tail:
        raise SvgError(f"{label}: decompressed, it is over the {max_bytes // 2**20} MiB limit")
    if not inflater.eof:
        raise SvgError(f"{label}: the gzip (.svgz) data is cut short")
    return out


#: The XML declaration's encoding name (after an optional UTF-8 byte order mark).
_DECLARED_ENCODING_RE = re.compile(
    rb"""(?:\xef\xbb\xbf)?<\?xml[^>]*?encoding\s*=\s*["']([A-Za-z][\w.:-]*)["']""")
_DECLARATION_RE = re.compile(r"""(<\?xml[^>]*encoding\s*=\s*)["'][^"']*["']""")


def to_utf8(data: bytes, label: str = "<bytes>") -> bytes:
    """``data`` as UTF-8, its XML declaration saying so: UTF-16 input (a byte order mark, or
    ``<`` followed by a zero byte) and input declared in any other encoding Python knows
    (``ISO-8859-1``, ``windows-1252``, ``Shift_JIS``, ...) are transcoded, so that every byte
    edit of the writer works on UTF-8 and spliced text needs no encoding of its own. UTF-8
    input (declared or not) is returned as it is; an encoding nobody knows is left to the
    parser to refuse. SvgError when the bytes are not valid in the declared encoding.
    """
    if data[:2] in (b"\xff\xfe", b"\xfe\xff") or (len(data) > 1 and data[0:1] == b"<"
                                                  and data[1:2] == b"\x00"):
        text = data.decode("utf-16")
    else:
        m = _DECLARED_ENCODING_RE.match(data)
        if m is None:
            return data
        name = m.group(1).decode("ascii")
        try:
            codec = codecs.lookup(name).name
        except LookupError:
            return data            # the parser refuses it with its own message
        if codec in ("utf-8", "utf-8-sig") or codec.startswith(("utf-16", "utf-32")):
            return data            # UTF-8 already; a UTF-16/32 declaration on 8-bit bytes lies
        try:
            text = data.decode(codec)
        except UnicodeDecodeError as err:
            raise SvgError(f"{label}: not valid {name} text (byte {err.start}: "
                           f"{err.reason})") from None
    return _DECLARATION_RE.sub(r'\1"UTF-8"', text, count=1).encode("utf-8")


class TreeParser:
    """expat → ElementTree, recording each element's byte offsets in the source."""

    def __init__(self, data: bytes, label: str):
        self.data = data
        self.label = label
        self.builder = ET.TreeBuilder()
        self.starts: dict[int, int] = {}
        self.ends: dict[int, int] = {}
        self.chars = 0
        self.limit = 2 * len(data) + (1 << 20)
        self.entities = 0
        self.depth = 0
        p = expat.ParserCreate(namespace_separator=" ")
        p.SetParamEntityParsing(expat.XML_PARAM_ENTITY_PARSING_NEVER)
        p.StartElementHandler = self._start
        p.EndElementHandler = self._end
        p.CharacterDataHandler = self._data
        p.EntityDeclHandler = self._entity
        p.ExternalEntityRefHandler = self._external
        p.XmlDeclHandler = self._declaration
        p.buffer_text = True
        self.parser = p

    @staticmethod
    def _name(raw: str) -> str:
        if " " in raw:
            uri, local = raw.split(" ", 1)
            return f"{{{uri}}}{local}"
        return raw

    def _grow(self, n: int) -> None:
        self.chars += n
        if self.chars > self.limit:
            raise SvgError(f"{self.label}: entity expansion makes the document too large")

    def _start(self, raw, attrs):
        self.depth += 1
        limits.check_depth(self.depth, self.label)
        attrib = {self._name(k): v for k, v in attrs.items()}
        self._grow(sum(len(v) for v in attrs.values()))
        el = self.builder.start(self._name(raw), attrib)
        self.starts[id(el)] = self.parser.CurrentByteIndex

    def _end(self, raw):
        self.depth -= 1
        el = self.builder.end(self._name(raw))
        self.ends[id(el)] = self.parser.CurrentByteIndex

    def _data(self, text):
        self._grow(len(text))
        self.builder.data(text)

    def _entity(self, name, is_param, value, base, system_id, public_id, notation):
        self.entities += 1
        if is_param or value is None or system_id is not None:
            raise SvgError(f"{self.label}: refusing external or parameter entity {name!r} "
                           "in the DOCTYPE")
        if (len(value) > _MAX_ENTITY_CHARS or any(c in value for c in "&%<")
                or self.entities > _MAX_ENTITIES):
            raise SvgError(f"{self.label}: refusing DOCTYPE entity {name!r} (only short plain "
                           "text entities are allowed)")

    def _declaration(self, version, encoding, standalone):
        # expat reads any version; libxml2 (librsvg, Inkscape) refuses all but 1.x, and an
        # export keeps the declaration as written
        if version is not None and not re.fullmatch(r"1\.[0-9]+", version):
            raise SvgError(f"{self.label}: unsupported XML version {version[:20]!r} in the XML "
                           "declaration (only 1.x)")

    def _external(self, context, base, system_id, public_id):
        raise SvgError(f"{self.label}: refusing external entity {system_id!r}")

    def span(self, node: ET.Element) -> tuple:
        """Byte offsets of ``node``: start, end of its start tag, start and end of its end tag
        (the last three equal for an empty-element tag); () when it cannot be located."""
        src = self.data
        s = self.starts.get(id(node), -1)
        if s < 0 or src[s:s + 1] != b"<":
            return ()
        e_tag = tag_end(src, s)
        if src[s:e_tag].rstrip(b">").rstrip().endswith(b"/"):   # an empty-element tag
            return (s, e_tag, e_tag, e_tag)
        e0 = self.ends.get(id(node), -1)
        return (s, e_tag, e0, src.index(b">", e0) + 1)

    def parse(self) -> ET.Element:
        try:
            self.parser.Parse(self.data, True)
        except expat.ExpatError as err:
            if err.code == expat.errors.codes[expat.errors.XML_ERROR_UNBOUND_PREFIX]:
                raise UnboundPrefix(str(err)) from None
            raise SvgError(f"{self.label}: not a well-formed XML file "
                           f"({expat.ErrorString(err.code)} at line {err.lineno}, "
                           f"column {err.offset + 1})") from None
        except LookupError as err:   # an encoding declaration naming no known encoding
            raise SvgError(f"{self.label}: not a readable XML file ({err})") from None
        except RecursionError:
            raise SvgError(f"{self.label}: elements nested too deeply") from None
        return self.builder.close()


class UnboundPrefix(SvgError):
    """The document uses a namespace prefix it never declares (see :func:`parse_lenient`)."""


_PREFIX_RE = re.compile(rb"[<\s/]([A-Za-z_][\w.-]*):[A-Za-z_]")
_DECLARED_RE = re.compile(rb"xmlns:([A-Za-z_][\w.-]*)\s*=")
_ROOT_RE = re.compile(rb"<(?![?!])[A-Za-z_][^\s/>]*")


def parse_lenient(data: bytes, label: str) -> tuple[TreeParser, ET.Element, list[str]]:
    """Parse ``data``; a document whose only fault is an undeclared namespace prefix (old
    Sodipodi and Inkscape files write ``inkscape:zoom`` without declaring ``inkscape``) is read
    with the missing prefixes declared on its root, in a namespace of their own that the reader
    ignores. Returns the parser (its ``data`` are the bytes read, which the writer splices), the
    root and the warnings to show."""
    parser = TreeParser(data, label)
    try:
        return parser, parser.parse(), []
    except UnboundPrefix:
        pass
    used = {m.group(1) for m in _PREFIX_RE.finditer(data)}
    missing = sorted(used - {m.group(1) for m in _DECLARED_RE.finditer(data)} - {b"xml", b"xmlns"})
    root = _ROOT_RE.search(data)
    if not missing or root is None:
        raise SvgError(f"{label}: not a well-formed XML file (an undeclared namespace prefix)")
    decl = b"".join(b' xmlns:' + p + b'="urn:x-splineskin:undeclared:' + p + b'"' for p in missing)
    fixed = data[:root.end()] + decl + data[root.end():]
    parser = TreeParser(fixed, label)
    names = ", ".join(p.decode("ascii", "replace") for p in missing)
    return parser, parser.parse(), [f"declared the missing namespace prefix(es) {names} (the "
                                    "file uses them without declaring them; the export will "
                                    "declare them too)"]


def tag_end(src: bytes, start: int) -> int:
    """Offset just past the '>' of the start tag beginning at ``start`` (quote-aware).

    Jumps from quote to quote with the C searches of ``re`` and ``bytes.find``: a start tag
    holds its path data (a glyph's: a kilobyte), which a loop over its bytes took ~0.2 ms
    to walk — a second of a 100k-curve export."""
    i = start
    while True:
        m = _TAG_STOP_RE.search(src, i)
        if m is None:
            break
        at = m.start()
        if src[at] == 0x3E:
            return at + 1
        close = src.find(src[at:at + 1], at + 1)   # the closing quote
        if close < 0:
            break
        i = close + 1
    raise SvgError("cannot locate an element's start tag in the source")


#: What ends a start tag or opens a quoted attribute value in it.
_TAG_STOP_RE = re.compile(rb"[\"'>]")

#: One token of an XML fragment: a comment, CDATA, processing instruction or declaration
#: (group 2 empty), or a tag: group 1 ``/`` for an end tag, group 2 its name, group 3 its
#: attribute text, group 4 ``/`` for an empty-element tag.
TOKEN_RE = re.compile(
    rb"<!--.*?-->|<!\[CDATA\[.*?\]\]>|<\?.*?\?>|<!.*?>"
    rb"|<(/?)([^\s/>!?]+)((?:\s+[^\s=/>]+\s*=\s*(?:\"[^\"]*\"|'[^']*'))*)\s*(/?)>", re.S)
