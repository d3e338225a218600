"""Preview operators of new handles: exact at rest, a partition of unity, the same answer as a
full precompute with the preview's weights, never a flexible solve."""
from __future__ import annotations

import numpy as np
import pytest

from splineskin.core import pipeline
from splineskin.core.errors import SolverError
from splineskin.core.geometry import affine
from splineskin.core.skin2d import preview
from splineskin.core.skin2d.operator import precompute
from tests.core.skin2d.solver_cases import IDENTITY, drawing, handles_for


SIM = np.array([[0.9, -0.5, 12.0], [0.5, 0.9, -7.0]])


@pytest.fixture(scope="module")
def art():
    return drawing()


@pytest.fixture(scope="module", params=["shepard", "bbw"])
def base(request, art):
    rest, _o, _c = art
    H = handles_for(rest, 3, seed=2)
    return pipeline.build(art, H, weights=request.param, region="rectangle", vertex_budget=800)


def new_handles(base, art):
    rest = art[0]
    return np.vstack([base.handles, handles_for(rest, 2, seed=7)])


def test_rest_is_reproduced_exactly(base, art):
    H = new_handles(base, art)
    p = preview.preview(base, H, art[0], base.offsets)
    X = p.solve(np.tile(IDENTITY, (len(H), 1, 1)))
    assert np.abs(X - art[0]).max() <= 1e-9 * np.abs(art[0]).max()


def test_weights_are_a_partition_of_unity_with_one_at_each_handle(base, art):
    H = new_handles(base, art)
    field = preview.preview(base, H, art[0], base.offsets).field
    rng = np.random.default_rng(0)
    P = art[0].reshape(-1, 2) + rng.normal(scale=5.0, size=(len(art[0]) * 4, 2))
    W = field.evaluate(np.vstack([P, H]))
    assert W.shape == (len(P) + len(H), len(H))
    assert W.min() >= 0.0 and W.max() <= 1.0 + 1e-12
    assert np.allclose(W.sum(axis=1), 1.0, atol=1e-12)
    # every new handle has weight 1 at itself; base handles keep what their field gave them
    assert np.allclose(W[len(P) + 3:, 3:], np.eye(2))
    assert np.allclose(W[len(P):len(P) + 3, :3], base.field.evaluate(H[:3]))


def test_matches_a_full_precompute_with_the_preview_weights(base, art):
    rest, offsets, closed = art
    H = new_handles(base, art)
    p = preview.preview(base, H, rest, offsets)
    op = precompute(rest, offsets, closed, base.joints, p.field)   # same quadrature (same edge)
    T = np.tile(IDENTITY, (len(H), 1, 1))
    T[-1, :, 2] = [6.0, -4.0]
    T[1] = SIM
    X = p.solve(T)
    assert np.abs(X - rest).max() > 1.0                              # the new handle moves art
    assert np.abs(X - op.solve(T)).max() <= 1e-8 * np.abs(rest).max()


def test_one_affine_on_all_handles_gives_its_image(base, art):
    H = new_handles(base, art)
    p = preview.preview(base, H, art[0], base.offsets)
    X = p.solve(np.tile(SIM, (len(H), 1, 1)))
    image = affine.apply(SIM, art[0])
    assert np.abs(X - image).max() <= 1e-6 * np.abs(image).max()


def test_a_single_handle_needs_no_base_and_is_exact(art):
    rest, offsets, _c = art
    p = preview.preview(None, rest[0, :1], rest, offsets)
    assert np.allclose(p.solve(SIM[None]), affine.apply(SIM, rest))


def test_no_preview_without_a_prefix_base(base, art):
    rest, offsets = art[0], base.offsets
    H = new_handles(base, art)
    assert preview.preview(None, H, rest, offsets) is None           # several handles, no base
    assert preview.preview(base, H[::-1], rest, offsets) is None     # not a prefix
    assert preview.preview(base, base.handles, rest, offsets) is None   # nothing new


def test_preview_has_no_flexible_solve(base, art):
    H = new_handles(base, art)
    p = preview.preview(base, H, art[0], base.offsets)
    with pytest.raises(SolverError, match="regular"):
        p.solve(np.tile(IDENTITY, (len(H), 1, 1)), mode="flexible")
    with pytest.raises(SolverError, match=r"\(5,2,3\)"):
        p.solve(np.tile(IDENTITY, (3, 1, 1)))
