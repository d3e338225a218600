"""Time of the flexible solve and of one Gauss–Newton step of the whole system vs curve count
(glyph page subsets, the page, and a two-page book = the page and a translated copy side by
side), with the log-log slopes. Prints a table.

    python bench/flexible_scaling.py [bench/cache/glyphs10k.svg]

Shepard weights, 4 spread handles, G1 joints (flexible=True); the drag of
:func:`splineskin.core.benchmark.drag_transforms`, its middle step. The solve runs every chain
as its own problem and drops converged chains, so its rounds shrink: "full steps" is its work
in steps of the whole system (Σ over rounds of the moving unknowns / all unknowns). One full
step: every chain's system assembled and solved at the regular solution, chain by chain as the
solve does (``_system(..., solve=True)``); "assembly" the same without the factorisation,
"factor+solve" the difference. All sets are built first and then timed in interleaved rounds (one of
each per round), medians over the rounds, so that a shared machine's load drifts over all
sets alike.
"""
from __future__ import annotations

import os
import sys
import time
import warnings
from pathlib import Path

import numpy as np

from splineskin.core import pipeline
from splineskin.core.benchmark import drag_transforms, spread_handles
from splineskin.core.errors import SplineSkinWarning
from splineskin.core.geometry.affine import complex_coefficients
from splineskin.core.rig import load_drawing


ROUNDS = 9


def subsets(rest, offsets, closed):
    """(label, (rest, offsets, closed)) from ~1k curves up to the page and the two-page book."""
    S = len(rest)
    out = []
    for target in (1000, 2500, 5000):
        n = int(np.searchsorted(offsets, target))
        out.append((f"{target // 1000}k" if target % 1000 == 0 else "2.5k",
                    (rest[:offsets[n]], offsets[:n + 1], closed[:n])))
    out.append(("page", (rest, offsets, closed)))
    w = float(np.ptp(rest[..., 0])) * 1.05
    book = np.concatenate([rest, rest + [w, 0.0]])
    out.append(("book", (book, np.concatenate([offsets, offsets[1:] + S]), np.concatenate([closed, closed]))))
    return out


def prepare(art):
    """(operator, T, solver, assembly arguments) for one set; builds the symbolic structure."""
    rest = art[0]
    H = spread_handles(rest, 4, "shepard")
    op = pipeline.build(art, H, weights="shepard", flexible=True).operator
    diag = float(np.hypot(*np.ptp(rest.reshape(-1, 2), axis=0)))
    drag = drag_transforms(H, diag, 10)
    T = drag[len(drag) // 2]
    r = op.solve_flexible(T)
    fs = op._flex
    Rc = (op.R @ complex_coefficients(T)).reshape(-1, 4)
    Xs = np.matmul(fs.gram_inv, Rc[:, :, None])[:, :, 0]
    x = op.slots_complex(T)
    args = (x[fs.var_slot], fs.sigma_rest.copy(), x, Xs, 1e-9)
    return {"op": op, "T": T, "fs": fs, "args": args, "its": r.iterations,
            "full_steps": r.full_steps, "curves": len(rest)}


def one_round(c) -> dict:
    """One timing of the whole solve, of one full step (every chain's system made and solved,
    chain by chain, as the solve does) and of its assembly alone (ms)."""
    fs = c["fs"]
    t0 = time.perf_counter()
    c["op"].solve_flexible(c["T"])
    t1 = time.perf_counter()
    fs._system(*c["args"])
    t2 = time.perf_counter()
    fs._system(*c["args"], solve=True)
    t3 = time.perf_counter()
    return {"total_ms": (t1 - t0) * 1e3, "assemble_ms": (t2 - t1) * 1e3,
            "step_ms": (t3 - t2) * 1e3, "factor_solve_ms": (t3 - t2 - (t2 - t1)) * 1e3}


def main(path):
    doc, _ = load_drawing(path)
    art = (doc.rest_points(), doc.spline_offsets(), doc.closed_flags())
    sets = [(label, prepare(part)) for label, part in subsets(*art)]
    times = {label: [] for label, _ in sets}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SplineSkinWarning)
        for _ in range(ROUNDS):
            for label, c in sets:
                times[label].append(one_round(c))
    rows = []
    for label, c in sets:
        rec = {key: float(np.median([t[key] for t in times[label]])) for key in times[label][0]}
        rec.update(label=label, curves=c["curves"], unknowns=c["fs"].n_real, band=c["fs"].band,
                   its=c["its"], full_steps=c["full_steps"])
        rows.append(rec)
    print("\n| set | curves | real unknowns | band | GN rounds | full steps | flexible ms | ms / full step | assembly ms | banded factor+solve ms |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['label']} | {r['curves']} | {r['unknowns']} | {r['band']} | {r['its']} | "
              f"{r['full_steps']:.2f} | {r['total_ms']:.1f} | {r['step_ms']:.2f} | "
              f"{r['assemble_ms']:.2f} | {r['factor_solve_ms']:.2f} |")
    c = np.log([r["curves"] for r in rows])
    for key in ("step_ms", "assemble_ms", "factor_solve_ms", "total_ms"):
        slope = np.polyfit(c, np.log([r[key] for r in rows]), 1)[0]
        big = np.log(rows[-1][key] / rows[-2][key]) / np.log(rows[-1]["curves"] / rows[-2]["curves"])
        print(f"log-log slope of {key}: {slope:.3f} (fit over all sets); page → book {big:.3f}")
    print(f"load average: {' '.join(f'{v:.2f}' for v in os.getloadavg())}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else str(Path(__file__).resolve().parents[1] / "bench" / "cache" / "glyphs10k.svg"))
