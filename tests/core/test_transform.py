"""SVG transform grammar and 2×3 affine helpers."""
from __future__ import annotations

import math

import numpy as np
import pytest

from splineskin.core.geometry import affine
from splineskin.core.svg import transform as tf
from splineskin.core.errors import SvgError

RNG = np.random.default_rng(7)


def random_affine() -> np.ndarray:
    T = RNG.normal(size=(2, 3))
    T[:, :2] += np.eye(2) * 2  # keep it well conditioned
    return T


def test_compose_applies_right_first():
    A, B = random_affine(), random_affine()
    p = RNG.normal(size=(10, 2))
    np.testing.assert_allclose(affine.apply(affine.compose(A, B), p), affine.apply(A, affine.apply(B, p)))


def test_invert_round_trips_and_identity_is_neutral():
    T = random_affine()
    p = RNG.normal(size=(10, 2))
    np.testing.assert_allclose(affine.apply(affine.invert(T), affine.apply(T, p)), p, atol=1e-12)
    np.testing.assert_allclose(affine.compose(T, affine.IDENTITY), T)
    with pytest.raises(ValueError, match="singular"):
        affine.invert(affine.scale(0.0, 1.0))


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


@pytest.mark.parametrize("value, text", [
    (1.0, "1"), (-0.0, "0"), (0.1 + 0.2, "0.3"), (100.0000001, "100.0000001"),
    (123456.789012345, "123456.789"), (1e-12, "1e-12"), (2.5e20, "2.5e20"),
])
def test_format_number_keeps_ten_significant_digits(value, text):
    assert tf.format_number(value) == text
    assert abs(float(tf.format_number(value)) - value) <= 1e-9 * max(1.0, abs(value))
