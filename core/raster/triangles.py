"""Forward rasterisation of a warped picture: a triangle mesh over the source picture, its
vertices moved, each triangle filled with its barycentric coordinates (DESIGN.md, "Pictures
and text that bend").

The inverse direction (for each output pixel its rest position) needs point location in the
deformed mesh; drawing each triangle forward with its barycentric coordinates avoids it:

1. **Triangles.** For each triangle, every output pixel centre inside it (barycentric
   coordinates ≥ −ε) takes the source colour at the interpolated source position, sampled
   bilinearly in premultiplied alpha (edge pixels clamped). Colours are *written*, not
   composited, so a pixel on an edge shared by two triangles gets the same sample from both
   (the map is continuous there): no seams, and a constant opaque picture stays exactly opaque
   inside.
2. **Antialiased rim.** Only the mesh's outer boundary is antialiased: each pixel within one
   pixel of a boundary segment gets the coverage ``clamp(½ ± d)`` of its centre's distance
   ``d`` to the nearest segment (+ inside, − outside; exact for a straight edge), and a pixel
   just outside takes its colour from the nearest boundary point.

Coordinates: source positions ``uv`` in source pixels (pixel ``(i, j)`` covers
``[i, i+1] × [j, j+1]``), output positions ``xy`` in output pixels. Cost: one pass over the
pixels each triangle covers, compiled (numba, cached on disk; ~20 ns a pixel); the output is
(H,W,4) float32, 16 bytes a pixel. Thread: any (no GIL held in the kernel).

Example
-------
>>> src = np.ones((2, 2, 4), np.float32)
>>> uv = np.array([[0, 0], [2, 0], [0, 2], [2, 2]], float)
>>> out = draw(src, uv, uv, np.array([[0, 1, 2], [1, 3, 2]]), (2, 2))
>>> bool(np.allclose(out, 1.0))
True
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

#: Barycentric slack: a pixel centre on a shared edge is drawn by both triangles (same colour).
EPS = 1e-9


def draw(src: np.ndarray, uv: np.ndarray, xy: np.ndarray, tris: np.ndarray,
         size: tuple[int, int], rim: np.ndarray | None = None) -> np.ndarray:
    """The warped picture, premultiplied RGBA (H,W,4) float32.

    Parameters
    ----------
    src : (h,w,4) float32
        The source picture, premultiplied alpha, any range (usually 0…1).
    uv, xy : (n,2) float64
        Each vertex's source position and output position (pixels).
    tris : (m,3) int64
        Triangles as vertex indices.
    size : (W, H)
        Output size in pixels.
    rim : (r,2) int64, optional
        The mesh's outer boundary as vertex index pairs (antialiased); default: the edges that
        belong to one triangle only.
    """
    W, H = int(size[0]), int(size[1])
    src = np.ascontiguousarray(src, dtype=np.float32)
    uv = np.ascontiguousarray(uv, dtype=np.float64)
    xy = np.ascontiguousarray(xy, dtype=np.float64)
    tris = np.ascontiguousarray(tris, dtype=np.int64)
    if src.ndim != 3 or src.shape[2] != 4:
        raise ValueError(f"src must be (h,w,4), got {src.shape}")
    if uv.shape != xy.shape or uv.ndim != 2 or uv.shape[1] != 2:
        raise ValueError(f"uv and xy must both be (n,2), got {uv.shape} and {xy.shape}")
    if tris.ndim != 2 or tris.shape[1] != 3:
        raise ValueError(f"tris must be (m,3), got {tris.shape}")
    rim = boundary_edges(tris) if rim is None else np.ascontiguousarray(rim, dtype=np.int64)
    out = np.zeros((H, W, 4), np.float32)
    dist = np.full((H, W), np.inf)
    covered = np.zeros((H, W), np.uint8)
    _fill(src, uv, xy, tris, out, covered)
    _rim(src, uv, xy, rim, out, covered, dist)
    _coverage(out, covered, dist)
    return out


def boundary_edges(tris: np.ndarray) -> np.ndarray:
    """(r,2) the edges of ``tris`` (m,3) that belong to exactly one triangle."""
    e = np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])
    key = np.sort(e, axis=1)
    _, first, count = np.unique(key, axis=0, return_index=True, return_counts=True)
    return e[first[count == 1]]


@njit(cache=True, nogil=True, inline="always")
def _sample(src, u, v, out, py, px, scale):   # pragma: no cover - compiled
    """Bilinear sample of ``src`` at (u, v) (pixel centres at i + ½, edges clamped), times
    ``scale``, written into ``out[py, px]``."""
    h, w = src.shape[0], src.shape[1]
    fx = u - 0.5
    fy = v - 0.5
    i0 = int(math.floor(fx))
    j0 = int(math.floor(fy))
    tx = fx - i0
    ty = fy - j0
    i1 = min(max(i0 + 1, 0), w - 1)
    j1 = min(max(j0 + 1, 0), h - 1)
    i0 = min(max(i0, 0), w - 1)
    j0 = min(max(j0, 0), h - 1)
    for ch in range(4):
        top = src[j0, i0, ch] * (1.0 - tx) + src[j0, i1, ch] * tx
        bot = src[j1, i0, ch] * (1.0 - tx) + src[j1, i1, ch] * tx
        out[py, px, ch] = (top * (1.0 - ty) + bot * ty) * scale


@njit(cache=True, nogil=True)
def _fill(src, uv, xy, tris, out, covered):   # pragma: no cover - compiled
    H, W = out.shape[0], out.shape[1]
    for t in range(tris.shape[0]):
        a, b, c = tris[t, 0], tris[t, 1], tris[t, 2]
        x0, y0 = xy[a, 0], xy[a, 1]
        x1, y1 = xy[b, 0], xy[b, 1]
        x2, y2 = xy[c, 0], xy[c, 1]
        det = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)
        if not abs(det) > 1e-300:
            continue
        ix0 = max(0, int(math.ceil(min(x0, x1, x2) - 0.5)))
        ix1 = min(W - 1, int(math.floor(max(x0, x1, x2) - 0.5)))
        iy0 = max(0, int(math.ceil(min(y0, y1, y2) - 0.5)))
        iy1 = min(H - 1, int(math.floor(max(y0, y1, y2) - 0.5)))
        inv = 1.0 / det
        for py in range(iy0, iy1 + 1):
            cy = py + 0.5
            for px in range(ix0, ix1 + 1):
                cx = px + 0.5
                l1 = ((cx - x0) * (y2 - y0) - (x2 - x0) * (cy - y0)) * inv
                l2 = ((x1 - x0) * (cy - y0) - (cx - x0) * (y1 - y0)) * inv
                l0 = 1.0 - l1 - l2
                if l0 < -EPS or l1 < -EPS or l2 < -EPS:
                    continue
                u = l0 * uv[a, 0] + l1 * uv[b, 0] + l2 * uv[c, 0]
                v = l0 * uv[a, 1] + l1 * uv[b, 1] + l2 * uv[c, 1]
                _sample(src, u, v, out, py, px, 1.0)
                covered[py, px] = 1


@njit(cache=True, nogil=True)
def _rim(src, uv, xy, rim, out, covered, dist):   # pragma: no cover - compiled
    """Distance of each pixel near the boundary to it; colour of uncovered ones from there."""
    H, W = out.shape[0], out.shape[1]
    for r in range(rim.shape[0]):
        a, b = rim[r, 0], rim[r, 1]
        x0, y0 = xy[a, 0], xy[a, 1]
        dx, dy = xy[b, 0] - x0, xy[b, 1] - y0
        ll = dx * dx + dy * dy
        ix0 = max(0, int(math.floor(min(x0, x0 + dx) - 1.5)))
        ix1 = min(W - 1, int(math.ceil(max(x0, x0 + dx) + 0.5)))
        iy0 = max(0, int(math.floor(min(y0, y0 + dy) - 1.5)))
        iy1 = min(H - 1, int(math.ceil(max(y0, y0 + dy) + 0.5)))
        for py in range(iy0, iy1 + 1):
            cy = py + 0.5
            for px in range(ix0, ix1 + 1):
                cx = px + 0.5
                t = ((cx - x0) * dx + (cy - y0) * dy) / ll if ll > 0 else 0.0
                t = min(max(t, 0.0), 1.0)
                ex = x0 + t * dx - cx
                ey = y0 + t * dy - cy
                d = math.sqrt(ex * ex + ey * ey)
                if d >= dist[py, px] or d > 1.0:
                    continue
                dist[py, px] = d
                if covered[py, px] == 0:
                    u = uv[a, 0] + t * (uv[b, 0] - uv[a, 0])
                    v = uv[a, 1] + t * (uv[b, 1] - uv[a, 1])
                    _sample(src, u, v, out, py, px, 1.0)


@njit(cache=True, nogil=True)
def _coverage(out, covered, dist):   # pragma: no cover - compiled
    H, W = out.shape[0], out.shape[1]
    for py in range(H):
        for px in range(W):
            d = dist[py, px]
            if covered[py, px]:
                if d < 0.5:
                    s = 0.5 + d
                    for ch in range(4):
                        out[py, px, ch] *= s
            elif d < 0.5:
                s = 0.5 - d
                for ch in range(4):
                    out[py, px, ch] *= s
            else:
                for ch in range(4):
                    out[py, px, ch] = 0.0


@njit(cache=True, nogil=True)
def png_rows(P, body):   # pragma: no cover - compiled
    """PNG scanlines of premultiplied RGBA ``P`` (h,w,4) float32 into ``body`` (h, 4w+1)
    uint8: straight alpha rounded to 8 bits (fully transparent pixels all 0), each row
    filtered *Up* (filter byte 2, the byte-wise difference to the row above, modulo 256)."""
    h, w = P.shape[0], P.shape[1]
    prev = np.zeros(4 * w, np.uint8)
    row = np.empty(4 * w, np.uint8)
    for y in range(h):
        body[y, 0] = 2
        for x in range(w):
            a = P[y, x, 3]
            ia = min(max(int(a * 255.0 + 0.5), 0), 255)
            for c in range(3):
                v = 0
                if ia > 0:
                    v = min(max(int(P[y, x, c] / a * 255.0 + 0.5), 0), 255)
                row[4 * x + c] = v
            row[4 * x + 3] = ia
        for i in range(4 * w):
            body[y, 1 + i] = (row[i] - prev[i]) & 255
            prev[i] = row[i]


@njit(cache=True, nogil=True)
def premultiply(rgba, out):   # pragma: no cover - compiled
    """Straight RGBA ``rgba`` (h,w,4) uint8 → premultiplied ``out`` (h,w,4) float32 in 0…1."""
    for y in range(rgba.shape[0]):
        for x in range(rgba.shape[1]):
            a = rgba[y, x, 3] / 255.0
            for c in range(3):
                out[y, x, c] = rgba[y, x, c] / 255.0 * a
            out[y, x, 3] = a
