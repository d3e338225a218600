"""Tests of core/weights.py (BBW, Shepard, harmonic coordinates) and core/iglwrap.py."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tests.conftest import PAPER_DIR

from splineskin.core.weights import iglwrap
from splineskin.core.weights import mesh as region
from splineskin.core.weights import cage as cagemod
from splineskin.core.weights import fields as weights
from splineskin.core.errors import Cancelled, WeightsError

PAPER = PAPER_DIR
BUDGET = 600          # small meshes keep the file fast; the default budget is benchmarked

# A sample-like layout: an elongated S-ish art outline with handles along it; for harmonic the
# same handles are a cage around the art (counter-clockwise).
ART = np.column_stack([np.linspace(0, 100, 80), 20 * np.sin(np.linspace(0, 2 * np.pi, 80))])
HANDLES = {"bbw": np.array([[0.0, 0.0], [35.0, 15.0], [65.0, -15.0], [100.0, 0.0]]),
           "shepard": np.array([[0.0, 0.0], [35.0, 15.0], [65.0, -15.0], [100.0, 0.0]]),
           "harmonic": np.array([[-10.0, -30.0], [110.0, -30.0], [110.0, 30.0], [50.0, 40.0],
                                 [-10.0, 30.0]])}


@pytest.fixture(scope="module", params=weights.WEIGHT_KINDS)
def field(request):
    return weights.compute_weights(request.param, HANDLES[request.param], ART, vertex_budget=BUDGET)


def query_points(field, n=4000, seed=0):
    """Random points over the art's surroundings, outside the region too, plus the art."""
    rng = np.random.default_rng(seed)
    lo, hi = np.array([-40.0, -60.0]), np.array([140.0, 60.0])
    return np.vstack([lo + rng.random((n, 2)) * (hi - lo), ART, field.handles])


def test_partition_of_unity_and_bounds(field):
    w = field.evaluate(query_points(field))
    assert w.shape == (4000 + len(ART) + len(field.handles), len(field.handles))
    np.testing.assert_allclose(w.sum(axis=1), 1.0, atol=1e-9)
    # BBW is bounded within the solver's tolerance; harmonic by the discrete maximum principle
    # (Delaunay meshes have non-negative cotangent weights); Shepard by construction.
    assert w.min() >= 0.0 and w.max() <= 1.0
    assert field.bound_violation <= 1e-6
    if field.vertex_weights is not None:
        assert field.vertex_weights.shape == (len(field.mesh.V), len(field.handles))
        np.testing.assert_allclose(field.vertex_weights.sum(axis=1), 1.0, atol=1e-12)


def test_kronecker_at_handles(field):
    k = len(field.handles)
    np.testing.assert_allclose(field.evaluate(field.handles), np.eye(k), atol=1e-12)


def test_continuity(field):
    # A dense walk through the whole domain (and outside it): consecutive points 0.02 apart
    # (edge length ≈ 3–4 at this budget) may differ by little — no jumps at triangle edges,
    # the rectangle's rim, the cage boundary or at handles.
    t = np.linspace(0, 1, 20000)
    path = np.column_stack([-30 + 160 * t, 45 * np.sin(9 * t)])
    w = field.evaluate(path)
    step = np.hypot(*np.diff(path, axis=0).T).max()
    jump = np.abs(np.diff(w, axis=0)).max()
    assert jump < 40 * step / field.mesh_edge_length if field.mesh is not None else jump < 0.01


def test_mesh_contains_art_and_handles(field):
    if field.mesh is None:
        assert field.kind == "shepard" and field.vertex_weights is None
        return
    np.testing.assert_array_equal(field.mesh.V[field.mesh.handle_vertices], field.handles)
    assert region.triangle_min_angles(field.mesh.V, field.mesh.F).min() >= 20.0 or field.kind == "harmonic"
    if field.kind == "bbw":
        faces, _ = field.mesh.locate(np.vstack([ART, field.handles]))
        assert (faces >= 0).all()
    assert 0 < field.mesh_edge_length < 10
    assert set(field.timings) >= {"mesh", "weights"}


def test_lbs_reproduces_one_affine_map(field):
    # Σ_j w_j(x) T [x;1] = T [x;1] for one T on every handle (follows from Σ_j w_j = 1).
    T = np.array([[1.2, -0.4, 3.0], [0.3, 0.9, -7.0]])
    x = query_points(field, n=500, seed=1)
    w = field.evaluate(x)
    xh = np.column_stack([x, np.ones(len(x))])
    lbs = np.einsum("qj,qd->qd", w, xh @ T.T)
    np.testing.assert_allclose(lbs, xh @ T.T, atol=1e-9)


def test_deterministic(field):
    again = weights.compute_weights(field.kind, HANDLES[field.kind], ART, vertex_budget=BUDGET)
    x = query_points(field, n=300, seed=2)
    np.testing.assert_array_equal(again.evaluate(x), field.evaluate(x))
    if field.mesh is not None:
        np.testing.assert_array_equal(again.mesh.V, field.mesh.V)
        np.testing.assert_array_equal(again.vertex_weights, field.vertex_weights)


def test_evaluate_checks_input(field):
    with pytest.raises(ValueError, match=r"\(q,2\)"):
        field.evaluate(np.zeros((3, 3)))
    with pytest.raises(ValueError, match="finite"):
        field.evaluate(np.array([[np.nan, 0.0]]))
    assert field.evaluate(np.zeros((0, 2))).shape == (0, len(field.handles))


def test_harmonic_linear_precision():
    # Harmonic coordinates reproduce linear functions inside the cage: Σ_j w_j(x) h_j = x
    # (x and y are harmonic with piecewise-linear boundary values; the cotangent Laplacian is
    # exact on linear functions). Outside, x maps to its nearest cage point.
    cage = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 1.0], [1.0, 1.0], [1.0, 3.0], [0.0, 3.0]])
    f = weights.compute_weights("harmonic", cage, np.zeros((0, 2)), vertex_budget=BUDGET)
    rng = np.random.default_rng(4)
    x = rng.random((3000, 2)) * [4, 3]
    inside = cagemod.inside_polygon(x, cage)
    np.testing.assert_allclose(f.evaluate(x[inside]) @ cage, x[inside], atol=1e-9)
    out = np.array([[1.5, 2.5], [5.0, 0.5], [-1.0, -1.0]])
    np.testing.assert_allclose(f.evaluate(out) @ cage, [[1.0, 2.5], [4.0, 0.5], [0.0, 0.0]], atol=1e-12)


def test_bbw_is_local_shepard_is_global():
    # Four handles in a row. Moving handle 0 should not drag the art between handles 1 and 2:
    # BBW's influence of handle 0 is screened by handle 1 (its weight is exactly 0 there: the
    # bound constraints are active), while Shepard's inverse-distance weights give every handle
    # a share everywhere (0.05 midway between 1 and 2, and tending to 1/k far away).
    hs = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0]])
    art = np.column_stack([np.linspace(0, 3, 30), np.zeros(30)])
    bbw = weights.compute_weights("bbw", hs, art, vertex_budget=BUDGET)
    shep = weights.compute_weights("shepard", hs, art)
    mid = np.array([[1.5, 0.0], [1.5, 0.1], [2.5, -0.1]])
    assert bbw.evaluate(mid)[:, 0].max() < 1e-3
    np.testing.assert_allclose(shep.evaluate(mid[:1])[0], [0.05, 0.45, 0.45, 0.05])
    assert shep.evaluate(mid)[:, 0].min() > 0.01


def test_shepard_golden_and_stable_near_handles():
    hs = np.array([[0.0, 0.0], [2.0, 0.0], [0.0, 1.0]])
    f = weights.compute_weights("shepard", hs, np.zeros((0, 2)))
    w = f.evaluate(np.array([[1.0, 0.0]]))[0]
    inv = np.array([1.0, 1.0, 0.5])                 # 1/d² to each handle
    np.testing.assert_allclose(w, inv / inv.sum())
    # 1e-200 away from a handle: d² underflows / overflows naively; here it is exactly 1/0.
    near = f.evaluate(np.array([[1e-200, 0.0], [2.0, 1e-170]]))
    np.testing.assert_array_equal(near, [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    assert f.mesh is None and f.vertex_weights is None
    assert f.mesh_edge_length == pytest.approx(np.hypot(2, 1) / 64)


def test_one_handle_is_all_ones():
    for kind in ("bbw", "shepard"):
        f = weights.compute_weights(kind, np.array([[5.0, 5.0]]), ART, vertex_budget=BUDGET)
        np.testing.assert_array_equal(f.evaluate(ART), np.ones((len(ART), 1)))


@pytest.mark.parametrize("kind", ["bbw", "harmonic"])
def test_far_handles_and_degenerate_art(kind):
    # A drawing that is one point, and one that is a straight line, with handles far away.
    hs = np.array([[0.0, 0.0], [500.0, 0.0], [250.0, 400.0]])
    for art in (np.array([[1.0, 1.0]]), np.column_stack([np.linspace(0, 3, 5), np.zeros(5)])):
        f = weights.compute_weights(kind, hs, art, vertex_budget=300)
        w = f.evaluate(np.vstack([art, hs]))
        np.testing.assert_allclose(w.sum(axis=1), 1.0, atol=1e-9)
        np.testing.assert_allclose(w[-3:], np.eye(3), atol=1e-12)
        if kind == "bbw":
            assert (f.mesh.locate(art)[0] >= 0).all()


@pytest.mark.parametrize("kind,handles,art,error,message", [
    ("bbw", np.zeros((0, 2)), ART, WeightsError, "no handles"),
    ("bbw", np.array([[0.0, 0.0], [1.0, 1.0], [5.0, 0.0], [0.0, 0.0]]), ART, WeightsError,
     r"handles 0 and 3 are 0 apart \(at 0,0\); handles must be at least 0.1\d* apart"),
    ("shepard", np.array([[0.0, 0.0], [50.0, 0.0], [50.0, 0.01]]), ART, WeightsError,
     "handles 1 and 2 are 0.01 apart"),
    ("bbw", np.array([[0.0, np.nan]]), ART, WeightsError, "handle 0 has a non-finite"),
    ("shepard", np.array([[0.0, 0.0], [np.inf, 1.0]]), ART, WeightsError, "handle 1 has a non-finite"),
    ("bbw", np.array([[0.0, 0.0]]), np.array([[1.0, np.inf]]), WeightsError, "non-finite"),
    ("magic", np.array([[0.0, 0.0]]), ART, WeightsError, "bbw, shepard, harmonic"),
    ("bbw", np.zeros((3, 3)), ART, ValueError, r"handles must be \(k,2\), got \(3, 3\)"),
    ("bbw", np.zeros(4), ART, ValueError, r"handles must be \(k,2\)"),
    ("bbw", np.array([[0.0, 0.0]]), np.zeros((5, 3)), ValueError, r"art_points must be \(p,2\)"),
    ("harmonic", np.array([[0.0, 0.0], [1.0, 0.0]]), ART, WeightsError, "at least 3"),
    ("harmonic", np.array([[0.0, 0.0], [10.0, 10.0], [10.0, 0.0], [0.0, 10.0]]), ART, WeightsError,
     "self-intersecting"),
    ("harmonic", np.array([[0.0, 0.0], [100.0, 0.0], [200.0, 1e-9]]), ART, WeightsError,
     "zero area|folds back"),
])
def test_bad_input(kind, handles, art, error, message):
    with pytest.raises(error, match=message):
        weights.compute_weights(kind, handles, art, vertex_budget=BUDGET)


def test_bad_budget():
    with pytest.raises(ValueError, match="vertex_budget"):
        weights.compute_weights("bbw", HANDLES["bbw"], ART, vertex_budget=10)


def test_progress_and_cancel():
    seen = []
    weights.compute_weights("bbw", HANDLES["bbw"], ART, vertex_budget=200,
                            progress=lambda f, label: seen.append(f))
    assert seen[0] == 0.0 and seen[-1] == 1.0 and seen == sorted(seen) and len(seen) >= 3
    calls = []

    def cancel_after_mesh():
        calls.append(1)
        return len(calls) > 1

    with pytest.raises(Cancelled):
        weights.compute_weights("bbw", HANDLES["bbw"], ART, vertex_budget=200,
                                cancelled=cancel_after_mesh)
    assert len(calls) == 2


def test_iglwrap_checks_what_libigl_does_not():
    V = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    F = np.array([[0, 1, 2], [1, 3, 2]])
    # libigl 2.6.3 silently accepts bc with the wrong number of rows.
    with pytest.raises(ValueError, match=r"bc must be \(2,w\)"):
        iglwrap.bbw(V, F, np.array([0, 3]), np.eye(3))
    with pytest.raises(ValueError, match="F indices"):
        iglwrap.harmonic(V, np.array([[0, 1, 7]]), np.array([0]), np.ones((1, 1)))
    W = iglwrap.harmonic(V, F, np.array([0, 1, 2, 3]), np.eye(4))
    np.testing.assert_allclose(W, np.eye(4), atol=1e-12)
    W = iglwrap.bbw(V, F, np.array([0, 3]), np.eye(2))
    assert W.shape == (4, 2) and W.dtype == np.float64 and np.isfinite(W).all()


def clam_points():
    svg = PAPER / "clam-songrun" / "clam-songrun.svg"
    if not svg.exists():
        pytest.skip(f"paper test cases not found at {PAPER}")
    from splineskin.core.svg import document as svgdoc
    return svgdoc.load(svg).rest_points().reshape(-1, 2)


@pytest.mark.parametrize("kind", ["bbw", "shepard"])
def test_clam(kind):
    art = clam_points()
    lo, hi = art.min(axis=0), art.max(axis=0)
    hs = lo + (hi - lo) * np.array([[0.2, 0.3], [0.8, 0.3], [0.5, 0.8], [0.5, 0.5]])
    f = weights.compute_weights(kind, hs, art)
    w = f.evaluate(art)
    np.testing.assert_allclose(w.sum(axis=1), 1.0, atol=1e-9)
    assert w.min() >= 0.0 and w.max() <= 1.0
    np.testing.assert_allclose(f.evaluate(hs), np.eye(4), atol=1e-12)
    if kind == "bbw":
        assert len(f.mesh.V) <= 3000
        assert (f.mesh.locate(art)[0] >= 0).all()
        assert region.triangle_min_angles(f.mesh.V, f.mesh.F).min() >= 20.0


def test_bbw_outside_takes_nearest_rectangle_point():
    f = weights.compute_weights("bbw", HANDLES["bbw"], ART, vertex_budget=BUDGET)
    lo, hi = f.mesh.bounds[:2], f.mesh.bounds[2:]
    rng = np.random.default_rng(8)
    far = lo - 50 + rng.random((500, 2)) * (hi - lo + 100)
    far = far[((far < lo) | (far > hi)).any(axis=1)]
    np.testing.assert_allclose(f.evaluate(far), f.evaluate(np.clip(far, lo, hi)), atol=1e-12)
    # ...and the clamped points are inside the mesh, not rescued by a fallback.
    assert (f.mesh.locate(np.clip(far, lo, hi))[0] >= 0).all()
