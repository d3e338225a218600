"""A test helper: the static SVG an animated SVG shows at frame ``f`` (SVG 1.1 § 19 SMIL, the
subset :mod:`splineskin.core.anim.svganim` writes: ``values`` + ``keyTimes`` at exact key
times, ``animateTransform`` chains with the first replacing and the rest post-multiplied).

It reads the file as XML and knows nothing of how the exporter computed the values, so the
rendering of its result by resvg can be compared with the per-frame export's rendering.
"""
from __future__ import annotations

from xml.etree import ElementTree as ET

import numpy as np

from splineskin.core.geometry import affine

SVG = "{http://www.w3.org/2000/svg}"
ET.register_namespace("", "http://www.w3.org/2000/svg")
ET.register_namespace("xlink", "http://www.w3.org/1999/xlink")


def _at(anim: ET.Element, f: int) -> str:
    vals = anim.get("values").split(";")
    times = [float(t) for t in anim.get("keyTimes").split(";")]
    t = f / (len(times) - 1)          # F frames → F + 1 key times (the last one held)
    i = int(np.argmin(np.abs(np.array(times) - t)))
    assert abs(times[i] - t) < 1e-9, "frame times are key times"
    return vals[i].strip()


def _transform(kind: str, text: str) -> np.ndarray:
    v = [float(x) for x in text.replace(",", " ").split()]
    if kind == "translate":
        return affine.translate(v[0], v[1] if len(v) > 1 else 0.0)
    if kind == "rotate":
        return affine.rotate(v[0])
    if kind == "skewX":
        return affine.skew_x(v[0])
    if kind == "scale":
        return affine.scale(v[0], v[1] if len(v) > 1 else v[0])
    raise AssertionError(kind)


def _remove_keeping_text(parent: ET.Element, child: ET.Element) -> None:
    """Remove ``child``; the text after it (its ``tail``: a text element's characters) stays."""
    if child.tail:
        kids = list(parent)
        i = kids.index(child)
        if i:
            kids[i - 1].tail = (kids[i - 1].tail or "") + child.tail
        else:
            parent.text = (parent.text or "") + child.tail
    parent.remove(child)


def frame(data: bytes, f: int) -> tuple[bytes, dict]:
    """(static SVG bytes of frame ``f``, {tag: number of animations seen})."""
    root = ET.fromstring(data)
    seen: dict = {}
    for el in root.iter():
        anims = [c for c in el if c.tag in (SVG + "animate", SVG + "animateTransform")]
        chains: dict = {}
        for a in anims:
            name = a.get("attributeName")
            seen[a.tag] = seen.get(a.tag, 0) + 1
            if a.tag == SVG + "animate":
                style = el.get("style", "")
                decls = [d for d in style.split(";") if d.strip()]
                if any(d.split(":")[0].strip() == name for d in decls):
                    # a CSS property set in ``style``: the animation overrides it there
                    decls = [d for d in decls if d.split(":")[0].strip() != name]
                    el.set("style", ";".join(decls + [f"{name}:{_at(a, f)}"]))
                else:
                    el.set(name, _at(a, f))
            else:
                M = _transform(a.get("type"), _at(a, f))
                if a.get("additive") == "sum":
                    chains[name] = affine.compose(chains[name], M)
                else:
                    chains[name] = M
            _remove_keeping_text(el, a)
        for name, M in chains.items():
            el.set(name, "matrix({})".format(" ".join(repr(float(x)) for x in affine.to_abcdef(M))))
    return ET.tostring(root), seen
