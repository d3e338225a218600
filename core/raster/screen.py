"""Warped pictures on screen: a triangle mesh drawn into 8-bit premultiplied pixels, fast enough
for every drag step (DESIGN.md, "Pictures and text that bend"; the editor's live pictures,
``app/drag/pictures.py``).

The export draws a warped picture with :mod:`.triangles` (float32, an antialiased rim, ~20 ns a
pixel: 12 ms for a picture covering 600,000 screen pixels — most of a frame). A drag step needs
the same map at a fraction of that, so this is its 8-bit twin:

1. **Spans.** Each triangle is drawn row by row: the pixel centres of a row inside it form one
   span, found from its three edge functions (no test per pixel of its bounding box), and along
   a span the source position moves by a constant step (the triangle's affine map).
2. **Samples.** Bilinear in premultiplied 8-bit channels (edges clamped; a span that stays
   inside the picture steps its position in 16.16 fixed point, unclamped), *written*, not
   composited, as in :mod:`.triangles`: a pixel centre on an edge shared by two triangles gets
   the same sample from both (the map is continuous there), so there are no seams.
3. **Levels.** A picture shown smaller than its pixels is sampled from a level of its
   :func:`pyramid` (each level half the one before, a 2×2 box filter), the finest at most twice
   as dense as the screen: bilinear sampling of a picture shrunk further would skip pixels
   (shimmer as it moves).
4. **Halves.** A big buffer is drawn as two bands of rows, one on the second thread
   (:data:`SPLIT_PIXELS`): each band clips every triangle to its rows, so no pixel is written
   twice.

The mesh's outer edge is not antialiased (a drag frame's art is not either on heavy frames; at
rest the exact view shows the export). Pixels are packed, one uint32 each (:func:`packed`),
blended two channels at a time in one integer with 8-bit fractions; channel order is the
caller's (the editor passes BGRA: QImage's ``Format_ARGB32_Premultiplied`` on little-endian
machines). Cost on this project's 2-core machine: 10–20 ns a drawn pixel on one core (busy
machine), about half that in two bands (``python bench/picture_live.py``); compiled (numba,
cached on disk), no GIL held. Thread: any.

Example
-------
>>> src = packed(np.full((2, 2, 4), 200, np.uint8))
>>> uv = np.array([[0, 0], [2, 0], [0, 2], [2, 2]], float)
>>> out = np.zeros((2, 2), np.uint32)
>>> draw(src, uv, uv, np.array([[0, 1, 2], [1, 3, 2]]), out)
>>> out.view(np.uint8).reshape(2, 2, 4)[..., 0].tolist()      # every pixel, every channel 200
[[200, 200], [200, 200]]
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from splineskin.core import parallel

#: Barycentric slack: a pixel centre on a shared edge is drawn by both triangles (same colour).
EPS = 1e-9
#: A level is used while the picture's pixels per screen pixel stay within this factor.
MAX_DENSITY = 2.0
#: The coarsest level kept (longer side, pixels).
MIN_LEVEL_SIDE = 8
#: A buffer of at least this many pixels is drawn in two halves of its rows, the second on the
#: process's second thread (:func:`splineskin.core.parallel.in_halves`; the kernel holds no GIL).
SPLIT_PIXELS = 100_000


def pyramid(src: np.ndarray) -> list[np.ndarray]:
    """[src, half, quarter, ...] of a (h,w,4) uint8 premultiplied picture: each level a 2×2 box
    filter of the one before (an odd last row or column is dropped), down to
    :data:`MIN_LEVEL_SIDE` pixels on the longer side."""
    levels = [np.ascontiguousarray(src, dtype=np.uint8)]
    while max(levels[-1].shape[:2]) >= 2 * MIN_LEVEL_SIDE and min(levels[-1].shape[:2]) >= 2:
        a = levels[-1].astype(np.uint16)
        h, w = (a.shape[0] // 2) * 2, (a.shape[1] // 2) * 2
        a = a[:h, :w]
        s = a[0::2, 0::2] + a[1::2, 0::2] + a[0::2, 1::2] + a[1::2, 1::2]
        levels.append(((s + 2) >> 2).astype(np.uint8))
    return levels


def level_for(density: float, count: int) -> int:
    """The level of a pyramid of ``count`` levels to sample a picture shown at ``density``
    source pixels per screen pixel (level 0 at most :data:`MAX_DENSITY`; each level halves it)."""
    if not density > MAX_DENSITY:
        return 0
    return int(min(count - 1, max(0, math.floor(math.log2(density / MAX_DENSITY)) + 1)))


def packed(rgba: np.ndarray) -> np.ndarray:
    """(h,w) uint32, one pixel an integer, of a (h,w,4) uint8 picture (its channels' order kept
    in memory: a QImage's bytes read as ``Format_ARGB32_Premultiplied``)."""
    return np.ascontiguousarray(rgba, dtype=np.uint8).view(np.uint32)[..., 0]


def draw(src: np.ndarray, uv: np.ndarray, xy: np.ndarray, tris: np.ndarray,
         out: np.ndarray) -> None:
    """Draw the mesh into ``out`` (H,W) uint32 (written where a triangle covers a pixel
    centre; other pixels keep what they had).

    ``src`` (h,w) uint32, premultiplied, four 8-bit channels a pixel (:func:`packed`); ``uv``
    (n,2) each vertex's position in ``src``'s pixels (pixel (i, j) covers [i, i+1] × [j, j+1]);
    ``xy`` (n,2) its position in ``out``'s pixels; ``tris`` (m,3) vertex indices."""
    for name, a in (("src", src), ("out", out)):
        if a.dtype != np.uint32 or a.ndim != 2 or not a.flags.c_contiguous:
            raise ValueError(f"{name} must be (h,w) contiguous uint32, got {a.dtype} {a.shape}")
    uv = np.ascontiguousarray(uv, dtype=np.float64)
    xy = np.ascontiguousarray(xy, dtype=np.float64)
    tris = np.ascontiguousarray(tris, dtype=np.int64)
    H = out.shape[0]
    rows = np.array([0, H // 2, H])

    def run(lo: int, hi: int) -> None:   # rows[lo]:rows[hi] of out, each half its own rows
        a, b = int(rows[lo]), int(rows[hi])
        _draw(src, uv, xy - np.array([0.0, a]), tris, out[a:b])

    parallel.in_halves(run, rows * out.shape[1], SPLIT_PIXELS)


@njit(cache=True, nogil=True)
def _draw(src, uv, xy, tris, out):   # pragma: no cover - compiled
    H, W = out.shape[0], out.shape[1]
    h, w = src.shape[0], src.shape[1]
    for t in range(tris.shape[0]):
        a, b, c = tris[t, 0], tris[t, 1], tris[t, 2]
        x0, y0, x1, y1, x2, y2 = xy[a, 0], xy[a, 1], xy[b, 0], xy[b, 1], xy[c, 0], xy[c, 1]
        det = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)
        if not abs(det) > 1e-12:
            continue
        inv = 1.0 / det
        # barycentric l1, l2 as affine functions of the pixel centre: l = gx * x + gy * y + g0
        g1x, g1y = (y2 - y0) * inv, -(x2 - x0) * inv
        g10 = -(g1x * x0 + g1y * y0)
        g2x, g2y = -(y1 - y0) * inv, (x1 - x0) * inv
        g20 = -(g2x * x0 + g2y * y0)
        g0x, g0y, g00 = -g1x - g2x, -g1y - g2y, 1.0 - g10 - g20
        # the source position (minus the half-pixel of the sample grid) along x and y
        du = uv[b, 0] - uv[a, 0]
        dv = uv[c, 0] - uv[a, 0]
        ux, uy, u0 = du * g1x + dv * g2x, du * g1y + dv * g2y, uv[a, 0] + du * g10 + dv * g20 - 0.5
        du = uv[b, 1] - uv[a, 1]
        dv = uv[c, 1] - uv[a, 1]
        vx, vy, v0 = du * g1x + dv * g2x, du * g1y + dv * g2y, uv[a, 1] + du * g10 + dv * g20 - 0.5
        iy0 = max(0, int(math.ceil(min(y0, y1, y2) - 0.5)))
        iy1 = min(H - 1, int(math.floor(max(y0, y1, y2) - 0.5)))
        for py in range(iy0, iy1 + 1):
            cy = py + 0.5
            # each barycentric coordinate gx * cx + (gy * cy + g0) >= -EPS bounds cx on one side
            lo, hi = _bound(g0x, g0y * cy + g00, -1e300, 1e300)
            lo, hi = _bound(g1x, g1y * cy + g10, lo, hi)
            lo, hi = _bound(g2x, g2y * cy + g20, lo, hi)
            if not hi - lo < 1e9:   # (a row through a degenerate sliver: no span)
                continue
            ix0 = max(0, int(math.ceil(lo - 0.5)))
            ix1 = min(W - 1, int(math.floor(hi - 0.5)))
            if ix1 < ix0:
                continue
            cx = ix0 + 0.5
            u = ux * cx + uy * cy + u0
            v = vx * cx + vy * cy + v0
            n = ix1 - ix0
            ue, ve = u + ux * n, v + vx * n
            if min(u, ue) >= 0.0 and max(u, ue) < w - 1.001 and \
                    min(v, ve) >= 0.0 and max(v, ve) < h - 1.001:
                _span_inside(src, w, u, v, ux, vx, out, py, ix0, ix1)
                continue
            for px in range(ix0, ix1 + 1):
                _sample(src, h, w, u, v, out, py, px)
                u += ux
                v += vx


@njit(cache=True, nogil=True, inline="always")
def _span_inside(src, w, u, v, ux, vx, out, py, ix0, ix1):   # pragma: no cover - compiled
    """A span whose samples all lie inside the picture (no clamping): positions in 16.16
    fixed point stepped by integers, the same blend as :func:`_sample`."""
    fu, fv = int(u * 65536.0 + 0.5), int(v * 65536.0 + 0.5)
    du, dv = int(round(ux * 65536.0)), int(round(vx * 65536.0))
    for px in range(ix0, ix1 + 1):
        i0, j0 = fu >> 16, fv >> 16
        tx, ty = (fu >> 8) & 255, (fv >> 8) & 255
        p00, p10, p01, p11 = src[j0, i0], src[j0, i0 + 1], src[j0 + 1, i0], src[j0 + 1, i0 + 1]
        out[py, px] = _blend(p00, p10, p01, p11, tx, ty)
        fu += du
        fv += dv


@njit(cache=True, nogil=True, inline="always")
def _bound(gx, rest, lo, hi):   # pragma: no cover - compiled
    """(lo, hi) narrowed by ``gx * cx + rest >= -EPS``."""
    if gx > 0.0:
        return max(lo, (-EPS - rest) / gx), hi
    if gx < 0.0:
        return lo, min(hi, (-EPS - rest) / gx)
    return (lo, hi) if rest >= -EPS else (1e300, -1e300)


@njit(cache=True, nogil=True, inline="always")
def _sample(src, h, w, fx, fy, out, py, px):   # pragma: no cover - compiled
    """Bilinear sample of ``src`` (h,w) uint32 — four 8-bit channels a pixel — at sample-grid
    position (fx, fy) (pixel centres at integers, edges clamped) into ``out[py, px]``: 8-bit
    fractions, two channels at a time in one integer (masks 0x00ff00ff), so four loads a
    sample instead of sixteen."""
    fu = int(min(max(fx, 0.0), w - 1.0) * 256.0 + 0.5)   # (rounded: the identity is exact)
    fv = int(min(max(fy, 0.0), h - 1.0) * 256.0 + 0.5)
    i0, j0 = fu >> 8, fv >> 8
    tx, ty = fu & 255, fv & 255
    i1, j1 = min(i0 + 1, w - 1), min(j0 + 1, h - 1)
    p00, p10, p01, p11 = src[j0, i0], src[j0, i1], src[j1, i0], src[j1, i1]
    out[py, px] = _blend(p00, p10, p01, p11, tx, ty)


@njit(cache=True, nogil=True, inline="always")
def _blend(p00, p10, p01, p11, tx, ty):   # pragma: no cover - compiled
    """The bilinear blend of four packed pixels with 8-bit fractions ``tx``, ``ty`` (0…255):
    two channels at a time in one integer (mask 0x00ff00ff; a lane holds at most
    255·256 + 128 < 2¹⁶), each stage rounded."""
    m, half = 0x00FF00FF, 0x00800080
    top = (((p00 & m) * (256 - tx) + (p10 & m) * tx + half) >> 8) & m
    bot = (((p01 & m) * (256 - tx) + (p11 & m) * tx + half) >> 8) & m
    even = ((top * (256 - ty) + bot * ty + half) >> 8) & m
    top = ((((p00 >> 8) & m) * (256 - tx) + ((p10 >> 8) & m) * tx + half) >> 8) & m
    bot = ((((p01 >> 8) & m) * (256 - tx) + ((p11 >> 8) & m) * tx + half) >> 8) & m
    odd = ((top * (256 - ty) + bot * ty + half) >> 8) & m
    return even | (odd << 8)
