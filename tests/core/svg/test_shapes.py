"""core.svg.shapes: rect, circle, ellipse, line, polyline and polygon as cubic sub-paths."""
from __future__ import annotations

import numpy as np
import pytest

from splineskin.core.geometry import bezier
from splineskin.core.svg import shapes


def dense(P: np.ndarray, n: int = 200) -> np.ndarray:
    return bezier.evaluate(P, np.linspace(0, 1, n)).reshape(-1, 2)


def test_rect_auto_radius_rules():
    def corner_radii(rx, ry):
        (sub,), _ = shapes.rect_subpaths(0, 0, 100, 40, rx, ry)
        pts = dense(sub.points)
        # the top edge is straight between x = rx' and 100 − rx'
        top = pts[np.abs(pts[:, 1]) < 1e-9]
        return top[:, 0].min(), sub

    assert corner_radii(10, None)[0] == pytest.approx(10)    # ry copies rx
    assert corner_radii(None, 10)[0] == pytest.approx(10)    # rx copies ry
    assert corner_radii(80, None)[0] == pytest.approx(50)    # clamped to half the width
    x0, sub = corner_radii(None, None)
    assert x0 == 0 and len(sub.points) == 4 and sub.closed   # sharp rect: 4 lines


def test_rounded_rect_corner_is_elliptic():
    (sub,), counts = shapes.rect_subpaths(0, 0, 100, 40, 20, 10)
    assert counts == {"line": 4, "quad": 0, "cubic": 0, "arc": 4}
    pts = dense(sub.points)
    corner = pts[(pts[:, 0] > 80 + 1e-9) & (pts[:, 1] < 10 - 1e-9)]
    r = ((corner[:, 0] - 80) / 20) ** 2 + ((corner[:, 1] - 10) / 10) ** 2
    np.testing.assert_allclose(r, 1.0, atol=1e-4)
    np.testing.assert_array_equal(sub.points[-1, 3], sub.points[0, 0])


def test_circle_and_ellipse_are_closed_and_accurate():
    (sub,), _ = shapes.ellipse_subpaths(5, 6, 40, 40)
    pts = dense(sub.points)
    assert sub.closed
    assert np.abs(np.linalg.norm(pts - [5, 6], axis=-1) - 40).max() <= 1e-4
    (sub,), _ = shapes.ellipse_subpaths(0, 0, 30, 10)
    pts = dense(sub.points)
    np.testing.assert_allclose((pts[:, 0] / 30) ** 2 + (pts[:, 1] / 10) ** 2, 1.0, atol=2e-5)
    assert shapes.ellipse_subpaths(0, 0, 0, 10)[0] == []


def test_polyline_polygon_line():
    (open_,), c = shapes.poly_subpaths([[0, 0], [10, 0], [10, 10]], closed=False)
    (closed,), _ = shapes.poly_subpaths([[0, 0], [10, 0], [10, 10]], closed=True)
    assert len(open_.points) == 2 and not open_.closed and c["line"] == 2
    assert len(closed.points) == 3 and closed.closed and closed.closepath
    assert shapes.poly_subpaths([[1, 1]], closed=False)[0] == []
