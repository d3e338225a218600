"""The splice writer: deformed splines back into the original SVG bytes.

:func:`save` / :func:`export` write each spline back into its own element, in the element's
local coordinates (inverse CTM; cubics are affine-invariant, so this is exact). Writing is a
byte splice of the original file: only the start tag (and, for a shape turned into a path, the
end tag) of elements whose control points changed is rewritten, so comments, DOCTYPE,
whitespace, namespaces and their prefixes, text, gradients, metadata stay byte-for-byte — and
an identity export is the input file itself. A shape rewritten as a path loses its
:data:`GEOMETRY_ATTRIBUTES`.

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

import os
import re
from pathlib import Path

import numpy as np

from splineskin.core.errors import SvgError
from splineskin.core.fileio import write_atomic
from splineskin.core.geometry import affine
from splineskin.core.svg import pathdata
from splineskin.core.svg.document import Document, ElementRef

#: Attributes a shape loses when it is rewritten as a path.
GEOMETRY_ATTRIBUTES = frozenset({"x", "y", "width", "height", "rx", "ry", "cx", "cy", "r",
                                 "points", "x1", "y1", "x2", "y2"})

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


def _rewrite_element(doc: Document, ref: ElementRef, d: str) -> list[tuple[int, int, bytes]]:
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
    if to_path:
        for m in attrs:
            if m.group(2) == b"style":
                style_value = m.group(4)[1:-1]
        new_style = _inline_tag_rules(doc, ref, style_value)
    for m in attrs:
        attr = m.group(2)
        if to_path and attr.decode("utf-8", "replace") in GEOMETRY_ATTRIBUTES:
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


def save(document: Document, control_points) -> bytes:
    """The SVG bytes of ``document`` with its splines replaced by ``control_points``.

    Parameters
    ----------
    document : Document
    control_points : (S,4,2) array or list of (s_i,4,2) arrays
        New control points in document user coordinates, all splines concatenated in
        document order, or one array per spline; per-spline curve counts may differ from
        the loaded ones (adaptive refinement splits curves).

    Returns
    -------
    bytes
        The original file with only changed elements rewritten (as ``path`` with new ``d``;
        shapes drop their geometry attributes, keep everything else). Unchanged input gives
        the input bytes exactly.

    Raises
    ------
    ValueError
        Wrong shapes or non-finite values.
    SvgError
        A changed element has a singular CTM.
    """
    per = _per_spline(document, control_points)
    edits: list[tuple[int, int, bytes]] = []
    for ref in document.elements:
        first, count = ref.first_spline, len(ref.subpaths)
        idx = range(first, first + count)
        if all(per[i].shape == document.splines[i].points.shape
               and np.array_equal(per[i], document.splines[i].points) for i in idx):
            continue
        if affine.is_singular(ref.ctm):
            raise SvgError(f"cannot write {ref.label} of {document.name}: its transform is "
                           f"singular (det={affine.determinant(ref.ctm):g}), so deformed "
                           "points have no local coordinates")
        inv = affine.invert(ref.ctm)
        subs = [(affine.apply(inv, per[i]), document.splines[i].closepath) for i in idx]
        d = pathdata.format_path(subs)
        edits.extend(_rewrite_element(document, ref, d))
    if not edits:
        return document.source
    edits.sort()
    out = []
    pos = 0
    src = document.source
    for a, b_, text in edits:
        out.append(src[pos:a])
        out.append(text)
        pos = b_
    out.append(src[pos:])
    return b"".join(out)


def export(document: Document, control_points, path, *, allow_overwrite_input: bool = False
           ) -> None:
    """:func:`save`, then write the result to ``path`` atomically
    (:func:`splineskin.core.fileio.write_atomic`).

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
