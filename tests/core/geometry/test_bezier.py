"""core.geometry.bezier: Bernstein basis, Gram matrix, splitting, degree elevation, batches."""
from __future__ import annotations

import numpy as np
import pytest

from splineskin.core.geometry import bezier

RNG = np.random.default_rng(11)


def test_gram_is_the_integral_of_the_basis_and_its_inverse_is_exact():
    t, w = bezier.gauss_legendre(8)                 # exact for degree 15 ≥ 6
    B = bezier.bernstein(t)
    np.testing.assert_allclose(B.T @ (w[:, None] * B), bezier.GRAM, atol=1e-15)
    np.testing.assert_allclose(bezier.GRAM @ bezier.GRAM_INV, np.eye(4), atol=1e-12)


def test_basis_is_a_partition_of_unity_and_derivative_sums_to_zero():
    t = np.linspace(0, 1, 11)
    np.testing.assert_allclose(bezier.bernstein(t).sum(axis=1), 1.0)
    np.testing.assert_allclose(bezier.bernstein_derivative(t).sum(axis=1), 0.0, atol=1e-12)


def test_split_halves_trace_the_same_curve():
    P = RNG.normal(size=(4, 2))
    left, right = bezier.split(P, 0.3)
    s = np.linspace(0, 1, 9)
    np.testing.assert_allclose(bezier.evaluate(left[None], s)[0], bezier.evaluate(P[None], 0.3 * s)[0])
    np.testing.assert_allclose(bezier.evaluate(right[None], s)[0],
                               bezier.evaluate(P[None], 0.3 + 0.7 * s)[0])


def test_line_and_quad_elevation_are_exact_and_take_batches():
    a, b, q = RNG.normal(size=(3, 5, 2))
    lines = bezier.line_to_cubic(a, b)
    assert lines.shape == (5, 4, 2) and bezier.line_to_cubic(a[0], b[0]).shape == (4, 2)
    t = np.linspace(0, 1, 7)
    # a line's cubic moves at constant speed: evaluating it is linear interpolation
    np.testing.assert_allclose(bezier.evaluate(lines, t), a[:, None] + t[:, None] * (b - a)[:, None])
    cubic = bezier.quad_to_cubic(a, q, b)
    u = (1 - t)[:, None]
    tt = t[:, None]
    exact = u * u * a[:, None] + 2 * u * tt * q[:, None] + tt * tt * b[:, None]
    np.testing.assert_allclose(bezier.evaluate(cubic, t), exact, atol=1e-14)


@pytest.mark.parametrize("n", [1, 4])
def test_arc_length_of_a_straight_cubic(n):
    P = bezier.line_to_cubic(np.zeros((n, 2)), np.tile([3.0, 4.0], (n, 1)))
    np.testing.assert_allclose(bezier.arc_lengths(P), 5.0)
    assert bezier.bbox(P).tolist() == [0.0, 0.0, 3.0, 4.0]
