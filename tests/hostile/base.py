"""The well-formed inputs every hostile case starts from (small, generated, nothing committed)."""
from __future__ import annotations

import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

SVG = b"""<?xml version="1.0" encoding="UTF-8"?>
<svg xmlns="http://www.w3.org/2000/svg" width="200" height="100" viewBox="0 0 200 100">
  <path id="a" fill="#e63946" d="M20 20 L80 20 L80 80 L20 80 Z"/>
  <path id="b" fill="none" stroke="#000" d="M100 50 C120 10 160 10 180 50 S160 90 140 80"/>
  <circle id="c" cx="150" cy="70" r="10"/>
</svg>
"""

#: Handles inside the drawing's bounding box, one of them moved.
HANDLES = [{"position": [30, 30], "transform": [1, 0, 0, 1, 5, 0]},
           {"position": [150, 50]}, {"position": [60, 75]}]


def svg(body: str, attrs: str = 'width="200" height="100" viewBox="0 0 200 100"') -> bytes:
    """An SVG document with ``body`` inside its root."""
    return (f'<svg xmlns="http://www.w3.org/2000/svg" {attrs}>{body}</svg>').encode()


def rig_dict(kind: str = "shepard", **extra) -> dict:
    d = {"format": "splineskin-rig", "version": 1, "handles": [dict(h) for h in HANDLES],
         "weights": {"kind": kind}}
    d.update(extra)
    return d


def rig(kind: str = "shepard", **extra) -> bytes:
    """Our rig (JSON bytes) with 3 handles inside :data:`SVG`'s box."""
    return json.dumps(rig_dict(kind, **extra)).encode()


def reference_rig(**extra) -> bytes:
    """A reference ``*-deformation.json`` carrying :data:`SVG`."""
    d = {"gInputSVGText": SVG.decode(), "filename": "art.svg", "weightFunction": "shepard",
         "gHandles": [{"pos": h["position"], "transform": dict(zip(
             "abcdef", h.get("transform", [1, 0, 0, 1, 0, 0])))} for h in HANDLES],
         "gPathsControlPointConstraints": [[{"continuity": "C0", "fixed": False}] * 4]}
    d.update(extra)
    return json.dumps(d).encode()


def cage() -> bytes:
    """A closed quad cage (the bundled cube)."""
    return (ROOT / "resources" / "cages" / "cube.obj").read_bytes()


def rig3d_dict(kind: str = "shepard") -> dict:
    return {"format": "splineskin-rig-3d", "version": 1, "weights": {"kind": kind},
            "handles": [{"position": [-1, -1, -1], "transform": [1, 0, 0, 0.1, 0, 1, 0, 0,
                                                                 0, 0, 1, 0]},
                        {"position": [1, 1, 1], "transform": [1, 0, 0, 0, 0, 1, 0, 0,
                                                              0, 0, 1, 0]}]}


def rig3d(kind: str = "shepard") -> bytes:
    return json.dumps(rig3d_dict(kind)).encode()


DEFORM = ["deform", "{d}/art.svg", "--rig", "{d}/rig.json", "-o", "{d}/out.svg"]
DEFORM3D = ["deform3d", "{d}/cage.obj", "--rig", "{d}/rig3d.json", "-o", "{d}/out.obj"]
