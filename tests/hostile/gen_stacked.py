"""Drawings with one element stacked on itself a thousand times (issue 27, from ``bench/fuzz.py``'s
``duplicate`` mutation): a long stroke, a filled shape, the children of a clip path, a clipped
path. Small files (40 KB – 1 MB) within every limit, so each command must finish: GEOS uniting
coincident outlines, k-d trees with a thousand coincident samples per leaf and per-element work
repeated for each copy once made them take minutes. Run in a subprocess under the suite's time
and memory limits; a deform's output keeps every copy."""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from tests.hostile import base
from tests.hostile.case import Case

COPIES = 1000


def _wave(cubics: int = 40) -> str:
    """Path data of a smooth open wave of ``cubics`` cubics across the 200×100 page."""
    x = np.linspace(10, 190, cubics + 1)
    y = 50 + 30 * np.sin(np.linspace(0, 5 * np.pi, cubics + 1))
    dx = (x[1] - x[0]) / 3
    dy = np.gradient(y, x) * dx
    d = [f"M{x[0]:.3f} {y[0]:.3f}"]
    for i in range(cubics):
        d.append(f"C{x[i] + dx:.3f} {y[i] + dy[i]:.3f} {x[i + 1] - dx:.3f} "
                 f"{y[i + 1] - dy[i + 1]:.3f} {x[i + 1]:.3f} {y[i + 1]:.3f}")
    return " ".join(d)


STROKE = (f'<path fill="none" stroke="#1d3557" stroke-width="6" stroke-linecap="round" '
          f'd="{_wave()}"/>')
BOX = '<rect x="20" y="20" width="60" height="50" fill="#2a7"/>'
CLIP_CHILD = '<circle cx="100" cy="50" r="40"/>'
CLIPPED = '<path d="M10 50 L190 50" stroke="#000" stroke-width="4" clip-path="url(#c)"/>'
FILLED = '<path d="M40 20 C60 0 140 0 160 20 C190 60 150 95 100 95 C50 95 10 60 40 20 Z" ' \
         'fill="#2a7" clip-path="url(#c)"/>'

DRAWINGS = {
    "stroke": base.svg(STROKE * COPIES + BOX),
    "filled-shape": base.svg(BOX * COPIES + STROKE),
    "clip-children": base.svg(f'<defs><clipPath id="c">{CLIP_CHILD * COPIES}</clipPath></defs>'
                              + FILLED + CLIPPED),
    "clipped-path": base.svg(f'<defs><clipPath id="c">{CLIP_CHILD}</clipPath></defs>'
                             + FILLED + CLIPPED * COPIES),
}

KEYED = {"fps": 24, "frames": 5, "keys": [
    {"frame": 0, "transforms": [[1, 0, 0, 1, 0, 0]] * 3},
    {"frame": 4, "transforms": [[1, 0, 0, 1, 8, 0], [1, 0, 0, 1, 0, 0], [1, 0, 0, 1, 0, 0]]}]}


def _bench(kind: str) -> list[str]:
    return ["bench", "{d}/art.svg", "--handles", "3", "--weights", kind, "--steps", "1",
            "--no-flexible", "--vertex-budget", "500"]


def _drawn(data: bytes) -> int:
    return len(re.findall(rb"<(?:path|rect|circle)\b", data))


def _keeps_every_copy(data: bytes):
    def check(folder: Path) -> list[str]:
        n, m = _drawn(data), _drawn((folder / "out.svg").read_bytes())
        return [] if m >= n else [f"the export draws {m} elements, the input {n}"]
    return check


def cases():
    out = []
    for name, data in DRAWINGS.items():
        out.append(Case("svg-stacked", f"{name}-x{COPIES}/bench-bbw", {"art.svg": data},
                        _bench("bbw"), "ok", subprocess=True))
    for name in ("stroke", "clipped-path"):
        data = DRAWINGS[name]
        out.append(Case("svg-stacked", f"{name}-x{COPIES}/deform-bbw",
                        {"art.svg": data, "rig.json": base.rig("bbw")}, list(base.DEFORM),
                        "ok", subprocess=True, check=_keeps_every_copy(data)))
        out.append(Case("svg-stacked", f"{name}-x{COPIES}/animate",
                        {"art.svg": data, "rig.json": base.rig(animation=KEYED)},
                        ["animate", "{d}/art.svg", "--rig", "{d}/rig.json", "-o",
                         "{d}/out.svg", "--jobs", "1"], "ok", subprocess=True,
                        check=_keeps_every_copy(data)))
    return out
