"""Render the 4k creature cage bent by a progressive rig: rest and deformed limit surfaces.

    .venv/bin/python bench/render3d.py [--out docs/images/bent_cage.png] [--weights bbw]

Five handles run along the body's long axis (x); handle i rotates about the y axis by an angle
growing with x, about its own position, so the limit surface bends like a curling spine. Both
limit meshes are drawn with flat Lambert shading into one PNG by a small numpy z-buffer (no
GUI toolkit needed).
"""
from __future__ import annotations

import argparse
import os
import struct
import sys
import time
import zlib
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

from splineskin.core.surface.obj import load_obj  # noqa: E402
from splineskin.core.surface.skinning import WEIGHT_KINDS_3D, precompute  # noqa: E402
from splineskin.core.surface.subdiv import limit_surface  # noqa: E402


def rot_y(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def bending_rig(points: np.ndarray, k: int = 5, angle: float = 1.4):
    """Handles on the surface's top line at k stations along x and their (k,3,4) transforms."""
    x = points[:, 0]
    stations = np.linspace(x.min() + 0.1 * np.ptp(x), x.max() - 0.1 * np.ptp(x), k)
    handles = []
    for xs in stations:
        near = np.flatnonzero(np.abs(x - xs) < 0.03 * np.ptp(x))
        handles.append(points[near[np.argmax(points[near, 2])]])    # the back, at that x
    handles = np.array(handles)
    T = []
    for i, h in enumerate(handles):
        R = rot_y(-angle * i / (k - 1))                              # tail end stays, head curls
        T.append(np.concatenate([R, (h - R @ h)[:, None]], axis=1))
    # chain the pivots so the spine stays connected: each handle follows the rotated segment
    for i in range(1, k):
        prev_moved = T[i - 1][:, :3] @ handles[i] + T[i - 1][:, 3]
        T[i][:, 3] += prev_moved - handles[i]
    return handles, np.array(T)


def write_png(path: Path, rgb: np.ndarray) -> None:
    """Minimal PNG writer (8-bit RGB, zlib), so the script needs no GUI toolkit."""
    h, w, _ = rgb.shape
    raw = b"".join(b"\x00" + rgb[y].tobytes() for y in range(h))

    def chunk(tag: bytes, data: bytes) -> bytes:
        return (struct.pack(">I", len(data)) + tag + data
                + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF))

    png = (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
           + chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b""))
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_bytes(png)
    os.replace(tmp, path)


def render(img: np.ndarray, zbuf: np.ndarray, P: np.ndarray, quads: np.ndarray,
           view: np.ndarray, origin, scale: float, color) -> None:
    """Flat-shaded z-buffer rendering of quads into ``img`` (H,W,3) uint8, in place.

    Each quad is split into two triangles, each triangle sampled on a barycentric grid finer
    than a pixel; the nearest sample wins each pixel (pure numpy: a point-splat z-buffer).
    (QPainter.drawPolygon in a 10⁵-call loop crashed PySide6 6.12 with "none_dealloc".)
    """
    Hh, Ww, _ = img.shape
    Q = P @ view.T
    tris = np.concatenate([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]])
    A, B, C = Q[tris[:, 0]], Q[tris[:, 1]], Q[tris[:, 2]]
    normal = np.cross(B - A, C - A)
    normal /= np.linalg.norm(normal, axis=1, keepdims=True).clip(min=1e-300)
    light = np.array([-0.4, 0.6, 0.7])
    light /= np.linalg.norm(light)
    shade = 0.2 + 0.8 * np.abs(normal @ light)
    m = 6
    i, j = np.meshgrid(np.arange(m + 1), np.arange(m + 1), indexing="ij")
    keep = i + j <= m
    a, b = i[keep] / m, j[keep] / m                                        # (s,)
    pts = (A[:, None] * (1 - a - b)[None, :, None] + B[:, None] * a[None, :, None]
           + C[:, None] * b[None, :, None]).reshape(-1, 3)
    col = np.repeat(shade, a.size)
    px = np.round(origin[0] + scale * pts[:, 0]).astype(np.int64)
    py = np.round(origin[1] - scale * pts[:, 1]).astype(np.int64)
    ok = (px >= 0) & (px < Ww) & (py >= 0) & (py < Hh)
    pix = py[ok] * Ww + px[ok]
    depth = -pts[ok, 2]                                                   # viewer at +z
    order = np.lexsort((depth, pix))
    first = np.unique(pix[order], return_index=True)[1]
    win = order[first]
    pix_w, depth_w, col_w = pix[win], depth[win], col[ok][win]
    zf = zbuf.reshape(-1)
    closer = depth_w < zf[pix_w]
    zf[pix_w[closer]] = depth_w[closer]
    flat = img.reshape(-1, 3)
    flat[pix_w[closer]] = np.clip(np.outer(col_w[closer], color), 0, 255).astype(np.uint8)


def disc(img: np.ndarray, x: float, y: float, r: float, color) -> None:
    Hh, Ww, _ = img.shape
    yy, xx = np.mgrid[0:Hh, 0:Ww]
    img[(xx - x) ** 2 + (yy - y) ** 2 <= r * r] = color


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cage", default=str(ROOT / "resources" / "cages" / "creature.obj"))
    ap.add_argument("--out", default=str(ROOT / "docs" / "images" / "bent_cage.png"))
    ap.add_argument("--weights", default="bbw", choices=WEIGHT_KINDS_3D)
    ap.add_argument("--levels", type=int, default=2)
    args = ap.parse_args()

    cage = load_obj(args.cage)
    t0 = time.perf_counter()
    rest_points = limit_surface(cage, args.levels).M @ cage.vertices
    handles, T = bending_rig(rest_points)
    op = precompute(cage, handles, levels=args.levels, weights=args.weights)
    t1 = time.perf_counter()
    new_cage = op.solve(T)
    t2 = time.perf_counter()
    bent = op.limit_points(new_cage)
    print(f"precompute+weights {t1 - t0:.2f} s, one update {1e3 * (t2 - t1):.3f} ms, "
          f"{op.surface.n_samples} samples, energy fit {op.energy(new_cage, T):.3g} vs LBS of "
          f"the cage {op.energy(op.lbs_cage(T), T):.3g}")

    # 3/4 view: turn 0.5 rad about z, then look along +y with z up.
    c, sn = np.cos(0.5), np.sin(0.5)
    view = np.array([[c, -sn, 0], [0, 0, 1], [-sn, -c, 0]])
    W, H = 1600, 800
    img = np.full((H, W, 3), 250, dtype=np.uint8)
    zbuf = np.full((H, W), np.inf)
    both = np.concatenate([rest_points, bent]) @ view.T
    center = 0.5 * (both.min(axis=0) + both.max(axis=0))
    scale = 0.85 * min(W / 2 / np.ptp(both[:, 0]), H / np.ptp(both[:, 1]))
    moved_handles = np.einsum("jdc,jc->jd", T[:, :, :3], handles) + T[:, :, 3]
    for k, (P, Hs) in enumerate(((rest_points, handles), (bent, moved_handles))):
        origin = (W / 4 + k * W / 2 - scale * center[0], H / 2 + scale * center[1])
        render(img, zbuf, P, op.surface.quads, view, origin, scale, (120, 170, 230))
        for h in Hs @ view.T:
            disc(img, origin[0] + scale * h[0], origin[1] - scale * h[1], 6, (210, 30, 30))
    img[20:H - 20, W // 2] = 160
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    write_png(out, img)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
