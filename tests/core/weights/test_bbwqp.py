"""Tests of core/weights/bbwqp.py: our active-set BBW against libigl's, and its invariants."""
from __future__ import annotations

import numpy as np
import pytest

from splineskin.core.weights import bbwqp, bbwworker, iglwrap
from splineskin.core.weights import mesh as region
from splineskin.core.weights.rules import normalise_weights

ART = np.column_stack([np.linspace(0, 100, 80), 20 * np.sin(np.linspace(0, 2 * np.pi, 80))])


def _mesh(k: int, seed: int, budget: int = 700):
    rng = np.random.default_rng(seed)
    H = np.column_stack([rng.uniform(0, 100, k), rng.uniform(-20, 20, k)])
    return region.rectangle_mesh(H, ART, vertex_budget=budget)


@pytest.mark.parametrize("k,seed", [
    (2, 0),      # two handles: one weight is 1 minus the other before normalisation
    (4, 1),      # the default rig size
    (12, 2),     # many handles: small supports, large active sets at 0
])
def test_same_optimum_as_igl(k, seed):
    m = _mesh(k, seed)
    ours = bbwqp.bbw(m.V, m.F, m.handle_vertices)
    ref = iglwrap.bbw(m.V, m.F, m.handle_vertices, np.eye(k))
    assert ours.shape == ref.shape == (len(m.V), k)
    assert np.abs(ours - ref).max() < 1e-5
    assert ours.min() >= -1e-12 and ours.max() <= 1.0 + 1e-12
    np.testing.assert_array_equal(ours[m.handle_vertices], np.eye(k))


def test_normalised_weights_are_a_partition_of_unity():
    m = _mesh(6, 3)
    W, violation = normalise_weights(bbwqp.bbw(m.V, m.F, m.handle_vertices), "BBW")
    assert violation < 1e-10
    np.testing.assert_allclose(W.sum(axis=1), 1.0, atol=1e-12)
    np.testing.assert_array_equal(W[m.handle_vertices], np.eye(6))


def test_unsettled_handles_fall_back_to_igl():
    m = _mesh(5, 4)
    # One iteration is too few for any handle here: every column comes from igl.bbw.
    ours = bbwqp.bbw(m.V, m.F, m.handle_vertices, max_iter=1)
    ref = iglwrap.bbw(m.V, m.F, m.handle_vertices, np.eye(5), max_iter=1)
    np.testing.assert_allclose(ours, ref, atol=1e-12)


def test_operator_is_symmetric_and_kills_constants():
    m = _mesh(3, 5)
    Q = bbwqp.biharmonic_operator(m.V, m.F)
    assert abs(Q - Q.T).max() <= 1e-9 * abs(Q).max()
    assert np.abs(Q @ np.ones(len(m.V))).max() <= 1e-8 * abs(Q).max()


def test_bad_input_is_rejected():
    m = _mesh(3, 6)
    with pytest.raises(ValueError, match="b must"):
        bbwqp.bbw(m.V, m.F, np.array([0, 0]))


def test_the_worker_process_gives_the_same_weights():
    m = _mesh(6, 7)
    serial = bbwqp.bbw(m.V, m.F, m.handle_vertices, parallel=False)
    shared = bbwqp.bbw(m.V, m.F, m.handle_vertices, parallel=True)
    np.testing.assert_array_equal(shared, serial)


def test_a_worker_that_dies_mid_request_is_replaced():
    m = _mesh(4, 8)
    assert bbwworker.WORKER.ready(wait=True)
    request = {"key": -1, "V": m.V, "F": m.F, "b": m.handle_vertices, "cols": np.array([1]),
               "W0": np.zeros((len(m.V), 1)), "max_iter": 10}
    pending = bbwworker.WORKER.submit("splineskin.core.weights.bbwqp:_solve_request", request)
    bbwworker.WORKER._proc.kill()
    assert pending.result() is None
    assert bbwworker.WORKER.ready(wait=True)       # a new helper


def test_a_failed_share_is_solved_here(monkeypatch):
    m = _mesh(4, 9)
    serial = bbwqp.bbw(m.V, m.F, m.handle_vertices, parallel=False)

    class Lost:                      # a helper that answers nothing (it died)
        def done(self):
            return True

        def result(self):
            return None
    assert bbwworker.WORKER.ready(wait=True)
    monkeypatch.setattr(bbwworker.WORKER, "submit", lambda *args: Lost())
    np.testing.assert_array_equal(bbwqp.bbw(m.V, m.F, m.handle_vertices, parallel=True), serial)


def test_the_worker_reports_errors_instead_of_dying():
    assert bbwworker.WORKER.ready(wait=True)
    pending = bbwworker.WORKER.submit("splineskin.core.weights.bbwqp:_solve_request", {"V": None})
    assert pending is not None and pending.result() is None
    assert bbwworker.WORKER.ready(wait=True)


def _factorisations(monkeypatch) -> list:
    count = []
    orig = bbwqp._Base.__init__

    def counting(self, *a, **kw):
        count.append(1)
        orig(self, *a, **kw)
    monkeypatch.setattr(bbwqp._Base, "__init__", counting)
    return count


@pytest.mark.parametrize("guess", ["solution", "other rig", "partial"])
def test_a_start_changes_the_iterations_not_the_optimum(guess, monkeypatch):
    m = _mesh(5, 8)
    cold = bbwqp.bbw(m.V, m.F, m.handle_vertices, parallel=False)
    if guess == "solution":
        start = cold.copy()
    elif guess == "other rig":   # another handle set's weights on another mesh, nearest vertex
        other = _mesh(5, 9)
        W = bbwqp.bbw(other.V, other.F, other.handle_vertices, parallel=False)
        start = W[np.argmin(np.linalg.norm(other.V[None] - m.V[:, None], axis=2), axis=1)]
    else:                                # a new handle: no guess for it
        start = cold.copy()
        start[:, 2] = np.nan
    count = _factorisations(monkeypatch)
    warm = bbwqp.bbw(m.V, m.F, m.handle_vertices, parallel=False, start=start)
    np.testing.assert_allclose(warm, cold, atol=1e-9)
    if guess == "solution":
        # the active sets are right from the start: one factorisation per handle, no update
        assert len(count) == 5


def test_a_start_of_the_wrong_shape_is_rejected():
    m = _mesh(3, 10)
    with pytest.raises(bbwqp.WeightsError, match="start has shape"):
        bbwqp.bbw(m.V, m.F, m.handle_vertices, start=np.zeros((3, 3)), parallel=False)
