"""Render the 4k creature cage bent by a progressive rig: rest and deformed limit surfaces.

    .venv/bin/python bench/render3d.py [--out docs/images/bent_cage.png] [--weights bbw]

Five handles run along the body's long axis (x); handle i rotates about the y axis by an angle
growing with x, about its own position, so the limit surface bends like a curling spine. Both
limit meshes are drawn with flat Lambert shading, back to front (painter's algorithm), into one
PNG with QImage/QPainter (offscreen; a bench script may use Qt, core/ never does).
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from core.obj import load_obj  # noqa: E402
from core.skin3d import precompute  # noqa: E402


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


def draw(painter, P, quads, view, origin, scale, color):
    from PySide6.QtCore import QPointF, Qt
    from PySide6.QtGui import QBrush, QColor, QPolygonF

    Q = P @ view.T
    tri = Q[quads]                                                   # (f,4,3)
    normal = np.cross(tri[:, 2] - tri[:, 0], tri[:, 3] - tri[:, 1])
    normal /= np.linalg.norm(normal, axis=1, keepdims=True).clip(min=1e-300)
    light = np.array([0.3, 0.5, 0.8]) / np.linalg.norm([0.3, 0.5, 0.8])
    shade = 0.25 + 0.75 * np.abs(normal @ light)
    order = np.argsort(tri[:, :, 2].mean(axis=1))                     # far (small z) first
    # A fixed palette of brushes made once: creating a QBrush per polygon in this loop hit a
    # refcount crash ("none_dealloc") in PySide6 6.12.
    levels = 64
    brushes = []
    for i in range(levels):
        c = np.clip(np.array(color) * (i + 0.5) / levels * 1.0, 0, 255).astype(int)
        brushes.append(QBrush(QColor(int(c[0]), int(c[1]), int(c[2]))))
    level = np.clip((shade * levels).astype(int), 0, levels - 1)
    xy = np.stack([origin[0] + scale * tri[:, :, 0], origin[1] - scale * tri[:, :, 1]], axis=2)
    painter.setPen(Qt.PenStyle.NoPen)
    for f in order.tolist():
        painter.setBrush(brushes[level[f]])
        poly = QPolygonF()
        for x, y in xy[f].tolist():
            poly.append(QPointF(x, y))
        painter.drawPolygon(poly)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cage", default=str(ROOT / "resources" / "cages" / "creature.obj"))
    ap.add_argument("--out", default=str(ROOT / "docs" / "images" / "bent_cage.png"))
    ap.add_argument("--weights", default="bbw", choices=("bbw", "shepard"))
    ap.add_argument("--levels", type=int, default=2)
    args = ap.parse_args()

    os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
    from PySide6.QtCore import QPointF, Qt
    from PySide6.QtGui import QColor, QFont, QGuiApplication, QImage, QPainter

    cage = load_obj(args.cage)
    rest_points = None
    t0 = time.perf_counter()
    from core.subdiv import limit_surface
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

    app = QGuiApplication.instance() or QGuiApplication(["render3d"])  # noqa: F841
    view = rot_y(0.0) @ np.array([[1, 0, 0], [0, 0, 1], [0, -1, 0]])  # look along +y, z up
    view = np.array([[np.cos(0.5), -np.sin(0.5), 0], [0, 0, 1],
                     [-np.sin(0.5), -np.cos(0.5), 0]]) @ np.eye(3)      # 3/4 view from the side
    W, H = 1600, 800
    img = QImage(W, H, QImage.Format.Format_RGB32)
    img.fill(QColor(250, 250, 250))
    painter = QPainter(img)
    painter.setRenderHint(QPainter.RenderHint.Antialiasing, True)
    both = np.concatenate([rest_points, bent]) @ view.T
    center = 0.5 * (both.min(axis=0) + both.max(axis=0))
    scale = 0.8 * min(W / 2 / np.ptp(both[:, 0]), H / np.ptp(both[:, 1]))
    for k, (P, label) in enumerate(((rest_points, "rest"), (bent, "bent (5 handles)"))):
        origin = (W / 4 + k * W / 2 - scale * center[0], H / 2 + scale * center[1])
        draw(painter, P, op.surface.quads, view, origin, scale, (120, 170, 230))
        Hs = (handles if k == 0 else np.einsum("jdc,jc->jd", T[:, :, :3], handles)
              + T[:, :, 3]) @ view.T
        painter.setBrush(QColor(220, 40, 40))
        painter.setPen(QColor(120, 0, 0))
        for h in Hs:
            painter.drawEllipse(QPointF(origin[0] + scale * h[0], origin[1] - scale * h[1]), 6, 6)
        painter.setPen(QColor(40, 40, 40))
        painter.setFont(QFont("Sans", 16))
        painter.drawText(int(k * W / 2 + 20), 40, label)
    painter.setPen(QColor(150, 150, 150))
    painter.drawLine(W // 2, 20, W // 2, H - 20)
    painter.end()
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(args.out).with_suffix(".tmp.png")
    if not img.save(str(tmp), "PNG"):
        print(f"could not write {tmp}", file=sys.stderr)
        return 1
    os.replace(tmp, args.out)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
