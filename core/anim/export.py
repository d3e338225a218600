"""One entry for every animation export: the format comes from the output's name.

=========================  ==========================================================
``OUT.svg``                animated SVG (:mod:`.svganim`)
``OUT.json``               Lottie / bodymovin JSON (:mod:`.lottie`)
``OUT.gif``, ``OUT.webp``  a looping movie of the rendered frames (:mod:`.frames`)
``DIR/`` (ends in ``/``)   ``DIR/frame_0000.svg`` … (``png=True``: ``.png`` of the same names)
=========================  ==========================================================

The CLI (``splineskin animate``) and the editor (File ▸ Export Animation) both call
:func:`export_animation` with a built deformer and every frame's pose.
"""
from __future__ import annotations

from pathlib import Path

from splineskin.core.anim import frames as framesmod
from splineskin.core.anim import svganim
from splineskin.core.anim.solve import solve_frames
from splineskin.core.errors import SvgError
from splineskin.core.fileio import write_atomic
from splineskin.core.progress import subrange
from splineskin.core.skin2d import adaptive
from splineskin.core.svg import picture

#: (label, file-dialog pattern) of each format, in menu order.
EXPORT_FORMATS = (
    ("Animated SVG", "*.svg"),
    ("Lottie JSON", "*.json"),
    ("Animated GIF", "*.gif"),
    ("Animated WebP", "*.webp"),
    ("Frame folder (SVG, PNG)", "*/"),
)


def format_of(path) -> str:
    """``svg``, ``lottie``, ``gif``, ``webp`` or ``frames`` (a folder) for an output path."""
    text = str(path)
    if text.endswith(("/", "\\")) or Path(text).is_dir():
        return "frames"
    ext = Path(text).suffix.lower()
    kinds = {".svg": "svg", ".json": "lottie", ".gif": "gif", ".webp": "webp"}
    if ext not in kinds:
        raise SvgError(f"{path}: cannot tell the format; end the name in .svg, .json, .gif or "
                       ".webp, or in / for a folder of frames")
    return kinds[ext]


def check_request(path, *, png: bool = False, fps: float = 24.0) -> str:
    """The format of ``path`` (:func:`format_of`) after checking what can be checked before
    any work: the ``png`` option needs a folder, ``fps`` must be positive. Raises SvgError."""
    kind = format_of(path)
    if not fps > 0:
        raise SvgError(f"fps must be positive, got {fps}")
    if png and kind != "frames":
        raise SvgError("--png adds PNGs to a folder of frames: end the output in '/'")
    return kind


def export_animation(doc, deformer, poses, path, *, fps: float, mode: str = "regular",
                     png: bool = False, jobs: int | None = None, size: int | None = None,
                     scale_strokes: bool = True, expand_clones: bool = True,
                     fit_page: bool = False, max_error: float | None = None,
                     max_curves: int | None = None, overwrite: bool = False, progress=None,
                     cancelled=None, image_dpi: float | None = None) -> str:
    """Solve every pose of ``poses`` (F,k,2,3) and write the animation to ``path``.

    ``max_error``: adaptive refinement over all frames (a curve splits where any frame misses;
    one topology for all). ``size``: longer side of rendered frames in px (default: the page).
    Frames and movies warp every picture that bends per frame (``image_dpi``: as
    :class:`~splineskin.core.svg.picture.Pictures`' ``dpi``); animated SVG and Lottie cannot
    animate pixels and give pictures their affine map (docs/CLI.md).
    Returns a one-line description of what was written. Raises SvgError, SolverError, Cancelled.
    """
    kind = check_request(path, png=png, fps=fps)
    if kind == "lottie" and max_error is not None:
        raise SvgError("adaptive refinement (--max-error) is not available for Lottie: its "
                       "layers keep the drawing's own curves; export SVG, frames or a movie")
    pixels = framesmod.frame_size(doc, size) if kind in ("gif", "webp") or png else (0, 0)
    solving = subrange(progress, 0.0, 0.1)
    if max_error is not None:
        res = adaptive.refine(deformer, poses, max_error=max_error, max_curves=max_curves,
                              mode=mode, cancelled=cancelled)
        points = [res.deformer.per_spline(X) for X in res.points]
        note = f", adaptive: {res.curves_before} → {res.curves_after} curves"
    else:
        points = solve_frames(deformer, poses, mode, progress=solving, cancelled=cancelled)
        note = ""
    writing = subrange(progress, 0.1, 1.0)
    options = {"scale_strokes": scale_strokes, "expand_clones": expand_clones, "fit_page": fit_page}
    F = len(poses)
    if kind == "svg":
        write_atomic(path, svganim.animated_svg(doc, points, fps, **options))
        return f"wrote {path} (animated SVG, {F} frames at {fps:g} fps{note})"
    if kind == "lottie":
        from splineskin.core.anim import lottie
        lottie.write_lottie(doc, points, fps, path, scale_strokes=scale_strokes)
        return f"wrote {path} (Lottie, {F} frames at {fps:g} fps{note})"
    if fit_page:
        raise SvgError("--fit-page is for animated SVG; frames and movies keep the page")
    options.pop("fit_page")
    field = res.deformer.field if max_error is not None else deformer.field
    pictures = (picture.Pictures(field.evaluate, poses[0], dpi=image_dpi,
                                 base=doc.path.parent if doc.path is not None else None), poses)
    if kind == "frames":
        written = framesmod.write_sequence(doc, points, path, png=png, pixels=pixels, jobs=jobs,
                                           writer_options=options, overwrite=overwrite,
                                           progress=writing, cancelled=cancelled,
                                           pictures=pictures)
        what = "SVG and PNG" if png else "SVG"
        return f"wrote {len(written)} files to {path} ({F} frames, {what}{note})"
    framesmod.write_movie(doc, points, path, fps, pixels=pixels, jobs=jobs,
                          writer_options=options, progress=writing, cancelled=cancelled,
                          pictures=pictures)
    return f"wrote {path} ({kind.upper()}, {F} frames at {fps:g} fps, {pixels[0]}×{pixels[1]} px{note})"
