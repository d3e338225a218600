"""Tests of core/weights/facing.py: the compiled facing-distance scan against the definition."""
from __future__ import annotations

import numpy as np
import pytest

from splineskin.core.weights import facing
from splineskin.core.weights.shape import FACING_COS


def _by_definition(P, N, radius, outward):
    """Every pair, as the definition says (O(n²))."""
    s = 1.0 if outward else -1.0
    out = np.full(len(P), np.inf)
    for i in range(len(P)):
        u = P - P[i]
        d = np.hypot(*u.T)
        ok = (d > 0) & (d <= radius)
        u = u[ok] / d[ok, None]
        hit = (s * (u @ N[i]) > FACING_COS) & (s * np.einsum("ij,ij->i", N[ok], -u) > FACING_COS)
        if hit.any():
            out[i] = d[ok][hit].min()
    return out


@pytest.mark.parametrize("spread,outward", [(10.0, True), (10.0, False), (1e4, True)])
def test_the_scan_finds_what_the_definition_does(spread, outward):
    rng = np.random.default_rng(3)
    # clusters far apart (a sparse grid of wide cells) plus duplicates (distance 0: ignored)
    centres = rng.uniform(0, spread, (6, 2))
    P = np.vstack([c + rng.normal(0, 1.0, (60, 2)) for c in centres])
    P = np.vstack([P, P[:5]])
    a = rng.uniform(0, 2 * np.pi, len(P))
    N = np.column_stack([np.cos(a), np.sin(a)])
    got = facing.facing_distance(P, N, 1.5, FACING_COS, outward)
    want = _by_definition(P, N, 1.5, outward)
    np.testing.assert_array_equal(got, want)
    assert np.isfinite(got).sum() > 20          # the case has facing pairs at all


def test_two_parallel_walls_face_each_other_across_the_gap():
    x = np.linspace(0, 10, 21)
    P = np.vstack([np.column_stack([x, np.zeros_like(x)]), np.column_stack([x, np.full_like(x, 2.0)])])
    N = np.vstack([np.tile([0.0, 1.0], (21, 1)), np.tile([0.0, -1.0], (21, 1))])   # facing
    np.testing.assert_allclose(facing.facing_distance(P, N, 3.0, FACING_COS, True), 2.0)
    assert np.isinf(facing.facing_distance(P, N, 3.0, FACING_COS, False)).all()
    assert np.isinf(facing.facing_distance(P, N, 1.9, FACING_COS, True)).all()
