"""3D benchmark table: the creature cage (4,058 control vertices), 6 handles, per level/weights.

    .venv/bin/python bench/bench3d.py [--updates 2000]

Prints a markdown table (the one in docs/3D.md) from :func:`splineskin.core.benchmark.bench3d`; the paper's
C++ row (rabbit, 4,139 control vertices) is printed beside it for reference.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

from splineskin.core.benchmark import bench3d  # noqa: E402
from splineskin.core.surface.obj import load_obj  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cage", default=str(ROOT / "resources" / "cages" / "creature.obj"))
    ap.add_argument("--handles", type=int, default=6)
    ap.add_argument("--updates", type=int, default=2000)
    args = ap.parse_args()
    cage = load_obj(args.cage)
    print("| cage | control vertices | handles | levels | samples | weights | weights s | "
          "precompute s (refine / masks / K / factorise / X_j) | update ms |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for weights, levels in (("bbw", 1), ("bbw", 2), ("shepard", 2), ("shepard", 3)):
        r = bench3d(cage, args.handles, levels=levels, weights=weights, updates=args.updates)
        parts = " / ".join(f"{r[k]:.3f}" for k in ("refine_s", "limit_masks_s", "assemble_K_s",
                                                    "factorise_s", "X_j_s"))
        print(f"| {Path(args.cage).stem} | {r['control_vertices']:,} | {r['handles']} | {levels} |"
              f" {r['samples']:,} | {weights} | {r['weights_s']:.2f} | {r['precompute_s']:.2f} "
              f"({parts}) | {r['update_ms']:.3f} |")
    print("| rabbit (paper, C++) | 4,139 | — | — | — | — | — | 9 | 0.2 |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
