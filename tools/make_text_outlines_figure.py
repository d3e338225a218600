"""docs/images/text-outlines.png: sample_svgs/paint/text.svg at rest, bent with its text as
text (one affine map: straight words) and bent with ``--text-to-paths`` (the words bend).

    python tools/make_text_outlines_figure.py [OUT.png]

Also prints how alike the outlines at identity render to the text (resvg lays the text out
itself): the share of pixels within 24 levels, on the page and on the inked pixels.
"""
from __future__ import annotations

import io
import sys
from pathlib import Path

import numpy as np
import resvg_py
from PIL import Image, ImageDraw

from splineskin.core import pipeline
from splineskin.core.rig import Handle, Rig
from splineskin.core.svg import document, outlines, writer

ROOT = Path(__file__).resolve().parents[1]
SAMPLE = ROOT / "sample_svgs" / "paint" / "text.svg"
SIZE = 320


def render(data: bytes, size: int = SIZE) -> np.ndarray:
    png = resvg_py.svg_to_bytes(svg_string=data.decode("utf-8"), width=size, height=size,
                                background="#ffffff", dpi=96)
    return np.asarray(Image.open(io.BytesIO(bytes(png))).convert("RGB"))


def agreement(a: np.ndarray, b: np.ndarray, tolerance: int = 24) -> tuple[float, float]:
    """(share of all pixels, share of inked pixels) whose channels differ by ≤ tolerance."""
    close = np.abs(a.astype(int) - b.astype(int)).max(-1) <= tolerance
    ink = (a.min(-1) < 250) | (b.min(-1) < 250)
    return float(close.mean()), float(close[ink].mean())


def _turn(degrees: float, centre, shift=(0.0, 0.0)) -> np.ndarray:
    """The (2,3) map turning by ``degrees`` about ``centre``, then moving by ``shift``."""
    t = np.deg2rad(degrees)
    m = np.array([[np.cos(t), -np.sin(t), 0.0], [np.sin(t), np.cos(t), 0.0]])
    m[:, 2] = np.asarray(centre) - m[:, :2] @ centre + shift
    return m


def bend_rig() -> Rig:
    """Three handles across the word: the middle one lowered, the outer ones turned up (a
    smile)."""
    left, mid, right = np.array([45.0, 100.0]), np.array([100.0, 100.0]), np.array([155.0, 100.0])
    return Rig(handles=[Handle(left, _turn(-25.0, left, (4.0, -8.0))),
                        Handle(mid, _turn(0.0, mid, (0.0, 10.0))),
                        Handle(right, _turn(25.0, right, (-4.0, -8.0)))])


def main(argv: list[str]) -> int:
    out = Path(argv[0]) if argv else ROOT / "docs" / "images" / "text-outlines.png"
    data = SAMPLE.read_bytes()
    outlined = outlines.load(SAMPLE)
    rest = writer.save(outlined, outlined.rest_points())
    page, ink = agreement(render(data), render(rest))
    print(f"identity: {page:.2%} of pixels alike, {ink:.2%} of inked pixels (24 levels)")
    plain = document.load(SAMPLE)
    rig = bend_rig()
    bent_text = writer.save(plain, pipeline.deform(plain, rig))
    bent_outlines = writer.save(outlined, pipeline.deform(outlined, rig))
    panels = [("at rest", data), ("bent: text stays text", bent_text),
              ("bent: --text-to-paths", bent_outlines)]
    figure = Image.new("RGB", (SIZE * len(panels), SIZE + 24), "white")
    draw = ImageDraw.Draw(figure)
    for i, (title, svg) in enumerate(panels):
        figure.paste(Image.fromarray(render(svg)), (i * SIZE, 24))
        draw.text((i * SIZE + 10, 6), title, fill="black")
    figure.save(out)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
