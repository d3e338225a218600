"""``splineskin animate``: keyframed poses of a rig → animated SVG, Lottie, frames, GIF, WebP.

The format comes from ``-o`` (:func:`splineskin.core.anim.export.format_of`); the poses from the
rig's ``animation`` block (:mod:`splineskin.core.anim.keys`). Everything is checked before the
precompute; on a terminal a progress bar runs on stderr.
"""
from __future__ import annotations

import os
import sys
import time

from splineskin.core import pipeline
from splineskin.core.anim import export as animexport
from splineskin.core.anim.keys import MAX_FPS, MAX_FRAMES
from splineskin.core.anim.solve import frame_poses
from splineskin.core.cli.skin import add_text_to_paths, apply_overrides, check_adaptive, \
    deform_options, outlined_rig, print_messages
from splineskin.core.errors import RigError, SvgError
from splineskin.core.fileio import check_writable, refuse_overwrite
from splineskin.core.rig import check_source, load_drawing
from splineskin.core.svg import picture


def register(sub) -> None:
    p = sub.add_parser(
        "animate", help="export a rig's keyframed animation (animated SVG, Lottie, frames, GIF, WebP)",
        description="Solve every frame of the rig's animation (one matrix product for all frames) "
        "and write it. The format comes from -o: OUT.svg animated SVG, OUT.json Lottie, OUT.gif / "
        "OUT.webp a looping movie, DIR/ (ending in /) frame_0000.svg … (--png adds PNGs).")
    p.add_argument("input", nargs="?", help="input SVG (optional with a reference rig that embeds it)")
    p.add_argument("--rig", required=True, help="*.skin.json with an 'animation' block")
    p.add_argument("-o", "--output", required=True, help="OUT.svg, OUT.json, OUT.gif, OUT.webp or DIR/")
    p.add_argument("--fps", type=float, help=f"frames per second (default: the rig's; ≤ {MAX_FPS:g})")
    p.add_argument("--frames", type=int, help="number of frames (default: the rig's)")
    p.add_argument("--jobs", type=int, help="worker processes for frames and movies (default: the cores)")
    p.add_argument("--png", action="store_true", help="with DIR/: a PNG next to each frame's SVG")
    p.add_argument("--size", type=int, metavar="PX",
                   help="longer side of rendered frames in pixels (default: the page's size)")
    deform_options(p, animation=True)
    add_text_to_paths(p)
    p.add_argument("--force", action="store_true", help="overwrite existing frame files")
    p.set_defaults(func=cmd_animate)


class TerminalBar:
    """A one-line progress bar on stderr, drawn only when stderr is a terminal."""

    def __init__(self, stream=sys.stderr):
        self.stream = stream
        self.on = stream.isatty()
        self.last = -1

    def __call__(self, fraction: float, label: str) -> None:
        if not self.on:
            return
        pct = int(100 * min(max(fraction, 0.0), 1.0))
        if pct == self.last:
            return
        self.last = pct
        filled = pct * 30 // 100
        self.stream.write(f"\r[{'#' * filled}{'.' * (30 - filled)}] {pct:3d}% {label:<24}")
        self.stream.flush()

    def done(self) -> None:
        if self.on and self.last >= 0:
            self.stream.write("\r" + " " * 64 + "\r")
            self.stream.flush()


def _check_output(args) -> str:
    """The output path, checked before any work: writable, not the input or the rig."""
    out = args.output
    kind = animexport.check_request(out, png=args.png)
    if kind != "frames":
        target = os.path.abspath(out)
        check_writable(target, SvgError)
        for source, what in ((args.input, "input file"), (args.rig, "rig")):
            if source:
                refuse_overwrite(target, source, error=SvgError, what=what,
                                 hint="choose another -o")
    return out


def cmd_animate(args) -> int:
    out = _check_output(args)
    if args.fps is not None and not 0 < args.fps <= MAX_FPS:
        raise RigError(f"--fps must be in (0, {MAX_FPS:g}], got {args.fps:g}")
    if args.frames is not None and not 1 <= args.frames <= MAX_FRAMES:
        raise RigError(f"--frames must be in 1 … {MAX_FRAMES}, got {args.frames}")
    if args.jobs is not None and args.jobs < 1:
        raise RigError(f"--jobs must be ≥ 1, got {args.jobs}")
    picture.check_dpi(args.image_dpi)
    doc, rig = load_drawing(args.input, args.rig, text_to_paths=args.text_to_paths)
    if args.text_to_paths:
        rig = outlined_rig(doc, rig, lambda: load_drawing(args.input, args.rig)[0])
    if rig.animation is None:
        raise RigError(f"{args.rig} has no 'animation' block (keyframed poses): set keys in the "
                       "editor's timeline and save the rig, or add the block by hand")
    max_error, max_curves = check_adaptive(args, doc, rig)
    check_source(doc, rig)
    apply_overrides(args, rig)
    anim = rig.animation.copy()
    if args.fps is not None:
        anim.fps = args.fps
    if args.frames is not None:
        anim.frames = args.frames
    bar = TerminalBar()
    t0 = time.perf_counter()
    try:
        bar(0.0, "precompute")
        d = pipeline.build_from_rig(doc, rig)
        print_messages(d.field)
        poses = frame_poses(rig, anim)
        text = animexport.export_animation(
            doc, d, poses, out, fps=anim.fps, mode=rig.solve, png=args.png, jobs=args.jobs,
            size=args.size, scale_strokes=args.scale_strokes, expand_clones=not args.keep_clones,
            fit_page=args.fit_page, max_error=max_error, max_curves=max_curves,
            overwrite=args.force, progress=bar, image_dpi=args.image_dpi)
    finally:
        bar.done()
    print(f"{text}; {d.n_curves} curves, {len(rig.handles)} handles, {rig.solve}, "
          f"{time.perf_counter() - t0:.2f} s")
    return 0
