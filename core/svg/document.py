"""The SVG document model: load art as cubic splines, write deformed splines back.

:func:`load` turns every drawable geometry element (``path``, ``rect``, ``circle``,
``ellipse``, ``line``, ``polyline``, ``polygon``) into splines — one per sub-path, ``(s,4,2)``
float64 cubic control points in document user coordinates (the element's CTM applied: every
ancestor ``transform``, nested ``<svg>`` viewports and the element's own ``transform``; the root
``viewBox`` mapping is kept apart in :attr:`Document.viewbox_transform`).

:func:`save` / :func:`export` write each spline back into its own element, in the element's
local coordinates (inverse CTM; cubics are affine-invariant, so this is exact). Writing is a
byte splice of the original file: only the start tag (and, for a shape turned into a path, the
end tag) of elements whose control points changed is rewritten, so comments, DOCTYPE,
whitespace, namespaces and their prefixes, text, gradients, metadata stay byte-for-byte — and
an identity export is the input file itself.

Conventions (see also :mod:`core.svgpath`):

- Skipped (not drawn directly): everything inside ``defs``, ``clipPath``, ``mask``,
  ``symbol``, ``marker``, ``pattern``, ``text``, ``foreignObject`` and foreign-namespace
  elements. ``<use>`` is left untouched and reported in :attr:`Document.warnings`.
- Elements whose CTM is singular (``scale(0)``) draw nothing: skipped with a warning.
- Elements with ``display:none`` (or inside a hidden group) are loaded and deformed like
  the rest so that showing them later stays consistent; :attr:`ElementRef.hidden` flags them.
- Security: XML is parsed by expat with DTD loading off; a DOCTYPE internal subset may only
  declare short plain-text general entities (Illustrator's namespace entities); external or
  parameter entities, entities containing markup or references, and documents whose entity
  expansion grows beyond twice their size are refused.
- Files over :data:`MAX_BYTES` (50 MiB) are refused.

Example
-------
>>> doc = load(b'<svg xmlns="http://www.w3.org/2000/svg"><path d="M0 0 L3 0"/></svg>')
>>> doc.rest_points().shape, doc.closed_flags().tolist()
((1, 4, 2), [False])
>>> save(doc, doc.rest_points()) == doc.source
True
"""
from __future__ import annotations

import hashlib
import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from xml.etree import ElementTree as ET

import numpy as np

from splineskin.core.geometry import affine, bezier
from splineskin.core.svg import pathdata as svgpath
from splineskin.core.svg import companions, follow, transform
from splineskin.core.errors import SvgError
from splineskin.core.fileio import write_atomic
from splineskin.core.svg.style import StyleSheet, compute_style
from splineskin.core.svg.xmltree import TreeParser, read_input, to_utf8

SVG_NS = "http://www.w3.org/2000/svg"
XLINK_NS = "http://www.w3.org/1999/xlink"

#: Largest input accepted, in bytes (50 MiB): bigger files are refused with an SvgError.
MAX_BYTES = 50 * 1024 * 1024

#: Arcs, circles and rounded corners stay this close (user units) to the true ellipse.
ARC_TOLERANCE = 1e-4

SHAPES = ("path", "rect", "circle", "ellipse", "line", "polyline", "polygon")
CONTAINERS = ("svg", "g", "a", "switch")
#: Attributes a shape loses when it is rewritten as a path.
GEOMETRY_ATTRIBUTES = frozenset({"x", "y", "width", "height", "rx", "ry", "cx", "cy", "r",
                                 "points", "x1", "y1", "x2", "y2"})
_NOT_DRAWN = frozenset({"defs", "clipPath", "mask", "symbol", "marker", "pattern", "text",
                        "foreignObject", "style", "script", "title", "desc", "metadata",
                        "linearGradient", "radialGradient", "filter", "font", "font-face",
                        "image", "view", "cursor", "animate", "set"})

_LENGTH_RE = re.compile(r"^\s*([+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)\s*"
                        r"(px|pt|pc|mm|cm|in|em|ex|%)?\s*$")
_UNITS = {None: 1.0, "px": 1.0, "pt": 96 / 72, "pc": 16.0, "mm": 96 / 25.4, "cm": 96 / 2.54,
          "in": 96.0, "em": 16.0, "ex": 8.0}


@dataclass
class ElementRef:
    """A drawable source element.

    ``tag`` is the local name (``"rect"``), ``ctm`` (2,3) maps its local coordinates to
    document user coordinates, ``node`` is its ElementTree element (read-only: export splices
    the original bytes and does not serialise the tree).
    """

    tag: str
    id: str | None
    ctm: np.ndarray
    node: ET.Element
    hidden: bool = False
    label: str = ""
    style: dict = field(default_factory=dict, repr=False)
    subpaths: list = field(default_factory=list, repr=False)  # svgpath.SubPath, local coords
    first_spline: int = 0
    role: str = "art"      # art | clip | mask | clone | proxy (:mod:`.companions`)
    owner: int = -1        # index into Document.owners for companions
    _start: int = field(default=-1, repr=False)   # byte offset of '<' of its start tag
    _end: int = field(default=-1, repr=False)     # byte offset expat reported at its end


@dataclass
class Spline:
    """One sub-path as cubics: ``points`` (s,4,2) in document user coordinates."""

    points: np.ndarray
    closed: bool
    element: int
    subpath: int
    closepath: bool = False  # the source wrote Z (export writes Z back)


@dataclass
class Document:
    """A loaded SVG drawing; see the module docstring. Built by :func:`load`."""

    splines: list[Spline]
    elements: list[ElementRef]
    viewbox_transform: np.ndarray
    width: float
    height: float
    warnings: list[str]
    segment_counts: dict[str, int]
    sha256: str
    name: str
    source: bytes = field(repr=False)
    path: Path | None = None
    root: ET.Element | None = field(default=None, repr=False)
    stylesheet: StyleSheet | None = field(default=None, repr=False)
    owners: list = field(default_factory=list, repr=False)   # companions.Owner

    def rest_points(self) -> np.ndarray:
        """All splines' control points concatenated → (S,4,2) float64 (a copy)."""
        if not self.splines:
            return np.zeros((0, 4, 2))
        return np.concatenate([s.points for s in self.splines], axis=0)

    def spline_offsets(self) -> np.ndarray:
        """(nsplines+1,) int64: the curves of spline i are ``offsets[i]:offsets[i+1]``."""
        counts = [len(s.points) for s in self.splines]
        return np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)

    def closed_flags(self) -> np.ndarray:
        """(nsplines,) bool."""
        return np.array([s.closed for s in self.splines], dtype=bool)

    def bbox(self) -> np.ndarray:
        """(4,) [xmin, ymin, xmax, ymax] of the control points of what is drawn (art, clones
        and text/image boxes; clip and mask geometry left out), user coordinates."""
        drawn = [s.points for s in self.splines
                 if self.elements[s.element].role in ("art", "clone", "proxy")]
        return bezier.bbox(np.concatenate(drawn) if drawn else self.rest_points())

    def spline_roles(self) -> list[str]:
        """The role of each spline's element (``art``, ``clip``, ``mask``, ``clone``,
        ``proxy``: :mod:`.companions`)."""
        return [self.elements[s.element].role for s in self.splines]

    def element_style(self, element_index: int) -> dict[str, str]:
        """Computed presentation style of element ``element_index`` (a copy)."""
        if not 0 <= element_index < len(self.elements):
            raise IndexError(f"element index must be in [0, {len(self.elements)}), "
                             f"got {element_index}")
        return dict(self.elements[element_index].style)

    def curve_count(self) -> int:
        """Total number of cubic curves S."""
        return int(sum(len(s.points) for s in self.splines))


# --- reading ----------------------------------------------------------------------------

def _split_tag(tag: str) -> tuple[str, str]:
    if tag.startswith("{"):
        uri, local = tag[1:].split("}", 1)
        return uri, local
    return "", tag


def _length(value: str | None, what: str, label: str, default: float | None,
            percent_of: float) -> float | None:
    """An SVG length in user units (px); ``%`` is relative to ``percent_of``."""
    if value is None or not value.strip():
        return default
    m = _LENGTH_RE.match(value)
    if not m:
        raise SvgError(f"bad {what}={value!r} on {label}: expected a number with an optional "
                       "unit (px, pt, pc, mm, cm, in, em, ex, %)")
    v = float(m.group(1))
    if not math.isfinite(v):
        raise SvgError(f"bad {what}={value!r} on {label}: not a finite number")
    unit = m.group(2)
    return v * percent_of / 100.0 if unit == "%" else v * _UNITS[unit]


def _numbers(text: str | None, what: str, label: str) -> np.ndarray:
    if text is None:
        return np.zeros(0)
    parts = [p for p in re.split(r"[\s,]+", text.strip()) if p]
    try:
        vals = np.array([float(p) for p in parts], dtype=np.float64)
    except ValueError:
        bad = next(p for p in parts if not _is_float(p))
        raise SvgError(f"bad {what} on {label}: expected numbers, got {bad!r}") from None
    if not np.isfinite(vals).all():
        raise SvgError(f"bad {what} on {label}: non-finite number")
    return vals


def _is_float(s: str) -> bool:
    try:
        float(s)
    except ValueError:
        return False
    return re.fullmatch(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?", s) is not None


def _label(local: str, node: ET.Element, index: int) -> str:
    el_id = node.get("id")
    return f"<{local} id={el_id!r}>" if el_id else f"<{local}> (drawable element #{index + 1})"


class _Loader:
    def __init__(self, root: ET.Element, label: str, parser: TreeParser):
        self.root = root
        self.label = label
        self.parser = parser
        self.elements: list[ElementRef] = []
        self.splines: list[Spline] = []
        self.warnings: list[str] = []
        self.counts = dict.fromkeys(svgpath.SEGMENT_KINDS, 0)
        self.sheet = StyleSheet()
        self.uses_left = 0
        self.zero_length = 0
        self.percent = (100.0, 100.0)
        # companions (clip, mask, clone, proxy): recorded during the walk, expanded after it
        self.role, self.owner = "art", -1
        self.pending: list[companions.Pending] = []
        self.svgpath = svgpath

    def collect_styles(self) -> None:
        for node in self.root.iter():
            ns, local = _split_tag(node.tag) if isinstance(node.tag, str) else ("", "")
            if local == "style" and ns in (SVG_NS, "") and (node.get("type") or "text/css") \
                    .strip().lower() == "text/css":
                self.sheet.add_css("".join(node.itertext()))
        bad = self.sheet.unsupported()
        if bad:
            self.warnings.append(f"ignored {len(bad)} CSS rule(s) with selectors other than "
                                 f"tag/.class/#id, e.g. {bad[0]!r}")

    def walk(self, node: ET.Element, ctm: np.ndarray, parent_style: dict | None,
             hidden: bool, is_root: bool = False) -> None:
        ns, local = _split_tag(node.tag)
        if ns not in (SVG_NS, "") or (local in _NOT_DRAWN and local not in companions.TAGS):
            return
        if local not in CONTAINERS and local not in SHAPES and local not in companions.TAGS:
            return
        index = len(self.elements)
        label = _label(local, node, index)
        own = transform.parse_transform(node.get("transform")) if node.get("transform") else None
        if own is not None:
            ctm = affine.compose(ctm, own)
        style = compute_style(local, node.attrib, parent_style, self.sheet)
        hidden = hidden or style.get("display", "").strip() == "none"
        if local == "svg" and not is_root:
            ctm = affine.compose(ctm, self._nested_viewport(node, label))
        if companions.wants(local, style) and (self.role in ("art", "clone")
                                               or local == "use"):
            self.pending.append(companions.Pending(local, node, ctm, style, hidden))
        if local in companions.TAGS:
            return
        if local in CONTAINERS:
            for child in node:
                if isinstance(child.tag, str):
                    self.walk(child, ctm, style, hidden)
            return
        self._shape(node, local, label, ctm, style, hidden)

    def _nested_viewport(self, node: ET.Element, label: str) -> np.ndarray:
        pw, ph = self.percent
        x = _length(node.get("x"), "x", label, 0.0, pw)
        y = _length(node.get("y"), "y", label, 0.0, ph)
        vb = transform.parse_viewbox(node.get("viewBox"))
        w = _length(node.get("width"), "width", label, pw, pw)
        h = _length(node.get("height"), "height", label, ph, ph)
        inner = transform.viewbox_transform(vb, w, h, node.get("preserveAspectRatio"))
        return affine.compose(affine.translate(x, y), inner)

    def _shape(self, node, local, label, ctm, style, hidden) -> None:
        scale = affine.max_scale(ctm)
        tol = ARC_TOLERANCE / scale if scale > 0 else ARC_TOLERANCE
        pw, ph = self.percent
        pd = math.hypot(pw, ph) / math.sqrt(2.0)

        def L(attr, ref, default=0.0):
            return _length(node.get(attr), attr, label, default, ref)

        if local == "path":
            parsed = svgpath.parse_path(node.get("d"), element=label, tolerance=tol)
            subs, counts = parsed.subpaths, parsed.segments
            self.zero_length += parsed.zero_length
        elif local == "rect":
            rx = L("rx", pw, None)
            ry = L("ry", ph, None)
            subs, counts = svgpath.rect_subpaths(L("x", pw), L("y", ph), L("width", pw),
                                                 L("height", ph), rx, ry, tol)
        elif local == "circle":
            r = L("r", pd)
            subs, counts = svgpath.ellipse_subpaths(L("cx", pw), L("cy", ph), r, r, tol)
        elif local == "ellipse":
            subs, counts = svgpath.ellipse_subpaths(L("cx", pw), L("cy", ph), L("rx", pw),
                                                    L("ry", ph), tol)
        elif local == "line":
            pts = np.array([[L("x1", pw), L("y1", ph)], [L("x2", pw), L("y2", ph)]])
            subs, counts = svgpath.poly_subpaths(pts, closed=False)
        else:  # polyline / polygon
            vals = _numbers(node.get("points"), "points", label)
            if len(vals) % 2:
                self.warnings.append(f"{label}: odd number of coordinates in points, "
                                     "the last one is ignored")
                vals = vals[:-1]
            subs, counts = svgpath.poly_subpaths(vals.reshape(-1, 2), closed=local == "polygon")
        if not subs:
            return
        for k, v in counts.items():
            self.counts[k] = self.counts.get(k, 0) + v
        self.add_element(node, local, ctm, style, hidden, subs, label)

    def add_element(self, node, local, ctm, style, hidden, subs, label=None) -> None:
        """Record ``node`` with sub-paths ``subs`` (local coordinates) as an element."""
        label = label or _label(local, node, len(self.elements))
        if affine.is_singular(ctm):
            self.warnings.append(f"{label}: skipped, its transform is singular (it draws "
                                 "nothing)")
            return
        index = len(self.elements)
        ref = ElementRef(tag=local, id=node.get("id"), ctm=ctm, node=node, hidden=hidden,
                         label=label, style=style, subpaths=subs,
                         first_spline=len(self.splines), role=self.role, owner=self.owner,
                         _start=self.parser.starts.get(id(node), -1),
                         _end=self.parser.ends.get(id(node), -1))
        for j, sub in enumerate(subs):
            with np.errstate(over="ignore", invalid="ignore"):  # overflow is reported below
                pts = affine.apply(ctm, sub.points)
            if not np.isfinite(pts).all():
                raise SvgError(f"{self.label}: {label} has non-finite coordinates after "
                               "applying its transforms")
            self.splines.append(Spline(pts, sub.closed, index, j, sub.closepath))
        self.elements.append(ref)


    # -- what companions.expand needs of the reader -----------------------------------------

    def length(self, value, what: str, label: str, default: float | None = 0.0):
        """An SVG length attribute in user units (percentages of the document width)."""
        return _length(value, what, label, default, self.percent[0])

    def font_size(self, style: dict) -> float:
        """The computed font size in user units (16 when absent or relative)."""
        try:
            v = _length(style.get("font-size"), "font-size", "text", 16.0, 16.0)
        except SvgError:
            return 16.0
        return v if v and v > 0 else 16.0

    def symbol_viewport(self, symbol: ET.Element, use: ET.Element, label: str) -> np.ndarray:
        """The map from a ``<symbol>``'s content to the ``<use>`` that places it."""
        vb = transform.parse_viewbox(symbol.get("viewBox"))
        if vb is None:
            return affine.IDENTITY.copy()
        w = self.length(use.get("width") or symbol.get("width"), "width", label, vb[2])
        h = self.length(use.get("height") or symbol.get("height"), "height", label, vb[3])
        return transform.viewbox_transform(vb, w, h, symbol.get("preserveAspectRatio"))

    def span(self, node: ET.Element) -> tuple[int, int, int, int]:
        """Byte offsets of ``node``: start, end of its start tag, start and end of its end tag
        (the last two equal the second for an empty-element tag)."""
        src = self.parser.data
        s = self.parser.starts.get(id(node), -1)
        if s < 0 or src[s:s + 1] != b"<":
            return ()
        e_tag = _tag_end(src, s)
        if src[s:e_tag].rstrip(b">").rstrip().endswith(b"/"):   # an empty-element tag
            return (s, e_tag, e_tag, e_tag)
        e0 = self.parser.ends.get(id(node), -1)
        return (s, e_tag, e0, src.index(b">", e0) + 1)

    def rest_box(self, node: ET.Element, ctm: np.ndarray) -> np.ndarray | None:
        """Bounding box (4,) in ``node``'s user space of the art elements inside ``node``."""
        inside = {id(n) for n in node.iter()}
        pts = [self.splines[r.first_spline + j].points for r in self.elements
               if r.role == "art" and id(r.node) in inside for j in range(len(r.subpaths))]
        if not pts or affine.is_singular(ctm):
            return None
        local = affine.apply(affine.invert(ctm), np.concatenate(pts))
        return follow.tight_bbox(local)


def _viewport(root: ET.Element, label: str) -> tuple[float | None, float | None, tuple | None]:
    vb = transform.parse_viewbox(root.get("viewBox"))
    pw, ph = (vb[2], vb[3]) if vb else (100.0, 100.0)
    w_attr, h_attr = root.get("width"), root.get("height")
    w = h = None
    if w_attr and not w_attr.strip().endswith("%"):
        w = _length(w_attr, "width", f"<svg> of {label}", None, pw)
    if h_attr and not h_attr.strip().endswith("%"):
        h = _length(h_attr, "height", f"<svg> of {label}", None, ph)
    if vb is not None:
        # A missing size follows the viewBox's aspect ratio (as browsers do).
        if w is None and h is None:
            w, h = vb[2], vb[3]
        elif w is None:
            w = h * vb[2] / vb[3]
        elif h is None:
            h = w * vb[3] / vb[2]
    return w, h, vb


def load(path_or_bytes, name: str | None = None) -> Document:
    """Load an SVG file (path) or SVG bytes into a :class:`Document`.

    Parameters
    ----------
    path_or_bytes : str, os.PathLike or bytes
        A file name, or the document itself as bytes (encode text first).
    name : str, optional
        How messages name the document (default: the file name, or ``"<bytes>"``).

    Raises
    ------
    SvgError
        Missing/unreadable file, over :data:`MAX_BYTES`, not XML, not SVG, unsafe DOCTYPE,
        bad path data / transform / length (naming the element and the bad token),
        non-finite coordinates, or nothing drawable ("no paths to deform").

    Cost: linear in file size; about 10 µs per path command.
    """
    data, label, path = read_input(path_or_bytes, name, MAX_BYTES)
    source = data
    data = to_utf8(data)
    parser = TreeParser(data, label)
    root = parser.parse()
    ns, local = _split_tag(root.tag)
    if local != "svg" or ns not in (SVG_NS, ""):
        raise SvgError(f"{label}: not an SVG document (the root element is <{local}>"
                       f"{' in namespace ' + ns if ns else ''})")
    loader = _Loader(root, label, parser)
    w, h, vb = _viewport(root, label)
    loader.percent = (vb[2], vb[3]) if vb else (w or 100.0, h or 100.0)
    loader.collect_styles()
    loader.walk(root, affine.IDENTITY.copy(), None, False, is_root=True)
    owners = companions.expand(loader, loader.pending)
    if not any(r.role == "art" for r in loader.elements):
        raise SvgError(f"{label}: no paths to deform (no path, rect, circle, ellipse, line, "
                       "polyline or polygon outside <defs>)")
    if loader.uses_left:
        loader.warnings.append(f"{loader.uses_left} <use> element(s) left untouched (their "
                               "target is missing or clones itself)")
    if loader.zero_length:
        loader.warnings.append(f"{loader.zero_length} zero-length segment(s) dropped")
    rest = np.concatenate([s.points for s in loader.splines])
    if w is None or h is None:  # no size and no viewBox: the drawing's extent, like Qt
        box = bezier.bbox(rest)
        w = w if w is not None else max(1.0, float(box[2]))
        h = h if h is not None else max(1.0, float(box[3]))
    if w <= 0 or h <= 0:
        loader.warnings.append(f"the document size {w:g}x{h:g} is not positive")
    vbt = transform.viewbox_transform(vb, w, h, root.get("preserveAspectRatio")) \
        if w > 0 and h > 0 else affine.IDENTITY.copy()
    return Document(
        splines=loader.splines, elements=loader.elements, viewbox_transform=vbt,
        width=float(w), height=float(h), warnings=loader.warnings,
        segment_counts=loader.counts, sha256=hashlib.sha256(source).hexdigest(), name=label,
        source=data, path=path, root=root, stylesheet=loader.sheet, owners=owners)


# --- writing ----------------------------------------------------------------------------

_ATTR_RE = re.compile(rb"""(\s+)([^\s=/>]+)(\s*=\s*)("[^"]*"|'[^']*')""")
_NAME_RE = re.compile(rb"<([^\s/>]+)")


def _tag_end(src: bytes, start: int) -> int:
    """Offset just past the '>' of the start tag beginning at ``start`` (quote-aware)."""
    quote = None
    i = start
    n = len(src)
    while i < n:
        c = src[i]
        if quote is not None:
            if c == quote:
                quote = None
        elif c in (0x22, 0x27):
            quote = c
        elif c == 0x3E:
            return i + 1
        i += 1
    raise SvgError("cannot locate an element's start tag in the source")


def _per_spline(doc: Document, control_points) -> list[np.ndarray]:
    n = len(doc.splines)
    if isinstance(control_points, np.ndarray) or not isinstance(control_points, (list, tuple)):
        X = np.asarray(control_points, dtype=np.float64)
        S = doc.curve_count()
        if X.shape != (S, 4, 2):
            raise ValueError(f"control_points must be ({S},4,2) or a list of {n} (s_i,4,2) "
                             f"arrays, got an array of shape {X.shape}")
        off = doc.spline_offsets()
        out = [X[off[i]:off[i + 1]] for i in range(n)]
    else:
        if len(control_points) != n:
            raise ValueError(f"control_points must list {n} per-spline arrays, "
                             f"got {len(control_points)}")
        out = []
        for i, P in enumerate(control_points):
            P = np.asarray(P, dtype=np.float64)
            if P.ndim != 3 or P.shape[1:] != (4, 2) or len(P) == 0:
                raise ValueError(f"control_points[{i}] must be (s,4,2) with s >= 1, "
                                 f"got {P.shape}")
            out.append(P)
    for i, P in enumerate(out):
        if not np.isfinite(P).all():
            raise ValueError(f"control_points of spline {i} contain NaN or infinity")
    return out


def _inline_tag_rules(doc: Document, ref: ElementRef, old_style: bytes | None) -> str | None:
    """When a shape becomes a path, rules selected by its old tag name would stop (and
    ``path`` rules start) applying: write the old matching rules into ``style`` instead."""
    sheet = doc.stylesheet
    if sheet is None or not any(r.tag in (ref.tag, "path") for r in sheet.rules):
        return None
    normal, _ = sheet.matching(ref.tag, ref.node.get("class"), ref.node.get("id"))
    if not normal:
        return None
    decls = "; ".join(f"{k}: {v}" for k, v in normal.items())
    if old_style:
        return decls + "; " + old_style.decode("utf-8")
    return decls


def _rewrite_element(doc: Document, ref: ElementRef, d: str,
                     style: dict[str, str] | None = None, *, drop_id: bool = False
                     ) -> list[tuple[int, int, bytes]]:
    """Edits that rewrite ``ref``'s tags with path data ``d`` and the ``style`` properties set
    (``drop_id``: for a copy of the element, which must not repeat its id)."""
    src = doc.source
    start = ref._start
    if start < 0 or src[start:start + 1] != b"<":
        raise SvgError(f"{doc.name}: cannot locate {ref.label} in the source")
    end = _tag_end(src, start)
    tag_text = src[start:end]
    raw_name = _NAME_RE.match(tag_text).group(1)
    to_path = ref.tag != "path"
    if to_path:
        prefix = raw_name.rsplit(b":", 1)[0] + b":" if b":" in raw_name else b""
        new_name = prefix + b"path"
    else:
        new_name = raw_name
    body_start = 1 + len(raw_name)
    attrs = list(_ATTR_RE.finditer(tag_text, body_start))
    tail_start = attrs[-1].end() if attrs else body_start
    pieces = [b"<" + new_name]
    wrote_d = False
    style_value = None
    new_style = None
    for m in attrs:
        if m.group(2) == b"style":
            style_value = m.group(4)[1:-1]
    if to_path:
        new_style = _inline_tag_rules(doc, ref, style_value)
    if style:
        base = new_style if new_style is not None else (
            _unescape(style_value.decode("utf-8")) if style_value else None)
        new_style = follow.merge_style(base, style)
    for m in attrs:
        attr = m.group(2)
        if to_path and attr.decode("utf-8", "replace") in GEOMETRY_ATTRIBUTES:
            continue
        if drop_id and attr == b"id":
            continue
        if attr == b"d":
            pieces.append(m.group(1) + b"d" + m.group(3) + b'"' + d.encode("ascii") + b'"')
            wrote_d = True
        elif attr == b"style" and new_style is not None:
            q = m.group(4)[:1]
            val = new_style.encode("utf-8")
            if q == b'"':
                val = val.replace(b'"', b"&quot;")
            else:
                val = val.replace(b"'", b"&apos;")
            pieces.append(m.group(1) + b"style" + m.group(3) + q + val + q)
            new_style = None
        else:
            pieces.append(m.group(0))
    if new_style is not None:
        pieces.append(b' style="' + new_style.encode("utf-8").replace(b'"', b"&quot;") + b'"')
    if not wrote_d:
        pieces.append(b' d="' + d.encode("ascii") + b'"')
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


def _unescape(text: str) -> str:
    return text.replace("&quot;", '"').replace("&apos;", "'").replace("&lt;", "<") \
        .replace("&gt;", ">").replace("&amp;", "&")


def save(document: Document, control_points, *, scale_strokes: bool = True,
         expand_clones: bool = True, fit_page: bool = False) -> bytes:
    """The SVG bytes of ``document`` with its splines replaced by ``control_points``.

    Parameters
    ----------
    document : Document
    control_points : (S,4,2) array or list of (s_i,4,2) arrays
        New control points in document user coordinates, all splines concatenated in
        document order, or one array per spline; per-spline curve counts may differ from
        the loaded ones (adaptive refinement splits curves).
    scale_strokes : bool
        Scale stroke widths and dashes with each element's local map (:mod:`.follow`).
    expand_clones : bool
        A ``<use>`` whose clone moved becomes a group with a deformed copy of what it draws;
        with False it stays a ``<use>``, placed by the clone's local map.
    fit_page : bool
        Grow the page (``viewBox``, ``width``, ``height``) to hold the deformed drawing.

    Returns
    -------
    bytes
        The original file with only changed elements rewritten (as ``path`` with new ``d``;
        shapes drop their geometry attributes, keep everything else), their paint following
        them (:mod:`.follow`), and deformed copies of the clip paths, masks and clones of
        moved companions (:mod:`.companions`). Unchanged input gives the input bytes exactly.

    Raises
    ------
    ValueError
        Wrong shapes or non-finite values.
    SvgError
        A changed element has a singular CTM.
    """
    per = _per_spline(document, control_points)
    writer = _Writer(document, per, follow.PaintFollower(document.root, scale_strokes=scale_strokes))
    writer.expand_clones = expand_clones
    if fit_page:
        writer.fit_page()
    for owner in document.owners:
        writer.owner(owner)
    for ref in document.elements:
        if ref.role == "art" and writer.changed(ref):
            writer.art(ref)
    writer.restyle_owners()
    if not writer.edits:
        return document.source
    return _splice(document.source, writer.edits)


def _splice(src: bytes, edits: list[tuple[int, int, bytes]]) -> bytes:
    """``src`` with each (start, end, text) edit applied; edits must not overlap."""
    out, pos = [], 0
    for a, b_, text in sorted(edits, key=lambda e: (e[0], e[1])):
        out.append(src[pos:a])
        out.append(text)
        pos = b_
    out.append(src[pos:])
    return b"".join(out)


class _Writer:
    """The edits of one :func:`save`: art rewritten in place, companions written as copies."""

    def __init__(self, doc: Document, per: list[np.ndarray], follower: follow.PaintFollower):
        self.doc, self.per, self.follower = doc, per, follower
        self.edits: list[tuple[int, int, bytes]] = []
        self.tag_style: dict[int, dict[str, str]] = {}   # owner start → style to set
        self.tag_attrs: dict[int, dict[str, str]] = {}   # owner start → attributes to set
        self.rewritten: set[int] = set()

    def changed(self, ref: ElementRef) -> bool:
        idx = range(ref.first_spline, ref.first_spline + len(ref.subpaths))
        return not all(self.per[i].shape == self.doc.splines[i].points.shape
                       and np.array_equal(self.per[i], self.doc.splines[i].points) for i in idx)

    def geometry(self, ref: ElementRef, *, drop_id: bool = False) -> list[tuple[int, int, bytes]]:
        """Edits writing ``ref``'s new points (its local coordinates), its paint following."""
        doc = self.doc
        if affine.is_singular(ref.ctm):
            raise SvgError(f"cannot write {ref.label} of {doc.name}: its transform is "
                           f"singular (det={affine.determinant(ref.ctm):g}), so deformed "
                           "points have no local coordinates")
        idx = range(ref.first_spline, ref.first_spline + len(ref.subpaths))
        inv = affine.invert(ref.ctm)
        d = svgpath.format_path([(affine.apply(inv, self.per[i]), doc.splines[i].closepath)
                                 for i in idx])
        rest = [doc.splines[i].points for i in idx]
        L = follow.local_map(rest, [self.per[i] for i in idx], ref.ctm)
        box = follow.tight_bbox(affine.apply(inv, np.concatenate(rest)))
        paint = self.follower.edit(ref.style, L, box)
        style = {**paint.style, **self.tag_style.pop(ref._start, {})}
        edits = _rewrite_element(doc, ref, d, style, drop_id=drop_id)
        if paint.inserts:
            edits.append((ref._start, ref._start, b"".join(paint.inserts)))
        return edits

    def art(self, ref: ElementRef) -> None:
        self.rewritten.add(ref._start)
        self.edits.extend(self.geometry(ref))

    def owner(self, owner) -> None:
        refs = [self.doc.elements[i] for i in owner.elements]
        if not owner.span or not any(self.changed(r) for r in refs):
            return
        if owner.kind == "proxy" or (owner.kind == "clone" and not self.expand_clones):
            idx = [i for r in refs for i in range(r.first_spline, r.first_spline + len(r.subpaths))]
            L = follow.local_map(self._drawn_by_use(owner, refs), [self.per[i] for i in idx],
                                 owner.ctm)
            own = transform.parse_transform(owner.node.get("transform"))
            self.tag_attrs.setdefault(owner.span[0], {})["transform"] = \
                follow.matrix_text(affine.compose(own, L))
        elif owner.kind in ("clip", "mask") and owner.server_span:
            self._server_copy(owner, refs)
        elif owner.kind == "clone" and owner.server_span:
            self._expanded_clone(owner, refs)

    def _drawn_by_use(self, owner, refs: list[ElementRef]) -> list[np.ndarray]:
        """Where the owner draws its companions' geometry as written (per spline, document
        coordinates): the rest boxes for a proxy; for a kept ``<use>``, its target as exported
        — deformed in place when the target is drawn art itself."""
        doc = self.doc
        if owner.kind == "proxy":
            return [doc.splines[i].points for r in refs
                    for i in range(r.first_spline, r.first_spline + len(r.subpaths))]
        art = {id(r.node): r for r in doc.elements if r.role == "art"}
        out = []
        for r in refs:
            a = art.get(id(r.node))
            for j in range(len(r.subpaths)):
                if a is None:
                    out.append(doc.splines[r.first_spline + j].points)
                else:   # the clone's frame applied to the target's exported local points
                    local = affine.apply(affine.invert(a.ctm), self.per[a.first_spline + j])
                    out.append(affine.apply(r.ctm, local))
        return out

    def _copy(self, span: tuple[int, int], refs: list[ElementRef]) -> bytes:
        """Source bytes ``span`` with the companions ``refs`` inside it rewritten (no ids)."""
        a, b_ = span
        inner = []
        for r in refs:
            if a <= r._start < b_:
                inner.extend(self.geometry(r, drop_id=True))
        shifted = [(s - a, e - a, text) for s, e, text in inner]
        return _splice(self.doc.source[a:b_], shifted)

    def _server_copy(self, owner, refs: list[ElementRef]) -> None:
        s, tag_end, e0, e1 = owner.server_span
        kind = "clipPath" if owner.kind == "clip" else "mask"
        new_id = self.follower.fresh_id(owner.server or kind)
        keep = _start_tag_attrs(self.doc.source[s:tag_end], drop={
            "id", "transform", "clipPathUnits", "maskContentUnits"})
        frame = follow.matrix_text(owner.frame)
        inner = self._copy((tag_end, e0), refs) if e0 > tag_end else b""
        if kind == "clipPath":
            head = (f'<clipPath xmlns="{SVG_NS}" id="{new_id}" clipPathUnits="userSpaceOnUse" '
                    f'transform="{frame}"').encode() + keep + b">"
            body = inner
        else:
            head = (f'<mask xmlns="{SVG_NS}" id="{new_id}" maskContentUnits="userSpaceOnUse"'
                    ).encode() + keep + b">"
            body = f'<g transform="{frame}">'.encode() + inner + b"</g>"
        self.edits.append((owner.span[0], owner.span[0], head + body + f"</{kind}>".encode()))
        prop = "clip-path" if owner.kind == "clip" else "mask"
        self.tag_style.setdefault(owner.span[0], {})[prop] = f"url(#{new_id})"

    def _expanded_clone(self, owner, refs: list[ElementRef]) -> None:
        """Replace the ``<use>`` with a group holding a deformed copy of what it draws."""
        s, tag_end, e0, e1 = owner.span
        keep = _start_tag_attrs(self.doc.source[s:tag_end], drop={
            "href", "xlink:href", "x", "y", "width", "height"})
        ts, t_end, t0, t1 = owner.server_span
        target = self._target_local(owner)
        if target == "symbol":
            inner = self._copy((t_end, t0), refs) if t0 > t_end else b""
            inner = (f'<g transform="{follow.matrix_text(self._symbol_map(owner, refs))}">'
                     ).encode() + inner + b"</g>"
        else:
            inner = self._copy((ts, t1), refs)
            inner = _drop_first_id(inner)
        frame = follow.matrix_text(owner.frame)
        text = (b"<g" + keep + b">" + f'<g transform="{frame}">'.encode() + inner
                + b"</g></g>")
        self.edits.append((s, e1, text))

    def _target_local(self, owner) -> str:
        ts, t_end = owner.server_span[:2]
        m = _NAME_RE.match(self.doc.source[ts:t_end])
        return m.group(1).decode("utf-8", "replace").rsplit(":", 1)[-1] if m else ""

    def _symbol_map(self, owner, refs: list[ElementRef]) -> np.ndarray:
        """The symbol's viewport map: what lies between the clone's frame and the content."""
        base = affine.compose(owner.ctm, owner.frame)
        ref = refs[0]
        own = transform.parse_transform(ref.node.get("transform"))
        # ref.ctm = base · symbol map · own  →  symbol map = base⁻¹ · ref.ctm · own⁻¹
        return affine.compose(affine.invert(base), affine.compose(ref.ctm, affine.invert(own)))

    def fit_page(self) -> None:
        """Grow the root's viewBox (and its size, in proportion) to hold what is drawn."""
        doc = self.doc
        drawn = [self.per[i] for i, r in enumerate(doc.spline_roles())
                 if r in ("art", "clone", "proxy")]
        if not drawn or doc.root is None:
            return
        x0, y0, x1, y1 = follow.tight_bbox(np.concatenate(drawn))
        vb = transform.parse_viewbox(doc.root.get("viewBox"))
        # the root's user space is the document space; without a viewBox it is the page in px
        vx, vy, vw, vh = vb if vb else (0.0, 0.0, doc.width, doc.height)
        nx, ny = min(vx, x0), min(vy, y0)
        nw, nh = max(vx + vw, x1) - nx, max(vy + vh, y1) - ny
        if (nx, ny, nw, nh) == (vx, vy, vw, vh) or vw <= 0 or vh <= 0:
            return
        start = self._root_start()
        attrs = {"viewBox": " ".join(transform.format_number(v) for v in (nx, ny, nw, nh)),
                 "width": _scaled_length(doc.root.get("width"), nw / vw, doc.width * nw / vw),
                 "height": _scaled_length(doc.root.get("height"), nh / vh, doc.height * nh / vh)}
        self.tag_attrs.setdefault(start, {}).update(attrs)

    def _root_start(self) -> int:
        m = re.search(rb"<(?:[A-Za-z_][\w.-]*:)?svg[\s>/]", self.doc.source)
        return m.start() if m else 0

    def restyle_owners(self) -> None:
        """Start tags of owners that were not rewritten as art get their new style/attributes."""
        for start in sorted(set(self.tag_style) | set(self.tag_attrs)):
            style = self.tag_style.get(start, {})
            attrs = self.tag_attrs.get(start, {})
            if start in self.rewritten and not attrs:
                continue
            end = _tag_end(self.doc.source, start)
            self.edits.append((start, end, _retag(self.doc.source[start:end], style, attrs)))


def _scaled_length(value: str | None, factor: float, fallback: float) -> str:
    """A root ``width``/``height`` scaled by ``factor``, keeping its unit."""
    m = _LENGTH_RE.match(value or "")
    if not m or m.group(2) == "%":
        return transform.format_number(fallback)
    return transform.format_number(float(m.group(1)) * factor) + (m.group(2) or "")


def _start_tag_attrs(tag: bytes, drop: set[str]) -> bytes:
    """The attributes of start tag ``tag`` (as source text, leading spaces kept) less ``drop``."""
    m = _NAME_RE.match(tag)
    body = 1 + len(m.group(1)) if m else 1
    kept = [a.group(0) for a in _ATTR_RE.finditer(tag, body)
            if a.group(2).decode("utf-8", "replace") not in drop]
    return b"".join(kept)


def _drop_first_id(copy: bytes) -> bytes:
    """``copy`` (an element's source) without the id of its outermost element."""
    end = _tag_end(copy, 0)
    m = _NAME_RE.match(copy)
    tag = copy[:end]
    kept = _start_tag_attrs(tag, {"id"})
    tail = tag[len(b"<" + m.group(1)):]
    last = list(_ATTR_RE.finditer(tag, 1 + len(m.group(1))))
    rest = tag[last[-1].end():] if last else tail
    return b"<" + m.group(1) + kept + rest + copy[end:]


def _retag(tag: bytes, style: dict[str, str], attrs: dict[str, str]) -> bytes:
    """Start tag ``tag`` with ``style`` properties merged into its style attribute and
    ``attrs`` set (replacing the same attributes)."""
    m = _NAME_RE.match(tag)
    found = list(_ATTR_RE.finditer(tag, 1 + len(m.group(1))))
    tail = tag[found[-1].end():] if found else tag[1 + len(m.group(1)):]
    pieces = [b"<" + m.group(1)]
    old_style = None
    for a in found:
        name = a.group(2).decode("utf-8", "replace")
        if name == "style":
            old_style = _unescape(a.group(4)[1:-1].decode("utf-8"))
        elif name not in attrs:
            pieces.append(a.group(0))
    for name, value in attrs.items():
        pieces.append(f' {name}="{value}"'.encode())
    if style or old_style is not None:
        merged = follow.merge_style(old_style, style) if style else old_style
        pieces.append(b' style="' + merged.replace('"', "&quot;").encode("utf-8") + b'"')
    pieces.append(tail)
    return b"".join(pieces)


def export(document: Document, control_points, path, *, allow_overwrite_input: bool = False
           ) -> None:
    """:func:`save` and write the result to ``path`` atomically (:func:`core.fileio.write_atomic`).

    The input file is never overwritten unless ``path`` is it and ``allow_overwrite_input``
    is True (otherwise ``SvgError("refusing to overwrite the input ...")``). Write failures
    become ``SvgError``.
    """
    path = Path(path)
    src = document.path
    if src is not None and not allow_overwrite_input:
        same = False
        try:
            same = path.exists() and os.path.samefile(path, src)
        except OSError:
            same = path.resolve() == src.resolve()
        if same:
            raise SvgError(f"refusing to overwrite the input {src} (choose another output "
                           "file, or pass allow_overwrite_input=True)")
    data = save(document, control_points)
    try:
        write_atomic(path, data)
    except OSError as err:
        raise SvgError(f"cannot write {path}: {err.strerror or err}") from None
