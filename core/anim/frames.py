"""Frame sequences and movies: one SVG (and PNG) per frame, GIF and WebP, in worker processes.

Each worker writes its frames' SVG with the splice writer and, for PNGs and movies, draws it
with resvg (the renderer the editor's exact view uses; ``dpi=96`` — resvg-py's default of 0
turns pt/mm/in lengths into 0). Workers are separate processes started with ``spawn`` (safe
from a threaded editor): they get the drawing's bytes and their frames' control points once, in
the initializer, and return only the encoded frames, so the parent's share of the work is small
(``--jobs 2`` is close to twice as fast on two cores). ``jobs=1`` runs in this process.

Pictures that bend are warped per frame (:mod:`splineskin.core.svg.picture`): the workers get
the LBS field (the weights, pickled once with the initializer) and every frame's pose, and
keep each picture's decoded pixels and grid weights between their frames.

Frame files are ``frame_0000.svg`` … (``.png`` of the same names); each is written atomically,
and a folder that already holds frame files is refused unless the caller allows overwriting.
"""
from __future__ import annotations

import io
import os
import shutil
import subprocess
from concurrent.futures import ProcessPoolExecutor
from functools import lru_cache
from multiprocessing import get_context
from pathlib import Path

from splineskin.core.errors import SvgError
from splineskin.core.fileio import write_atomic
from splineskin.core.progress import checkpoint
from splineskin.core.svg import document as svgdoc
from splineskin.core.svg import writer as svgwriter

#: The longest side of a rendered frame, in pixels (memory: 4 bytes a pixel per frame in flight).
MAX_SIZE = 8192
#: Frames per task sent to a worker (fewer round trips; still fine-grained for progress).
CHUNK = 4


def frame_name(f: int, ext: str) -> str:
    """``frame_0000.svg`` for frame 0 (four digits, more when the animation is longer)."""
    return f"frame_{f:04d}.{ext}"


def default_jobs() -> int:
    """The worker count when none is asked for: this machine's cores (1 if unknown)."""
    return max(1, os.cpu_count() or 1)


@lru_cache(maxsize=1)
def font_families() -> tuple[tuple[str, str], ...]:
    """resvg's generic-family options → the families fontconfig picks here (its defaults,
    Arial and Times New Roman, are often absent on Linux, and text would vanish)."""
    if shutil.which("fc-match") is None:
        return ()
    out = []
    for option, generic in (("serif_family", "serif"), ("sans_serif_family", "sans-serif"),
                            ("monospace_family", "monospace")):
        try:
            name = subprocess.run(["fc-match", "-f", "%{family[0]}", generic], capture_output=True,
                                  text=True, timeout=10).stdout.strip()
        except (OSError, subprocess.SubprocessError):
            continue
        if name:
            out.append((option, name))
    return tuple(out)


def render_png(svg: bytes, width: int, height: int) -> bytes:
    """PNG bytes of SVG bytes drawn at ``width`` × ``height`` px by resvg."""
    import resvg_py   # a runtime dependency; imported here so the reader of frames needs none
    try:
        return bytes(resvg_py.svg_to_bytes(svg_string=svg.decode("utf-8"), width=width,
                                           height=height, dpi=96, **dict(font_families())))
    except (ValueError, UnicodeDecodeError) as err:
        raise SvgError(f"resvg could not draw the frame: {err}") from None


def frame_size(doc, size: int | None) -> tuple[int, int]:
    """Pixels (width, height) of a rendered frame: the page's size, or ``size`` on its longer
    side (the page's aspect kept)."""
    w, h = float(doc.width or 0), float(doc.height or 0)
    if not (w > 0 and h > 0):
        raise SvgError(f"{doc.name} has no page size to render (width/height or viewBox)")
    if size is None:
        out = (round(w), round(h))
    else:
        if isinstance(size, bool) or not isinstance(size, int) or not 1 <= size <= MAX_SIZE:
            raise SvgError(f"--size must be a whole number of pixels in 1 … {MAX_SIZE}, got {size!r}")
        k = size / max(w, h)
        out = (round(w * k), round(h * k))
    if max(out) > MAX_SIZE or min(out) < 1:
        raise SvgError(f"a frame of {out[0]} × {out[1]} px is outside 1 … {MAX_SIZE}; pass --size")
    return max(1, out[0]), max(1, out[1])


# -- one frame, in whichever process --------------------------------------------------------------
_STATE: dict = {}


def _init(source: bytes, name: str, frames, options: dict) -> None:
    """Worker initializer: the drawing and every frame's points, once per process."""
    _STATE.update(doc=svgdoc.load(source, name=name), frames=frames, options=options)


def _work(indices: list[int]) -> list[tuple[int, bytes | None, bytes | None]]:
    """(frame, SVG bytes or None, encoded image or None) for each frame of ``indices``."""
    doc, frames, opt = _STATE["doc"], _STATE["frames"], _STATE["options"]
    out = []
    field = opt.get("pictures")
    for f in indices:
        pictures = field[0].at(field[1][f]) if field is not None else None
        svg = svgwriter.save(doc, frames[f], pictures=pictures, **opt["writer"])
        image = None
        if opt["image"]:
            png = render_png(svg, *opt["pixels"])
            image = png if opt["image"] == "png" else _movie_frame(png, opt["image"])
        out.append((f, svg if opt["keep_svg"] else None, image))
    return out


def _movie_frame(png: bytes, kind: str) -> bytes:
    """A rendered frame made ready for a movie: GIF frames on white with a 256-colour palette
    (GIF has no partial transparency), WebP frames as RGBA PNG bytes."""
    from PIL import Image
    im = Image.open(io.BytesIO(png)).convert("RGBA")
    if kind == "gif":
        white = Image.new("RGBA", im.size, (255, 255, 255, 255))
        im = Image.alpha_composite(white, im).convert("RGB").quantize(256, dither=Image.Dither.NONE)
    buf = io.BytesIO()
    im.save(buf, "PNG")
    return buf.getvalue()


def run_frames(doc, frames, *, image: str | None, keep_svg: bool, pixels=(0, 0),
               writer_options: dict | None = None, jobs: int | None = None, progress=None,
               cancelled=None, pictures=None):
    """Yield (frame, SVG bytes | None, image bytes | None) for every frame, in frame order.

    ``frames``: (F,S,4,2) or a list of per-spline lists. ``image``: None, ``"png"``, ``"gif"``
    or ``"webp"`` (what each frame is drawn into). ``jobs``: worker processes (default: the
    cores); 1 runs here. ``pictures``: (:class:`~splineskin.core.svg.picture.Pictures`, poses
    (F,k,2,3)) to warp pictures per frame, or None.
    """
    jobs = default_jobs() if jobs is None else jobs
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise SvgError(f"--jobs must be a whole number ≥ 1, got {jobs!r}")
    options = {"writer": dict(writer_options or {}), "image": image, "keep_svg": keep_svg,
               "pixels": tuple(pixels), "pictures": pictures}
    F = len(frames)
    chunks = [list(range(a, min(F, a + CHUNK))) for a in range(0, F, CHUNK)]
    done = 0
    if jobs == 1 or F <= CHUNK:
        _init(doc.source, doc.name, frames, options)
        try:
            for chunk in chunks:
                checkpoint(progress, cancelled, done / F, f"frame {done + 1}/{F}", "export")
                for item in _work(chunk):
                    done += 1
                    yield item
        finally:
            _STATE.clear()
        return
    with ProcessPoolExecutor(max_workers=min(jobs, len(chunks)), mp_context=get_context("spawn"),
                             initializer=_init,
                             initargs=(doc.source, doc.name, frames, options)) as pool:
        futures = [pool.submit(_work, c) for c in chunks]
        try:
            for fut in futures:            # in order: frames come out as the file needs them
                checkpoint(progress, cancelled, done / F, f"frame {done + 1}/{F}", "export")
                for item in fut.result():
                    done += 1
                    yield item
        except BaseException:
            for fut in futures:
                fut.cancel()
            raise


def check_folder(folder: Path, frames: int, exts: tuple[str, ...], overwrite: bool) -> None:
    """Refuse a folder whose frame files would be overwritten (unless ``overwrite``)."""
    if folder.exists() and not folder.is_dir():
        raise SvgError(f"{folder} is a file, not a folder: give a folder ending in '/' for frames")
    if overwrite or not folder.is_dir():
        return
    clash = [n for f in range(frames) for n in (frame_name(f, e) for e in exts) if (folder / n).exists()]
    if clash:
        raise SvgError(f"{folder} already holds {clash[0]} (and {len(clash) - 1} more frame "
                       "files); choose an empty folder or pass --force")


def write_sequence(doc, frames, folder, *, png: bool = False, pixels=(0, 0), jobs=None,
                   writer_options=None, overwrite: bool = False, progress=None,
                   cancelled=None, pictures=None) -> list[Path]:
    """Write ``folder/frame_0000.svg`` … (and ``.png`` of the same names with ``png``).

    Returns the written paths. The folder is made when missing.
    """
    folder = Path(folder)
    exts = ("svg", "png") if png else ("svg",)
    check_folder(folder, len(frames), exts, overwrite)
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for f, svg, image in run_frames(doc, frames, image="png" if png else None, keep_svg=True,
                                    pixels=pixels, writer_options=writer_options, jobs=jobs,
                                    progress=progress, cancelled=cancelled, pictures=pictures):
        write_atomic(folder / frame_name(f, "svg"), svg)
        written.append(folder / frame_name(f, "svg"))
        if png:
            write_atomic(folder / frame_name(f, "png"), image)
            written.append(folder / frame_name(f, "png"))
    return written


def write_movie(doc, frames, path, fps: float, *, pixels, jobs=None, writer_options=None,
                progress=None, cancelled=None, pictures=None) -> None:
    """Write an animated GIF or WebP (from ``path``'s extension) that loops forever."""
    from PIL import Image
    kind = Path(path).suffix.lower().lstrip(".")
    if kind not in ("gif", "webp"):
        raise SvgError(f"{path}: a movie must end in .gif or .webp")
    images = [Image.open(io.BytesIO(img)) for _f, _svg, img in run_frames(
        doc, frames, image=kind, keep_svg=False, pixels=pixels, writer_options=writer_options,
        jobs=jobs, progress=progress, cancelled=cancelled, pictures=pictures)]
    # GIF counts time in hundredths of a second: round each frame's time, keep the total right
    ms = [int(round((f + 1) * 1000 / fps, -1 if kind == "gif" else 0))
          - int(round(f * 1000 / fps, -1 if kind == "gif" else 0)) for f in range(len(images))]
    buf = io.BytesIO()
    extra = {"lossless": True} if kind == "webp" else {"disposal": 2}
    images[0].save(buf, kind.upper(), save_all=True, append_images=images[1:], duration=ms,
                   loop=0, **extra)
    write_atomic(path, buf.getvalue())
