"""Facing distances of boundary samples, compiled (numba): the shape region's gap-aware margin
and the shape mesher's thickness ask, for every boundary sample, how far the nearest sample is
that *faces* it (both normals within 60° of the line joining them).

A pair search (``cKDTree.query_pairs``) followed by numpy filtering materialises every pair
within the radius — millions on a 100k-curve page, nearly all of them neighbours along the same
ring that fail the test — and costs seconds. Here the samples are bucketed in a grid of cells
at least the radius wide, and each sample scans the 3 × 3 cells around it once: the same pairs
(distance ≤ radius, > 0), tested as they are met, nothing stored.

Compiled on first use and cached on disk (``cache=True``); imported only where a shape region
or mesh is built.
"""
from __future__ import annotations

import numpy as np
from numba import njit

#: Cells per sample at most (a sparse drawing gets wider cells instead of a huge empty grid).
CELLS_PER_POINT = 4


def facing_distance(points: np.ndarray, normals: np.ndarray, radius: float, cos_min: float,
                    outward: bool) -> np.ndarray:
    """(b,) distance from each of ``points`` (b,2) with unit ``normals`` (b,2) to the nearest
    other sample within ``radius`` that faces it: ``s n_i·u > cos_min`` and ``s n_j·(−u) >
    cos_min`` with ``u`` the unit vector from i to j and ``s`` = 1 across empty space
    (``outward``), −1 across the material; ``inf`` where none does."""
    points = np.ascontiguousarray(points, dtype=np.float64)
    normals = np.ascontiguousarray(normals, dtype=np.float64)
    n = len(points)
    out = np.full(n, np.inf)
    if n < 2 or not radius > 0:
        return out
    lo = points.min(axis=0)
    span = points.max(axis=0) - lo
    cell = float(radius)
    # (cells never narrower than the radius, so the 3 × 3 block around a sample holds every
    # sample within the radius; wider ones when the grid would be mostly empty)
    while (span[0] / cell + 1) * (span[1] / cell + 1) > CELLS_PER_POINT * n + 16:
        cell *= 2.0
    nx = int(span[0] / cell) + 1
    ny = int(span[1] / cell) + 1
    cx = np.minimum((points[:, 0] - lo[0]) / cell, nx - 1).astype(np.int64)
    cy = np.minimum((points[:, 1] - lo[1]) / cell, ny - 1).astype(np.int64)
    key = cy * nx + cx
    order = np.argsort(key, kind="stable")
    start = np.searchsorted(key[order], np.arange(nx * ny + 1))
    _scan(points, normals, float(radius) ** 2, 1.0 if outward else -1.0, float(cos_min),
          cx, cy, nx, ny, order, start, out)
    return out


@njit(cache=True, nogil=True)
def _scan(points, normals, r2, sign, cos_min, cx, cy, nx, ny, order, start, out):
    for i in range(len(points)):
        xi, yi = points[i, 0], points[i, 1]
        nxi, nyi = normals[i, 0], normals[i, 1]
        best = out[i]
        for gy in range(max(cy[i] - 1, 0), min(cy[i] + 2, ny)):
            for gx in range(max(cx[i] - 1, 0), min(cx[i] + 2, nx)):
                c = gy * nx + gx
                for q in range(start[c], start[c + 1]):
                    j = order[q]
                    dx, dy = points[j, 0] - xi, points[j, 1] - yi
                    d2 = dx * dx + dy * dy
                    if d2 > r2 or d2 == 0.0 or sign * (nxi * dx + nyi * dy) <= 0.0:
                        continue          # (too far, the same point, or behind sample i)
                    # (as the pair search did: the unit vector, then the dot products)
                    d = np.hypot(dx, dy)
                    ux, uy = dx / d, dy / d
                    if (sign * (nxi * ux + nyi * uy) > cos_min
                            and sign * (normals[j, 0] * -ux + normals[j, 1] * -uy) > cos_min
                            and d < best):
                        best = d
        out[i] = best
