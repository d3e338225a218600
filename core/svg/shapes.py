"""SVG basic shapes (``rect``, ``circle``, ``ellipse``, ``line``, ``polyline``, ``polygon``) as
cubic sub-paths, with the same conventions as path data (:mod:`splineskin.core.svg.pathdata`):
lines become thirds cubics, corners and ellipses are arcs within ``tolerance``, shapes are
closed with ``closepath`` set (their export writes ``Z``).

Example
-------
>>> (sub,), counts = ellipse_subpaths(0, 0, 2, 1, tolerance=0.01)
>>> sub.points.shape, sub.closed, counts["arc"]     # four quarter arcs
((4, 4, 2), True, 1)
>>> len(ellipse_subpaths(0, 0, 2, 1)[0][0].points)  # the default tolerance 1e-4 needs six
6
"""
from __future__ import annotations

import math

import numpy as np

from splineskin.core.geometry import bezier
from splineskin.core.svg.arcs import ARC_TOLERANCE, ArcBudget, ellipse_arc_cubics
from splineskin.core.svg.subpaths import SEGMENT_KINDS, SubPath


# --- basic shapes -----------------------------------------------------------------------

def rect_subpaths(x: float, y: float, w: float, h: float, rx: float | None, ry: float | None,
                  tolerance: float = ARC_TOLERANCE, budget: ArcBudget | None = None
                  ) -> tuple[list[SubPath], dict[str, int]]:
    """``<rect>`` as one closed sub-path; rx/ry follow SVG's auto rules (a missing one copies
    the other, both are clamped to half the width/height). Zero width or height draws nothing.
    ``budget`` pays for the corners' arc pieces."""
    counts = dict.fromkeys(SEGMENT_KINDS, 0)
    if w <= 0 or h <= 0:
        return [], counts
    if rx is None and ry is None:
        rx = ry = 0.0
    elif rx is None:
        rx = ry
    elif ry is None:
        ry = rx
    rx = min(max(rx, 0.0), w / 2.0)
    ry = min(max(ry, 0.0), h / 2.0)
    if rx == 0.0 or ry == 0.0:
        corners = np.array([[x, y], [x + w, y], [x + w, y + h], [x, y + h], [x, y]])
        counts["line"] = 4
        return [SubPath(bezier.line_to_cubic(corners[:-1], corners[1:]), True, True)], counts
    segs: list[np.ndarray] = []
    half_pi = math.pi / 2

    def edge(a, b_):
        if not np.array_equal(a, b_):  # rx = w/2 leaves no straight edge
            segs.append(bezier.line_to_cubic(a, b_))
            counts["line"] += 1

    def corner(cx, cy, theta0):
        segs.extend(ellipse_arc_cubics((cx, cy), rx, ry, 0.0, theta0, half_pi, tolerance,
                                       budget))
        counts["arc"] += 1

    # Clockwise on screen (y down) from the top edge, like Inkscape's rect→path.
    edge(np.array([x + rx, y]), np.array([x + w - rx, y]))
    corner(x + w - rx, y + ry, -half_pi)
    edge(np.array([x + w, y + ry]), np.array([x + w, y + h - ry]))
    corner(x + w - rx, y + h - ry, 0.0)
    edge(np.array([x + w - rx, y + h]), np.array([x + rx, y + h]))
    corner(x + rx, y + h - ry, half_pi)
    edge(np.array([x, y + h - ry]), np.array([x, y + ry]))
    corner(x + rx, y + ry, math.pi)
    pts = np.array(segs)
    pts[1:, 0] = pts[:-1, 3]  # join pieces exactly
    pts[-1, 3] = pts[0, 0]
    return [SubPath(pts, True, True)], counts


def ellipse_subpaths(cx: float, cy: float, rx: float, ry: float,
                     tolerance: float = ARC_TOLERANCE, budget: ArcBudget | None = None
                     ) -> tuple[list[SubPath], dict[str, int]]:
    """``<circle>``/``<ellipse>`` as one closed sub-path starting at (cx+rx, cy), clockwise on
    screen (SVG 2's direction). A zero or negative radius draws nothing. ``budget`` pays for
    the arc pieces."""
    counts = dict.fromkeys(SEGMENT_KINDS, 0)
    if rx <= 0 or ry <= 0:
        return [], counts
    pts = ellipse_arc_cubics((cx, cy), rx, ry, 0.0, 0.0, 2 * math.pi, tolerance, budget)
    pts[-1, 3] = pts[0, 0]
    counts["arc"] = 1
    return [SubPath(pts, True, True)], counts


def poly_subpaths(coords: np.ndarray, closed: bool) -> tuple[list[SubPath], dict[str, int]]:
    """``<polyline>`` / ``<polygon>`` / ``<line>`` from vertices (p,2) as one sub-path of lines."""
    counts = dict.fromkeys(SEGMENT_KINDS, 0)
    coords = np.asarray(coords, dtype=np.float64).reshape(-1, 2)
    if len(coords) < 2:
        return [], counts
    if closed and not np.array_equal(coords[0], coords[-1]):
        coords = np.concatenate([coords, coords[:1]])
    pts = bezier.line_to_cubic(coords[:-1], coords[1:])
    counts["line"] = len(pts)
    keep = ~np.all(pts == pts[:, :1], axis=(1, 2))
    if not keep.any():
        keep[0] = True
    pts = pts[keep]
    is_closed = closed or (len(pts) > 1 and np.array_equal(pts[0, 0], pts[-1, 3]))
    return [SubPath(pts, bool(is_closed), closed)], counts
