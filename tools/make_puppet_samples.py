"""Write the puppet-pin samples of sample_svgs/legs.svg and their pictures (docs/PUPPET.md).

    python tools/make_puppet_samples.py

For the swing (the left foot's pin turned 30° about the left hip) and the kick (the left foot
at knee height): ``sample_svgs/legs-{swing,kick}.skin.json`` (``"rotations": "auto"``, every
handle a pin, the solved transforms stored so that a manual replay gives the same pose) and
``docs/images/puppet-{swing,kick}.png``: rest, manual rotations and automatic rotations side by
side, drawn by resvg, pins as dots (hollow: at rest, filled: where they were dragged).
"""
from __future__ import annotations

import io
import sys
from pathlib import Path

import numpy as np
from PIL import Image

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))

from puppet_legs import KICK, LEGS, PINS, SWING, translated  # noqa: E402

from splineskin.core import pipeline  # noqa: E402
from splineskin.core.anim.frames import render_png  # noqa: E402
from splineskin.core.rig import Handle, Rig, save_rig  # noqa: E402
from splineskin.core.svg import document, writer  # noqa: E402

SCALE = 0.75


def with_pins(svg: bytes, rest: np.ndarray, moved: np.ndarray) -> bytes:
    dots = "".join(
        f'<circle cx="{q[0]:.2f}" cy="{q[1]:.2f}" r="7" fill="{"#e63946" if np.any(p != q) else "none"}" '
        f'stroke="#e63946" stroke-width="3"/>' for p, q in zip(rest, moved))
    text = svg.decode("utf-8")
    i = text.rindex("</svg>")
    return (text[:i] + dots + text[i:]).encode("utf-8")


def panel(doc, X, targets) -> Image.Image:
    svg = with_pins(writer.save(doc, X), PINS, targets)
    w, h = round(doc.width * SCALE), round(doc.height * SCALE)
    return Image.open(io.BytesIO(render_png(svg, w, h))).convert("RGBA")


def main() -> int:
    doc = document.load(str(LEGS))
    d = pipeline.build(doc, PINS, weights="bbw")
    pp = d.puppet()
    for name, target in (("swing", SWING), ("kick", KICK)):
        targets = np.vstack([PINS[:-1], target])
        T = pp.solve(targets)
        rig = Rig(handles=[Handle(p.copy(), t.copy(), "pin") for p, t in zip(PINS, T)],
                  weights={"kind": "bbw", "region": "shape"}, rotations="auto",
                  source={"name": LEGS.name, "sha256": doc.sha256})
        save_rig(rig, ROOT / "sample_svgs" / f"legs-{name}.skin.json")
        manual = d.solve(translated(PINS, 3, target))
        panels = [panel(doc, d.rest, PINS), panel(doc, manual, targets),
                  panel(doc, d.solve(T), targets)]
        sheet = Image.new("RGBA", (sum(p.width for p in panels), panels[0].height), "white")
        x = 0
        for p in panels:
            sheet.alpha_composite(p, (x, 0))
            x += p.width
        out = ROOT / "docs" / "images" / f"puppet-{name}.png"
        sheet.convert("RGB").save(out, optimize=True)
        print(f"wrote {out.relative_to(ROOT)} and sample_svgs/legs-{name}.skin.json")
    return 0


if __name__ == "__main__":
    sys.exit(main())
