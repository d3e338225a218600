"""The splice writer: deformed splines back into the original SVG bytes.

:func:`save` / :func:`export` write each spline back into its own element, in the element's
local coordinates (inverse CTM; cubics are affine-invariant, so this is exact). Writing is a
byte splice of the original file: only the start tag (and, for a shape turned into a path, the
end tag) of elements whose control points changed is rewritten, so comments, DOCTYPE,
whitespace, namespaces and their prefixes, text, gradients, metadata stay byte-for-byte — and
an identity export is the input file itself. A shape rewritten as a path loses its
:data:`~splineskin.core.svg.tags.GEOMETRY_ATTRIBUTES`.

This module owns what is written where (which elements change, companions' copies, the page
fitted to the drawing); the byte edits of start tags it makes — attributes, escaping, the
splice itself — are :mod:`splineskin.core.svg.tags`'.

Example
-------
>>> from splineskin.core.svg.document import load
>>> doc = load(b'<svg xmlns="http://www.w3.org/2000/svg"><rect width="2" height="1"/></svg>')
>>> save(doc, doc.rest_points()) == doc.source
True
>>> save(doc, doc.rest_points() * 2).decode()
'<svg xmlns="http://www.w3.org/2000/svg"><path d="M0,0 C1.333333333,0 2.666666667,0 4,0 C4,0.6666666667 4,1.333333333 4,2 C2.666666667,2 1.333333333,2 0,2 C0,1.333333333 0,0.6666666667 0,0 Z"/></svg>'
"""
from __future__ import annotations

import gzip
import re
from pathlib import Path

import numpy as np

from splineskin.core import limits
from splineskin.core.errors import SvgError
from splineskin.core.fileio import refuse_overwrite, write_atomic
from splineskin.core.geometry import affine, bezier
from splineskin.core.progress import IsCancelled, checkpoint
from splineskin.core.svg import embed, follow, numbers, pathdata, picture, portable, transform
from splineskin.core.svg.xmltree import SVG_NS, tag_end
from splineskin.core.svg.document import Document, ElementRef
from splineskin.core.svg.tags import (NAME_RE, ROOT_RE, drop_first_id, retag, rewrite_element,
                                      splice, start_tag_attrs)


#: Elements with more curves than this get short path data
#: (:func:`~splineskin.core.svg.pathdata.format_path_compact`; the usual form takes about 90
#: bytes a curve), so that no export holds an attribute of
#: :data:`~splineskin.core.limits.MAX_ATTRIBUTE_BYTES` or more.
COMPACT_CURVES = 10_000


def split_points(doc: Document, control_points) -> list[np.ndarray]:
    n = len(doc.splines)
    if isinstance(control_points, np.ndarray) or not isinstance(control_points, (list, tuple)):
        X = np.asarray(control_points, dtype=np.float64)
        S = doc.curve_count()
        if X.shape != (S, 4, 2):
            raise SvgError(f"control_points must be ({S},4,2) or a list of {n} (s_i,4,2) "
                             f"arrays, got an array of shape {X.shape}")
        off = doc.spline_offsets()
        out = [X[off[i]:off[i + 1]] for i in range(n)]
    else:
        if len(control_points) != n:
            raise SvgError(f"control_points must list {n} per-spline arrays, "
                             f"got {len(control_points)}")
        out = []
        for i, P in enumerate(control_points):
            P = np.asarray(P, dtype=np.float64)
            if P.ndim != 3 or P.shape[1:] != (4, 2) or len(P) == 0:
                raise SvgError(f"control_points[{i}] must be (s,4,2) with s >= 1, "
                                 f"got {P.shape}")
            out.append(P)
    for i, P in enumerate(out):
        if not np.isfinite(P).all():
            raise SvgError(f"control_points of spline {i} contain NaN or infinity")
    return out


def save(document: Document, control_points, *, scale_strokes: bool = True,
         expand_clones: bool = True, fit_page: bool = False,
         cancelled: IsCancelled | None = None, rig=None, pictures=None) -> bytes:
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
    cancelled : callable, optional
        Asked before each element; when it returns True the write stops with ``Cancelled``
        (the editor's exact view of a pose that has changed meanwhile).
    rig : splineskin.core.rig.Rig, optional
        Embed it and every rewritten element's rest state (:mod:`.embed`), so the file can be
        resumed; None (the plain export) writes neither.
    pictures : splineskin.core.svg.picture.Pictures, optional
        The pose's LBS field: every ``<image>`` that bends is written as a warped copy
        (:mod:`.picture`); None: images get their affine map only.

    Returns
    -------
    bytes
        The original file with only changed elements rewritten (as ``path`` with new ``d``;
        shapes drop their geometry attributes, keep everything else), their paint following
        them (:mod:`.follow`), and deformed copies of the clip paths, masks and clones of
        moved companions (:mod:`.companions`). Unchanged input gives the input bytes exactly;
        changed input declared in another encoding than UTF-8 is written as UTF-8, its
        declaration saying so.

    Raises
    ------
    SvgError
        Wrong shapes or non-finite values, or a changed element has a singular CTM.
    """
    edits = plan_edits(document, control_points, scale_strokes=scale_strokes,
                       expand_clones=expand_clones, fit_page=fit_page, cancelled=cancelled,
                       pictures=pictures)
    if rig is not None:
        return embed.annotate(document, edits, rig)
    if not edits:   # the input itself (in its own encoding: see Document.original)
        return document.original if document.original is not None else document.source
    return splice(document.source, edits)


def plan_edits(document: Document, control_points, *, scale_strokes: bool = True,
               expand_clones: bool = True, fit_page: bool = False, stable: bool = False,
               page_box=None, cancelled: IsCancelled | None = None, pictures=None
               ) -> list[tuple[int, int, bytes]]:
    """The byte edits (start, end, text) of :func:`save`, sorted.

    ``stable``: every element with geometry is written (unchanged ones too) and every paint
    copy is its own element's, so any two poses give edits at the same places holding the same
    elements with other attribute values — the frames of an animation
    (:mod:`splineskin.core.anim.svganim`). ``page_box`` (x0, y0, x1, y1): with ``fit_page``,
    the box the page must hold (an animation's, over all frames) instead of this pose's.
    ``cancelled``, ``pictures``: as :func:`save`'s.
    """
    per = split_points(document, control_points)
    writer = _Writer(document, per, follow.PaintFollower(document.root, scale_strokes=scale_strokes,
                                                          stable=stable))
    writer.expand_clones = expand_clones
    writer.stable = stable
    writer.pictures = pictures
    if fit_page:
        writer.fit_page(page_box)
    for owner in document.owners:
        checkpoint(None, cancelled, 0.0, "a companion", "export")
        writer.owner(owner)
    for ref in document.elements:
        checkpoint(None, cancelled, 0.0, "an element", "export")
        if ref.role == "art" and writer.changed(ref):
            writer.art(ref)
    writer.restyle_owners()
    return sorted(writer.edits, key=lambda e: (e[0], e[1]))


class _Writer:
    """The edits of one :func:`save`: art rewritten in place, companions written as copies."""

    def __init__(self, doc: Document, per: list[np.ndarray], follower: follow.PaintFollower):
        self.doc, self.per, self.follower = doc, per, follower
        self.edits: list[tuple[int, int, bytes]] = []
        self.tag_style: dict[int, dict[str, str]] = {}   # owner start → style to set
        self.tag_attrs: dict[int, dict[str, str]] = {}   # owner start → attributes to set
        self.rewritten: set[int] = set()
        self.stable = False
        self.pictures, self._nested = None, None   # picture.Pictures; see _proxies_of
        self._inverses: dict[bytes, np.ndarray | None] = {}   # ctm bytes → inverse (_inverse)

    def changed(self, ref: ElementRef) -> bool:
        if self.stable:
            return True
        idx = range(ref.first_spline, ref.first_spline + len(ref.subpaths))
        return not all(self.per[i].shape == self.doc.splines[i].points.shape
                       and np.array_equal(self.per[i], self.doc.splines[i].points) for i in idx)

    def geometry(self, ref: ElementRef, *, drop_id: bool = False) -> list[tuple[int, int, bytes]]:
        """Edits writing ``ref``'s new points (its local coordinates), its paint following."""
        doc = self.doc
        inv = self._inverse(ref.ctm)
        if inv is None:
            raise SvgError(f"cannot write {ref.label} of {doc.name}: its transform is "
                           f"singular (det={affine.determinant(ref.ctm):g}), so deformed "
                           "points have no local coordinates")
        idx = range(ref.first_spline, ref.first_spline + len(ref.subpaths))
        rest = [doc.splines[i].points for i in idx]
        frame = self._frame_follows(ref)
        # the local map (a fit over samples of every curve) only where paint follows it
        L = follow.local_map(rest, [self.per[i] for i in idx], ref.ctm) \
            if frame or self.follower.follows(ref.style) else None
        if frame:
            # A stroke in a non-uniformly scaled frame: one width cannot follow the map, so the
            # element's own transform takes L (stroke, paint and filters follow it exactly, as
            # for an affine map) and the path keeps only the rest of the deformation.
            own = transform.parse_transform(ref.node.get("transform"))
            inv = affine.invert(affine.compose(ref.ctm, L))
            d = self._path_data(ref, [(affine.apply(inv, self.per[i]), doc.splines[i].closepath)
                                      for i in idx])
            return rewrite_element(doc, ref, d, self.tag_style.pop(ref._start, {}),
                                    drop_id=drop_id,
                                    set_attrs={**self.tag_attrs.pop(ref._start, {}), "transform":
                                               follow.matrix_text(affine.compose(own, L))})
        d = self._path_data(ref, [(affine.apply(inv, self.per[i]), doc.splines[i].closepath)
                                  for i in idx])
        if L is None:
            paint = follow.FollowEdit()
        else:
            paint = self.follower.edit(ref.style, L, lambda: bezier.tight_bbox(
                affine.apply(inv, np.concatenate(rest))), ref._start)
        style = {**paint.style, **self.tag_style.pop(ref._start, {})}
        edits = rewrite_element(doc, ref, d, style, drop_id=drop_id,
                                set_attrs=self.tag_attrs.pop(ref._start, None))
        if paint.inserts:
            edits.append((ref._start, ref._start, b"".join(paint.inserts)))
        return edits

    def _path_data(self, ref: ElementRef, subpaths: list) -> str:
        """``ref``'s new path data: as :func:`~.pathdata.format_path` writes it, or short
        (:data:`COMPACT_CURVES`) — never for the frames of an animation, which must all have
        the same commands; SvgError when even short it reaches the attribute limit."""
        if self.stable or sum(len(P) for P, _ in subpaths) <= COMPACT_CURVES:
            return pathdata.format_path(subpaths)
        d = pathdata.format_path_compact(subpaths)
        limits.check_attribute(len(d), f"cannot write {ref.label} of {self.doc.name}: its path "
                               "data, written short,")
        return d

    def _inverse(self, ctm: np.ndarray) -> np.ndarray | None:
        """The inverse of ``ctm`` (2,3), or None when it is singular; kept per matrix (the
        elements of a page share a few)."""
        key = np.asarray(ctm, dtype=np.float64).tobytes()
        if key not in self._inverses:
            self._inverses[key] = None if affine.is_singular(ctm) else affine.invert(ctm)
        return self._inverses[key]

    def _frame_follows(self, ref: ElementRef) -> bool:
        """Whether ``ref`` takes its local map in its transform rather than in its paint: a
        stroked art element in a frame scaled differently along its axes (σ₂ < 0.98 σ₁), with
        strokes scaling, and no clip path or mask of its own (their copies are written in the
        element's user space)."""
        if ref.role != "art" or not self.follower.scale_strokes:
            return False
        if ref.style.get("stroke", "none") in ("none", "") or ref.style.get("clip-path") \
                or ref.style.get("mask"):
            return False
        s = np.linalg.svd(np.asarray(ref.ctm)[:, :2], compute_uv=False)
        return bool(s[1] < 0.98 * s[0])

    def art(self, ref: ElementRef) -> None:
        self.rewritten.add(ref._start)
        self.edits.extend(self.geometry(ref))

    def owner(self, owner) -> None:
        if owner.kind == "proxy" and owner.clone >= 0:
            return      # drawn by its clone: written into the clone's copy (or moved with it)
        refs = [self.doc.elements[i] for i in owner.elements]
        # the boxes of the texts and images a clone draws (a <use> of a bare <image>)
        nested = [self.doc.elements[i] for o in self._proxies_of(owner) for i in o.elements]
        if not owner.span or not any(self.changed(r) for r in refs + nested):
            return
        kept = not self.expand_clones or (not refs and self._target_local(owner) == "symbol")
        if owner.kind == "proxy" or (owner.kind == "clone" and kept):
            self.tag_attrs.setdefault(owner.span[0], {}).update(
                self._placed(owner, refs or nested))
        elif owner.kind in ("clip", "mask") and owner.server_span:
            self._server_copy(owner, refs)
        elif owner.kind == "clone" and owner.server_span:
            self._expanded_clone(owner, refs)

    def _placed(self, owner, refs: list[ElementRef]) -> dict[str, str]:
        """Attributes placing a proxy or kept clone: a ``transform`` (its local map), or an
        ``<image>`` that bends as its warped copy (:mod:`.picture`)."""
        idx = [i for r in refs for i in range(r.first_spline, r.first_spline + len(r.subpaths))]
        L = follow.local_map(self._drawn_by_use(owner, refs), [self.per[i] for i in idx],
                             owner.ctm)
        if self.pictures is not None and owner.kind == "proxy" \
                and owner.node.tag.rsplit("}", 1)[-1] == "image":
            free = not any(o.kind in ("clip", "mask") and o.node is owner.node for o in self.doc.owners)
            attrs = picture.warp_attributes(self.pictures, self.doc, owner, L, free)
            if attrs is not None:
                return attrs
        own = transform.parse_transform(owner.node.get("transform"))
        return {"transform": follow.matrix_text(affine.compose(own, L))}

    def _proxies_of(self, owner) -> list:
        """The proxies (texts, images) read inside clone ``owner``; [] for other owners."""
        if owner.kind != "clone":
            return []
        if self._nested is None:    # clone owner's index → its proxies, made once
            self._nested: dict = {}
            for o in self.doc.owners:
                if o.kind == "proxy" and o.clone >= 0:
                    self._nested.setdefault(o.clone, []).append(o)
            self._index = {id(o): i for i, o in enumerate(self.doc.owners)}
        return self._nested.get(self._index[id(owner)], [])

    def _clone_proxies(self, owner, span: tuple[int, int]) -> list[tuple[int, int, bytes]]:
        """Edits placing the texts and images that clone ``owner`` draws, inside its copy of
        the source bytes ``span`` (ids dropped: the copy's own)."""
        a, b_ = span
        out = []
        for o in self._proxies_of(owner):
            if o.span and a <= o.span[0] < b_:
                refs = [self.doc.elements[i] for i in o.elements]
                out.append((o.span[0], o.span[1], retag(self.doc.source[o.span[0]:o.span[1]], {},
                                                        self._placed(o, refs), drop={"id"})))
        return out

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

    def _copy(self, span: tuple[int, int], refs: list[ElementRef], clone=None) -> bytes:
        """Source bytes ``span`` with the companions ``refs`` inside it rewritten (no ids), and
        the texts and images of clone owner ``clone`` placed."""
        a, b_ = span
        inner = self._clone_proxies(clone, span) if clone is not None else []
        for r in refs:
            if a <= r._start < b_:
                inner.extend(self.geometry(r, drop_id=True))
        shifted = [(s - a, e - a, text) for s, e, text in inner]
        return splice(self.doc.source[a:b_], shifted)

    def _server_copy(self, owner, refs: list[ElementRef]) -> None:
        s, tag_end, e0, e1 = owner.server_span
        kind = "clipPath" if owner.kind == "clip" else "mask"
        new_id = self.follower.fresh_id(owner.server or kind)
        keep = start_tag_attrs(self.doc.source[s:tag_end], drop={   # (xmlns: written here;
            "id", "transform", "clipPathUnits", "maskContentUnits", "xmlns"})  # a copy's own)
        frame = follow.matrix_text(owner.frame)
        inner = self._copy((tag_end, e0), refs) if e0 > tag_end else b""
        if kind == "clipPath":
            head = (f'<clipPath xmlns="{SVG_NS}" id="{new_id}" clipPathUnits="userSpaceOnUse"'
                    ).encode() + keep + b">"
            body = portable.frame_on_children(inner, frame)   # Inkscape ignores it on clipPath
        else:
            head = (f'<mask xmlns="{SVG_NS}" id="{new_id}" maskContentUnits="userSpaceOnUse"'
                    ).encode() + keep + b">"
            body = f'<g transform="{frame}">'.encode() + inner + b"</g>"
        self.edits.append((owner.span[0], owner.span[0], head + body + f"</{kind}>".encode()))
        style, attrs = portable.reference(owner.node, "clip-path" if owner.kind == "clip"
                                          else "mask", f"url(#{new_id})", self.doc.stylesheet)
        self.tag_style.setdefault(owner.span[0], {}).update(style)
        self.tag_attrs.setdefault(owner.span[0], {}).update(attrs)

    def _expanded_clone(self, owner, refs: list[ElementRef]) -> None:
        """Replace the ``<use>`` with a group holding a deformed copy of what it draws."""
        s, tag_end, e0, e1 = owner.span
        keep = start_tag_attrs(self.doc.source[s:tag_end], drop={
            "href", "xlink:href", "x", "y", "width", "height"})
        ts, t_end, t0, t1 = owner.server_span
        target = self._target_local(owner)
        clip = portable.symbol_clip(self.doc, self.per, owner, refs, self.follower.fresh_id) \
            if target == "symbol" else None   # the symbol's viewport clip, kept
        if target == "symbol":
            inner = self._copy((t_end, t0), refs, owner) if t0 > t_end else b""
            inner = (f'<g transform="{follow.matrix_text(self._symbol_map(owner, refs))}">'
                     ).encode() + inner + b"</g>"
        else:
            inner = self._copy((ts, t1), refs, owner)
            inner = drop_first_id(inner)
        frame = follow.matrix_text(owner.frame)
        viewport = f' clip-path="url(#{clip[1]})"' if clip else ""
        text = (b"<g" + keep + b">" + f'<g transform="{frame}"{viewport}>'.encode() + inner
                + b"</g></g>")
        text = clip[0] + text if viewport else text
        self.edits.append((s, e1, text))

    def _target_local(self, owner) -> str:
        ts, t_end = owner.server_span[:2]
        m = NAME_RE.match(self.doc.source[ts:t_end])
        return m.group(1).decode("utf-8", "replace").rsplit(":", 1)[-1] if m else ""

    def _symbol_map(self, owner, refs: list[ElementRef]) -> np.ndarray:
        """The symbol's viewport map: what lies between the clone's frame and the content."""
        base = affine.compose(owner.ctm, owner.frame)
        ref = refs[0]
        own = transform.parse_transform(ref.node.get("transform"))
        # ref.ctm = base · symbol map · own  →  symbol map = base⁻¹ · ref.ctm · own⁻¹
        return affine.compose(affine.invert(base), affine.compose(ref.ctm, affine.invert(own)))

    def fit_page(self, box=None) -> None:
        """Grow the root's viewBox (and its size, in proportion) to hold what is drawn (or the
        box (x0, y0, x1, y1) given)."""
        doc = self.doc
        if doc.root is None:
            return
        if box is None:
            box = drawn_box(doc, self.per)
            if box is None:
                return
        x0, y0, x1, y1 = box
        vb = transform.parse_viewbox(doc.root.get("viewBox"))
        # the root's user space is the document space; without a viewBox it is the page in px
        vx, vy, vw, vh = vb if vb else (0.0, 0.0, doc.width, doc.height)
        nx, ny = min(vx, x0), min(vy, y0)
        nw, nh = max(vx + vw, x1) - nx, max(vy + vh, y1) - ny
        if ((nx, ny, nw, nh) == (vx, vy, vw, vh) and not self.stable) or vw <= 0 or vh <= 0:
            return
        start = self._root_start()
        attrs = {"viewBox": " ".join(numbers.format_number(v) for v in (nx, ny, nw, nh)),
                 "width": _scaled_length(doc.root.get("width"), nw / vw, doc.width * nw / vw),
                 "height": _scaled_length(doc.root.get("height"), nh / vh, doc.height * nh / vh)}
        self.tag_attrs.setdefault(start, {}).update(attrs)

    def _root_start(self) -> int:
        m = ROOT_RE.search(self.doc.source)
        return m.start() if m else 0

    def restyle_owners(self) -> None:
        """Start tags of owners that were not rewritten as art get their new style/attributes."""
        for start in sorted(set(self.tag_style) | set(self.tag_attrs)):
            style = self.tag_style.get(start, {})
            attrs = self.tag_attrs.get(start, {})
            if start in self.rewritten and not attrs:
                continue
            end = tag_end(self.doc.source, start)
            self.edits.append((start, end, retag(self.doc.source[start:end], style, attrs)))


def drawn_box(doc: Document, per: list[np.ndarray]):
    """(x0, y0, x1, y1) of what the splines ``per`` (list of (s_i,4,2)) draw on the page —
    art, clones, proxies; not clip or mask shapes — or None when nothing is drawn."""
    drawn = [per[i] for i, r in enumerate(doc.spline_roles()) if r in ("art", "clone", "proxy")]
    if not drawn:
        return None
    return tuple(float(v) for v in bezier.tight_bbox(np.concatenate(drawn)))


def with_viewport(data: bytes, viewbox: tuple[float, float, float, float], width: int,
                  height: int) -> bytes:
    """SVG bytes ``data`` (a document this module wrote, or any SVG) seen through another
    window: the root's ``viewBox`` set to ``viewbox`` (user units), its size to ``width`` ×
    ``height`` px and ``preserveAspectRatio="none"`` — so a renderer draws only that region, at
    that resolution (the editor renders the part of the page it shows this way)."""
    m = ROOT_RE.search(data)
    if m is None:
        raise SvgError("not an SVG document (no <svg> root)")
    start = m.start()
    end = tag_end(data, start)
    vb = " ".join(numbers.format_number(v) for v in viewbox)
    tag = retag(data[start:end], {}, {"viewBox": vb, "width": str(int(width)),
                                       "height": str(int(height)),
                                       "preserveAspectRatio": "none"})
    return data[:start] + tag + data[end:]


def _scaled_length(value: str | None, factor: float, fallback: float) -> str:
    """A root ``width``/``height`` scaled by ``factor``, keeping its unit."""
    m = re.fullmatch(r"\s*(" + numbers.NUMBER + r")\s*([a-z]*)\s*", value or "")
    if not m or m.group(2) not in numbers.UNITS:
        return numbers.format_number(fallback)
    return numbers.format_number(float(m.group(1)) * factor) + m.group(2)


def export(document: Document, control_points, path, *, allow_overwrite_input: bool = False,
           **options) -> None:
    """:func:`save`, then write the result to ``path`` atomically
    (:func:`splineskin.core.fileio.write_atomic`).

    ``options`` are those of :func:`save` (``scale_strokes``, ``expand_clones``, ``fit_page``).
    A ``.svgz`` path is written gzip-compressed.
    The input file is never overwritten unless ``path`` is it and ``allow_overwrite_input``
    is True (otherwise ``SvgError("refusing to overwrite the input ...")``). Write failures
    become ``SvgError``.
    """
    path = Path(path)
    if not allow_overwrite_input:
        refuse_overwrite(path, document.path, error=SvgError, what="input",
                         hint="choose another output file, or pass allow_overwrite_input=True")
    data = save(document, control_points, **options)
    if path.suffix.lower() == ".svgz":  # gzip, as Inkscape writes it (mtime 0: reproducible)
        data = gzip.compress(data, mtime=0)
    try:
        write_atomic(path, data)
    except OSError as err:
        raise SvgError(f"cannot write {path}: {err.strerror or err}") from None
