"""The editor's live pictures: one drag step's mesh draw of a 1-megapixel picture on screen.

    python bench/picture_live.py [--repeat 20]

A 1254 × 836 picture (tools/picture_cases.py's texture) under a smooth bend, its live grid
(app/drag/pictures.py: 32 × 22 cells), drawn by core/raster/screen.py into a buffer at three
on-screen sizes — the picture at a quarter, half and the whole of a 1280 × 800 canvas's width —
from the pyramid level the editor picks. Prints the median time of ``--repeat`` draws (plus
zeroing the buffer, as each step does) and the cost per drawn pixel. The whole drag step with
such a picture: ``splineskin bench bench/cache/photo1mp.svg --gui`` (docs/BENCHMARKS.md).
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))


def main(argv=None) -> int:
    import numpy as np
    from picture_cases import texture
    from splineskin.app.drag.pictures import grid_cells
    from splineskin.core.raster import screen
    from splineskin.core.svg.picture import grid, grid_triangles

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=20)
    args = ap.parse_args(argv)
    w, h = 1254, 836
    rgba = np.concatenate([texture(w, h), np.full((h, w, 1), 255, np.uint8)], axis=-1)
    levels = [screen.packed(lv) for lv in screen.pyramid(rgba)]
    nx, ny = grid_cells(w, h)
    uv = grid(np.array([0.0, 0.0, w, h]), nx, ny).reshape(-1, 2)
    tris = grid_triangles(nx, ny)
    print(f"live picture draw: {w}×{h} source, {nx}×{ny} cells, median of {args.repeat}")
    print("| on screen (px wide) | pixels drawn | level | ms | ns / pixel |")
    print("|---|---|---|---|---|")
    for width in (320, 640, 1280):
        s = width / w
        xy = np.column_stack([uv[:, 0] * s, uv[:, 1] * s + 0.08 * width * np.sin(uv[:, 0] / w * 3)])
        xy += 2 - xy.min(axis=0)
        size = np.ceil(xy.max(axis=0) + 2).astype(int)
        level = screen.level_for(1.0 / s, len(levels))
        src, luv = levels[level], uv / 2 ** level
        out = np.zeros((size[1], size[0]), np.uint32)
        screen.draw(src, luv, xy, tris, out)          # (compiled on the first call)
        times = []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            out[:] = 0
            screen.draw(src, luv, xy, tris, out)
            times.append(time.perf_counter() - t0)
        n = int((out != 0).sum())
        ms = float(np.median(times)) * 1e3
        print(f"| {width} | {n:,} | {level} | {ms:.2f} | {ms * 1e6 / max(n, 1):.1f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
