"""core.svg.transform: the transform and viewBox grammars, preserveAspectRatio."""
from __future__ import annotations

import math

import numpy as np
import pytest

from splineskin.core.geometry import affine
from splineskin.core.svg import transform as tf
from splineskin.core.errors import SvgError


@pytest.mark.parametrize("text, expected", [
    # each case: the attribute, and the same transform built from the helpers
    ("translate(10)", affine.translate(10, 0)),
    ("translate(10,-5)", affine.translate(10, -5)),
    ("scale(2)", affine.scale(2, 2)),
    ("scale(2 3)", affine.scale(2, 3)),
    ("rotate(90)", affine.matrix(0, 1, -1, 0, 0, 0)),
    ("matrix(1 2 3 4 5 6)", np.array([[1.0, 3, 5], [2, 4, 6]])),
    ("skewX(45)", affine.matrix(1, 0, 1, 1, 0, 0)),
    ("skewY(45)", affine.matrix(1, 1, 0, 1, 0, 0)),
    # rotate about a centre == translate(c) rotate translate(-c)
    ("rotate(30 5 7)", affine.compose(affine.translate(5, 7), affine.compose(affine.rotate(30), affine.translate(-5, -7)))),
    # lists compose left to right, commas and odd spacing allowed
    ("translate(1,2) , scale(3)rotate(-90)",
     affine.compose(affine.translate(1, 2), affine.compose(affine.scale(3), affine.rotate(-90)))),
    ("translate(1e1 .5e1)", affine.translate(10, 5)),
    ("", affine.IDENTITY),
    (None, affine.IDENTITY),
])
def test_parse_transform(text, expected):
    np.testing.assert_allclose(tf.parse_transform(text), expected, atol=1e-12)


def test_rotate_keeps_its_centre_fixed():
    T = tf.parse_transform("rotate(73 12 -4)")
    np.testing.assert_allclose(affine.apply(T, [12.0, -4.0]), [12.0, -4.0], atol=1e-12)
    assert math.isclose(affine.determinant(T), 1.0)


@pytest.mark.parametrize("text, message", [
    ("translate(1 2 3)", "translate\\(\\) takes 1 or 2 numbers, got 3"),
    ("rotate(a)", "expected a number in rotate\\(\\), got 'a'"),
    ("spin(3)", "unknown function 'spin'"),
    ("Scale(2)", "unknown function 'Scale'"),
    ("scale(2", "cannot parse"),
    ("scale(1e999)", "non-finite"),
])
def test_bad_transforms_name_the_problem(text, message):
    with pytest.raises(SvgError, match=message):
        tf.parse_transform(text)


@pytest.mark.parametrize("par, expected", [
    ("none", affine.matrix(2, 0, 0, 4, -20, -40)),
    # meet: scale min(2, 4) = 2, the 50-unit-high content is moved down by (100 − 50)·k
    ("xMidYMid meet", affine.matrix(2, 0, 0, 2, -20, -20 + 25)),
    ("xMinYMin meet", affine.matrix(2, 0, 0, 2, -20, -20)),
    ("xMaxYMax meet", affine.matrix(2, 0, 0, 2, -20, -20 + 50)),
    # slice: scale max(2, 4) = 4, the 200-unit-wide content is centred horizontally
    ("xMidYMid slice", affine.matrix(4, 0, 0, 4, -40 - 50, -40)),
])
def test_viewbox_transform(par, expected):
    # viewBox 10 10 50 25 into a 100 × 100 viewport
    got = tf.viewbox_transform((10, 10, 50, 25), 100, 100, par)
    np.testing.assert_allclose(got, expected)


def test_viewbox_maps_its_corners_into_the_viewport():
    T = tf.viewbox_transform((-50, -50, 500, 400), 250, 200)
    np.testing.assert_allclose(affine.apply(T, [[-50, -50], [450, 350]]), [[0, 0], [250, 200]])
    assert tf.parse_viewbox("0 0 -1 5") is None and tf.parse_viewbox("1,2,3,4") == (1, 2, 3, 4)
