"""``splineskin info FILE.svg [--json]``: what a drawing is made of, before deforming it.

Registered by ``core.cli`` through :func:`register`; no Qt import.
"""
from __future__ import annotations

import argparse
import json
import sys

from splineskin.core import rig as rigs
from splineskin.core import resume
from splineskin.core.svg import document as svgdoc


def register(subparsers) -> None:
    """Add the ``info`` subcommand to an ``argparse`` subparsers object."""
    p = subparsers.add_parser(
        "info", help="describe an SVG: splines, curves, segment kinds, bounding box",
        description="Load FILE.svg the way the deformer does and describe it: number of "
                    "splines (sub-paths) and cubic curves, segment kinds before conversion, "
                    "closed/open splines, bounding box of the control points (user units), "
                    "warnings.")
    p.add_argument("file", metavar="FILE.svg", help="SVG file to describe")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of text")
    p.set_defaults(func=run_info)


def describe(doc: svgdoc.Document) -> dict:
    """The ``info`` summary of a loaded document as a JSON-ready dict."""
    roles = doc.spline_roles()
    art = [i for i, r in enumerate(roles) if r == "art"]
    closed = doc.closed_flags()[art]
    companions = {}
    for r in roles:
        if r != "art":
            companions[r] = companions.get(r, 0) + 1
    return {
        "file": doc.name,
        "sha256": doc.sha256,
        "splines": len(art),
        "curves": int(sum(len(doc.splines[i].points) for i in art)),
        "closed": int(closed.sum()),
        "open": int((~closed).sum()),
        "companions": companions,
        "elements": sum(1 for e in doc.elements if e.role == "art"),
        "hidden_elements": sum(1 for e in doc.elements if e.hidden and e.role == "art"),
        "segments": {k: int(v) for k, v in doc.segment_counts.items()},
        "bbox": [float(v) for v in doc.bbox()],
        "width": doc.width,
        "height": doc.height,
        "warnings": list(doc.warnings),
    }


_COMPANION_NAMES = {"clip": "clip-path shapes", "mask": "mask shapes", "clone": "<use> clone shapes",
                   "proxy": "text/image boxes"}


def run_info(args: argparse.Namespace) -> int:
    """Print the summary of ``args.file``; SvgError propagates to ``core.cli.main`` (exit 2)."""
    r = resume.load(args.file)
    info = describe(r.doc)
    if r.rig is not None:
        info["rig"] = rigs.rig_to_dict(r.rig)
        info["notes"] = list(r.notes)
    out = sys.stdout
    if args.json:
        json.dump(info, out)
        out.write("\n")
        return 0
    seg = ", ".join(f"{k} {v}" for k, v in info["segments"].items() if v) or "none"
    x0, y0, x1, y1 = info["bbox"]
    lines = [
        f"file:      {info['file']}",
        f"size:      {info['width']:g} x {info['height']:g} px",
        f"splines:   {info['splines']} ({info['closed']} closed, {info['open']} open) "
        f"in {info['elements']} elements"
        + (f", {info['hidden_elements']} hidden" if info["hidden_elements"] else ""),
        f"curves:    {info['curves']} cubic",
    ]
    if info["companions"]:
        lines.append("follow:    " + ", ".join(
            f"{n} {_COMPANION_NAMES[k]}" for k, n in sorted(info["companions"].items()))
            + " (deformed with the art)")
    lines += [
        f"segments:  {seg} (before conversion to cubics)",
        f"bbox:      [{x0:.6g}, {y0:.6g}, {x1:.6g}, {y1:.6g}] (user units)",
    ]
    if "rig" in info:
        rig = info["rig"]
        lines.append(f"rig:       {len(rig['handles'])} handles embedded ({rig['weights']['kind']}, "
                     f"{rig['solve']}{', animated' if 'animation' in rig else ''}); the "
                     "figures above are its rest drawing's")
        lines += [f"note:      {n}" for n in info["notes"]]
    lines += [f"warning:   {w}" for w in info["warnings"]]
    out.write("\n".join(lines) + "\n")
    return 0
