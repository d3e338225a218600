"""The editor's file flows: open, import, save and export, and which drawing a rig belongs to.

Qt-light and testable without a window: every flow works on an
:class:`~splineskin.app.model.document.EditorDocument` (the model) and asks the user, when it must,
through a callable it is given; it returns what the window needs to update itself (an
:class:`Opened`) and raises :class:`~splineskin.core.errors.SplineSkinError` (or ``OSError``)
for the window to show. The window (``app/shell/window.py``) asks the questions and shows the
results; its menus are ``menus.py``, its messages ``messages.py``.

Rules that live here and nowhere else in the editor:

* ``drawing.svg`` saves its rig as ``drawing.skin.json`` beside it (:func:`rig_path_for`);
* a rig names its drawing by file name beside it (or by absolute path when saved elsewhere);
  reopening it finds the drawing beside the rig or at that path, the one whose SHA-256 matches
  first (:func:`find_drawing`), and asks only when neither exists;
* "Save Drawing As" writes the deformed drawing and makes it the document's file
  (:func:`save_drawing_as`); ``.svgz`` names are written gzip-compressed;
* after a bake the rest drawing is not a file on disk, so saving the rig writes it beside the
  rig as ``NAME-rest.svg``;
* the input drawing is overwritten only when the user agreed (:func:`is_input`, then
  ``allow_overwrite_input``).

Format detection, the SHA mismatch warning and the reference's joint indices are core's
(:mod:`splineskin.core.rig`).
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from splineskin.core import fileio, pipeline
from splineskin.core import rig as crig
from splineskin.core.errors import RigError, SplineSkinError, SplineSkinWarning
from splineskin.core.svg import document as svgdoc
from splineskin.core.svg import picture, writer as svgwriter

RIG_SUFFIX = ".skin.json"
#: ``ask_svg(caption, start_folder) -> path or ""``: the window's "where is the drawing?" dialog.
AskSvg = Callable[[str, Path], str]


@dataclass
class Opened:
    """What a flow opened: the drawing file (None: embedded or the current one), our rig file
    to save back to (None: none yet), warnings for the user and files for the recent list."""

    svg_path: Path | None = None
    rig_path: Path | None = None
    warnings: list = field(default_factory=list)
    recent: list = field(default_factory=list)


def rig_path_for(svg: Path) -> Path:
    """Default rig file beside an SVG: ``drawing.svg`` → ``drawing.skin.json``."""
    return svg.with_name(svg.stem + RIG_SUFFIX)


def default_rig_path(doc) -> Path:
    """Where "Save Rig As" starts: beside the drawing, else in the working folder."""
    if doc.path is not None:
        return rig_path_for(doc.path)
    return Path.cwd() / (Path(doc.source.name).stem + RIG_SUFFIX)


def default_export_path(doc) -> Path:
    """Where "Export" starts: ``drawing-deformed.svg`` beside the drawing."""
    base = doc.path if doc.path is not None else Path.cwd() / Path(doc.source.name).name
    return base.with_name(base.stem + "-deformed.svg")


def with_rig_suffix(path: Path) -> Path:
    """``path`` as a rig file name (``.skin.json`` added unless it ends in ``.json``)."""
    return path if path.name.endswith(".json") else path.with_name(path.name + RIG_SUFFIX)


def is_input(doc, path) -> bool:
    """True when writing ``path`` would replace the drawing ``doc`` was opened from."""
    return doc.path is not None and fileio.same_file(path, doc.path)


# -- opening ----------------------------------------------------------------------------------
def open_path(doc, path, ask_svg: AskSvg) -> Opened | None:
    """Open an SVG, one of our rigs or a reference rig by file name; None when the user gave up."""
    p = Path(path)
    if p.name.endswith(".json"):
        rig = crig.load_rig(p)
        if rig.reference_paths:
            return import_reference(doc, p, rig)
        return open_rig(doc, p, rig, ask_svg)
    resumed = doc.load_svg(p)    # a deformed export resumes on its rest drawing and rig
    notes = list(resumed.notes)
    if resumed.rig is not None:
        doc.apply_rig(resumed.rig)
        notes.append(f"{p.name}: resumed its embedded rig ({len(resumed.rig.handles)} handles)")
    return Opened(svg_path=p, recent=[p], warnings=notes)


def drawing_candidates(rig, rig_file: Path) -> list[Path]:
    """The files that may be ``rig``'s drawing (read from ``rig_file``), in order: its name
    beside the rig, then the path it records (relative paths are taken from the rig's
    folder). Only those that exist."""
    name = (rig.source or {}).get("name")
    if not name:
        return []
    recorded = Path(name) if Path(name).is_absolute() else rig_file.parent / name
    out = []
    for p in (rig_file.with_name(Path(name).name), recorded):
        if p.is_file() and not any(fileio.same_file(p, q) for q in out):
            out.append(p)
    return out


def drawing_of(rig, rig_file: Path) -> Path | None:
    """The drawing file ``rig`` names, if one exists (:func:`find_drawing` without loading)."""
    found = drawing_candidates(rig, rig_file)
    return found[0] if found else None


def find_drawing(rig, rig_file: Path):
    """(path, loaded drawing) of ``rig``'s drawing: the first candidate whose SHA-256 is the
    recorded one, else the first that loads; (None, None) when there is none."""
    want = (rig.source or {}).get("sha256")
    first = None
    for p in drawing_candidates(rig, rig_file):
        try:
            drawing = svgdoc.load(str(p))
        except SplineSkinError:
            continue
        if not want or drawing.sha256 == want:
            return p, drawing
        first = first or (p, drawing)
    return first or (None, None)


def open_rig(doc, rig_file: Path, rig, ask_svg: AskSvg) -> Opened | None:
    """Our ``*.skin.json``: its drawing (found by :func:`find_drawing`, else the one the user
    picks) + the rig."""
    svg, drawing = find_drawing(rig, rig_file)
    if svg is None:
        picked = ask_svg(f"Where is the drawing of {rig_file.name}?", rig_file.parent)
        if not picked:
            return None
        svg = Path(picked)
        drawing = svgdoc.load(str(svg))
    doc.set_source(drawing, svg)
    warning = crig.source_mismatch(drawing, rig)
    doc.apply_rig(rig)
    return Opened(svg_path=svg, rig_path=rig_file, warnings=[warning] if warning else [],
                  recent=[svg, rig_file])


def import_reference(doc, path, rig=None) -> Opened:
    """The paper's ``*-deformation.json``, with the drawing it carries (else onto the current)."""
    p = Path(path)
    rig = rig if rig is not None else crig.load_rig(p)
    if not rig.reference_paths:
        raise RigError(f"{p.name} is not a reference *-deformation.json rig")
    if rig.svg_text:
        name = p.name.replace("-deformation.json", ".svg")
        doc.set_source(svgdoc.load(rig.svg_text.encode("utf-8"), name=name), None)
    elif doc.source is None:
        raise SplineSkinError(f"{p.name} carries no SVG; open its drawing first")
    doc.apply_rig(rig)
    return Opened()


def apply_rig_file(doc, rig_file) -> list[str]:
    """``--rig``: a rig of either format onto the drawing already open; the warnings."""
    rig = crig.load_rig(Path(rig_file))
    warning = crig.source_mismatch(doc.source, rig) if doc.source is not None else None
    doc.apply_rig(rig)
    return [warning] if warning else []


# -- saving -----------------------------------------------------------------------------------
def write_rig(doc, path: Path) -> None:
    """Write the session's rig to ``path``; after a bake also the rest drawing beside it."""
    src = None
    if doc.baked or doc.path is None:
        # The rest pose is not a file on disk: write it beside the rig.
        rest_svg = path.with_name(path.name.replace(RIG_SUFFIX, "").replace(".json", "")
                                  + "-rest.svg")
        fileio.write_atomic(rest_svg, doc.source.source)
        src = {"name": rest_svg.name, "sha256": doc.source.sha256}
    elif doc.path.parent.resolve() != path.parent.resolve():
        src = {"name": str(Path(doc.path).resolve()), "sha256": doc.source.sha256}
    crig.save_rig(doc.to_rig(src), path)


def export_svg(doc, path, *, allow_overwrite_input: bool = False, fit_page: bool = False,
               plain: bool = False, text_to_paths: bool = False,
               image_dpi: float | None = None, **paint) -> None:
    """Write the deformed drawing to ``path`` (never over the input unless allowed; ``.svgz``
    is gzip-compressed; with ``fit_page`` the page grows to hold the art; ``paint``:
    ``scale_strokes``, ``expand_clones`` as :func:`splineskin.core.svg.writer.save`). With
    handles and not ``plain`` the file carries its rig and rest state (docs/RIG.md), so opening
    it again resumes the pose. ``text_to_paths``: text as glyph outlines deformed with the art
    (:func:`splineskin.core.pipeline.text_outlines`: the pose solved again, UI thread; a
    drawing without text keeps its own points). ``image_dpi``: pixels per inch of the page for
    pictures that bend (None: each picture's own resolution), as ``--image-dpi``."""
    doc.require_final()     # never export a preview's points
    rig = None if plain or doc.handle_count == 0 else doc.to_rig()
    drawing, points = doc.source, doc.per_spline()
    if text_to_paths:
        pose = doc.to_rig() if doc.handle_count else None
        left: list[str] = []
        outlined = pipeline.text_outlines(doc.source, pose, notes=left)
        for line in left:      # (the Problems dock: a text with no font stays text)
            warnings.warn(SplineSkinWarning(line), stacklevel=2)
        if outlined is not None:
            drawing, points = outlined.drawing, outlined.points(pose)
    # pictures bend with the LBS field of the pose (core/svg/picture.py), linked ones read here
    paint.setdefault("pictures", picture.for_pose(doc.deformer, doc.transforms, doc.path,
                                                  dpi=image_dpi))
    svgwriter.export(drawing, points, str(path), rig=rig,
                     allow_overwrite_input=allow_overwrite_input, fit_page=fit_page, **paint)


def save_drawing_as(doc, path, *, allow_overwrite_input: bool = False, **options) -> Path:
    """File ▸ Save Drawing As: write the deformed drawing to ``path`` and make that file the
    document (its rest drawing and original; handles stay where they are, transforms become the
    identity). ``options`` as :func:`export_svg`. Returns the path."""
    p = Path(path)
    export_svg(doc, p, allow_overwrite_input=allow_overwrite_input, **options)
    doc.adopt_file(p)
    return p
