"""Time per Gauss–Newton step of the flexible solve vs curve count (glyph page subsets, the
page, and a two-page book = the page and a translated copy side by side), with the log-log
slope. Prints a table.

    python bench/flexible_scaling.py [bench/cache/glyphs10k.svg]

Shepard weights, 4 spread handles, G1 joints (flexible=True); the drag of
:func:`splineskin.core.benchmark.drag_transforms`. Per step: one assembly (``_assemble``) and one
factorised solve (``_step``) at the regular solution, medians of repeats.
"""
from __future__ import annotations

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


def median_ms(fn, repeat=7):
    ts = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        ts.append((time.perf_counter() - t0) * 1e3)
    return float(np.median(ts))


def measure(art):
    rest = art[0]
    H = spread_handles(rest, 4, "shepard")
    d = pipeline.build(art, H, weights="shepard", flexible=True)
    op = d.operator
    diag = float(np.hypot(*np.ptp(rest.reshape(-1, 2), axis=0)))
    drag = drag_transforms(H, diag, 10)
    T = drag[len(drag) // 2]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SplineSkinWarning)
        r = op.solve_flexible(T)
        total = median_ms(lambda: op.solve_flexible(T), 5)
    fs = op._flex
    Rc = (op.R @ complex_coefficients(T)).reshape(-1, 4)
    Xs = np.matmul(fs.gram_inv, Rc[:, :, None])[:, :, 0]
    x = op.slots_complex(T)
    y, sigma = x[fs.var_slot], fs.sigma_rest.copy()
    asm = median_ms(lambda: fs._assemble(y, sigma, x, Xs, 1e-9))
    A, g = fs._assemble(y, sigma, x, Xs, 1e-9)
    step = median_ms(lambda: fs._step(A, g))
    return {"curves": len(rest), "unknowns": fs.n_real, "band": fs.band, "its": r.iterations,
            "total_ms": total, "per_it_ms": total / max(r.iterations, 1),
            "assemble_ms": asm, "factor_solve_ms": step}


def main(path):
    doc, _ = load_drawing(path)
    art = (doc.rest_points(), doc.spline_offsets(), doc.closed_flags())
    rows = []
    for label, part in subsets(*art):
        rec = measure(part)
        rec["label"] = label
        rows.append(rec)
        print(rec, flush=True)
    print("\n| set | curves | real unknowns | band | GN its | flexible ms | ms / GN step | assembly ms | banded factor+solve ms |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['label']} | {r['curves']} | {r['unknowns']} | {r['band']} | {r['its']} | "
              f"{r['total_ms']:.1f} | {r['per_it_ms']:.2f} | {r['assemble_ms']:.2f} | {r['factor_solve_ms']:.2f} |")
    c = np.log([r["curves"] for r in rows])
    for key in ("per_it_ms", "assemble_ms", "factor_solve_ms"):
        slope = np.polyfit(c, np.log([r[key] for r in rows]), 1)[0]
        print(f"log-log slope of {key}: {slope:.3f}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else str(Path(__file__).resolve().parents[1] / "bench" / "cache" / "glyphs10k.svg"))
