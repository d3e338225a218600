"""What a Lottie export of a drawing leaves out, announced when it is written (issue 26).

Lottie shape layers have no text, clips, masks, patterns, filters, markers, and only
circular, padded gradients (:mod:`splineskin.core.anim.lottie`, "Dropped"; pictures are image
layers, :mod:`splineskin.core.anim.lottieimages`, which warns of each picture it cannot read
when the animation is made). :func:`dropped`
lists one line per kind the drawing uses — what the editor shows — and
:func:`warn_dropped` gives each as a :class:`LottieDropWarning` (a
:class:`~splineskin.core.errors.SplineSkinWarning`: the CLI prints each as
``splineskin: warning: …``). Cost: one pass over the elements and their paint.

Example
-------
>>> from splineskin.core.svg.document import load
>>> doc = load(b'<svg xmlns="http://www.w3.org/2000/svg"><path d="M0 0H9V9Z"/>'
...            b'<text x="1" y="5">hi</text></svg>')
>>> dropped(doc)
['the Lottie export leaves out text (1 element)']
"""
from __future__ import annotations

import re
import warnings
from collections import Counter

import numpy as np

from splineskin.core.errors import SplineSkinWarning
from splineskin.core.geometry import affine, bezier
from splineskin.core.svg.document import Document, ElementRef
from splineskin.core.svg.paint import Gradient, GradientResolver, resolve_paint

#: The kinds, in the order they are announced: key → what is left out.
KINDS = {
    "text": "text", "foreignObject": "foreignObject content",
    "clip": "clip paths", "mask": "masks", "pattern": "patterns", "filter": "filters",
    "marker": "markers", "elliptical": "elliptical radial gradients (drawn circular)",
    "spread": "reflected or repeated gradients (drawn padded)",
}
_URL_RE = re.compile(r"^\s*url\(\s*['\"]?#([^)'\"]+)")
_MARKERS = ("marker-start", "marker-mid", "marker-end", "marker")


class LottieDropWarning(SplineSkinWarning):
    """A kind of content the Lottie export leaves out (one warning per kind)."""


def dropped(doc: Document) -> list[str]:
    """One line per kind of content of ``doc`` that a Lottie export leaves out or draws
    otherwise, with how many elements use it; [] when it draws everything."""
    counts: Counter = Counter()
    for owner in doc.owners:
        if owner.kind == "proxy" and owner.node.tag.rsplit("}", 1)[-1] != "image":
            counts[owner.node.tag.rsplit("}", 1)[-1]] += 1
        elif owner.kind in ("clip", "mask"):
            counts[owner.kind] += 1
    gradients = GradientResolver(doc.root)
    servers = {n.get("id"): n.tag.rsplit("}", 1)[-1] for n in doc.root.iter()
               if isinstance(n.tag, str) and n.get("id")} if doc.root is not None else {}
    for ref in doc.elements:
        if ref.role in ("art", "clone") and not ref.hidden:
            counts.update(_paint_drops(doc, ref, gradients, servers))
    counts["filter"] += sum(1 for n in (doc.root.iter() if doc.root is not None else ())
                            if isinstance(n.tag, str) and _uses_filter(n))
    out = []
    for key, what in KINDS.items():
        if counts[key]:
            n = counts[key]
            out.append(f"the Lottie export leaves out {what} ({n} element{'s' * (n != 1)})")
    return out


def warn_dropped(doc: Document) -> list[str]:
    """:func:`dropped`, each line also warned as a :class:`LottieDropWarning`; the lines."""
    lines = dropped(doc)
    for line in lines:
        warnings.warn(line, LottieDropWarning, stacklevel=2)
    return lines


def _paint_drops(doc: Document, ref: ElementRef, gradients: GradientResolver,
                 servers: dict) -> list[str]:
    out = []
    if any(_URL_RE.match(ref.style.get(m, "") or "") for m in _MARKERS):
        out.append("marker")
    paint = resolve_paint(ref.style, gradients)
    for prop, value in (("fill", paint.fill), ("stroke", paint.stroke)):
        m = _URL_RE.match(ref.style.get(prop, "") or "")
        if m and servers.get(m.group(1)) == "pattern":
            out.append("pattern")
        if isinstance(value, Gradient):
            if value.spread != "pad":
                out.append("spread")
            if value.kind == "radial" and _elliptical(doc, ref, value):
                out.append("elliptical")
    return out


def _elliptical(doc: Document, ref: ElementRef, g: Gradient) -> bool:
    """Whether radial gradient ``g`` paints ellipses on ``ref`` at rest: its transform, the
    bounding box (in bounding-box units) and the element's CTM are not a similarity."""
    M = affine.compose(ref.ctm, g.transform)
    if g.bounding_box_units:
        rest = np.concatenate([doc.splines[ref.first_spline + j].points
                               for j in range(len(ref.subpaths))])
        if affine.is_singular(ref.ctm):
            return False
        x0, y0, x1, y1 = bezier.tight_bbox(affine.apply(affine.invert(ref.ctm), rest))
        M = affine.compose(M, affine.matrix(x1 - x0, 0.0, 0.0, y1 - y0, 0.0, 0.0))
    s = np.linalg.svd(np.asarray(M)[:, :2], compute_uv=False)
    return bool(s[0] > 0 and s[1] < (1 - 1e-6) * s[0])


def _uses_filter(node) -> bool:
    """Whether an element refers to a filter (attribute or ``style``)."""
    if _URL_RE.match(node.get("filter", "") or ""):
        return True
    return bool(re.search(r"(^|;)\s*filter\s*:\s*url\(", node.get("style", "") or ""))
