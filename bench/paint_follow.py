"""Pixel agreement of "paint follows the deformation" on the feature samples and real icons.

    python bench/paint_follow.py [--icons DIR] [--limit N] [--size PX]

For each drawing, one similarity (30° about the page centre, scale 0.8, a shift) moves every
curve; the export (``svgwriter.save``) and the input wrapped in ``<g transform=…>`` are both
rendered by resvg (an independent renderer) and compared: the share of pixels whose colour
differs by at most 24/255 per channel. "paint left behind" is the same export with gradients, patterns,
strokes and filters left as they were (clips, masks, clones and text still follow), for contrast. Prints a Markdown table. Real icons
default to the Debian gartoon theme (``apt-get install gnome-icon-theme-gartoon``), skipped
when absent. Never part of the tests.
"""
from __future__ import annotations

import argparse
import io
import re
import sys
from pathlib import Path

import numpy as np

from splineskin.core.errors import SplineSkinError
from splineskin.core.geometry import affine
from splineskin.core.svg import document as svgdoc
from splineskin.core.svg import follow
from splineskin.core.svg import writer as svgwriter

ROOT = Path(__file__).resolve().parents[1]
ICONS = Path("/usr/share/icons/gartoon/scalable")


def render(data: bytes, size: int) -> np.ndarray:
    import resvg_py
    from PIL import Image

    # dpi=96: resvg-py's default 0 makes every pt/mm/cm/in length 0
    png = resvg_py.svg_to_bytes(svg_string=data.decode("utf-8"), width=size,
                                background="#ffffff", dpi=96)
    return np.asarray(Image.open(io.BytesIO(bytes(png))).convert("RGB")).astype(np.int16)


def wrapped(source: bytes, T: np.ndarray) -> bytes:
    text = source.decode("utf-8")
    m = re.search(r"<(?:\w+:)?svg\b[^>]*>", text)
    end = text.rindex("</")
    if text[m.end() - 2] == "/":
        raise ValueError("empty root")
    a, b, c, d, e, f = affine.to_abcdef(T)
    return (text[:m.end()] + f'<g transform="matrix({a} {b} {c} {d} {e} {f})">'
            + text[m.end():end] + "</g>" + text[end:]).encode("utf-8")


class _Inert(follow.PaintFollower):
    """The writer before paint followed: geometry only."""

    def edit(self, style, L, rest_bbox):
        return follow.FollowEdit()


def agreement(a: np.ndarray, b: np.ndarray) -> float:
    return float((np.abs(a - b).max(axis=-1) <= 24).mean())


def measure(path: Path, size: int) -> dict | None:
    try:
        doc = svgdoc.load(path)
        render(doc.source, size)
    except (SplineSkinError, ValueError):   # we or resvg refuse the input itself
        return None
    cx, cy = doc.width / 2, doc.height / 2
    T = affine.compose(affine.translate(cx + 0.05 * doc.width, cy),
                       affine.compose(affine.rotate(30), affine.compose(
                           affine.scale(0.8), affine.translate(-cx, -cy))))
    # the map acts in document (root user) space: conjugate by the root's viewBox map
    X = affine.apply(affine.compose(affine.invert(doc.viewbox_transform),
                                    affine.compose(T, doc.viewbox_transform)), doc.rest_points())
    out = svgwriter.save(doc, X)
    want = render(wrapped(doc.source, affine.compose(affine.invert(doc.viewbox_transform),
                                                     affine.compose(T, doc.viewbox_transform))), size)
    got = render(out, size)
    orig = follow.PaintFollower
    try:
        follow.PaintFollower = _Inert
        plain = render(svgwriter.save(doc, X), size)
    finally:
        follow.PaintFollower = orig
    return {"file": path.name, "curves": doc.curve_count(), "follow": agreement(got, want),
            "paint left behind": agreement(plain, want)}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--icons", default=str(ICONS))
    ap.add_argument("--limit", type=int, default=60)
    ap.add_argument("--size", type=int, default=256)
    args = ap.parse_args()
    rows = []
    for path in sorted((ROOT / "sample_svgs" / "paint").glob("*.svg")):
        rows.append(("feature", measure(path, args.size)))
    icons = sorted(p for p in Path(args.icons).rglob("*.svg")
                   if b"Gradient" in p.read_bytes()) if Path(args.icons).is_dir() else []
    for path in icons[: args.limit]:
        rows.append(("icon", measure(path, args.size)))
    print("| kind | file | curves | follow | paint left behind |")
    print("|---|---|---|---|---|")
    for kind, r in rows:
        if r is None:
            continue
        print(f"| {kind} | {r['file']} | {r['curves']} | {100 * r['follow']:.2f}% | "
              f"{100 * r['paint left behind']:.2f}% |")
    icon = [r for k, r in rows if k == "icon" and r]
    if icon:
        f = np.array([r["follow"] for r in icon])
        print(f"\nicons: {len(icon)}, median {100 * np.median(f):.2f}%, min {100 * f.min():.2f}%, "
              f"≥ 99.5%: {int((f >= 0.995).sum())}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
