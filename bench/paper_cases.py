"""The paper's reference rigs replayed and measured against the reference's saved outputs.

    .venv/bin/python bench/paper_cases.py [--region shape|rectangle] [--kind bbw|shepard|all]

For every ``*-deformation.json`` under ``../shared/paper`` that has a saved output beside it
(``<name>.svg``), run the rig as ``splineskin deform --rig …`` does (core.cli.skin.load_drawing →
splineskin.core.pipeline.deform) and print a Markdown table: case, weights, the largest per-path symmetric
Hausdorff distance to the reference's output (core.geometry.compare.hausdorff, the reference's
"paths" paired in order) and that distance as a percentage of the input drawing's diagonal.
``--region`` overrides the region of BBW rigs (default: what the rig says, i.e. the shape region).
A path the reference itself got wrong (a closed path of a single cubic, whose start it collapses
to (0,0): octopus path 1, ../shared/paper/README.md) is left out of the distance and counted in
the last column.

``--separation`` prints instead how well the weights respect gaps, on both regions: the largest
weight of the lower-lip handle along the upper lip's outline on the paper's clam (one handle on
each lip), and of the left-foot handle along the right leg's outline on sample_svgs/legs.svg.
Never part of the tests; needs ../shared/paper (the legs alone do not).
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
from splineskin.core.rig import load_drawing, reference_path_splines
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


def measure(rig_path: Path, out_path: Path, region: str | None, expand: float | None = None
            ) -> tuple[str, float, float, float, int]:
    """(weight kind, max distance, % of diagonal, seconds, paths left out) of one case."""
    doc, rig = load_drawing(None, str(rig_path))
    if not rig.handles:
        raise SplineSkinError("the rig has no handles")
    if region is not None:
        rig.weights = {**rig.weights, "region": region}
    if expand is not None:
        rig.weights = {**rig.weights, "expand": expand}
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SplineSkinWarning)
        per_spline = pipeline.deform(doc, rig)
    dt = time.perf_counter() - t0
    ref = svgdoc.load(out_path)
    ours, theirs = reference_path_splines(doc), reference_path_splines(ref)
    if len(ours) != len(theirs):
        raise SplineSkinError(f"{len(ours)} paths here, {len(theirs)} in the reference output")
    faulty = [a for a in ours if doc.splines[a].closed and len(doc.splines[a].points) == 1]
    dist = max(compare.hausdorff(per_spline[a], ref.splines[b].points)
               for a, b in zip(ours, theirs) if a not in faulty)
    box = doc.bbox()
    diag = float(np.hypot(*(box[2:] - box[:2])))
    return rig.weight_kind, dist, 100.0 * dist / diag, dt, len(faulty)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--region", choices=("shape", "rectangle"), help="override the BBW region")
    ap.add_argument("--kind", choices=("bbw", "shepard", "all"), default="all")
    ap.add_argument("--expand", type=float, help="override the shape region's margin")
    ap.add_argument("--only", help="cases whose name contains this text")
    ap.add_argument("--separation", action="store_true", help="the lip and leg weight figures")
    args = ap.parse_args(argv)
    if args.separation:
        return separation()
    if not PAPER.is_dir():
        print(f"{PAPER} is absent: nothing to measure", file=sys.stderr)
        return 1
    print(f"region: {args.region or 'as the rig says'}\n")
    print("| case | weights | distance | % of diagonal | s | paths left out |")
    print("|---|---|---|---|---|---|")
    for name, rig_path, out in cases(args.kind):
        if args.only and args.only not in name:
            continue
        try:
            kind, dist, pct, dt, left = measure(rig_path, out, args.region, args.expand)
        except SplineSkinError as err:
            print(f"| {name} | — | failed: {err} | | | |")
            continue
        print(f"| {name} | {kind} | {dist:.3f} | {pct:.2f}% | {dt:.2f} | {left or ''} |", flush=True)
    return 0


#: The clam's lips path (the #7E9ACF element): curves of the upper lip's outline (outer edge
#: 0–2, mouth edge 18–21; 3–5 and 15–17 are the loop that joins the lips), and handles: one in
#: the middle of each lip and one on the body at the right (where the paper's rigs hold it).
#: With the two lip handles alone the weights must cross over through the loop (they sum to 1),
#: so the figure is also printed for that rig, for the record.
CLAM_UPPER_LIP = [0, 1, 2, 18, 19, 20, 21]
CLAM_LIP_HANDLES = np.array([[310.0, 316.0], [297.0, 357.0], [614.0, 369.0]])
#: sample_svgs/legs.svg: hips, left foot, right foot.
LEG_HANDLES = np.array([[192.0, 130.0], [142.0, 480.0], [242.0, 480.0]])


def _max_weight(doc, handles, handle: int, points, region: str) -> float:
    from splineskin.core.weights.fields import compute_weights

    field = compute_weights("bbw", handles, doc.rest_points().reshape(-1, 2), region=region,
                            shape_source=doc if region == "shape" else None)
    return float(field.evaluate(points)[:, handle].max())


def separation() -> int:
    """Print the lip and leg figures (module docstring) for both regions."""
    from splineskin.core.geometry import bezier

    rows = []
    clam = PAPER / "clam-songrun" / "clam-songrun.svg"
    if clam.exists():
        doc = svgdoc.load(clam)
        lips = next(s for s in doc.splines if doc.elements[s.element].style.get("fill") == "#7E9ACF")
        pts = bezier.evaluate(lips.points[CLAM_UPPER_LIP], np.linspace(0, 1, 50)).reshape(-1, 2)
        rows.append(("clam: lower-lip handle along the upper lip", doc, CLAM_LIP_HANDLES, 1, pts))
        rows.append(("clam, lip handles only: the same", doc, CLAM_LIP_HANDLES[:2], 1, pts))
    doc = svgdoc.load(ROOT / "sample_svgs" / "legs.svg")
    legs = doc.splines[0].points
    pts = bezier.evaluate(legs, np.linspace(0, 1, 50)).reshape(-1, 2)
    right = pts[(pts[:, 0] > 192.0) & (pts[:, 1] > 230.0)]
    rows.append(("legs: left-foot handle along the right leg", doc, LEG_HANDLES, 1, right))
    print("| weight (max) | rectangle | shape |")
    print("|---|---|---|")
    for label, d, H, j, P in rows:
        print(f"| {label} | {_max_weight(d, H, j, P, 'rectangle'):.3f} | "
              f"{_max_weight(d, H, j, P, 'shape'):.3f} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
