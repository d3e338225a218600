"""Open a deformed SVG that carries its rig: the rest drawing, the rig, the notes.

:func:`load` is the one call the CLI, the Inkscape extension and the editor make to open a
drawing: a file written with a rig (:mod:`.embed`) comes back as its rest drawing with the rig
in its current pose; any other file loads as it is (no rig). The rig's joint overrides name
splines by index: they are mapped onto the rest drawing element by element, so art added or
deleted elsewhere does not shift them (the joints of an element edited elsewhere, or gone, are
dropped).

Example
-------
>>> from splineskin.core import resume                            # doctest: +SKIP
>>> r = resume.load("out.svg")                                        # doctest: +SKIP
>>> r.doc, r.rig.transforms().shape, r.notes                          # doctest: +SKIP
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from splineskin.core import rig as rigs
from splineskin.core.errors import RigError
from splineskin.core.svg import document as svgdoc, embed, outlines
from splineskin.core.svg.document import MAX_BYTES
from splineskin.core.svg.xmltree import read_input


@dataclass
class Resumed:
    """A drawing as opened: ``doc`` (the rest drawing when the file carried a rig), ``rig``
    (the embedded rig, or None), ``notes`` (edits made elsewhere, for a status bar) and
    ``rest`` (the rest drawing's bytes when the file carried a rig, else None)."""

    doc: svgdoc.Document
    rig: rigs.Rig | None = None
    notes: list[str] = field(default_factory=list)
    rest: bytes | None = None


def load(path_or_bytes, name: str | None = None, *, text_to_paths: bool = False) -> Resumed:
    """Open an SVG (path or bytes): resumed on its rest drawing and rig when it carries one.
    ``text_to_paths``: its text as glyph outlines (:func:`splineskin.core.svg.outlines.load`).

    Raises SvgError (the drawing) or RigError (a damaged embedded rig).
    Cost: the document load plus one more pass over the file.
    """
    data, label, path = read_input(path_or_bytes, name, MAX_BYTES)
    restored = embed.restore(data) if embed.has_rig(data) else None
    read = outlines.load if text_to_paths else svgdoc.load
    if restored is None:
        doc = read(data, name=label)
        doc.path = path
        return Resumed(doc)
    doc = read(restored.rest, name=label)
    doc.path = path
    rig = None
    if restored.rig is not None:
        try:
            rig = rigs._rig_from_dict(restored.rig, f"{label}: embedded rig")
        except RigError:
            raise
        rig.joints = _mapped_joints(doc, rig.joints, restored.splines)
    return Resumed(doc, rig, list(restored.notes), restored.rest)


def _mapped_joints(doc, joints: rigs.JointMap, kept: dict[int, tuple[int, int]]) -> rigs.JointMap:
    """``joints`` (spline indices of the exported drawing) on the splines of ``doc``, through
    the elements that kept their rest state (byte offset in ``doc`` → exported first spline,
    spline count)."""
    old_to_new: dict[int, int] = {}
    for ref in doc.elements:
        rec = kept.get(ref._start)
        if rec is not None and rec[1] == len(ref.subpaths):
            for j in range(rec[1]):
                old_to_new[rec[0] + j] = ref.first_spline + j
    if not old_to_new and joints:   # nothing recorded (no element rewritten): same drawing
        return dict(joints)
    return {(old_to_new[s], j): jt for (s, j), jt in joints.items() if s in old_to_new}


def load_drawing(path: str | None, rig_path: str | None = None, *,
                 text_to_paths: bool = False):
    """(Document, Rig | None, notes): :func:`splineskin.core.rig.load_drawing`, except that an
    SVG carrying its rig is opened on its rest drawing, with its embedded rig unless
    ``rig_path`` gives another one. ``text_to_paths``: as :func:`load`'s."""
    if path and not path.endswith(".json"):
        r = load(path, text_to_paths=text_to_paths)
        rig = rigs.load_rig(rig_path) if rig_path else r.rig
        if rig is not None:     # refused before any work, as rigs.load_drawing does
            rigs.check_handles(r.doc, rig, Path(rig_path or path).name)
        return r.doc, rig, r.notes
    doc, rig = rigs.load_drawing(path, rig_path, text_to_paths=text_to_paths)
    return doc, rig, []


def embedded_rig(path) -> dict | None:
    """The JSON object of the rig embedded in the SVG at ``path`` (None without one)."""
    r = load(Path(path))
    return None if r.rig is None else rigs.rig_to_dict(r.rig)
