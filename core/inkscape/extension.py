"""What Extensions ▸ SplineSkin runs: Inkscape's effect protocol around SplineSkin.

Inkscape (1.0 and later) runs the launcher with the options of the ``.inx`` (``--action=…``),
``--id=ID`` once per selected object (and ``--selected-nodes=…``, ignored) and, last, the path
of a temporary copy of the document; it reads the resulting document from stdout and applies
it as one undo step; empty output changes nothing. ``inkex`` parses the same way
(``inkex.base.InkscapeExtension`` / ``inkex.extensions.EffectExtension``); this module needs no
inkex, as it runs in SplineSkin's own Python.

- ``--action=deform``: the editor opens the document — only the selection when there is one
  (:func:`selection_document`: the other art left out) — resumed on its embedded rig when it
  has one; Apply writes the result with its rig, which goes back into the document
  (:func:`merge`: the selected elements replaced, everything else byte for byte). Cancel
  writes nothing. ``SPLINESKIN_HEADLESS_APPLY`` (a rig path, or ``embedded``) runs the
  editor's headless apply instead (tests).
- ``--action=reapply``: no window: the embedded rig is solved again (:func:`reposed`).
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import warnings
import tempfile
from pathlib import Path

from splineskin.core import pipeline
from splineskin.core import rig as rigs
from splineskin.core import resume
from splineskin.core.svg import embed, picture, writer as svgwriter
from splineskin.core.svg.document import CONTAINERS, SHAPES
from splineskin.core.svg.tags import ROOT_RE, retag, splice
from splineskin.core.svg.xmltree import TreeParser, split_tag, tag_end

_DRAWN = frozenset(SHAPES) | frozenset(CONTAINERS) | {"use", "text", "image"}


def parse(argv: list[str]) -> argparse.Namespace:
    """Inkscape's arguments: ``action``, ``ids`` (selected, in order), ``document`` (None:
    stdin) and ``output`` (None: stdout); unknown options are ignored, as inkex does for
    parameters an extension does not declare."""
    p = argparse.ArgumentParser(prog="splineskin_launch.py", add_help=False)
    p.add_argument("--action", choices=("deform", "reapply"), default="deform")
    p.add_argument("--id", dest="ids", action="append", default=[])
    p.add_argument("--output")
    p.add_argument("document", nargs="?")
    args, _ = p.parse_known_args(argv)
    return args


def _spans(data: bytes):
    """(root element, {id(el): (start, end)}) of SVG bytes (whole elements, tags included)."""
    tp = TreeParser(data, "document")
    root = tp.parse()
    spans = {}
    for el in root.iter():
        s, e = tp.starts[id(el)], tp.ends[id(el)]
        spans[id(el)] = (s, tag_end(data, e if data.startswith(b"</", e) else s))
    return root, spans


def selection_document(data: bytes, ids: list[str]) -> bytes:
    """``data`` with the drawn elements that neither hold nor lie in the selection ``ids``
    left out (defs, metadata and the like stay: the selection's paint and rig still resolve)."""
    root, spans = _spans(data)
    wanted = set(ids)
    drop = []

    def walk(el) -> bool:          # True: el is or holds a selected element
        if el.get("id") in wanted:
            return True
        kids = [c for c in el if isinstance(c.tag, str)]
        held = [walk(c) for c in kids]
        if any(held):
            drop.extend(spans[id(c)] for c, h in zip(kids, held)
                        if not h and split_tag(c.tag)[1] in _DRAWN)
            return True
        return False

    if not walk(root):
        return data
    return splice(data, [(s, e, b"") for s, e in drop])


def merge(original: bytes, result: bytes, ids: list[str]) -> bytes:
    """``original`` with the selected elements ``ids`` (and the copies the writer put just
    before them) taken from ``result``, our rig's metadata replaced and its namespace declared;
    every other byte stays."""
    rroot, rspans = _spans(result)
    known, ospans = _rooted(original)
    edits, meta = [], None
    for parent in rroot.iter():
        kids = [c for c in parent if isinstance(c.tag, str)]
        for i, c in enumerate(kids):
            if c.get("id") == embed.METADATA_ID:
                meta = result[slice(*rspans[id(c)])]
            if c.get("id") not in ids or c.get("id") not in known:
                continue
            s, e = rspans[id(c)]
            j = i
            while j > 0 and kids[j - 1].get(f"{{{embed.NS}}}copy") is not None:
                j -= 1
                s = rspans[id(kids[j])][0]
            os_, oe = ospans[c.get("id")]
            edits.append((os_, oe, result[s:e]))
    if meta is not None:
        if embed.METADATA_ID in known:
            edits.append(ospans[embed.METADATA_ID] + (meta,))
        else:
            close = original.rfind(b"</")
            edits.append((close, close, meta))
    if not embed.has_rig(original):
        rs = _root_start(original)
        te = tag_end(original, rs)
        edits.append((rs, te, retag(original[rs:te], {}, {f"xmlns:{embed.PREFIX}": embed.NS})))
    return splice(original, edits)


def _rooted(data: bytes):
    """({id: element}, {id: (start, end)}) of the elements of ``data`` that have an id."""
    root, spans = _spans(data)
    els = {el.get("id"): el for el in root.iter() if el.get("id")}
    return els, {k: spans[id(el)] for k, el in els.items()}


def _root_start(data: bytes) -> int:
    return ROOT_RE.search(data).start()


def reposed(data: bytes, rig_path=None) -> bytes | None:
    """The document re-solved from its rest drawing with its embedded rig (or the rig at
    ``rig_path``), written with the rig; None when there is no rig."""
    r = resume.load(data)
    rig = rigs.load_rig(rig_path) if rig_path else r.rig
    if rig is None:
        return None
    d = pipeline.build_from_rig(r.doc, rig)
    T = pipeline.rig_transforms(d, rig)
    X = pipeline.solve_checked(d, rig, T)
    # pictures bend with the pose, as the CLI's and the editor's exports (embedded ones: the
    # document here is Inkscape's temporary copy, so a linked picture keeps its affine map)
    return svgwriter.save(r.doc, d.per_spline(X), rig=rig, pictures=picture.for_pose(d, T))


def _editor(path: Path, result: Path) -> int:
    """Run the editor on ``path``; Apply writes ``result``."""
    cmd = [sys.executable, "-m", "splineskin.app.shell.launch", "--inkscape-apply", str(result)]
    headless = os.environ.get("SPLINESKIN_HEADLESS_APPLY")
    if headless:
        cmd.append("--headless-apply")
        if headless != "embedded":
            cmd += ["--rig", headless]
    return subprocess.call([*cmd, str(path)], stdout=sys.stderr)


def run(args: argparse.Namespace, data: bytes) -> bytes | None:
    """The document to hand back to Inkscape (None: nothing changed)."""
    part = selection_document(data, args.ids) if args.ids else data
    if args.action == "reapply":
        out = reposed(part)
        if out is None:
            print("SplineSkin: this document carries no SplineSkin rig to re-apply "
                  "(use Extensions ▸ SplineSkin ▸ Deform… first)", file=sys.stderr)
            return None
    else:
        with tempfile.TemporaryDirectory(prefix="splineskin-inkscape-") as tmp:
            src, result = Path(tmp) / "drawing.svg", Path(tmp) / "result.svg"
            src.write_bytes(part)
            rc = _editor(src, result)
            if rc != 0 or not result.is_file() or result.stat().st_size == 0:
                return None
            out = result.read_bytes()
    return merge(data, out, args.ids) if args.ids else out


def main(argv: list[str] | None = None) -> int:
    """The launcher's entry: read the document, write the result to stdout (or --output)."""
    args = parse(list(sys.argv[1:] if argv is None else argv))
    data = Path(args.document).read_bytes() if args.document else sys.stdin.buffer.read()
    try:
        with warnings.catch_warnings(record=True) as caught:   # one line each, as the CLI's
            warnings.simplefilter("always")
            out = run(args, data)
    except Exception as err:   # Inkscape shows stderr to the artist; the document stays
        print(f"SplineSkin: {err}", file=sys.stderr)
        return 1
    for w in caught:
        print(f"SplineSkin: warning: {w.message}", file=sys.stderr)
    if out is None:
        return 0
    if args.output:
        Path(args.output).write_bytes(out)
    else:
        sys.stdout.buffer.write(out)
        sys.stdout.flush()
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
