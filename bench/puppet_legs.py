"""Print the puppet-pin table of sample_svgs/legs.svg (issue 25's "Done when", docs/PUPPET.md).

    python bench/puppet_legs.py [--json]

BBW on the shape region, pins at both hips and both feet. For each case (swing, kick, and the
two-pin rigid target) the distortion ‖A − R‖_F / ‖R‖_F and the rotation of R, the rotation
nearest the least-squares affine map A of a region's rest outline samples to their deformed
places (:func:`splineskin.core.geometry.compare.region_distortion`), with automatic rotations
(FAST, from no drag history) and manual ones (the dragged pin only translated).
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from splineskin.core import pipeline
from splineskin.core.geometry.compare import region_distortion
from splineskin.core.skin2d import puppet
from splineskin.core.svg import document

ROOT = Path(__file__).resolve().parents[1]
LEGS = ROOT / "sample_svgs" / "legs.svg"
PINS = np.array([[142.0, 140.0], [237.0, 140.0], [237.0, 470.0], [142.0, 470.0]])
SWING = np.array([307.0, 425.8])         # the left foot's pin turned 30° about the left hip
KICK = np.array([262.0, 320.0])           # the left foot at knee height
REGIONS = {"left shin": (90, 300, 192, 430), "left foot": (90, 430, 192, 510),
           "right shin": (192, 300, 292, 430)}


def translated(handles: np.ndarray, j: int, target: np.ndarray) -> np.ndarray:
    """(k,2,3): identity everywhere, handle ``j`` translated to ``target`` (a manual drag)."""
    T = np.tile(np.eye(2, 3), (len(handles), 1, 1))
    T[j, :, 2] = target - handles[j]
    return T


def case(d: pipeline.Deformer, pp: puppet.Puppet, target: np.ndarray) -> dict:
    """Auto and manual figures of the last pin moved to ``target``."""
    T = translated(d.handles, len(d.handles) - 1, target)
    info = pp.solve_info(targets=np.vstack([d.handles[:-1], target]))
    out = {"iterations": info.iterations, "converged": info.converged}
    for mode, TT in (("auto", info.transforms), ("manual", T)):
        X = d.solve(TT)
        out[mode] = {name: region_distortion(d.rest, X, box) for name, box in REGIONS.items()}
        out[mode + "_points"] = X
    return out


def rigid_target(doc) -> dict:
    """Two pins, the second turned −30° about the first: the largest distance of the result to
    the exact rotation of the whole drawing, from no drag history."""
    H = PINS[[0, 3]]
    d = pipeline.build(doc, H, weights="bbw")
    pp = puppet.precompute(d.field)
    a = np.radians(-30.0)
    R = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    info = pp.solve_info(targets=np.vstack([H[0], H[0] + R @ (H[1] - H[0])]))
    X = d.solve(info.transforms)
    exact = (d.rest - H[0]) @ R.T + H[0]
    Xm = d.solve(translated(H, 1, H[0] + R @ (H[1] - H[0])))
    return {"auto_error": float(np.abs(X - exact).max()),
            "manual_error": float(np.abs(Xm - exact).max()),
            "iterations": info.iterations, "converged": info.converged}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    doc = document.load(str(LEGS))
    d = pipeline.build(doc, PINS, weights="bbw")
    pp = puppet.precompute(d.field)
    rows = {"swing": case(d, pp, SWING), "kick": case(d, pp, KICK)}
    rigid = rigid_target(doc)
    if args.json:
        clean = {k: {m: v[m] for m in ("auto", "manual", "iterations", "converged")}
                 for k, v in rows.items()}
        print(json.dumps({"cases": clean, "rigid_target": rigid}))
        return 0
    print("| case | region | auto distortion | auto turn ° | manual distortion | manual turn ° |")
    print("|---|---|---|---|---|---|")
    for name, r in rows.items():
        for reg in REGIONS:
            (da, ra), (dm, rm) = r["auto"][reg], r["manual"][reg]
            print(f"| {name} | {reg} | {da:.3f} | {ra:.1f} | {dm:.3f} | {rm:.1f} |")
    print()
    for name, r in rows.items():
        print(f"{name}: {r['iterations']} rounds from rest, converged: {r['converged']}")
    print(f"rigid target (2 pins, −30°): largest distance to the exact rotation "
          f"{rigid['auto_error']:.2e} units auto ({rigid['iterations']} rounds from rest, "
          f"converged: {rigid['converged']}), {rigid['manual_error']:.1f} manual")
    return 0


if __name__ == "__main__":
    sys.exit(main())
