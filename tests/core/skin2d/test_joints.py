"""Junction inference and tangent slots."""
from __future__ import annotations

import numpy as np
import pytest

from splineskin.core.errors import SolverError

from splineskin.core.geometry import bezier
from splineskin.core.skin2d.joints import (
    Joint,
    infer_all_joints,
    infer_joints,
    joint_count,
    joint_curves,
    rest_angles_deg,
    tangent_slots,
)
from tests.core.skin2d.solver_cases import circle_spline, open_wave, square_spline


def test_counts_and_curves_follow_the_reference_convention():
    assert joint_count(5, True) == 5 and joint_count(5, False) == 6
    assert joint_curves(0, 5, True) == (4, 0)          # closed: joint 0 joins the last and first
    assert joint_curves(0, 5, False) == (None, 0)      # open ends
    assert joint_curves(5, 5, False) == (4, None)
    assert joint_curves(0, 1, True) == (0, 0)          # a single cubic meets itself


def test_smooth_spline_is_c1_or_g1():
    P = circle_spline(8)
    assert {j.kind for j in infer_joints(P, True)} == {"C1"}
    assert {j.kind for j in infer_joints(P, True, flexible=True)} == {"G1"}


def test_square_corners_are_fixed_angle():
    assert [j.kind for j in infer_joints(square_spline(), True)] == ["A"] * 4


def test_open_ends_are_free_and_a_45_degree_corner_is_c0():
    a, b, c = (0, 0), (10, 0), (20, 10)
    P = np.array([bezier.line_to_cubic(a, b), bezier.line_to_cubic(b, c)])
    assert [j.kind for j in infer_joints(P, False)] == ["free", "C0", "free"]
    assert [j.kind for j in infer_joints(open_wave(), False)][0] == "free"


def test_nearly_smooth_within_8_degrees_is_smooth_not_beyond():
    def kink(deg):
        t = np.radians(deg)
        b = np.array([10.0, 0.0])
        c = b + 10 * np.array([np.cos(t), np.sin(t)])
        return np.array([bezier.line_to_cubic((0, 0), b), bezier.line_to_cubic(b, c)])

    assert infer_joints(kink(7.0), False)[1].kind == "C1"
    assert infer_joints(kink(9.0), False)[1].kind == "C0"
    assert infer_joints(kink(90.3), False)[1].kind == "A"
    assert infer_joints(kink(-89.6), False)[1].kind == "A"
    assert infer_joints(kink(91.0), False)[1].kind == "C0"


def test_zero_length_handles_use_the_next_distinct_point():
    P = np.array([[0, 0], [0, 0], [5, 5], [10, 0]], float)   # P1 == P0
    Q = np.array([[0, 0], [5, 5], [10, 0], [10, 0]], float)  # P2 == P3
    dot = np.zeros((4, 2))
    end, start = tangent_slots(np.stack([P, Q, dot]), 1e-9)
    assert start.tolist() == [2, 1, -1] and end.tolist() == [2, 1, -1]
    # tangent of Q at its end is (10,0)-(5,5); of P at its start (5,5)-(0,0): 90° apart
    angles = rest_angles_deg(np.stack([Q, P + [10, 0]]), False, 1e-9)
    assert np.isnan(angles[[0, 2]]).all() and angles[1] == pytest.approx(90.0)
    # the two slot rules agree with the per-curve ones, and a closed spline wraps around
    closed = rest_angles_deg(np.stack([Q, P + [10, 0]]), True, 1e-9)
    assert closed[1] == pytest.approx(90.0) and np.isfinite(closed[0])


def test_tangent_slots_take_the_next_distinct_point_for_every_pattern():
    """Every pattern of coincident control points (and a per-curve tolerance)."""
    rng = np.random.default_rng(2)
    base = rng.random((4, 2))
    curves = []
    for mask in range(16):                       # which of P0..P3 collapse onto P0 or P3
        c = base.copy()
        for i in range(4):
            if mask >> i & 1:
                c[i] = c[0] if i < 2 else c[3]
        curves.append(c)
    curves.append(np.zeros((4, 2)))              # all four coincide: no tangent
    P = np.stack(curves)
    end, start = tangent_slots(P, np.full(len(P), 1e-9))
    for c, e, s in zip(P, end, start):
        differ_back = [k for k in (2, 1, 0) if np.linalg.norm(c[3] - c[k]) > 1e-9]
        differ_on = [m for m in (1, 2, 3) if np.linalg.norm(c[m] - c[0]) > 1e-9]
        assert e == (differ_back[0] if differ_back else -1)
        assert s == (differ_on[0] if differ_on else -1)


def test_every_spline_is_inferred_with_its_own_tolerance():
    # a spline a million units wide beside a tiny one whose handles are 1e-5 long: the tiny
    # one's joint is smooth (its own tolerance, 1e-9), not degenerate (the big one's, 1e-3)
    big = np.array([bezier.line_to_cubic((0, 0), (1e6, 0)), bezier.line_to_cubic((1e6, 0), (2e6, 0))])
    tiny = np.array([[[0, 0], [0, 1e-5], [1, 1 - 1e-5], [1, 1]],
                     [[1, 1], [1, 1 + 1e-5], [2, 2 - 1e-5], [2, 2]]], float) + [0, 5]
    rest = np.concatenate([big, tiny])
    both = infer_all_joints(rest, np.array([0, 2, 4]), np.array([False, False]))
    assert [j.kind for j in both[1]] == ["free", "C1", "free"]
    assert both == [infer_joints(big, False), infer_joints(tiny, False)]


def test_degenerate_curve_gives_c0():
    P = np.array([bezier.line_to_cubic((0, 0), (10, 0)), np.tile([10.0, 0.0], (4, 1)),
                  bezier.line_to_cubic((10, 0), (20, 0))])
    assert [j.kind for j in infer_joints(P, False)] == ["free", "C0", "C0", "free"]


def test_bad_kind_and_shape():
    with pytest.raises(SolverError, match="joint kind"):
        Joint("G2")
    with pytest.raises(SolverError, match=r"\(s,4,2\)"):
        infer_joints(np.zeros((3, 3, 2)), True)
