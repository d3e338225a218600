"""The SVG document model and its reader: load art as cubic splines.

:func:`load` turns every drawable geometry element (``path``, ``rect``, ``circle``,
``ellipse``, ``line``, ``polyline``, ``polygon``) into splines — one per sub-path, ``(s,4,2)``
float64 cubic control points in document user coordinates (the element's CTM applied: every
ancestor ``transform``, nested ``<svg>`` viewports and the element's own ``transform``; the root
``viewBox`` mapping is kept apart in :attr:`Document.viewbox_transform`).

:mod:`splineskin.core.svg.writer` writes deformed splines back into the original bytes
(:func:`~splineskin.core.svg.writer.save`, :func:`~splineskin.core.svg.writer.export`); the
reader records what it needs for that: each element's byte offsets and its CTM.

Conventions (see also :mod:`splineskin.core.svg.pathdata`):

- Skipped (not drawn directly): everything inside ``defs``, ``clipPath``, ``mask``,
  ``symbol``, ``marker``, ``pattern``, ``text``, ``foreignObject`` and foreign-namespace
  elements. ``<use>`` is left untouched and reported in :attr:`Document.warnings`.
- Elements whose CTM is singular (``scale(0)``) or shrinks them below
  :data:`~splineskin.core.limits.MIN_CTM_SCALE` (``scale(1e-310)``) draw nothing: skipped with
  a warning, so that the rest of the drawing deforms and exports as usual.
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
"""
from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field
from pathlib import Path
from xml.etree import ElementTree as ET

import numpy as np

from splineskin.core import limits
from splineskin.core.geometry import affine, bezier
from splineskin.core.svg import pathdata, shapes
from splineskin.core.svg.arcs import ARC_TOLERANCE, ArcBudget
from splineskin.core.svg.subpaths import SEGMENT_KINDS
from splineskin.core.svg import companions, transform
from splineskin.core.errors import SvgError
from splineskin.core.svg.numbers import parse_length, scan_numbers
from splineskin.core.svg.style import StyleSheet, compute_style
from splineskin.core.svg.xmltree import (SVG_NS, TreeParser, parse_lenient, read_input, split_tag,
                                         to_utf8)

#: Largest input accepted, in bytes (50 MiB): bigger files are refused with an SvgError.
MAX_BYTES = 50 * 1024 * 1024

SHAPES = ("path", "rect", "circle", "ellipse", "line", "polyline", "polygon")
CONTAINERS = ("svg", "g", "a", "switch")
_NOT_DRAWN = frozenset({"defs", "clipPath", "mask", "symbol", "marker", "pattern", "text",
                        "foreignObject", "style", "script", "title", "desc", "metadata",
                        "linearGradient", "radialGradient", "filter", "font", "font-face",
                        "image", "view", "cursor", "animate", "set"})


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
    subpaths: list = field(default_factory=list, repr=False)  # svg.subpaths.SubPath, local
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
    #: The file's bytes as read, when :attr:`source` is their UTF-8 transcoding (UTF-16 or
    #: another declared encoding, see :func:`~splineskin.core.svg.xmltree.to_utf8`); an
    #: identity export writes them back unchanged.
    original: bytes | None = field(default=None, repr=False)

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

def _length(value: str | None, what: str, label: str, default: float | None,
            percent_of: float) -> float | None:
    """An SVG length in user units (px); ``%`` is relative to ``percent_of``."""
    if value is None or not value.strip():
        return default
    v = parse_length(value, percent_of=percent_of)
    if v is None:
        raise SvgError(f"bad {what}={value!r} on {label}: expected a number with an optional "
                       "unit (px, pt, pc, mm, cm, in, em, ex, %)")
    if not math.isfinite(v):
        raise SvgError(f"bad {what}={value!r} on {label}: not a finite number")
    return v


def _numbers(text: str | None, what: str, label: str) -> np.ndarray:
    vals, bad = scan_numbers(text)
    if bad is not None:
        raise SvgError(f"bad {what} on {label}: expected numbers, got {bad!r}")
    if not all(map(math.isfinite, vals)):
        raise SvgError(f"bad {what} on {label}: non-finite number")
    return np.array(vals, dtype=np.float64)


def _label(local: str, node: ET.Element, index: int) -> str:
    el_id = node.get("id")
    return f"<{local} id={el_id!r}>" if el_id else f"<{local}> (drawable element #{index + 1})"


def read_stylesheet(root: ET.Element) -> tuple[StyleSheet, list[str]]:
    """The rules of every ``<style type="text/css">`` under ``root``, and a warning when
    some of their selectors are not supported (:meth:`StyleSheet.unsupported`)."""
    sheet = StyleSheet()
    for node in root.iter():
        ns, local = split_tag(node.tag)
        if local == "style" and ns in (SVG_NS, "") and (node.get("type") or "text/css") \
                .strip().lower() == "text/css":
            sheet.add_css("".join(node.itertext()))
    bad = sheet.unsupported()
    if not bad:
        return sheet, []
    return sheet, [f"ignored {len(bad)} CSS rule(s) with selectors other than tag/.class/#id, "
                   f"e.g. {bad[0]!r}"]


class _Loader:
    def __init__(self, root: ET.Element, label: str, parser: TreeParser):
        self.root = root
        self.label = label
        self.parser = parser
        self.elements: list[ElementRef] = []
        self.splines: list[Spline] = []
        self.warnings: list[str] = []
        self.counts = dict.fromkeys(SEGMENT_KINDS, 0)
        self.sheet = StyleSheet()
        self.uses_left = 0
        self.zero_length = 0
        self.percent = (100.0, 100.0)
        # companions (clip, mask, clone, proxy): recorded during the walk, expanded after it
        self.role, self.owner = "art", -1
        self.pending: list[companions.Pending] = []
        self.arcs = ArcBudget(label)   # the drawing's arc cubics (limits.MAX_ARC_CUBICS)

    def collect_styles(self) -> None:
        self.sheet, notes = read_stylesheet(self.root)
        self.warnings.extend(notes)

    def walk(self, node: ET.Element, ctm: np.ndarray, parent_style: dict | None,
             hidden: bool, is_root: bool = False) -> None:
        ns, local = split_tag(node.tag)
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

    def _subpaths(self, node, local: str, label: str, tol: float):
        """The sub-paths (local coordinates) and segment counts of one shape element."""
        pw, ph = self.percent
        pd = math.hypot(pw, ph) / math.sqrt(2.0)

        def L(attr, ref, default=0.0):
            return _length(node.get(attr), attr, label, default, ref)

        self.arcs.element = label
        if local == "path":
            parsed = pathdata.parse_path(node.get("d"), element=label, tolerance=tol,
                                         budget=self.arcs)
            subs, counts = parsed.subpaths, parsed.segments
            self.zero_length += parsed.zero_length
        elif local == "rect":
            rx = L("rx", pw, None)
            ry = L("ry", ph, None)
            subs, counts = shapes.rect_subpaths(L("x", pw), L("y", ph), L("width", pw),
                                                 L("height", ph), rx, ry, tol, self.arcs)
        elif local == "circle":
            r = L("r", pd)
            subs, counts = shapes.ellipse_subpaths(L("cx", pw), L("cy", ph), r, r, tol, self.arcs)
        elif local == "ellipse":
            subs, counts = shapes.ellipse_subpaths(L("cx", pw), L("cy", ph), L("rx", pw),
                                                    L("ry", ph), tol, self.arcs)
        elif local == "line":
            pts = np.array([[L("x1", pw), L("y1", ph)], [L("x2", pw), L("y2", ph)]])
            subs, counts = shapes.poly_subpaths(pts, closed=False)
        else:  # polyline / polygon
            vals = _numbers(node.get("points"), "points", label)
            if len(vals) % 2:
                self.warnings.append(f"{label}: odd number of coordinates in points, "
                                     "the last one is ignored")
                vals = vals[:-1]
            subs, counts = shapes.poly_subpaths(vals.reshape(-1, 2), closed=local == "polygon")
        return subs, counts

    def _shape(self, node, local, label, ctm, style, hidden) -> None:
        """Read one shape's sub-paths and record it as an element with its splines."""
        if not np.isfinite(ctm).all() or np.abs(ctm).max() > limits.MAX_COORDINATE:
            raise SvgError(f"{self.label}: {label} has non-finite coordinates or coordinates "
                           f"beyond ±{limits.MAX_COORDINATE:g} after applying its transforms")
        scale = affine.max_scale(ctm)
        # arcs stay within ARC_TOLERANCE of the true ellipse in *user* units
        tol = ARC_TOLERANCE / scale if scale > 0 else ARC_TOLERANCE
        subs, counts = self._subpaths(node, local, label, tol)
        if not subs:
            return
        for k, v in counts.items():
            self.counts[k] = self.counts.get(k, 0) + v
        self.add_element(node, local, ctm, style, hidden, subs, label)

    def add_element(self, node, local, ctm, style, hidden, subs, label=None) -> None:
        """Record ``node`` with sub-paths ``subs`` (local coordinates) as an element of the
        loader's current role (art, or a companion while :mod:`.companions` reads one)."""
        label = label or _label(local, node, len(self.elements))
        degenerate = limits.ctm_degenerate(ctm)
        if degenerate:
            self.warnings.append(f"{label}: skipped, {degenerate}")
            return
        index = len(self.elements)
        limits.check_elements(index + 1, self.label)
        ref = ElementRef(tag=local, id=node.get("id"), ctm=ctm, node=node, hidden=hidden,
                         label=label, style=style, subpaths=subs,
                         first_spline=len(self.splines), role=self.role, owner=self.owner,
                         _start=self.parser.starts.get(id(node), -1),
                         _end=self.parser.ends.get(id(node), -1))
        identity = np.array_equal(ctm, affine.IDENTITY)
        for j, sub in enumerate(subs):
            if identity:   # most elements: skip a (q,2)@(2,2) pass over every point (50 MB paths)
                pts = sub.points
            else:
                with np.errstate(over="ignore", invalid="ignore"):  # overflow is reported below
                    pts = affine.apply(ctm, sub.points)
            if not np.isfinite(pts).all():
                raise SvgError(f"{self.label}: {label} has non-finite coordinates after "
                               "applying its transforms")
            limits.check_coordinates(pts, self.label, label)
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

    def box_subpaths(self, x: float, y: float, w: float, h: float) -> list:
        """The closed sub-path of a box (a text's or image's proxy), local coordinates."""
        return shapes.rect_subpaths(x, y, w, h, None, None, ARC_TOLERANCE)[0]

    def symbol_viewport(self, symbol: ET.Element, use: ET.Element, label: str) -> np.ndarray:
        """The map from a ``<symbol>``'s content to the ``<use>`` that places it."""
        vb = transform.parse_viewbox(symbol.get("viewBox"))
        if vb is None:
            return affine.IDENTITY.copy()
        w = self.length(use.get("width") or symbol.get("width"), "width", label, vb[2])
        h = self.length(use.get("height") or symbol.get("height"), "height", label, vb[3])
        return transform.viewbox_transform(vb, w, h, symbol.get("preserveAspectRatio"))

    def span(self, node: ET.Element) -> tuple:
        """:meth:`~splineskin.core.svg.xmltree.TreeParser.span` of ``node``."""
        return self.parser.span(node)

    def rest_box(self, node: ET.Element, ctm: np.ndarray) -> np.ndarray | None:
        """Bounding box (4,) in ``node``'s user space of the art elements inside ``node``."""
        inside = {id(n) for n in node.iter()}
        pts = [self.splines[r.first_spline + j].points for r in self.elements
               if r.role == "art" and id(r.node) in inside for j in range(len(r.subpaths))]
        if not pts or limits.ctm_degenerate(ctm):
            return None
        local = affine.apply(affine.invert(ctm), np.concatenate(pts))
        return bezier.tight_bbox(local)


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
    data = to_utf8(data, label)
    parser, root, notes = parse_lenient(data, label)
    # the input as read stays the identity export when only its encoding was changed
    original = source if parser.data is not source and parser.data is data else None
    data = parser.data
    ns, local = split_tag(root.tag)
    if local != "svg" or ns not in (SVG_NS, ""):
        raise SvgError(f"{label}: not an SVG document (the root element is <{local}>"
                       f"{' in namespace ' + ns if ns else ''})")
    loader = _Loader(root, label, parser)
    loader.warnings.extend(notes)
    w, h, vb = _viewport(root, label)
    loader.percent = (vb[2], vb[3]) if vb else (w or 100.0, h or 100.0)
    limits.check_elements(sum(1 for n in root.iter() if isinstance(n.tag, str)
                              and n.tag.rpartition("}")[2] in SHAPES), label)
    loader.collect_styles()
    loader.walk(root, affine.IDENTITY.copy(), None, False, is_root=True)
    owners = companions.expand(loader, loader.pending)
    # a picture alone is something to deform (its box is a spline: the picture bends with it,
    # as in Photoshop's Puppet Warp); text alone is not (its box only stands for the glyphs)
    if not any(r.role == "art" or (r.role == "proxy" and r.tag == "image")
               for r in loader.elements):
        raise SvgError(f"{label}: no paths to deform (no path, rect, circle, ellipse, line, "
                       "polyline, polygon or image outside <defs>)")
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
        source=data, path=path, root=root, stylesheet=loader.sheet, owners=owners,
        original=original)
