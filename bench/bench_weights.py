"""Benchmark: region mesh + weights for 4 handles, and evaluation of 200k points, per kind.

Prints a table (medians of several repeats: the CPU is shared). Run:
    .venv/bin/python bench/bench_weights.py [--repeats N] [--budget 3000]
Inputs: (a) the clam's control points from ../shared/paper (skipped when absent) and (b) a
synthetic cloud of 10k curves' worth of control points (40k points, seeded). For the clam, the
``bbw-shape`` row is BBW on the drawing's own shape region (core.weights.shape), the other bbw
row the padded rectangle.
"""
from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np

from splineskin.core.weights import fields as weights

PAPER = Path(__file__).resolve().parents[2] / "shared" / "paper"


def clam_doc():
    svg = PAPER / "clam-songrun" / "clam-songrun.svg"
    if not svg.exists():
        return None
    from splineskin.core.svg import document as svgdoc
    return svgdoc.load(svg)


def clam_points() -> np.ndarray | None:
    doc = clam_doc()
    return None if doc is None else doc.rest_points().reshape(-1, 2)


def cloud_points(curves: int = 10_000, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    starts = rng.random((curves, 1, 2)) * [800.0, 600.0]
    return (starts + rng.normal(scale=5.0, size=(curves, 4, 2))).reshape(-1, 2)


def handles_for(art: np.ndarray, kind: str) -> np.ndarray:
    lo, hi = art.min(axis=0), art.max(axis=0)
    if kind == "harmonic":     # a cage around the art, counter-clockwise
        rel = np.array([[-0.05, -0.05], [1.05, -0.05], [1.05, 1.05], [-0.05, 1.05]])
    else:
        rel = np.array([[0.2, 0.3], [0.8, 0.3], [0.5, 0.8], [0.5, 0.5]])
    return lo + (hi - lo) * rel


def median_time(fn, repeats: int) -> tuple[float, object]:
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--budget", type=int, default=3000)
    args = parser.parse_args()
    inputs = []
    clam = clam_points()
    if clam is not None:
        inputs.append(("clam (56 curves)", clam))
    else:
        print(f"(clam skipped: {PAPER} not found)")
    inputs.append(("cloud (10k curves)", cloud_points()))
    rng = np.random.default_rng(1)
    header = (f"{'input':<20} {'kind':<9} {'points':>7} {'verts':>6} {'mesh s':>8} {'weights s':>10} "
              f"{'total s':>8} {'eval 200k rand s':>17} {'eval 200k curve s':>18}")
    print(header)
    print("-" * len(header))
    for name, art in inputs:
        lo, hi = art.min(axis=0), art.max(axis=0)
        rand = lo + rng.random((200_000, 2)) * (hi - lo)
        # Quadrature-like order: points along curves, consecutive ones close together.
        t = np.linspace(0, 1, 200_000)
        along = lo + (hi - lo) * np.column_stack([0.5 + 0.45 * t * np.cos(60 * t),
                                                  0.5 + 0.45 * t * np.sin(60 * t)])
        kinds = list(weights.WEIGHT_KINDS) + (["bbw-shape"] if name.startswith("clam") else [])
        for kind in kinds:
            hs = handles_for(art, kind.split("-")[0])
            extra = {"region": "shape", "shape_source": clam_doc()} if kind == "bbw-shape" else {}
            total, field = median_time(
                lambda: weights.compute_weights(kind.split("-")[0], hs, art, vertex_budget=args.budget,
                                                **extra), args.repeats)
            ev_rand, _ = median_time(lambda: field.evaluate(rand), args.repeats)
            ev_along, _ = median_time(lambda: field.evaluate(along), args.repeats)
            verts = "-" if field.mesh is None else str(len(field.mesh.V))
            print(f"{name:<20} {kind:<9} {len(art):>7} {verts:>6} {field.timings['mesh']:>8.3f} "
                  f"{field.timings['weights']:>10.3f} {total:>8.3f} {ev_rand:>17.3f} {ev_along:>18.3f}")


if __name__ == "__main__":
    main()
