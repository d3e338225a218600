"""Animated SVG: the input file with SMIL animations of what the deformation changes.

Every frame is written by the splice writer in its *stable* mode
(:func:`splineskin.core.svg.writer.plan_edits`): each element with geometry is rewritten and
each paint copy (gradient, pattern, filter, clip path, mask, expanded clone) is its own
element's, so all frames give edits at the same byte ranges holding the same elements — only
attribute values differ. Each edit is then written once, as frame 0 wrote it, with animations
of the attributes that change, as children of the element they animate:

- ``d`` → ``<animate attributeName="d" values="…;…" keyTimes="…"/>`` (one per deformed path;
  every frame has the same commands, so players interpolate between frames);
- ``transform`` / ``gradientTransform`` / ``patternTransform`` (text, images and kept clones
  placed by their local map, gradient and pattern copies following the art) → four
  ``<animateTransform>`` (translate, rotate, skewX, scale; the rotation unwrapped so it never
  spins back), the first replacing the attribute, the others ``additive="sum"``;
- properties in ``style`` (scaled ``stroke-width``, dashes) → ``<animate attributeName="stroke-width">``
  (an animation overrides the ``style`` attribute, SVG 1.1 § 19.2.9);
- other attributes (filter radii, the page's ``viewBox``) → ``<animate>``, discrete when the
  values are not numbers.

Timing: frame ``f`` is at ``f / fps`` seconds, the last frame lasts one frame, then it loops
(``repeatCount="indefinite"``). The static attributes are frame 0's, so a renderer without
animation (resvg, Inkscape) draws frame 0.
"""
from __future__ import annotations

import re

import numpy as np

from splineskin.core import limits
from splineskin.core.errors import SvgError
from splineskin.core.geometry import affine
from splineskin.core.svg import tags as svgtags, writer as svgwriter
from splineskin.core.svg.document import Document
from splineskin.core.svg.numbers import format_number
from splineskin.core.svg.style import parse_declarations
from splineskin.core.svg.transform import parse_transform
from splineskin.core.svg.xmltree import TOKEN_RE

#: Attributes that hold a transform list (animated with ``<animateTransform>``).
TRANSFORM_ATTRIBUTES = ("transform", "gradientTransform", "patternTransform")

_ATTR_RE = re.compile(rb"""([^\s=/>]+)\s*=\s*("[^"]*"|'[^']*')""")
_NUMBERS_ONLY = re.compile(r"^[\s,0-9eE+\-.]*$")


class Timing:
    """When each of ``frames`` frames shows at ``fps``: the shared SMIL timing attributes."""

    def __init__(self, frames: int, fps: float):
        self.frames, self.fps = frames, fps
        times = [f / frames for f in range(frames)] + [1.0]
        self.attrs = (f'dur="{format_number(frames / fps)}s" repeatCount="indefinite" '
                      f'keyTimes="{";".join(format_number(t) for t in times)}"')

    def values(self, per_frame: list[str]) -> str:
        """The ``values`` list: one per frame and the last again (it holds to the loop's end)."""
        return ";".join(per_frame + per_frame[-1:])


def animated_svg(doc: Document, frames, fps: float, *, scale_strokes: bool = True,
                 expand_clones: bool = True, fit_page: bool = False) -> bytes:
    """The animated SVG bytes of ``doc`` deformed to ``frames``.

    ``frames``: (F,S,4,2) control points of every frame (all splines concatenated, document
    coordinates), or a list of F per-spline lists (adaptive refinement: the same curve counts in
    every frame). ``fit_page`` grows the page to hold every frame. Raises SvgError.
    """
    frames = list(frames)
    if not frames:
        raise SvgError("an animation needs at least one frame")
    if not fps > 0:
        raise SvgError(f"fps must be positive, got {fps}")
    options = {"scale_strokes": scale_strokes, "expand_clones": expand_clones}
    box = _union_box(doc, frames) if fit_page else None
    per_frame = [svgwriter.plan_edits(doc, X, fit_page=fit_page, page_box=box, stable=True,
                                      **options) for X in frames]
    first = per_frame[0]
    for f, edits in enumerate(per_frame[1:], 1):
        if [(a, b) for a, b, _ in edits] != [(a, b) for a, b, _ in first]:
            raise SvgError(f"frame {f} changes other parts of the file than frame 0 "
                           "(the drawing's structure must be the same in every frame)")
    if len(frames) == 1:
        return svgtags.splice(doc.source, first)
    timing = Timing(len(frames), fps)
    merged = [(a, b, animate_fragment([edits[n][2] for edits in per_frame], timing))
              for n, (a, b, _) in enumerate(first)]
    return svgtags.splice(doc.source, merged)


def _union_box(doc: Document, frames) -> tuple[float, float, float, float] | None:
    boxes = [svgwriter.drawn_box(doc, svgwriter.split_points(doc, X)) for X in frames]
    boxes = [b for b in boxes if b is not None]
    if not boxes:
        return None
    b = np.array(boxes)
    return (float(b[:, 0].min()), float(b[:, 1].min()), float(b[:, 2].max()), float(b[:, 3].max()))


# -- one edit over all frames -----------------------------------------------------------------
def _start_tags(fragment: bytes) -> list[re.Match]:
    """The start tags (self-closing too) of an XML fragment, comments and CDATA skipped."""
    return [m for m in TOKEN_RE.finditer(fragment) if m.group(2) and not m.group(1)]


def animate_fragment(fragments: list[bytes], timing: Timing) -> bytes:
    """Frame 0's fragment with animations of every attribute that differs between frames.

    ``fragments``: the same edit (a start tag, or inserted elements) written for each frame.
    """
    tags = [_start_tags(fr) for fr in fragments]
    first = tags[0]
    for f, t in enumerate(tags[1:], 1):
        if [m.group(2) for m in t] != [m.group(2) for m in first]:
            raise SvgError(f"frame {f} writes other elements than frame 0")
    out, pos = [], 0
    src = fragments[0]
    for n, m in enumerate(first):
        attrs = [_attributes(t[n].group(3)) for t in tags]
        children = _animations(attrs, timing)
        if not children:
            continue
        out.append(src[pos:m.start()])
        name = m.group(2)
        head = src[m.start():m.end()]
        if m.group(4):   # self-closing: open it, animate, close it
            body = head[:head.rindex(b"/")].rstrip()
            out.append(body + b">" + children + b"</" + name + b">")
        else:
            out.append(head + children)
        pos = m.end()
    out.append(src[pos:])
    return b"".join(out)


def _attributes(text: bytes) -> dict[str, str]:
    """Attribute name → value (unescaped) of a start tag's attribute text."""
    return {m.group(1).decode("utf-8"): svgtags.unescape_attribute(m.group(2)[1:-1].decode("utf-8"))
            for m in _ATTR_RE.finditer(text)}


def _animations(attrs: list[dict[str, str]], timing: Timing) -> bytes:
    """The animation elements for the attributes of one element over all frames."""
    names = list(attrs[0])
    if any(list(a) != names for a in attrs[1:]):
        raise SvgError("an element has other attributes in some frames")
    pieces = []
    for name in names:
        vals = [a[name] for a in attrs]
        if all(v == vals[0] for v in vals):
            continue
        if name == "style":
            pieces += _style_animations(vals, timing)
        elif name in TRANSFORM_ATTRIBUTES:
            pieces.append(_transform_animation(name, vals, timing))
        else:
            pieces.append(_animate(name, vals, timing))
    return "".join(pieces).encode("utf-8")


def _animate(name: str, vals: list[str], timing: Timing) -> str:
    numeric = all(_NUMBERS_ONLY.match(v) for v in vals) or name == "d"
    if any(";" in v for v in vals):
        raise SvgError(f"cannot animate {name}: a value holds ';'")
    mode = "linear" if numeric else "discrete"
    text = svgtags.escape_attribute(timing.values(vals)).decode("utf-8")
    limits.check_attribute(len(text.encode("utf-8")), f"cannot animate {name}: its values over "
                           f"{len(vals)} frames")
    return (f'<animate attributeName="{name}" calcMode="{mode}" values="{text}" '
            f'{timing.attrs}/>')


def _style_animations(vals: list[str], timing: Timing) -> list[str]:
    decls = [{**parse_declarations(v)[0], **parse_declarations(v)[1]} for v in vals]
    out = []
    for prop in decls[0]:
        per = [d.get(prop) for d in decls]
        if any(p is None for p in per):
            raise SvgError(f"the style property {prop} is missing in some frames")
        if not all(p == per[0] for p in per):
            out.append(_animate(prop, per, timing))
    return out


def _transform_animation(name: str, vals: list[str], timing: Timing) -> str:
    """Four ``<animateTransform>``: translate · rotate · skewX · scale, the rotation unwrapped."""
    M = np.array([parse_transform(v) for v in vals])                 # (F,2,3)
    theta, sx, sy, kappa = affine.decompose(M)
    if not all(np.isfinite(v).all() for v in (theta, sx, sy, kappa)):
        raise SvgError(f"cannot animate {name}: in some frame the map is singular or not "
                       "finite, so it has no rotation, skew and scale to interpolate")
    parts = {
        "translate": [f"{format_number(e)},{format_number(f)}" for e, f in M[:, :, 2]],
        "rotate": [format_number(a) for a in np.degrees(np.unwrap(theta))],
        "skewX": [format_number(a) for a in np.degrees(np.arctan(kappa))],
        "scale": [f"{format_number(x)},{format_number(y)}" for x, y in zip(sx, sy)],
    }
    out = []
    for n, (kind, per) in enumerate(parts.items()):
        additive = "replace" if n == 0 else "sum"
        out.append(f'<animateTransform attributeName="{name}" type="{kind}" additive="{additive}" '
                   f'calcMode="linear" values="{timing.values(per)}" {timing.attrs}/>')
    return "".join(out)
