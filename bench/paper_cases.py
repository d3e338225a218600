"""The paper's reference rigs replayed and measured against the reference's saved outputs.

    .venv/bin/python bench/paper_cases.py [--region shape|rectangle] [--kind bbw|shepard|all]

For every ``*-deformation.json`` under ``../shared/paper`` that has a saved output beside it
(``<name>.svg``), run the rig as ``splineskin deform --rig …`` does (core.cli.skin.load_drawing →
core.pipeline.deform) and print a Markdown table: case, weights, the largest per-path symmetric
Hausdorff distance to the reference's output (core.geometry.compare.hausdorff, the reference's
"paths" paired in order) and that distance as a percentage of the input drawing's diagonal.
``--region`` overrides the region of BBW rigs (default: what the rig says, i.e. the shape region).
Never part of the tests; needs ../shared/paper.
"""
from __future__ import annotations

import argparse
import sys
import time
import warnings
from pathlib import Path

import numpy as np

import splineskin.core  # noqa: F401  (single-threaded BLAS before numpy loads)
from splineskin.core import pipeline
from splineskin.core.cli.skin import load_drawing
from splineskin.core.errors import SplineSkinError, SplineSkinWarning
from splineskin.core.geometry import compare
from splineskin.core.svg import document as svgdoc

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT.parent / "shared" / "paper"


def cases(kind: str):
    """(case name, rig path, reference output path) of every rig with a saved output."""
    for rig_path in sorted(PAPER.rglob("*-deformation.json")):
        out = rig_path.with_name(rig_path.name[:-len("-deformation.json")] + ".svg")
        if not out.exists():
            continue
        text = rig_path.read_text(encoding="utf-8")
        is_bbw = '"weightFunction": "bbw"' in text or '"weightFunction":"bbw"' in text \
            or '"weightFunction"' not in text
        if kind != "all" and (kind == "bbw") != is_bbw:
            continue
        name = str(rig_path.parent.relative_to(PAPER))
        if len(list(rig_path.parent.glob("*-deformation.json"))) > 1:
            name += "/" + rig_path.name[:-len("-deformation.json")]
        yield name, rig_path, out


def measure(rig_path: Path, out_path: Path, region: str | None) -> tuple[str, float, float, float]:
    """(weight kind, max distance, % of diagonal, seconds) of one case."""
    doc, rig = load_drawing(None, str(rig_path))
    if not rig.handles:
        raise SplineSkinError("the rig has no handles")
    if region is not None:
        rig.weights = {**rig.weights, "region": region}
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SplineSkinWarning)
        per_spline = pipeline.deform(doc, rig)
    dt = time.perf_counter() - t0
    ref = svgdoc.load(out_path)
    ours, theirs = pipeline.reference_path_splines(doc), pipeline.reference_path_splines(ref)
    if len(ours) != len(theirs):
        raise SplineSkinError(f"{len(ours)} paths here, {len(theirs)} in the reference output")
    dist = max(compare.hausdorff(per_spline[a], ref.splines[b].points) for a, b in zip(ours, theirs))
    box = doc.bbox()
    diag = float(np.hypot(*(box[2:] - box[:2])))
    return rig.weight_kind, dist, 100.0 * dist / diag, dt


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--region", choices=("shape", "rectangle"), help="override the BBW region")
    ap.add_argument("--kind", choices=("bbw", "shepard", "all"), default="all")
    args = ap.parse_args(argv)
    if not PAPER.is_dir():
        print(f"{PAPER} is absent: nothing to measure", file=sys.stderr)
        return 1
    print(f"region: {args.region or 'as the rig says'}\n")
    print("| case | weights | distance | % of diagonal | s |")
    print("|---|---|---|---|---|")
    for name, rig_path, out in cases(args.kind):
        try:
            kind, dist, pct, dt = measure(rig_path, out, args.region)
        except SplineSkinError as err:
            print(f"| {name} | — | failed: {err} | | |")
            continue
        print(f"| {name} | {kind} | {dist:.3f} | {pct:.2f}% | {dt:.2f} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
