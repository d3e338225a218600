"""``splineskin deform`` and ``splineskin bench``: headless replay of rigs and benchmarks.

The drawing and rig loader is :func:`splineskin.core.rig.load_drawing`, the timing harness
:mod:`splineskin.core.benchmark`; this module only parses arguments, checks them before any
precompute and prints.
"""
from __future__ import annotations

import dataclasses
import json
import os
import sys
import time

from splineskin.core import limits, pipeline
from splineskin.core.benchmark import format_table, run_bench
from splineskin.core.errors import RigError, SvgError
from splineskin.core.fileio import check_writable, refuse_overwrite
from splineskin.core.rig import MEASURES, ROTATIONS, SOLVE_MODES, check_source, load_drawing
from splineskin.core.skin2d import adaptive
from splineskin.core.skin2d.integrals import drawing_scale
from splineskin.core import resume
from splineskin.core.svg import outlines, picture, writer as svgwriter
from splineskin.core.weights.fields import REGIONS, WEIGHT_KINDS


def add_text_to_paths(p) -> None:
    """The ``--text-to-paths`` option of ``deform`` and ``animate``."""
    p.add_argument("--text-to-paths", action="store_true",
                   help="turn <text> into paths of its glyph outlines (the fonts fontconfig "
                   "finds) when IN.svg is read, so the words bend with the art; a text that "
                   "cannot be laid out stays text, with a warning")


def register(sub) -> None:
    p = sub.add_parser("deform", help="deform an SVG with a rig (no rig: identity round trip)",
                       description="Deform IN.svg with a rig and write OUT.svg. A reference "
                       "*-deformation.json that carries its input SVG needs no IN.svg. Without "
                       "--rig the drawing goes through the export path unchanged; an SVG that "
                       "carries its rig (a SplineSkin export) is re-solved from its rest drawing "
                       "with its own rig (or --rig's). OUT.svg carries the rig unless --plain.")
    p.add_argument("input", nargs="?", help="input SVG (optional with a reference rig that embeds it)")
    p.add_argument("--rig", help="*.skin.json or the reference's *-deformation.json")
    p.add_argument("-o", "--output", required=True, help="output SVG (written atomically)")
    deform_options(p)
    p.add_argument("--rotations", choices=ROTATIONS,
                   help="override the rig's rotations: auto solves the pins' rotations as a "
                   "puppet (FAST), manual applies the transforms as given")
    p.add_argument("--force", action="store_true", help="allow OUT to be the input file")
    p.add_argument("--rest", action="store_true",
                   help="write IN.svg's rest drawing (IN.svg must carry its rig)")
    p.add_argument("--plain", action="store_true",
                   help="leave the embedded rig and rest state out of OUT.svg")
    add_text_to_paths(p)
    p.set_defaults(func=cmd_deform)

    b = sub.add_parser("bench", help="time precompute and drag updates on a drawing",
                       description="Place K handles spread over the drawing (deterministic), run "
                       "the precompute, replay a drag (one handle translated by 10%% of the bounding "
                       "box in small steps, then rotated) and print the timings.")
    b.add_argument("file", help="SVG, or a reference *-deformation.json carrying its SVG")
    b.add_argument("--handles", type=int, default=4, help="number of handles (default 4)")
    b.add_argument("--weights", choices=WEIGHT_KINDS, default="bbw")
    b.add_argument("--vertex-budget", type=int, default=3000)
    _region_flags(b)
    b.add_argument("--steps", type=int, default=20, help="drag steps per phase (default 20)")
    b.add_argument("--no-flexible", action="store_true", help="skip the flexible updates")
    b.add_argument("--rotations", choices=ROTATIONS, default="manual",
                   help="auto: also time the puppet drag step (auto_update_ms: FAST iterations "
                   "plus the regular solve) and its precompute (auto_precompute_s)")
    b.add_argument("--gui", action="store_true", help="benchmark the real editor offscreen")
    b.add_argument("--json", action="store_true", help="print one JSON object")
    b.set_defaults(func=cmd_bench)


def deform_options(p, *, animation: bool = False) -> None:
    """The options of a deformation that ``deform`` and ``animate`` share: the rig's overrides
    (:func:`apply_overrides`), adaptive refinement and the export's options."""
    p.add_argument("--weights", choices=WEIGHT_KINDS, help="override the rig's weight kind")
    p.add_argument("--solve", choices=SOLVE_MODES, help="override the rig's solve mode")
    p.add_argument("--measure", choices=MEASURES, help="override the rig's measure")
    _region_flags(p)
    p.add_argument("--max-error", type=float, metavar="TOL",
                   help="adaptive: split curves until each is within TOL of its LBS target"
                   + (" in every frame" if animation else ""))
    p.add_argument("--max-curves", type=int, metavar="N", help="adaptive: curve budget")
    p.add_argument("--fit-page", action="store_true",
                   help="grow the page (viewBox, width, height) to hold the deformed art"
                   + (" of every frame (animated SVG)" if animation else ""))
    p.add_argument("--no-scale-strokes", dest="scale_strokes", action="store_false",
                   help="keep stroke widths and dashes as they are (default: they scale with "
                   "each element's local map, as Illustrator's 'Scale Strokes')")
    p.add_argument("--keep-clones", action="store_true",
                   help="keep <use> clones as <use>, placed by their local map (default: each "
                   "becomes its own deformed copy)")
    p.add_argument("--image-dpi", type=float, metavar="DPI",
                   help="pixels per inch of the page for pictures that bend (default: each "
                   "picture's own resolution, at least 96; capped at "
                   f"{limits.MAX_WARPED_PIXELS} pixels a picture)"
                   + ("; animated SVG and Lottie give pictures their affine map" if animation
                      else ""))


def apply_overrides(args, rig) -> None:
    """Lay ``--weights``, ``--region``, ``--expand``, ``--solve``, ``--measure`` over ``rig``."""
    if args.weights:
        rig.weights = {**rig.weights, "kind": args.weights}
    rig.weights = {**rig.weights, **_region_settings(args)}
    if args.solve:
        rig.solve = args.solve
    if args.measure:
        rig.measure = args.measure


def _region_flags(p) -> None:
    p.add_argument("--region", choices=REGIONS,
                   help="BBW's domain: the drawing's painted shape (default for new rigs and "
                   "bench) or a padded rectangle (rigs saved before regions existed)")
    p.add_argument("--expand", type=float, metavar="UNITS",
                   help="shape region margin in user units (default 2; never closes a gap)")


def _region_settings(args) -> dict:
    """The ``weights`` settings that ``--region`` / ``--expand`` ask for (checked)."""
    out = {}
    if args.region:
        out["region"] = args.region
    if args.expand is not None:
        if not args.expand >= 0:
            raise RigError(f"--expand must be a number ≥ 0 (user units), got {args.expand}")
        out["expand"] = args.expand
    return out


def pictures_of(args, doc, field, T) -> picture.Pictures:
    """The LBS field of pose ``T`` (k,2,3) for the export's pictures (:mod:`..svg.picture`):
    ``field``'s weights, ``--image-dpi``, linked files read beside ``doc``."""
    return picture.Pictures(field.evaluate, T, dpi=args.image_dpi,
                            base=doc.path.parent if doc.path is not None else None)


def print_messages(field) -> None:
    for m in getattr(field, "messages", []) or []:
        print(f"note: {m}", file=sys.stderr)


def check_adaptive(args, doc, rig) -> tuple[float | None, int | None]:
    """The adaptive tolerance and curve budget of ``deform`` (flags, else the rig's), checked
    before any precompute: SolverError / RigError name the flag."""
    max_error, max_curves = args.max_error, args.max_curves
    if max_error is None and rig is not None and rig.adaptive:
        max_error = rig.adaptive.get("max_error")
        max_curves = max_curves or rig.adaptive.get("max_curves")
    if max_curves is not None and max_error is None:
        raise RigError("--max-curves needs --max-error (the tolerance adaptive refinement aims at)")
    if max_error is not None:
        names = ("--max-error", "--max-curves") if args.max_error is not None else \
            ("adaptive.max_error", "adaptive.max_curves")
        adaptive.check_budget(max_error, max_curves, doc.curve_count(), names=names)
        limits.check_tolerance(max_error, drawing_scale(doc.rest_points()), names[0])
    return max_error, max_curves


def cmd_deform(args) -> int:
    out = os.path.abspath(args.output)
    check_writable(out, SvgError)
    if not args.force:
        for source, what in ((args.input, "input file"), (args.rig, "rig")):
            if source:
                refuse_overwrite(out, source, error=SvgError, what=what,
                                 hint="pass --force or choose another -o")
    picture.check_dpi(args.image_dpi)
    doc, rig, notes = resume.load_drawing(args.input, args.rig,
                                          text_to_paths=args.text_to_paths)
    if args.text_to_paths:
        rig = outlined_rig(doc, rig, lambda: resume.load_drawing(args.input, args.rig)[0])
    for note in notes:
        print(f"note: {note}", file=sys.stderr)
    if args.rest:
        return write_rest(args, doc, out)
    options = {"fit_page": args.fit_page, "scale_strokes": args.scale_strokes,
               "expand_clones": not args.keep_clones}
    if rig is None:
        svgwriter.export(doc, doc.rest_points(), out, allow_overwrite_input=args.force, **options)
        print(f"wrote {args.output} (identity round trip, {len(doc.rest_points())} curves)")
        return 0
    max_error, max_curves = check_adaptive(args, doc, rig)
    check_source(doc, rig)
    apply_overrides(args, rig)
    if args.rotations:
        rig.rotations = args.rotations
    t0 = time.perf_counter()
    d = pipeline.build_from_rig(doc, rig)
    print_messages(d.field)
    T = pipeline.rig_transforms(d, rig)
    if max_error is not None:
        res = adaptive.refine(d, T, max_error=max_error, max_curves=max_curves, mode=rig.solve)
        splines = res.deformer.per_spline(res.points)
        note = (f", adaptive: {res.curves_before} → {res.curves_after} curves, "
                f"max error {float(res.errors.max()):.3g}")
    else:
        splines = d.per_spline(pipeline.solve_checked(d, rig, T))
        note = ""
    svgwriter.export(doc, splines, out, allow_overwrite_input=args.force, **options,
                     rig=None if args.plain else rig, pictures=pictures_of(args, doc, d.field, T))
    dt = time.perf_counter() - t0
    region = f" on the {d.field.region} region" if getattr(d.field, "region", None) else ""
    print(f"wrote {args.output} ({d.n_curves} curves, {len(rig.handles)} handles, "
          f"{rig.weight_kind}{region}, {rig.solve}, {rig.rotations} rotations, {dt:.2f} s{note})")
    return 0


def outlined_rig(doc, rig, plain):
    """``--text-to-paths``: say which text of ``doc`` (read with its text as outlines) stayed
    text, one line each, and return ``rig`` with its joint overrides on ``doc``'s splines —
    they name splines of the drawing with its text as text (``plain()`` reads it), and the
    outlines are splines of their own, so each moves with its element to its new index."""
    for w in doc.warnings:
        if outlines.LEFT_AS_TEXT in w:
            print(f"warning: {w}", file=sys.stderr)
    if rig is None or not rig.joints:
        return rig
    return dataclasses.replace(rig, joints=pipeline.moved_joints(plain(), doc, rig.joints))


def write_rest(args, doc, out: str) -> int:
    """``deform IN.svg --rest``: the rest drawing of an SVG that carries its rig."""
    if args.rig:
        raise RigError("--rest writes IN.svg's own rest drawing: leave --rig out")
    r = resume.load(args.input) if args.input else None
    if r is None or r.rest is None:
        raise SvgError(f"{args.input or 'the input'} carries no SplineSkin rig, so it has no "
                       "rest drawing to write back")
    svgwriter.export(r.doc, r.doc.rest_points(), out, allow_overwrite_input=args.force)
    print(f"wrote {args.output} (the rest drawing, {len(r.doc.rest_points())} curves)")
    return 0


def cmd_bench(args) -> int:
    limits.check_count(args.handles, "--handles", 1, limits.MAX_HANDLES)
    limits.check_vertex_budget(args.vertex_budget, "--vertex-budget")
    limits.check_count(args.steps, "--steps", 1, limits.MAX_STEPS)
    if args.gui:
        # The library never imports the editor; the console entry (app/shell/launch.py) runs
        # `bench --gui` itself, so only `python -m splineskin.core bench --gui` arrives here.
        raise RigError("bench --gui needs the editor: run it as `splineskin bench FILE --gui`")
    doc, _ = load_drawing(args.file)
    reg = _region_settings(args)
    rec = run_bench(doc, args.handles, args.weights, vertex_budget=args.vertex_budget,
                    steps=args.steps, flexible=not args.no_flexible,
                    region=reg.get("region", "shape"), expand=reg.get("expand"),
                    rotations=args.rotations)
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
