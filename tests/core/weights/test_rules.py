"""One Shepard rule and one clip-and-normalise rule for 2D and 3D."""
from __future__ import annotations

import numpy as np
import pytest

from splineskin.core.errors import SplineSkinWarning, WeightsError
from splineskin.core.surface.skinning import shepard_weights as shepard3d
from splineskin.core.weights.rules import normalise_weights, shepard_weights


def test_shepard_is_the_same_in_2d_and_3d():
    rng = np.random.default_rng(1)
    P, H = rng.normal(size=(50, 2)), rng.normal(size=(4, 2))
    lift = lambda X: np.column_stack([X, np.zeros(len(X))])       # noqa: E731
    np.testing.assert_allclose(shepard_weights(P, H), shepard3d(lift(P), lift(H)), atol=1e-15)
    W = shepard_weights(np.vstack([P, H]), H)
    np.testing.assert_allclose(W.sum(axis=1), 1.0)
    np.testing.assert_array_equal(W[-4:], np.eye(4))


def test_normalise_clips_warns_and_fails_by_bounds():
    W, v = normalise_weights(np.array([[0.5, 0.5], [1.0, 0.0]]), "t")
    assert v == 0.0 and np.allclose(W.sum(axis=1), 1)
    with pytest.warns(SplineSkinWarning, match="left"):
        W, v = normalise_weights(np.array([[1.001, -0.001], [0.5, 0.5]]), "t")
    assert W.min() >= 0 and W.max() <= 1
    with pytest.raises(WeightsError, match="did not converge"):
        normalise_weights(np.array([[1.5, -0.5]]), "t")
    with pytest.raises(WeightsError, match="all weights zero"):
        normalise_weights(np.array([[0.0, 0.0], [1.0, 0.0]]), "t", hint="!")
