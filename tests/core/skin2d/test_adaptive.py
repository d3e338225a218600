"""Adaptive re-fit: within tolerance, rest shape unchanged, identity needs nothing, budget."""
from __future__ import annotations

import numpy as np
import pytest

from splineskin.core.errors import SolverError
from splineskin.core.skin2d import adaptive
from splineskin.core.geometry import bezier
from splineskin.core import pipeline
from splineskin.core import rig as rigmod
from splineskin.core.svg import document as svgdoc
from splineskin.core.svg import writer as svgwriter
from splineskin.core.rig import Handle, Rig
from tests.core.skin2d.solver_cases import IDENTITY, drawing, handles_for


@pytest.fixture(scope="module")
def bent():
    rest, offsets, closed = drawing()
    H = handles_for(rest, 3, seed=4)
    d = pipeline.build((rest, offsets, closed), H, weights="shepard")
    T = np.tile(IDENTITY, (3, 1, 1))
    a = np.radians(50)
    T[0] = [[np.cos(a), -np.sin(a), 40.0], [np.sin(a), np.cos(a), -30.0]]
    T[1, :, 2] = [-25.0, 30.0]
    return d, T


def test_result_is_within_tolerance_and_better_than_plain(bent):
    d, T = bent
    plain = d.curve_errors(d.solve(T), T).max()
    tol = plain / 8
    res = adaptive.refine(d, T, max_error=tol)
    assert res.converged and res.errors.max() <= tol
    assert res.curves_after > res.curves_before
    # an independent check: the refined fit against a fresh, denser sampling of the target
    dense = res.deformer.operator.curve_errors(res.points, T, samples=501)
    assert dense.max() <= tol * 1.02


def test_refinement_never_changes_the_rest_shape(bent):
    d, T = bent
    res = adaptive.refine(d, T, max_error=d.curve_errors(d.solve(T), T).max() / 6)
    new = res.deformer
    u = np.linspace(0, 1, 33)
    for c in range(new.n_curves):   # every piece traces exactly its interval of the original
        a, b = res.interval[c]
        np.testing.assert_allclose(bezier.evaluate(new.rest[c:c + 1], u),
                                   bezier.evaluate(d.rest[res.origin[c]:res.origin[c] + 1],
                                                   a + u * (b - a)), atol=1e-9)
    assert np.all(np.diff(res.origin) >= 0) and res.origin[-1] == d.n_curves - 1
    # new joints are smooth (C1) and the deformed halves join smoothly
    X = res.points
    for c in range(1, len(X)):
        if res.origin[c] == res.origin[c - 1]:
            u, v = X[c - 1, 3] - X[c - 1, 2], X[c, 1] - X[c, 0]
            assert abs(u[0] * v[1] - u[1] * v[0]) <= 1e-8 * np.linalg.norm(u) * np.linalg.norm(v)


def test_identity_needs_no_split(bent):
    d, _ = bent
    res = adaptive.refine(d, np.tile(IDENTITY, (3, 1, 1)), max_error=1e-6)
    assert res.curves_after == res.curves_before and res.rounds == 0
    np.testing.assert_allclose(res.points, d.rest, atol=1e-9)


def test_budget_is_respected(bent):
    d, T = bent
    budget = d.n_curves + 3
    res = adaptive.refine(d, T, max_error=1e-4, max_curves=budget)
    assert res.curves_after <= budget and not res.converged
    with pytest.raises(SolverError, match="max_curves"):
        adaptive.refine(d, T, max_error=1.0, max_curves=d.n_curves - 1)
    with pytest.raises(SolverError, match="positive"):
        adaptive.refine(d, T, max_error=0.0)
    with pytest.raises(SolverError, match="--max-curves .* integer"):
        adaptive.check_budget(1.0, 2.5, 3, names=("--max-error", "--max-curves"))


def test_original_deformer_is_untouched(bent):
    d, T = bent
    before = d.solve(T).copy()
    adaptive.refine(d, T, max_error=0.5)
    np.testing.assert_array_equal(d.solve(T), before)   # "undo" is dropping the result


def test_export_of_refined_curves_renders_the_rest_shape(tmp_path, sample_dir):
    doc = svgdoc.load(sample_dir / "shell.svg")
    rest = doc.rest_points()
    lo, hi = rest.reshape(-1, 2).min(0), rest.reshape(-1, 2).max(0)
    T = np.array([[0.8, -0.6, 0.0], [0.6, 0.8, 0.0]])
    rig = Rig(handles=[Handle(lo), Handle(hi, T)], weights={"kind": "shepard"})
    d = pipeline.build_from_rig(doc, rig)
    res = adaptive.refine(d, rig.transforms(), max_error=0.5)
    per = res.deformer.per_spline(res.deformer.rest)
    back = svgdoc.load(svgwriter.save(doc, per))
    # the art is written back as curves (the text's box only lends the text its local map)
    art = [i for i, r in enumerate(back.spline_roles()) if r == "art"]
    got = np.concatenate([back.splines[i].points for i in art])
    n_art = sum(len(per[i]) for i, r in enumerate(doc.spline_roles()) if r == "art")
    assert len(got) == n_art and art == [i for i, r in enumerate(doc.spline_roles()) if r == "art"]
    u = np.linspace(0, 1, 17)
    for c in range(len(got)):     # written and read back: still the original rest curves
        a, b = res.interval[c]
        o = res.origin[c]
        np.testing.assert_allclose(bezier.evaluate(got[c:c + 1], u),
                                   bezier.evaluate(rest[o:o + 1], a + u * (b - a)), atol=1e-6)


def test_paper_clam_goal(paper_dir):
    # the goal: --max-error 0.5 within 0.5 units of the exact Shepard target, ≤ 1.5×
    rig = rigmod.load_rig(paper_dir / "clam-songrun" / "clam-Our-shepard"
                          / "clam-songrun-deformation.json")
    doc = svgdoc.load(rig.svg_text.encode())
    d = pipeline.build_from_rig(doc, rig)
    T = rig.transforms()
    res = adaptive.refine(d, T, max_error=0.5)
    assert res.curves_after <= 1.5 * res.curves_before
    # independent check: Shepard weights evaluated here, not through the weight field
    t = np.linspace(0, 1, 1001)
    P = bezier.evaluate(res.deformer.rest, t).reshape(-1, 2)
    H = rig.rest_handles()
    inv = 1.0 / np.maximum(((P[:, None] - H[None]) ** 2).sum(-1), 1e-300)
    w = inv / inv.sum(1, keepdims=True)
    g = np.einsum("qj,jab,qb->qa", w, T[:, :, :2], P) + w @ T[:, :, 2]
    fit = bezier.evaluate(res.points, t).reshape(-1, 2)
    assert np.linalg.norm(fit - g, axis=1).max() <= 0.5
