"""Animation benchmarks: all frames at once vs one frame, and rendering frames in workers.

    python bench/animate.py [--frames 240] [--render-frames 240] [--size 1024] [--skip-render]

1. Solve: the regular solve of F frames (``SkinningOperator.solve_frames``, one matrix product)
   against the regular solve of one frame (``solve``), on the paper's octopus (its BBW rig,
   animated from rest to the rig's pose and back) and the 10,000-curve glyph page (8 handles
   spread over it, each turning about itself and drifting). Also the pose interpolation of all
   frames (``Animation.all_poses``). Medians of repeated runs, one BLAS thread (as the library).
2. Render: ``splineskin animate`` of the octopus to a folder of PNG frames at ``--size`` px,
   ``--jobs 1`` against ``--jobs 2`` (wall time of the whole command, precompute included).
Prints Markdown tables. Never part of the tests.
"""
from __future__ import annotations

import argparse
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import splineskin.core  # noqa: F401  (single-threaded BLAS before numpy loads)
from splineskin.core import pipeline
from splineskin.core.anim.keys import Animation, Key
from splineskin.core.benchmark import spread_handles
from splineskin.core.geometry import affine
from splineskin.core.rig import Handle, Rig, load_drawing, save_rig

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT.parent / "shared" / "paper"
OCTOPUS = PAPER / "octopus" / "bbw" / "alec-octopus-deformation.json"


def median_time(fn, repeat: int, inner: int = 1) -> float:
    """Median seconds of one call of ``fn`` over ``repeat`` runs of ``inner`` calls."""
    fn()
    out = []
    for _ in range(repeat):
        t = time.perf_counter()
        for _ in range(inner):
            fn()
        out.append((time.perf_counter() - t) / inner)
    return statistics.median(out)


def octopus_animation(rig, frames: int) -> Animation:
    """Rest at frame 0, the reference rig's pose halfway, rest again at the end."""
    k = len(rig.handles)
    rest = np.tile(affine.IDENTITY, (k, 1, 1))
    return Animation(24, frames, [Key(0, rest, "ease-in-out"), Key(frames // 2, rig.transforms(), "ease-in-out"),
                                  Key(frames - 1, rest)])


def page_animation(handles: np.ndarray, frames: int) -> Animation:
    """Every handle turns about itself (±60°, in turn) and drifts, eased, over three keys."""
    k = len(handles)
    bend = np.array([affine.compose(affine.translate(15 * np.cos(j), 15 * np.sin(j)),
                                    affine.rotate(60 if j % 2 else -60, *h)) for j, h in enumerate(handles)])
    rest = np.tile(affine.IDENTITY, (k, 1, 1))
    return Animation(24, frames, [Key(0, rest, "ease-in-out"), Key(frames // 2, bend, "ease-in-out"),
                                  Key(frames - 1, rest)])


def solve_row(label: str, d, anim: Animation, handles: np.ndarray) -> dict:
    poses = anim.all_poses(handles)
    op = d.operator
    one = median_time(lambda: op.solve(poses[len(poses) // 2]), 30, 20)
    allf = median_time(lambda: op.solve_frames(poses), 15)
    loop = median_time(lambda: [op.solve(T) for T in poses], 5)
    interp = median_time(lambda: anim.all_poses(handles), 15)
    mid = len(poses) // 2
    frame = median_time(lambda: op.solve(anim.poses_at([mid], handles)[0]), 30, 20)
    X = op.solve_frames(poses)
    ref = np.stack([op.solve(T) for T in poses])
    err = float(np.abs(X - ref).max() / np.abs(ref).max())
    return {"drawing": label, "curves": d.n_curves, "handles": len(handles), "frames": len(poses),
            "one_ms": one * 1e3, "all_ms": allf * 1e3, "ratio": allf / one, "loop_ms": loop * 1e3,
            "poses_ms": interp * 1e3, "err": err, "frame_ms": frame * 1e3,
            "frame_ratio": (allf + interp) / frame}


def render_rows(frames: int, size: int, tmp: Path) -> list[dict]:
    doc, rig = load_drawing(str(OCTOPUS))
    rig = Rig(handles=[Handle(h.position, h.transform) for h in rig.handles],
              weights=dict(rig.weights), solve="regular", animation=octopus_animation(rig, frames))
    rig_path = tmp / "octopus.anim.skin.json"
    save_rig(rig, rig_path)
    svg = tmp / "octopus.svg"
    svg.write_bytes(doc.source)
    exe = shutil.which("splineskin") or str(Path(sys.executable).with_name("splineskin"))
    rows = []
    for jobs in (1, 2):
        out = tmp / f"frames{jobs}"
        t = time.perf_counter()
        subprocess.run([exe, "animate", str(svg), "--rig", str(rig_path), "-o", f"{out}/", "--png",
                        "--size", str(size), "--jobs", str(jobs)], check=True,
                       stdout=subprocess.DEVNULL)
        rows.append({"jobs": jobs, "s": time.perf_counter() - t,
                     "pngs": len(list(out.glob("*.png")))})
    return rows


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=240)
    ap.add_argument("--render-frames", type=int, default=240)
    ap.add_argument("--size", type=int, default=1024)
    ap.add_argument("--skip-render", action="store_true")
    args = ap.parse_args()
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
          f"load {os.getloadavg()[0]:.2f}\n")
    rows = []
    if OCTOPUS.exists():
        doc, rig = load_drawing(str(OCTOPUS))
        d = pipeline.build_from_rig(doc, rig)
        rows.append(solve_row("octopus (paper, BBW)", d, octopus_animation(rig, args.frames),
                              rig.rest_handles()))
    glyphs = ROOT / "bench" / "cache" / "glyphs10k.svg"
    if not glyphs.exists():
        subprocess.run([sys.executable, str(ROOT / "tools" / "make_glyph_page.py"), str(glyphs)], check=True)
    doc, _ = load_drawing(str(glyphs))
    handles = spread_handles(doc.rest_points(), 8, "shepard")
    d = pipeline.build(doc, handles, weights="shepard")
    rows.append(solve_row("glyphs 10k (Shepard)", d, page_animation(handles, args.frames), handles))
    print("| drawing | curves | handles | frames | solve of one pose (ms) | solve of all frames (ms) | "
          "ratio | loop of one-pose solves (ms) | poses of all frames (ms) | one frame, pose + solve (ms) | "
          "all frames, poses + solve / one frame | max rel. diff |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        print(f"| {r['drawing']} | {r['curves']} | {r['handles']} | {r['frames']} | {r['one_ms']:.3f} | "
              f"{r['all_ms']:.2f} | {r['ratio']:.1f}× | {r['loop_ms']:.1f} | {r['poses_ms']:.2f} | "
              f"{r['frame_ms']:.3f} | {r['frame_ratio']:.1f}× | {r['err']:.1e} |")
    if args.skip_render or not OCTOPUS.exists():
        return 0
    with tempfile.TemporaryDirectory() as tmp:
        rr = render_rows(args.render_frames, args.size, Path(tmp))
    print(f"\nrendering {args.render_frames} PNG frames of the octopus at {args.size} px "
          "(`splineskin animate … -o DIR/ --png`, wall time, precompute included):\n")
    print("| --jobs | seconds | PNGs | speed-up |")
    print("|---:|---:|---:|---:|")
    for r in rr:
        print(f"| {r['jobs']} | {r['s']:.2f} | {r['pngs']} | {rr[0]['s'] / r['s']:.2f}× |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
