"""Benchmark: final BBW weights with our active-set QP against ``igl.bbw``, interleaved.

    .venv/bin/python bench/bbw_solver.py [--repeats 3] [--handles 4 18] [FILE ...]

For each drawing (default: the paper's octopus rig and bench/cache/glyphs10k.svg when present)
and handle count, the handles are spread as ``splineskin bench`` spreads them and the final
deformer is built as ``bbw_final_s`` measures it (``pipeline.build`` with the shape region
reused), alternately with the BBW QP of :mod:`splineskin.core.weights.bbwqp` (``ours``) and with
``igl.bbw`` in its place (``igl``, what the project used before). Prints a Markdown table of
medians (the CPU is shared: pairs run back to back) with the weights' solve alone, the whole
build, the largest difference of the normalised vertex weights between the two, and the load.
"""
from __future__ import annotations

import argparse
import os
import statistics
import time
from contextlib import contextmanager
from pathlib import Path

import numpy as np

import splineskin.core  # noqa: F401  (single-threaded BLAS before numpy loads)
from splineskin.core import benchmark, pipeline
from splineskin.core.rig import load_drawing
from splineskin.core.weights import bbwqp, fields, iglwrap

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_FILES = [ROOT.parent / "shared" / "paper" / "octopus" / "bbw" / "alec-octopus-deformation.json",
                 ROOT / "bench" / "cache" / "glyphs10k.svg"]


@contextmanager
def igl_solver():
    """``igl.bbw`` in place of our QP (the solver before bbwqp)."""
    ours = bbwqp.bbw
    bbwqp.bbw = lambda V, F, b, max_iter=100: iglwrap.bbw(V, F, b, np.eye(len(b)), max_iter=max_iter)
    try:
        yield
    finally:
        bbwqp.bbw = ours


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("files", nargs="*", type=Path)
    ap.add_argument("--handles", type=int, nargs="+", default=[4, 18])
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    files = args.files or [f for f in DEFAULT_FILES if f.exists()]
    print(f"load before: {os.getloadavg()[0]:.2f}")
    print("| file | handles | mesh vertices | solver | weights solve s | final build s | "
          "max weight diff |")
    print("|---|---|---|---|---|---|---|")
    for path in files:
        doc, _ = load_drawing(str(path))
        region = fields.shape_region(doc)
        for k in args.handles:
            H = benchmark.spread_handles(doc.rest_points(), k, "bbw")
            times = {"ours": ([], []), "igl": ([], [])}
            W = {}
            for _ in range(args.repeats):
                for name in ("igl", "ours"):
                    ctx = igl_solver() if name == "igl" else contextmanager(lambda: (yield))()
                    with ctx:
                        t0 = time.perf_counter()
                        d = pipeline.build(doc, H, weights="bbw", flexible=True, shape=region)
                        times[name][1].append(time.perf_counter() - t0)
                    times[name][0].append(d.timings["weights_weights"])
                    W[name] = d.field.vertex_weights
            diff = float(np.abs(W["ours"] - W["igl"]).max())
            for name in ("igl", "ours"):
                solve, total = (statistics.median(t) for t in times[name])
                print(f"| {path.name} | {k} | {len(W[name])} | {name} | {solve:.3f} | {total:.3f} | "
                      f"{diff:.1e} |")
    print(f"load after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
