"""Pictures stay on the vector art drawn on them: the checkerboard-and-grid case.

    python bench/picture_grid.py [--size PX] [--weights bbw|shepard]

A 256×256 PNG of 8×8 squares placed as an ``<image>``, a vector grid drawn exactly on its
squares' edges, three handles with the right one turned 30° and lifted 40 units
(tools/picture_cases.py). Each row renders with resvg and measures the share of grid pixels
within 2 px of an edge of the rendered picture: the rest input, the export with the picture's
best-fit affine map only (what every export did before pictures could bend) and the export
with the picture warped by the LBS field (:mod:`splineskin.core.svg.picture`). Done when the
warped share is ≥ 95% of the rest share. Prints a Markdown table. Never part of the tests.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))

import picture_cases as cases  # noqa: E402

from splineskin.core import pipeline  # noqa: E402
from splineskin.core.svg import document, picture, writer  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--size", type=int, default=cases.PAGE, help="render size in px")
    ap.add_argument("--weights", default="bbw", choices=("bbw", "shepard"))
    args = ap.parse_args()
    svg = cases.checkerboard_svg()
    doc = document.load(svg)
    H, T = cases.checkerboard_pose()
    d = pipeline.build(doc, H, weights=args.weights)
    X = d.per_spline(d.solve(T))
    t0 = time.perf_counter()
    warped = writer.save(doc, X, pictures=picture.Pictures(d.field.evaluate, T))
    dt = time.perf_counter() - t0
    rows = [("rest input", svg), ("affine map only (before)", writer.save(doc, X)),
            ("warped by the LBS field", warped)]
    rest = cases.grid_share(svg, args.size)
    print(f"checkerboard {cases.BOARD}×{cases.BOARD} px, {cases.SQUARES}×{cases.SQUARES} squares, "
          f"3 handles ({args.weights}), right one turned 30° and lifted 40; render {args.size} px "
          "(resvg)\n")
    print("| export | grid pixels within 2 px of a picture edge | share of the rest's |")
    print("| --- | --- | --- |")
    for name, data in rows:
        share = cases.grid_share(data, args.size)
        print(f"| {name} | {share:.1%} | {share / rest:.1%} |")
    print(f"\nexport with the warp: {dt:.3f} s (first call: includes compiling the raster kernel "
          "unless cached)")


if __name__ == "__main__":
    main()
