"""core.geometry.affine: composition, inversion, the a..f order."""
from __future__ import annotations

import numpy as np
import pytest

from splineskin.core.geometry import affine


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


def test_min_scale_is_scale_free():
    """Subnormal entries give their true size, not 0 or an overflowing inverse (issue 27)."""
    from splineskin.core.geometry import affine
    for s in (1.0, 1e-160, 1e-310, 1e200):
        assert affine.min_scale(affine.scale(s)) == pytest.approx(s, rel=1e-6)
    assert affine.min_scale(affine.scale(2.0, 1e-5)) == pytest.approx(1e-5)
    assert affine.min_scale(np.zeros((2, 3))) == 0.0
