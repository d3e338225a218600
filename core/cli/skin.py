"""``splineskin deform`` and ``splineskin bench``: headless replay of rigs and benchmarks."""
from __future__ import annotations

import json
import os
import sys
import time
import warnings
from pathlib import Path

import numpy as np

from splineskin.core.errors import RigError, SplineSkinWarning, SvgError


def register(sub) -> None:
    p = sub.add_parser("deform", help="deform an SVG with a rig (no rig: identity round trip)",
                       description="Deform IN.svg with a rig and write OUT.svg. A reference "
                       "*-deformation.json that carries its input SVG needs no IN.svg. Without "
                       "--rig the drawing goes through the export path unchanged.")
    p.add_argument("input", nargs="?", help="input SVG (optional with a reference rig that embeds it)")
    p.add_argument("--rig", help="*.skin.json or the reference's *-deformation.json")
    p.add_argument("-o", "--output", required=True, help="output SVG (written atomically)")
    p.add_argument("--weights", choices=("bbw", "shepard", "harmonic"), help="override the rig's weight kind")
    p.add_argument("--solve", choices=("regular", "flexible"), help="override the rig's solve mode")
    p.add_argument("--measure", choices=("length", "arclength"), help="override the rig's measure")
    _region_flags(p)
    p.add_argument("--max-error", type=float, metavar="TOL",
                   help="adaptive: split curves until each is within TOL of its LBS target")
    p.add_argument("--max-curves", type=int, metavar="N", help="adaptive: curve budget")
    p.add_argument("--force", action="store_true", help="allow OUT to be the input file")
    p.set_defaults(func=cmd_deform)

    b = sub.add_parser("bench", help="time precompute and drag updates on a drawing",
                       description="Place K handles spread over the drawing (deterministic), run "
                       "the precompute, replay a drag (one handle translated by 10%% of the bounding "
                       "box in small steps, then rotated) and print the timings.")
    b.add_argument("file", help="SVG, or a reference *-deformation.json carrying its SVG")
    b.add_argument("--handles", type=int, default=4, help="number of handles (default 4)")
    b.add_argument("--weights", choices=("bbw", "shepard", "harmonic"), default="bbw")
    b.add_argument("--vertex-budget", type=int, default=3000)
    _region_flags(b)
    b.add_argument("--steps", type=int, default=20, help="drag steps per phase (default 20)")
    b.add_argument("--no-flexible", action="store_true", help="skip the flexible updates")
    b.add_argument("--gui", action="store_true", help="benchmark the real editor offscreen")
    b.add_argument("--json", action="store_true", help="print one JSON object")
    b.set_defaults(func=cmd_bench)


def _region_flags(p) -> None:
    p.add_argument("--region", choices=("shape", "rectangle"),
                   help="BBW's domain: the drawing's painted shape (default for new rigs and "
                   "bench) or a padded rectangle (rigs saved before regions existed)")
    p.add_argument("--expand", type=float, metavar="UNITS",
                   help="shape region margin in user units (default 2; never closes a gap)")


def _region_settings(args) -> dict:
    """The ``weights`` settings that ``--region`` / ``--expand`` ask for."""
    out = {}
    if args.region:
        out["region"] = args.region
    if args.expand is not None:
        if args.expand < 0:
            raise RigError("--expand must be ≥ 0 (user units)")
        out["expand"] = args.expand
    return out


def _print_messages(field) -> None:
    for m in getattr(field, "messages", []) or []:
        print(f"note: {m}", file=sys.stderr)


# -- loading ---------------------------------------------------------------------------------
def load_drawing(path: str | None, rig_path: str | None = None):
    """(Document, Rig | None) from an SVG path and/or a rig path (reference rigs may embed the SVG)."""
    from splineskin.core import rig as rigmod
    from splineskin.core.svg import document as svgdoc

    rig = None
    svg_text = None
    if rig_path:
        text = Path(rig_path).read_text(encoding="utf-8") if Path(rig_path).is_file() else None
        if text is None:
            raise RigError(f"{rig_path}: no such rig file")
        if '"gHandles"' in text:
            rig, svg_text = rigmod.load_reference_rig(rig_path)
        else:
            rig = rigmod.load_rig(rig_path)
    if path:
        if path.endswith(".json"):
            ref, svg_text = rigmod.load_reference_rig(path)
            if svg_text is None:
                raise RigError(f"{path}: this reference rig does not carry its input SVG")
            return svgdoc.load(svg_text.encode("utf-8"), name=Path(path).stem + ".svg"), rig or ref
        return svgdoc.load(path), rig
    if svg_text is None:
        raise SvgError("no input SVG given (and the rig does not carry one)")
    return svgdoc.load(svg_text.encode("utf-8"), name=Path(rig_path).stem + ".svg"), rig


def check_source(doc, rig) -> None:
    src = rig.source or {}
    if src.get("sha256") and src["sha256"] != doc.sha256:
        warnings.warn(f"the rig was made for {src.get('name', 'another file')!r} "
                      f"(different SHA-256); applying it anyway", SplineSkinWarning)


def cmd_deform(args) -> int:
    from splineskin.core import pipeline
    from splineskin.core.svg import document as svgdoc

    doc, rig = load_drawing(args.input, args.rig)
    out = os.path.abspath(args.output)
    same = (args.input and os.path.exists(out) and os.path.exists(args.input)
            and os.path.samefile(args.input, out))
    if same and not args.force:
        raise SvgError(f"refusing to overwrite the input file {args.input}; "
                       "pass --force or choose another -o")
    if rig is None:
        svgdoc.export(doc, doc.rest_points(), out, allow_overwrite_input=args.force)
        print(f"wrote {args.output} (identity round trip, {len(doc.rest_points())} curves)")
        return 0
    check_source(doc, rig)
    if args.weights:
        rig.weights = {**rig.weights, "kind": args.weights}
    rig.weights = {**rig.weights, **_region_settings(args)}
    if args.solve:
        rig.solve = args.solve
    if args.measure:
        rig.measure = args.measure
    max_error = args.max_error
    max_curves = args.max_curves
    if max_error is None and rig.adaptive:
        max_error = rig.adaptive.get("max_error")
        max_curves = max_curves or rig.adaptive.get("max_curves")
    t0 = time.perf_counter()
    d = pipeline.build_from_rig(doc, rig)
    _print_messages(d.field)
    T = rig.transforms()
    if max_curves is not None and max_error is None:
        raise RigError("--max-curves needs --max-error (the tolerance adaptive refinement aims at)")
    if max_error is not None:
        from splineskin.core.skin2d import adaptive

        if max_error <= 0:
            raise RigError("--max-error must be positive")
        res = adaptive.refine(d, T, max_error=max_error, max_curves=max_curves, mode=rig.solve)
        per_spline = res.deformer.per_spline(res.points)
        note = (f", adaptive: {res.curves_before} → {res.curves_after} curves, "
                f"max error {float(res.errors.max()):.3g}")
    else:
        per_spline = pipeline.deform(doc, rig, deformer=d)
        note = ""
    svgdoc.export(doc, per_spline, out, allow_overwrite_input=args.force)
    dt = time.perf_counter() - t0
    region = f" on the {d.field.region} region" if getattr(d.field, "region", None) else ""
    print(f"wrote {args.output} ({d.n_curves} curves, {len(rig.handles)} handles, "
          f"{rig.weight_kind}{region}, {rig.solve}, {dt:.2f} s{note})")
    return 0


# -- bench -----------------------------------------------------------------------------------
def spread_handles(rest: np.ndarray, k: int, kind: str) -> np.ndarray:
    """Deterministic handle placement: farthest-point sampling on curve points.

    For harmonic coordinates the handles must form a simple cage around the art, so they go
    on an ellipse around the bounding box instead, in angular order.
    """
    from splineskin.core.geometry import bezier

    pts = bezier.evaluate(rest, np.linspace(0, 1, 5)).reshape(-1, 2)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    if kind == "harmonic":
        c, r = (lo + hi) / 2, (hi - lo) / 2 * 1.25 + 1e-3
        a = np.linspace(0, 2 * np.pi, k, endpoint=False) + np.pi / 4
        return c + np.c_[r[0] * np.cos(a), r[1] * np.sin(a)]
    first = np.argmin(np.linalg.norm(pts - (lo + hi) / 2, axis=1))
    chosen = [first]
    d = np.linalg.norm(pts - pts[first], axis=1)
    for _ in range(1, k):
        nxt = int(np.argmax(d))
        chosen.append(nxt)
        d = np.minimum(d, np.linalg.norm(pts - pts[nxt], axis=1))
    return pts[chosen]


def drag_transforms(handles: np.ndarray, diag: float, steps: int) -> list[np.ndarray]:
    """One handle translated by 10% of the diagonal in ``steps`` steps, then rotated up to 30°."""
    k = len(handles)
    out = []
    base = np.tile(np.eye(2, 3), (k, 1, 1))
    j = k - 1
    for i in range(1, steps + 1):
        T = base.copy()
        T[j, :, 2] = [0.1 * diag * i / steps * 0.8, 0.1 * diag * i / steps * 0.6]
        out.append(T)
    move = out[-1][j, :, 2].copy()
    h = handles[j]
    for i in range(1, steps + 1):
        a = np.radians(30.0) * i / steps
        R = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
        T = base.copy()
        T[j, :, :2] = R
        T[j, :, 2] = h - R @ h + move
        out.append(T)
    return out


def _median_ms(fn, items, repeat: int) -> float:
    times = []
    for T in items:
        t0 = time.perf_counter()
        for _ in range(repeat):
            fn(T)
        times.append((time.perf_counter() - t0) / repeat * 1e3)
    return float(np.median(times))


def run_bench(doc, k: int, kind: str, *, vertex_budget: int = 3000, steps: int = 20,
              flexible: bool = True, region: str = "shape", expand: float | None = None) -> dict:
    """Benchmark record for ``doc`` with ``k`` spread handles (see ``splineskin bench``)."""
    from splineskin.core import pipeline

    rest = doc.rest_points()
    handles = spread_handles(rest, k, kind)
    t0 = time.perf_counter()
    d = pipeline.build(doc, handles, weights=kind, vertex_budget=vertex_budget, flexible=True,
                       region=region, expand=expand)
    precompute_s = time.perf_counter() - t0
    diag = float(np.hypot(*(doc.bbox()[2:] - doc.bbox()[:2])))
    drag = drag_transforms(handles, diag, steps)
    op = d.operator
    op.solve(drag[0])
    reg = _median_ms(op.solve, drag, repeat=50 if d.n_curves < 5000 else 10)
    rec = {
        "file": doc.name,
        "curves": int(d.n_curves),
        "splines": int(len(d.offsets) - 1),
        "handles": int(k),
        "weights": kind,
        "region": getattr(d.field, "region", None),
        "messages": list(getattr(d.field, "messages", [])),
        "precompute_s": precompute_s,
        "regular_update_ms": reg,
        "flexible_update_ms": None,
        "flexible_iterations": None,
        "g1_joints": int(op.param.e_flex.sum()),
        "parts_s": {key: float(v) for key, v in d.timings.items()},
    }
    if flexible:
        t1 = time.perf_counter()
        op.solve_flexible(drag[0])  # builds the symbolic structure once
        rec["parts_s"]["flexible_setup"] = time.perf_counter() - t1
        its = []
        times = []
        sample = drag[:: max(1, len(drag) // 10)]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", SplineSkinWarning)
            for T in sample:
                t1 = time.perf_counter()
                r = op.solve_flexible(T)
                times.append((time.perf_counter() - t1) * 1e3)
                its.append(r.iterations)
        rec["flexible_update_ms"] = float(np.median(times))
        rec["flexible_iterations"] = float(np.median(its))
    return rec


def format_table(rows: list[dict]) -> str:
    head = ["file", "curves", "handles", "weights", "precompute s", "regular ms", "flexible ms", "GN its"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        fl = "—" if r["flexible_update_ms"] is None else f"{r['flexible_update_ms']:.1f}"
        it = "—" if r["flexible_iterations"] is None else f"{r['flexible_iterations']:.0f}"
        lines.append(f"| {r['file']} | {r['curves']} | {r['handles']} | {r['weights']} | "
                     f"{r['precompute_s']:.3f} | {r['regular_update_ms']:.4f} | {fl} | {it} |")
    return "\n".join(lines)


def cmd_bench(args) -> int:
    if args.handles < 1:
        raise RigError("--handles must be at least 1")
    if args.gui:
        # The library never imports the editor; the console entry (app/launch.py) runs
        # `bench --gui` itself, so only `python -m splineskin.core bench --gui` arrives here.
        raise RigError("bench --gui needs the editor: run it as `splineskin bench FILE --gui`")
    doc, _ = load_drawing(args.file)
    reg = _region_settings(args)
    rec = run_bench(doc, args.handles, args.weights, vertex_budget=args.vertex_budget,
                    steps=args.steps, flexible=not args.no_flexible,
                    region=reg.get("region", "shape"), expand=reg.get("expand"))
    if args.json:
        print(json.dumps(rec))
        return 0
    print(format_table([rec]))
    if rec["region"]:
        print(f"\nregion: {rec['region']}")
    for m in rec["messages"]:
        print(f"note: {m}")
    print("\nprecompute parts (s):")
    for key, v in rec["parts_s"].items():
        print(f"  {key:28s} {v:8.4f}")
    return 0
