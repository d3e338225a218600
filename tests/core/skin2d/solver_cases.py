"""Small drawings and helpers shared by the solver tests (no test functions here)."""
from __future__ import annotations

import numpy as np

from splineskin.core.geometry import bezier
from splineskin.core.skin2d.joints import Joint
from splineskin.core.weights.fields import compute_weights

IDENTITY = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])


def circle_spline(n: int = 8, r: float = 50.0, c=(60.0, 50.0), wobble: float = 0.0) -> np.ndarray:
    """A closed spline of ``n`` smooth cubics approximating a circle → (n,4,2)."""
    th = np.linspace(0, 2 * np.pi, n + 1)
    rr = r * (1 + wobble * np.sin(3 * th))
    pts = np.c_[np.cos(th), np.sin(th)] * rr[:, None] + c
    k = 4 / 3 * np.tan(np.pi / (2 * n))
    tang = np.c_[-np.sin(th), np.cos(th)] * (rr * k)[:, None]
    return np.stack([pts[:-1], pts[:-1] + tang[:-1], pts[1:] - tang[1:], pts[1:]], axis=1)


def square_spline(a=(0.0, 0.0), size: float = 40.0) -> np.ndarray:
    """A closed square of four line cubics (90° corners) → (4,4,2)."""
    x, y = a
    c = [(x, y), (x + size, y), (x + size, y + size), (x, y + size), (x, y)]
    return np.array([bezier.line_to_cubic(c[i], c[i + 1]) for i in range(4)])


def open_wave(n: int = 5, length: float = 100.0, amp: float = 10.0, y0: float = 120.0) -> np.ndarray:
    """An open, smooth S-wave of ``n`` cubics → (n,4,2)."""
    xs = np.linspace(0, length, n + 1)
    ys = y0 + amp * np.sin(np.linspace(0, np.pi * 2, n + 1))
    dx = length / n / 3
    slope = np.gradient(ys, xs)
    P = np.stack([np.c_[xs[:-1], ys[:-1]],
                  np.c_[xs[:-1] + dx, ys[:-1] + slope[:-1] * dx],
                  np.c_[xs[1:] - dx, ys[1:] - slope[1:] * dx],
                  np.c_[xs[1:], ys[1:]]], axis=1)
    return P


def drawing():
    """(rest (S,4,2), offsets, closed) with a closed smooth blob, a square and an open wave."""
    parts = [circle_spline(8, wobble=0.15), square_spline((130, 10)), open_wave()]
    rest = np.concatenate(parts)
    offsets = np.cumsum([0] + [len(p) for p in parts])
    closed = np.array([True, True, False])
    return rest, offsets, closed


def all_joints(offsets, closed, kind: str, pinned_every: int = 0):
    """Every joint ``kind`` (open ends free); pin every ``pinned_every``-th joint if > 0."""
    out = []
    for i in range(len(offsets) - 1):
        n = int(offsets[i + 1] - offsets[i])
        m = n if closed[i] else n + 1
        js = []
        for j in range(m):
            k = "free" if (not closed[i] and j in (0, n)) else kind
            js.append(Joint(k, bool(pinned_every) and j % pinned_every == 0))
        out.append(js)
    return out


def handles_for(rest: np.ndarray, k: int = 3, seed: int = 0) -> np.ndarray:
    """``k`` seeded random handle positions inside the drawing's bounding box."""
    rng = np.random.default_rng(seed)
    lo, hi = rest.reshape(-1, 2).min(0), rest.reshape(-1, 2).max(0)
    return lo + rng.random((k, 2)) * (hi - lo)


def random_transforms(k: int, seed: int = 1, scale: float = 0.3, shift: float = 15.0) -> np.ndarray:
    """Seeded random affine transforms near identity → (k,2,3)."""
    rng = np.random.default_rng(seed)
    T = np.tile(IDENTITY, (k, 1, 1))
    T[:, :, :2] += scale * (rng.random((k, 2, 2)) - 0.5)
    T[:, :, 2] += shift * (rng.random((k, 2)) - 0.5) * 2
    return T


def tangents(X: np.ndarray, offsets, closed):
    """Yield (spline, joint, end-tangent u, start-tangent v, P3, Q0) at every interior joint."""
    for i in range(len(offsets) - 1):
        a, b = int(offsets[i]), int(offsets[i + 1])
        n = b - a
        joints = range(n) if closed[i] else range(1, n)
        for j in joints:
            P = X[a + (j - 1) % n]
            Q = X[a + j]
            yield i, j, P[3] - P[2], Q[1] - Q[0], P[3], Q[0]


def field_for(kind, rest, k=4, seed=0):
    """A weight field of ``kind`` for rest curves ``rest`` (harmonic: a cage around them)."""
    if kind == "harmonic":  # the handles must be a simple cage around the art
        lo, hi = rest.reshape(-1, 2).min(0) - 20, rest.reshape(-1, 2).max(0) + 20
        H = np.array([lo, [hi[0], lo[1]], hi, [lo[0], hi[1]]])[:k]
    else:
        H = handles_for(rest, k, seed)
    return compute_weights(kind, H, rest.reshape(-1, 2), vertex_budget=800)
