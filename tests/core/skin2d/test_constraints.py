"""The constraint parameterisation's fallbacks on degenerate curves (core/skin2d/constraints.py)."""
from __future__ import annotations

import numpy as np
import pytest

from splineskin.core.errors import SplineSkinWarning
from splineskin.core.geometry import bezier
from splineskin.core.skin2d.constraints import build_parameterization
from splineskin.core.skin2d.joints import Joint


def _line(a, b):
    return bezier.line_to_cubic(a, b)


def test_a_curve_without_tangent_keeps_its_joints_c0():
    rest = np.array([_line((0, 0), (10, 0)), np.tile([10.0, 0.0], (4, 1)), _line((10, 0), (20, 0))])
    joints = [[Joint("free"), Joint("C1"), Joint("G1"), Joint("free")]]
    with pytest.warns(SplineSkinWarning, match="no tangent") as caught:
        p = build_parameterization(rest, np.array([0, 3]), np.array([False]), joints)
    assert [str(w.message)[:18] for w in caught] == ["spline 0 joint 1: ", "spline 0 joint 2: "]
    assert [j.kind for j in p.joints[0]] == ["free", "C0", "C0", "free"]
    assert len(p.e_slot) == 0


def test_handles_shared_by_two_tangent_joints_keep_one_c0():
    # joint 2 joins a curve whose last handle sits on its end (its end tangent slot is P1, which
    # its start joint uses too) to one whose first handle sits on its start (slot P2, which its
    # end joint uses too): neither side has a slot of its own to eliminate
    rest = np.array([[[0, 0], [3, 2], [7, 2], [10, 0]], [[10, 0], [13, -2], [20, 0], [20, 0]],
                     [[20, 0], [20, 0], [27, 2], [30, 0]], [[30, 0], [33, -2], [37, -2], [40, 0]]],
                    float)
    joints = [[Joint("free"), Joint("C1"), Joint("C1"), Joint("C1"), Joint("free")]]
    with pytest.warns(SplineSkinWarning, match="spline 0 joint 2: its tangent handles are shared"):
        p = build_parameterization(rest, np.array([0, 4]), np.array([False]), joints)
    assert [j.kind for j in p.joints[0]] == ["free", "C1", "C0", "C1", "free"]
    assert len(p.e_slot) == 2
    # the parameterisation still reproduces the rest curves
    z = (rest[..., 0] + 1j * rest[..., 1]).reshape(-1)
    np.testing.assert_allclose(p.slots(z[p.first_slot_of_var()]), z, atol=1e-12)
