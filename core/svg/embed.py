"""The rig inside the export: a private XML namespace that keeps a deformed SVG editable.

A deformed SVG written with a rig (:func:`splineskin.core.svg.writer.save` ``rig=``) carries,
in the namespace :data:`NS` (prefix ``splineskin``, declared on the root):

- the rig as JSON (:func:`splineskin.core.rig.rig_to_dict`, without ``source``) in a
  ``<metadata id="splineskin-rig"><splineskin:rig>…</splineskin:rig></metadata>``, the last
  child of the root, with ``elements``: how many elements carry a rest state;
- on every start tag the writer rewrote, ``splineskin:rest``: JSON ``{"a": {name: [original
  value or null, hash of the written value]}, "t": original tag name (a shape written as a
  path), "s": [first spline, splines]}`` — the exact original attribute values, not a re-fit;
- on every element the writer added (paint, clip and mask copies, an expanded clone),
  ``splineskin:copy="1"``, and on an expanded clone its original source in ``splineskin:was``.

Other programs ignore foreign attributes and metadata, so the file renders as without them;
Inkscape keeps both when it saves. :func:`restore` undoes the annotated edits on the bytes of
such a file (ours, or as Inkscape saved it) and reconciles what was done to it elsewhere:
added art has no rest state and stays as it is (rest art where it is); a deleted element's
rest state went with it; an attribute the artist changed since (its hash differs from what we
wrote) keeps the artist's value, and an element whose path data was edited keeps all of its
current state as its new rest (a note says so). Hashes of path data compare the numbers
(rounded to 9 digits), so a program that rewrites the same path differently is no edit.

Cost: one expat pass and a splice, linear in the file size. Thread: any.
"""
from __future__ import annotations

import base64
import hashlib
import json
import re
import warnings
import zlib
from dataclasses import dataclass, field

from splineskin.core.errors import SplineSkinWarning, SvgError
from splineskin.core.limits import MAX_ATTRIBUTE_BYTES
from splineskin.core.svg.tags import ATTR_RE, NAME_RE, ROOT_RE, retag, splice, unescape_attribute
from splineskin.core.svg.xmltree import TreeParser, tag_end, to_utf8

#: Our namespace (stable: files written by every version carry it).
NS = "https://splineskin.example/ns/1"
PREFIX = "splineskin"
METADATA_ID = "splineskin-rig"
_REST, _COPY, _WAS, _RIG = (f"{{{NS}}}{n}" for n in ("rest", "copy", "was", "rig"))
_NUM_RE = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|[A-Za-z]")


def escape(text: str) -> str:
    """``text`` as a double-quoted attribute value that parses back exactly (line breaks and
    tabs as character references: a parser would turn them into spaces)."""
    return (text.replace("&", "&amp;").replace("<", "&lt;").replace('"', "&quot;")
            .replace("\n", "&#10;").replace("\r", "&#13;").replace("\t", "&#9;"))


def value_hash(name: str, value: str | None) -> str | None:
    """A short hash of an attribute value as written; path data by its numbers (9 digits)."""
    if value is None:
        return None
    if name == "d":
        value = " ".join(t if t.isalpha() else f"{float(t):.9g}" for t in _NUM_RE.findall(value))
    return hashlib.sha256(value.strip().encode("utf-8")).hexdigest()[:16]


def _attrs(tag: bytes) -> tuple[bytes, dict[str, str]]:
    """(raw name, {raw attribute name: value}) of start tag ``tag``."""
    m = NAME_RE.match(tag)
    found = ATTR_RE.finditer(tag, 1 + len(m.group(1)))
    return m.group(1), {a.group(2).decode("utf-8", "replace"):
                        unescape_attribute(a.group(4)[1:-1].decode("utf-8")) for a in found}


def _top_level(fragment: bytes) -> list[int]:
    """Offsets of the start tags of the outermost elements of an XML ``fragment``."""
    out, depth, i = [], 0, fragment.find(b"<")
    while 0 <= i < len(fragment):
        if fragment.startswith(b"<!--", i):
            i = fragment.find(b"-->", i) + 3
        elif fragment.startswith(b"<![CDATA[", i):
            i = fragment.find(b"]]>", i) + 3
        elif fragment.startswith(b"<?", i) or fragment.startswith(b"<!", i):
            i = fragment.find(b">", i) + 1
        elif fragment.startswith(b"</", i):
            depth -= 1
            i = fragment.find(b">", i) + 1
        else:
            end = tag_end(fragment, i)
            if depth == 0:
                out.append(i)
            if fragment[end - 2:end - 1] != b"/":
                depth += 1
            i = end
        i = fragment.find(b"<", i) if i > 0 else -1
    return out


def _mark_copies(text: bytes, was: bytes | None = None) -> bytes:
    """``text`` (elements the writer adds) with ``splineskin:copy`` on each outermost element
    (and ``splineskin:was``, the source it replaces, on the first)."""
    edits = []
    for n, at in enumerate(_top_level(text)):
        end = tag_end(text, at)
        attrs = {f"{PREFIX}:copy": "1"}
        if was is not None and n == 0:
            attrs[f"{PREFIX}:was"] = escape(was.decode("utf-8"))
        edits.append((at, end, retag(text[at:end], {}, attrs)))
    return splice(text, edits)


def _rest_record(old: bytes, new: bytes, spans: dict[int, tuple[int, int]], start: int) -> dict:
    """The rest state of a start tag rewritten from ``old`` to ``new``."""
    old_name, old_attrs = _attrs(old)
    new_name, new_attrs = _attrs(new)
    changed = {k: [old_attrs.get(k), value_hash(k, new_attrs.get(k))]
               for k in sorted(set(old_attrs) | set(new_attrs))
               if old_attrs.get(k) != new_attrs.get(k)}
    rec: dict = {"a": changed}
    if old_name != new_name:     # a shape written as a path
        rec["t"] = old_name.decode("utf-8")
    if old_name != new_name or set(old_attrs) - set(new_attrs):
        rec["o"] = old.decode("utf-8")   # its start tag as it was (renamed, or attributes dropped)
    if start in spans:
        rec["s"] = list(spans[start])
    return rec


#: A rest record longer than this is stored zlib-compressed (base64): a path of 200k segments
#: must not carry its rest ``d`` as an attribute other programs refuse (libxml2: 10 MB).
COMPRESS_ABOVE = 1 << 16


def _rest_value(rec: dict) -> str:
    """The ``splineskin:rest`` attribute value of ``rec``: JSON, or ``{"z": base64(zlib(JSON))}``
    when long."""
    text = json.dumps(rec, separators=(",", ":"))
    if len(text) > COMPRESS_ABOVE:
        packed = base64.b64encode(zlib.compress(text.encode("utf-8"), 9)).decode("ascii")
        text = json.dumps({"z": packed}, separators=(",", ":"))
    return escape(text)


def _rest_record_of(value: str | None) -> dict | None:
    """The rest record of a ``splineskin:rest`` attribute value (:func:`_rest_value`)."""
    if not value:
        return None
    try:
        rec = json.loads(value)
        if isinstance(rec, dict) and "z" in rec:
            rec = json.loads(zlib.decompress(base64.b64decode(rec["z"])).decode("utf-8"))
    except (ValueError, zlib.error) as err:
        raise SvgError(f"a damaged splineskin:rest attribute ({err}); "
                       "open the file with --plain tools or remove it") from None
    if not isinstance(rec, dict) or not isinstance(rec.get("a"), dict):
        raise SvgError("a damaged splineskin:rest attribute (not a rest record)")
    return rec


def annotate(document, edits: list[tuple[int, int, bytes]], rig) -> bytes:
    """The writer's output with the rest state and ``rig`` embedded (see the module docstring).

    Parameters
    ----------
    document : splineskin.core.svg.document.Document
        The rest drawing the edits apply to.
    edits : list of (start, end, bytes)
        The writer's sorted byte edits of ``document.source``
        (:func:`splineskin.core.svg.writer.plan_edits`).
    rig : splineskin.core.rig.Rig or dict (its ``to_dict()`` is written)
        The rig (its current pose is the pose the edits draw).
    """
    src = document.source
    spans = {r._start: (r.first_spline, len(r.subpaths)) for r in document.elements}
    m = ROOT_RE.search(src)
    if m is None:
        raise SvgError("not an SVG document (no <svg> root)")
    root = m.start()
    out, records, root_done = [], 0, False
    for s, e, text in edits:
        if s == e:
            out.append((s, e, _mark_copies(text)))
        elif src.startswith(b"</", s):
            out.append((s, e, text))
        elif e == tag_end(src, s) and text.startswith(b"<"):
            te = tag_end(text, 0)
            rec = _rest_record(src[s:e], text[:te], spans, s)
            value = _rest_value(rec)
            attrs = {} if value is None else {f"{PREFIX}:rest": value}
            if value is not None and te + len(value) >= MAX_ATTRIBUTE_BYTES:
                # libxml2 refuses a start tag of 10 MB: this element gives up its rest state
                # (reopened, its current shape is its rest, like art added elsewhere)
                warnings.warn(SplineSkinWarning(
                    f"element at byte {s}: too large to carry its rest state; the export stays "
                    "editable, but this element's rest is its deformed shape"))
                attrs = {}
            if s == root:
                attrs[f"xmlns:{PREFIX}"], root_done = NS, True
            records += bool(attrs.get(f"{PREFIX}:rest"))
            out.append((s, e, retag(text[:te], {}, attrs) + text[te:]))
        else:
            out.append((s, e, _mark_copies(text, src[s:e])))
    if not root_done:
        te = tag_end(src, root)
        out.append((root, te, retag(src[root:te], {}, {f"xmlns:{PREFIX}": NS})))
    data = rig if isinstance(rig, dict) else rig.to_dict()
    data = {k: v for k, v in data.items() if k != "source"}
    data["elements"] = records
    text = json.dumps(data, separators=(",", ":"))
    text = text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
    meta = (f'<metadata id="{METADATA_ID}"><{PREFIX}:rig>{text}</{PREFIX}:rig></metadata>'
            ).encode("utf-8")
    close = src.rfind(b"</")
    out.append((close, close, meta))
    return splice(src, out)


@dataclass
class Restored:
    """What :func:`restore` found: the ``rest`` drawing (bytes), the embedded ``rig`` (its JSON
    object, ``elements`` removed), ``notes`` on edits made elsewhere, and ``splines``: for each
    element of the rest drawing that kept its recorded rest state, its byte offset there →
    (first spline, splines) when it was exported."""

    rest: bytes
    rig: dict | None
    notes: list[str] = field(default_factory=list)
    splines: dict[int, tuple[int, int]] = field(default_factory=dict)


def has_rig(data: bytes) -> bool:
    """Cheap test: whether SVG bytes declare our namespace (see :func:`restore`)."""
    return NS.encode() in data


class _Restorer:
    """The edits that turn an annotated file back into its rest drawing."""

    def __init__(self, data: bytes):
        self.data = data
        parser = TreeParser(data, "embedded rig")
        self.root = parser.parse()
        self.starts, self.ends = parser.starts, parser.ends
        self.prefixes = {p.decode() for p in re.findall(
            rb'xmlns:([\w.-]+)\s*=\s*["\']' + re.escape(NS.encode()) + rb'["\']', data)}
        self.edits: list[tuple[int, int, bytes]] = []
        self.rig: dict | None = None
        self.edited: list[str] = []
        self.records = 0
        self.kept: list[tuple[int, tuple[int, int]]] = []

    def span(self, el) -> tuple[int, int]:
        s, e = self.starts[id(el)], self.ends[id(el)]
        return s, tag_end(self.data, e if self.data.startswith(b"</", e) else s)

    def ours(self, name: str) -> bool:
        return name.split(":", 1)[0] in self.prefixes or name in {f"xmlns:{p}" for p in self.prefixes}

    def walk(self, el) -> None:
        if el.get(_COPY) is not None:
            s, e = self.span(el)
            was = el.get(_WAS)
            self.edits.append((s, e, was.encode("utf-8") if was is not None else b""))
            return
        if el.tag == _RIG:
            self.rig = json.loads(el.text or "null")
            return
        if el.tag == "{http://www.w3.org/2000/svg}metadata" and el.get("id") == METADATA_ID \
                and len(el) == 1 and el[0].tag == _RIG:
            self.rig = json.loads(el[0].text or "null")
            self.edits.append(self.span(el) + (b"",))
            return
        self.retag(el)
        for child in el:
            if isinstance(child.tag, str):
                self.walk(child)

    def retag(self, el) -> None:
        s = self.starts[id(el)]
        te = tag_end(self.data, s)
        raw, attrs = _attrs(self.data[s:te])
        if not any(self.ours(k) for k in attrs):
            return
        rec = _rest_record_of(el.get(_REST))
        keep = {k: v for k, v in attrs.items() if not self.ours(k)}
        name = raw
        if rec is not None:
            self.records += 1
            if "d" in rec["a"] and value_hash("d", attrs.get("d")) != rec["a"]["d"][1]:
                self.edited.append(el.get("id") or f"<{raw.decode()}>")
            else:
                keep = self.rest_attrs(keep, rec)
                if "t" in rec:
                    prefix = raw.rsplit(b":", 1)[0] + b":" if b":" in raw else b""
                    name = prefix + rec["t"].rsplit(":", 1)[-1].encode()
                if "s" in rec:
                    self.kept.append((s, tuple(rec["s"])))
        tail = self.data[s:te][-2:] if self.data[s:te].endswith(b"/>") else b">"
        body = "".join(f' {k}="{escape(v)}"' for k, v in keep.items()).encode("utf-8")
        tag = b"<" + name + body + tail
        if rec is not None and "o" in rec and _attrs(rec["o"].encode())[1] == keep:
            tag = rec["o"].encode("utf-8")      # nothing changed elsewhere: the tag as it was
        self.edits.append((s, te, tag))
        e = self.ends[id(el)]
        if name != raw and self.data.startswith(b"</", e):
            self.edits.append((e, tag_end(self.data, e), b"</" + name + b">"))

    @staticmethod
    def rest_attrs(current: dict[str, str], rec: dict) -> dict[str, str]:
        """``current`` attributes with each recorded one set back to its original value,
        unless it was changed since it was written (then the change stays)."""
        out = dict(current)
        for k, (orig, written) in rec["a"].items():
            if value_hash(k, current.get(k)) != written:
                continue
            if orig is None:
                out.pop(k, None)
            else:
                out[k] = orig
        return out


def restore(data: bytes) -> Restored | None:
    """The rest drawing and rig of SVG bytes written with a rig, or None without one.

    Every recorded attribute gets its original value back (byte for byte in the attribute
    values; the tag is written anew), every copy the writer added is removed (an expanded
    clone becomes its ``<use>`` again) and the rig's metadata goes. Raises SvgError when the
    file is not well-formed XML or its embedded rig is not JSON.
    """
    data = to_utf8(data)
    if not has_rig(data):
        return None
    r = _Restorer(data)
    try:
        r.walk(r.root)
    except (ValueError, KeyError, TypeError) as err:
        raise SvgError(f"the embedded SplineSkin rig is damaged ({err})") from None
    if r.rig is None and not r.records:
        return None
    rest = splice(data, r.edits)
    notes = []
    if r.edited:
        notes.append(f"{len(r.edited)} element(s) edited outside SplineSkin since the export "
                     f"keep their edit as the new rest: {', '.join(r.edited[:5])}"
                     + (" …" if len(r.edited) > 5 else ""))
    rig = r.rig
    if isinstance(rig, dict):
        gone = int(rig.pop("elements", r.records) or 0) - r.records
        if gone > 0:
            notes.append(f"{gone} deformed element(s) were deleted since the export; "
                         "their rest state is dropped")
    return Restored(rest, rig, notes, _shifted(r.kept, r.edits))


def _shifted(kept, edits) -> dict[int, tuple[int, int]]:
    """Offsets in the spliced bytes of the start tags at source offsets ``kept``."""
    out, shift, k = {}, 0, 0
    edits = sorted(edits, key=lambda e: (e[0], e[1]))
    for s, rec in sorted(kept):
        while k < len(edits) and edits[k][0] < s:
            shift += len(edits[k][2]) - (edits[k][1] - edits[k][0])
            k += 1
        out[s + shift] = rec
    return out

