"""Adaptive refinement table: tolerance → curves → max error, on the paper's rigs.

    python bench/adaptive_table.py

Uses the reference rigs of the clam (``clam-Our-shepard``, Shepard), the octopus (``octopus/bbw``,
our bounding-region BBW) and the seven turtles (``wobble_4``, Shepard), from ../shared/paper.
"max error" is the refined fit's largest distance to the LBS target (129 samples per curve);
"check" re-measures it against a 1001-sample target computed with the rig's weights.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path


import splineskin.core  # noqa: F401
from splineskin.core.skin2d import adaptive
from splineskin.core import pipeline
from splineskin.core.rig import load_drawing

PAPER = Path(__file__).resolve().parents[2] / "shared" / "paper"
CASES = [
    ("clam", "clam-songrun/clam-Our-shepard/clam-songrun-deformation.json", (4, 2, 1, 0.5, 0.25)),
    ("octopus", "octopus/bbw/alec-octopus-deformation.json", (0.25, 0.1, 0.05)),
    ("seven turtles", "turtle-seven-stack/wobble_4/turtles-seven-deformation.json", (4, 2, 1, 0.5)),
]


def main() -> int:
    if not PAPER.is_dir():
        print(f"needs the paper's cases in {PAPER}")
        return 1
    print("| drawing | tolerance | curves | × input | max error | check (1001 samples) | rounds | time s |")
    print("|---|---|---|---|---|---|---|---|")
    for label, rel, tols in CASES:
        doc, rig = load_drawing(None, str(PAPER / rel))
        d = pipeline.build_from_rig(doc, rig)
        T = rig.transforms()
        plain = d.curve_errors(d.solve(T), T).max()
        print(f"| {label} | — (plain fit) | {d.n_curves} | 1.00 | {plain:.3f} | | | |")
        for tol in tols:
            t0 = time.perf_counter()
            res = adaptive.refine(d, T, max_error=tol)
            dt = time.perf_counter() - t0
            check = res.deformer.operator.curve_errors(res.points, T, samples=1001).max()
            print(f"| {label} | {tol} | {res.curves_after} | {res.curves_after / res.curves_before:.2f} "
                  f"| {res.errors.max():.3f} | {check:.3f} | {res.rounds} | {dt:.2f} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
