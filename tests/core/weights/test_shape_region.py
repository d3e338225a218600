"""The shape region: painted polygons, gap-aware margin, quality mesh, per-component BBW."""
from __future__ import annotations

import json

import numpy as np
import pytest
import shapely

from splineskin.core import pipeline
from splineskin.core import rig as rigmod
from splineskin.core.geometry import affine, bezier
from splineskin.core.skin2d.joints import Joint
from splineskin.core.svg import document as svgdoc
from splineskin.core.weights import painted as paintedmod, shape, shapemesh
from splineskin.core.weights.fields import compute_weights
from splineskin.core.weights.mesh import triangle_min_angles

LEG_HANDLES = np.array([[192.0, 130.0], [142.0, 480.0], [242.0, 480.0]])


def svg(body: str) -> svgdoc.Document:
    return svgdoc.load(f'<svg xmlns="http://www.w3.org/2000/svg" width="400" height="300">'
                       f'{body}</svg>'.encode())


def two_squares(gap: float) -> svgdoc.Document:
    """Two filled 100×100 squares side by side, ``gap`` apart."""
    x = 100 + gap
    return svg(f'<path d="M0,0 H100 V100 H0 Z"/><path d="M{x},0 H{x + 100} V100 H{x} Z"/>')


def field_of(doc, H, **kw):
    return compute_weights("bbw", np.asarray(H, float), doc.rest_points().reshape(-1, 2),
                           region="shape", shape_source=doc, **kw)


@pytest.fixture(scope="module")
def legs(sample_dir):
    return svgdoc.load(sample_dir / "legs.svg")


@pytest.fixture(scope="module")
def legs_field(legs):
    return field_of(legs, LEG_HANDLES)


def test_weights_are_bounded_partition_of_unity_and_interpolate(legs, legs_field):
    f = legs_field
    assert f.region == "shape" and not f.messages
    rng = np.random.default_rng(0)
    lo, hi = legs.bbox()[:2], legs.bbox()[2:]
    P = np.vstack([rng.uniform(lo - 20, hi + 20, (2000, 2)), f.mesh.V,
                   bezier.evaluate(legs.rest_points(), np.linspace(0, 1, 9)).reshape(-1, 2)])
    W = f.evaluate(P)
    assert W.min() >= 0.0 and W.max() <= 1.0
    np.testing.assert_allclose(W.sum(axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(f.evaluate(LEG_HANDLES), np.eye(3), atol=1e-12)


def test_mesh_is_conforming_quality_with_handles_as_vertices(legs_field):
    m = legs_field.mesh
    assert triangle_min_angles(m.V, m.F).min() >= 20.0
    np.testing.assert_array_equal(m.V[m.handle_vertices], LEG_HANDLES)
    # every triangle lies in the region: none bridges the slit
    part = legs_field.shape.region.parts[0]     # (the mesh follows it within 2% of its spacing)
    assert shapely.contains_xy(part.buffer(0.03 * m.edge_length), *m.V[m.F].mean(axis=1).T).all()
    assert not shapely.contains_xy(part, 192.0, 400.0)          # the slit is not in the region


def test_slit_keeps_the_legs_apart(legs, legs_field):
    pts = bezier.evaluate(legs.splines[0].points, np.linspace(0, 1, 50)).reshape(-1, 2)
    right_leg = pts[(pts[:, 0] > 192.0) & (pts[:, 1] > 230.0)]
    assert legs_field.evaluate(right_leg)[:, 1].max() <= 0.05      # the left foot's handle
    rect = compute_weights("bbw", LEG_HANDLES, legs.rest_points().reshape(-1, 2), region="rectangle")
    assert rect.evaluate(right_leg)[:, 1].max() > 0.3              # what the rectangle did


def test_slit_is_meshed_at_least_two_triangles_wide_each_side(legs_field):
    m = legs_field.mesh
    # the legs are 95 units wide; a horizontal line across a leg meets several triangles
    for y in (300.0, 420.0):
        xs = np.linspace(96.0, 188.0, 400)
        faces, _ = m.locate(np.column_stack([xs, np.full_like(xs, y)]))
        assert len(np.unique(faces[faces >= 0])) >= 4


def test_a_part_without_handles_takes_its_nearest_points_weights():
    doc = two_squares(gap=40.0)
    H = [[20.0, 20.0], [80.0, 80.0]]
    f = field_of(doc, H)
    region = f.shape.region
    assert len(region.parts) == 2
    loose = int(np.flatnonzero(~f.shape.meshed)[0])
    held = int(np.flatnonzero(f.shape.meshed)[0])
    near = shapely.get_coordinates(shapely.shortest_line(region.parts[loose], region.parts[held]))[1]
    expected = f.evaluate(near[None])[0]
    P = np.array([[160.0, 50.0], [200.0, 10.0], [239.0, 99.0]])       # inside the loose square
    np.testing.assert_allclose(f.evaluate(P), np.tile(expected, (3, 1)), atol=1e-12)


def test_a_handle_outside_every_part_joins_the_nearest_one():
    doc = two_squares(gap=40.0)
    f = field_of(doc, [[20.0, 20.0], [-30.0, 50.0]])
    assert any("handle 2 is outside the drawing" in m for m in f.messages)   # numbered from 1, as in the editor
    assert f.shape.handle_part.tolist() == [0, 0] or len(set(f.shape.handle_part.tolist())) == 1
    W = f.evaluate(np.array([[1.0, 50.0]]))
    assert W[0, 1] > 0.8


def test_curve_points_look_up_their_own_component_across_a_gap():
    # 1.5 units apart: the margin (2 by default) is limited so the gap stays open
    doc = two_squares(gap=1.5)
    f = field_of(doc, [[50.0, 50.0], [150.0, 50.0]])
    region = f.shape.region
    assert len(region.parts) == 2
    assert shapely.distance(region.parts[0], region.parts[1]) >= 0.39 * 1.5
    # the left square's right edge and the right square's left edge, and points just outside
    # their own part (in the gap, nearer to the other square): each keeps its own weights
    y = np.linspace(1, 99, 50)
    left_edge = np.column_stack([np.full_like(y, 100.0), y])
    right_edge = np.column_stack([np.full_like(y, 101.5), y])
    assert f.evaluate(left_edge)[:, 1].max() == 0.0
    assert f.evaluate(right_edge)[:, 0].max() == 0.0


def test_holes_stay_holes_and_evenodd_fills():
    doc = svg('<path fill-rule="evenodd" d="M0,0 H200 V200 H0 Z M80,80 H120 V120 H80 Z"/>')
    f = field_of(doc, [[20.0, 20.0], [180.0, 180.0]])
    part = f.shape.region.parts[0]
    assert len(part.interiors) == 1
    centres = f.mesh.V[f.mesh.F].mean(axis=1)
    inside_hole = (np.abs(centres - 100.0) < 15.0).all(axis=1)     # hole 40 wide, margin 2
    assert not inside_hole.any()


def test_nonzero_fill_of_nested_same_direction_squares_has_no_hole():
    area = paintedmod.fill_area([np.array([[0, 0], [10, 0], [10, 10], [0, 10]], float),
                            np.array([[3, 3], [7, 3], [7, 7], [3, 7]], float)], "nonzero")
    assert area.area == pytest.approx(100.0)
    area = paintedmod.fill_area([np.array([[0, 0], [10, 0], [10, 10], [0, 10]], float),
                            np.array([[3, 3], [3, 7], [7, 7], [7, 3]], float)], "nonzero")
    assert area.area == pytest.approx(84.0)


def test_stroke_outline_is_half_the_width_each_side_after_the_transform():
    doc = svg('<g transform="scale(2)"><path d="M10,10 H110" fill="none" stroke="#000" '
              'stroke-width="4"/></g>')
    painted = paintedmod.painted_area(doc, step=1.0, min_width=1e-3)
    # 200 long, 8 wide in user units, flat caps
    assert painted.area == pytest.approx(200.0 * 8.0, rel=1e-6)


def test_hairlines_only_fall_back_to_the_rectangle_with_a_message():
    doc = svg('<path d="M0,0 L100,50 L200,0" fill="none" stroke="#000" stroke-width="0.01"/>')
    f = field_of(doc, [[0.0, 0.0], [200.0, 0.0]])
    assert f.region == "rectangle"
    assert f.messages and "rectangle" in f.messages[0]
    assert np.isfinite(f.evaluate(np.array([[100.0, 50.0]]))).all()


def test_identity_and_affine_exactness_on_the_shape_region(legs):
    d = pipeline.build(legs, LEG_HANDLES, weights="bbw", region="shape")
    assert d.field.region == "shape"
    k = len(LEG_HANDLES)
    np.testing.assert_allclose(d.solve(np.tile(np.eye(2, 3), (k, 1, 1))), d.rest, atol=1e-9)
    # a similarity with the inferred joints; a shear with C0 joints (C1 keeps its rest angle)
    S = np.array([[0.8, -0.45, 40.0], [0.45, 0.8, -25.0]])
    np.testing.assert_allclose(d.solve(np.tile(S, (k, 1, 1))), affine.apply(S, d.rest), atol=1e-8)
    c0 = {(i, j): Joint("C0" if jt.kind != "free" else "free")
          for i, js in enumerate(d.joints) for j, jt in enumerate(js)}
    d = pipeline.build(legs, LEG_HANDLES, weights="bbw", region="shape", joint_overrides=c0)
    A = affine.from_abcdef([0.9, 0.3, -0.2, 1.1, 12.0, -7.0])
    np.testing.assert_allclose(d.solve(np.tile(A, (k, 1, 1))), affine.apply(A, d.rest), atol=1e-8)


def test_old_rigs_load_with_the_rectangle_and_new_ones_state_their_region(legs):
    old = {"format": "splineskin-rig", "version": 1, "weights": {"kind": "bbw"},
           "handles": [{"position": h.tolist()} for h in LEG_HANDLES]}
    r = rigmod.load_rig(json.dumps(old))
    assert r.weights["region"] == "rectangle"
    assert pipeline.build_from_rig(legs, r).field.region == "rectangle"
    saved = rigmod.rig_to_dict(rigmod.Rig(handles=r.handles, weights={"kind": "bbw"}))
    assert saved["weights"]["region"] == "shape"
    with pytest.raises(rigmod.RigError, match="weights.region"):
        rigmod.load_rig(json.dumps({**old, "weights": {"kind": "bbw", "region": "circle"}}))


def test_reference_rigs_run_on_the_shape_region(paper_dir):
    r = rigmod.load_rig(paper_dir / "octopus" / "bbw" / "alec-octopus-deformation.json")
    assert r.weights["region"] == "shape"


def test_clam_lips_move_apart(paper_dir):
    doc = svgdoc.load(paper_dir / "clam-songrun" / "clam-songrun.svg")
    lips = next(s for s in doc.splines if doc.elements[s.element].style.get("fill") == "#7E9ACF")
    upper = bezier.evaluate(lips.points[[0, 1, 2, 18, 19, 20, 21]], np.linspace(0, 1, 30)).reshape(-1, 2)
    H = np.array([[310.0, 316.0], [297.0, 357.0], [614.0, 369.0]])   # upper lip, lower lip, body
    f = field_of(doc, H)
    assert f.evaluate(upper)[:, 1].max() <= 0.05
    m = f.mesh
    assert triangle_min_angles(m.V, m.F).min() >= 20.0


def test_the_mesh_honours_its_vertex_budget_and_quality(legs):
    # (below about 1100 vertices the slit's sides alone need more: the budget gives way; at
    # 1500 a few slivers stay against the tight curve at the top of the slit, see the report)
    for budget in (1500, 3000, 6000):
        m, _ = shapemesh.shape_mesh([shape.from_document(legs).parts[0]], LEG_HANDLES,
                                    vertex_budget=budget)
        assert len(m.V) <= shapemesh.BUDGET_SLACK * budget
        if budget >= 3000:
            assert triangle_min_angles(m.V, m.F).min() >= 20.0


def test_grouped_union_equals_one_geos_union():
    rng = np.random.default_rng(5)
    # 150 squares: most apart, some overlapping or touching (chains and clusters)
    polys = []
    for i in range(150):
        x, y = rng.integers(0, 40, 2) * 3.0
        polys.append(shapely.box(x, y, x + rng.choice([2.0, 3.0, 4.5]), y + 2.0))
    grouped, reference = paintedmod.union(polys), shapely.union_all(polys)
    assert len(polys) >= paintedmod.GROUPED_UNION_MIN and grouped.is_valid
    assert grouped.symmetric_difference(reference).area <= 1e-9 * reference.area
    assert len(shapely.get_parts(grouped)) == len(shapely.get_parts(reference))


def test_part_of_points_by_one_tree_query():
    from splineskin.core.weights import shape as shapemod
    parts = [shapely.box(0, 0, 1, 1), shapely.box(2, 0, 3, 1), shapely.box(0, 2, 1, 3)]
    pts = np.array([[0.5, 0.5], [2.5, 0.5], [0.5, 2.5], [1.5, 0.5], [1.0, 0.5], [9, 9]])
    assert shapemod.part_of_points(parts, pts).tolist() == [0, 1, 2, -1, -1, -1]


@pytest.mark.parametrize("edit", ["add", "move", "remove"])
def test_weights_started_from_the_last_handle_set_are_the_same(legs, edit):
    # The editor starts BBW from the weights before a handle edit; the optimum is unique, so
    # the weights must not depend on it (nor on the meshes remembered in between).
    region = shape.from_document(legs)
    before = LEG_HANDLES
    after = {"add": np.vstack([LEG_HANDLES, [[192.0, 250.0]]]),
             "move": np.vstack([LEG_HANDLES[:2], [[250.0, 470.0]]]),
             "remove": LEG_HANDLES[:2]}[edit]
    from splineskin.core.weights import shapefield
    old = shapefield.solve(region, before)
    warm = shapefield.solve(region, after, warm=old)
    shapemesh._base_state.cache_clear()
    cold = shapefield.solve(region, after)
    np.testing.assert_array_equal(warm.mesh.V, cold.mesh.V)
    np.testing.assert_array_equal(warm.mesh.F, cold.mesh.F)
    np.testing.assert_allclose(warm.vertex_weights, cold.vertex_weights, atol=1e-9)
    np.testing.assert_allclose(warm.raw_weights, cold.raw_weights, atol=1e-9)
    # the raw weights normalise to the weights
    raw = warm.raw_weights
    np.testing.assert_allclose(raw / raw.sum(axis=1, keepdims=True), warm.vertex_weights,
                               atol=1e-12)


def test_a_warm_start_looks_up_only_the_handles_both_sets_share(legs):
    from splineskin.core.weights import shapefield
    region = shape.from_document(legs)
    old = shapefield.solve(region, LEG_HANDLES[:2])
    V = old.mesh.V
    guess = old.start_for(V, 0, np.vstack([LEG_HANDLES[1], [[250.0, 470.0]], LEG_HANDLES[0]]))
    assert np.isnan(guess[:, 1]).all()                        # a new handle: no guess
    np.testing.assert_allclose(guess[:, 0], old.raw_weights[:, 1], atol=1e-9)
    np.testing.assert_allclose(guess[:, 2], old.raw_weights[:, 0], atol=1e-9)


def test_the_mesh_depends_on_the_parts_and_handles_only(legs):
    # the handle-free refinement is remembered per parts and size; a mesh made after others
    # equals the one made from nothing
    part = [shape.from_document(legs).parts[0]]
    first, _ = shapemesh.shape_mesh(part, LEG_HANDLES)
    shapemesh.shape_mesh(part, LEG_HANDLES[:2] + 7.0)
    again, _ = shapemesh.shape_mesh(part, LEG_HANDLES)
    shapemesh._base_state.cache_clear()
    fresh, _ = shapemesh.shape_mesh(part, LEG_HANDLES)
    for m in (again, fresh):
        np.testing.assert_array_equal(m.V, first.V)
        np.testing.assert_array_equal(m.F, first.F)


def test_stacked_copies_paint_and_sample_once(monkeypatch):
    # an element duplicated in place 50 times (one stroke, one filled box): the region is the
    # one of a single copy, each distinct element's area is made once, each curve sampled once
    stroke = '<path d="M20 150 C80 60 160 240 300 150" fill="none" stroke="#000" stroke-width="9"/>'
    box = '<rect x="40" y="20" width="90" height="60" fill="#c00"/>'
    single, stacked = svg(stroke + box), svg(stroke * 50 + box)
    made = []
    real = paintedmod.element_area
    monkeypatch.setattr(paintedmod, "element_area", lambda *a, **k: made.append(1) or real(*a, **k))
    one, many = shape.from_document(single), shape.from_document(stacked)
    assert len(made) == 4                     # 2 distinct elements, in each document
    assert len(many.parts) == len(one.parts) and many.area == pytest.approx(one.area, rel=1e-12)
    np.testing.assert_array_equal(many.curve_samples, one.curve_samples)
    np.testing.assert_array_equal(many.curve_sample_part, one.curve_sample_part)
    assert len(many.spline_part) == 51
    assert (many.spline_part[:50] == one.spline_part[0]).all()
    assert many.spline_part[50] == one.spline_part[1]


def test_first_copies():
    a, b = np.arange(8.0).reshape(2, 2, 2), np.ones((1, 2, 2))
    first, copy_of = shape.first_copies([a, b, a.copy(), b, a[:1]])
    assert first.tolist() == [0, 1, 4] and copy_of.tolist() == [0, 1, 0, 1, 4]
