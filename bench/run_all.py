"""The benchmark table of the README: precompute and drag-update times on real drawings.

    python bench/run_all.py [--json]

Runs ``splineskin bench``'s measurement (splineskin.core.benchmark.run_bench) on the paper's clam, octopus
and seven turtles (from ../shared/paper, skipped when absent), the project's shell sample and a
10,000-curve page of glyph outlines (tools/make_glyph_page.py, generated on first use), with
Shepard (3 handles, as the reference's numbers) and BBW (4 handles). Prints a Markdown table.
Never part of the tests.
"""
from __future__ import annotations

import argparse
import json
import platform
import subprocess
import sys
from pathlib import Path

import splineskin.core  # noqa: F401  (single-threaded BLAS before numpy loads)
from splineskin.core.benchmark import format_table, run_bench
from splineskin.core.rig import load_drawing

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT.parent / "shared" / "paper"


def inputs():
    yield "shell", ROOT / "sample_svgs" / "shell.svg"
    if PAPER.is_dir():
        yield "clam", PAPER / "clam-songrun" / "clam-songrun.svg"
        yield "octopus", PAPER / "octopus" / "bbw" / "alec-octopus-deformation.json"
        yield "seven turtles", PAPER / "turtle-seven-stack" / "before" / "turtles-seven-deformation.json"
    glyphs = ROOT / "bench" / "cache" / "glyphs10k.svg"
    if not glyphs.exists():
        subprocess.run([sys.executable, str(ROOT / "tools" / "make_glyph_page.py"), str(glyphs)],
                       check=True)
    yield "glyphs 10k", glyphs


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--only", help="run only inputs whose label contains this")
    args = ap.parse_args()
    rows = []
    for label, path in inputs():
        if args.only and args.only not in label:
            continue
        doc, _ = load_drawing(str(path))
        for kind, k in (("shepard", 3), ("bbw", 4)):
            rec = run_bench(doc, k, kind)
            rec["file"] = label
            rows.append(rec)
            print(format_table([rec]).splitlines()[-1], flush=True, file=sys.stderr)
    if args.json:
        print(json.dumps(rows, indent=1))
    else:
        print(f"machine: {platform.machine()}, {platform.processor() or 'cpu'}, "
              f"Python {platform.python_version()}")
        print(format_table(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
