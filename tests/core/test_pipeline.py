"""End to end on real art: the paper's own cases (skipped without ../shared/paper)."""
from __future__ import annotations

import numpy as np
import pytest

from splineskin.core.geometry import affine
from splineskin.core.skin2d import baselines
from splineskin.core.geometry import bezier
from splineskin.core.geometry import compare
from splineskin.core import pipeline
from splineskin.core.svg import document as svgdoc
from splineskin.core import rig as rigmod
from splineskin.core.rig import Handle, Rig
from splineskin.core.skin2d.joints import Joint


def case(paper_dir, name):
    """(input Document, reference Rig, reference output Document) of a paper case folder."""
    folder = paper_dir / name
    rig_file = next(folder.glob("*-deformation.json"))
    rig = rigmod.load_rig(rig_file)
    svg = rig.svg_text
    out = next(p for p in folder.glob("*.svg") if "overlay" not in p.name)
    return svgdoc.load(svg.encode()), rig, svgdoc.load(out)


def path_distances(doc, per_spline, ref_doc):
    """Hausdorff distance per reference "path" between our result and the reference output."""
    ours = rigmod.reference_path_splines(doc)
    theirs = rigmod.reference_path_splines(ref_doc)
    assert len(ours) == len(theirs)
    return np.array([compare.hausdorff(per_spline[a], ref_doc.splines[b].points)
                     for a, b in zip(ours, theirs)])


def clam_handles(rest, kind, k):
    """Handle positions for the clam: a cage around it for harmonic, points on it otherwise."""
    lo, hi = rest.reshape(-1, 2).min(0), rest.reshape(-1, 2).max(0)
    if kind == "harmonic":  # harmonic coordinates need a simple cage enclosing the art
        return np.array([lo - 30, [hi[0] + 30, lo[1] - 30], hi + 30, [lo[0] - 30, hi[1] + 30]])
    f = np.array([[0.2, 0.3], [0.8, 0.3], [0.5, 0.8], [0.3, 0.6]])[:k]
    return lo + (hi - lo) * f


def test_clam_regular_shepard_matches_the_reference(paper_dir):
    doc, rig, ref = case(paper_dir, "clam-songrun/clam-Our-shepard")
    assert rig.weight_kind == "shepard" and rig.solve == "regular"
    d = path_distances(doc, pipeline.deform(doc, rig), ref)
    assert d.max() <= 1.0, d


@pytest.mark.parametrize("name, bound", [
    # flexible (G1) case: the reference stops its alternation at a 1-unit absolute tolerance and
    # its result depends on the drag history, ours is converged — so they differ a little.
    ("clam-songrun/clam-Ours2-Shepard", 1.0),
    # 1,324 curves with lines: the reference's (A,A,B,B) lines fit differently from our thirds
    ("turtle-seven-stack/wobble_4", 1.0),
])
def test_other_reference_cases_land_close(paper_dir, name, bound):
    doc, rig, ref = case(paper_dir, name)
    d = path_distances(doc, pipeline.deform(doc, rig), ref)
    print(f"{name}: max {d.max():.4f}, median {np.median(d):.4f} units")
    assert d.max() <= bound, d


def test_fit_beats_the_naive_baselines_on_the_clam(paper_dir):
    # the paper's claim: closer to the LBS target than skinning control points directly
    doc, rig, _ = case(paper_dir, "clam-songrun/clam-Our-shepard")
    d = pipeline.build_from_rig(doc, rig)
    T = rig.transforms()
    target = d.operator.lbs_target(T, samples=200)
    ours = compare.parametric_l2(d.solve(T), target)
    four = compare.parametric_l2(baselines.run("fourcontrols", d.rest, d.field, T), target)
    two = compare.parametric_l2(baselines.run("twoendpoints", d.rest, d.field, T), target)
    print(f"RMS distance to the LBS target: ours {ours:.3f}, four controls {four:.3f}, "
          f"two endpoints {two:.3f}")
    assert ours < four and ours < two
    assert d.operator.energy(d.solve(T), T) < d.operator.energy(
        baselines.run("fourcontrols", d.rest, d.field, T), T)


def test_reference_baseline_rig_replays(paper_dir):
    doc, rig, ref = case(paper_dir, "clam-songrun/clam-FourControls-Shepard")
    assert rig.engine == "fourcontrols"
    assert path_distances(doc, pipeline.deform(doc, rig), ref).max() <= 0.01


@pytest.mark.parametrize("kind", ["shepard", "bbw", "harmonic"])
def test_one_affine_on_every_handle_moves_the_clam_exactly(paper_dir, kind):
    doc = svgdoc.load(paper_dir / "clam-songrun" / "clam-songrun.svg")
    rest = doc.rest_points()
    pos = clam_handles(rest, kind, 4)
    # rotation + uniform scale + translation: every joint kind can follow it exactly
    A = np.array([[0.8, -0.45, 40.0], [0.45, 0.8, -25.0]])
    for solve in ("regular", "flexible"):
        rig = Rig(handles=[Handle(np.array(p, float), A) for p in pos], weights={"kind": kind},
                  solve=solve)
        X = np.concatenate(pipeline.deform(doc, rig))
        image = affine.apply(A, rest)
        assert np.abs(X - image).max() <= 1e-6 * np.abs(image).max()


def test_identity_rig_reproduces_samples(sample_dir):
    for f in sorted(sample_dir.glob("*.svg")):
        doc = svgdoc.load(f)
        rest = doc.rest_points()
        lo, hi = rest.reshape(-1, 2).min(0), rest.reshape(-1, 2).max(0)
        rig = Rig(handles=[Handle(lo + (hi - lo) * 0.25), Handle(lo + (hi - lo) * 0.75)],
                  weights={"kind": "bbw"})
        X = np.concatenate(pipeline.deform(doc, rig))
        assert np.abs(X - rest).max() <= 1e-9 * max(1.0, np.abs(rest).max()), f.name


def test_general_affine_moves_the_clam_exactly_with_c0_joints(paper_dir):
    # A shear changes angles, so only joints that keep no angle (C0/free) can follow it
    # exactly; C1/G1/A keep their rest angle by definition (see the similarity test above).
    doc = svgdoc.load(paper_dir / "clam-songrun" / "clam-songrun.svg")
    rest = doc.rest_points()
    lo, hi = rest.reshape(-1, 2).min(0), rest.reshape(-1, 2).max(0)
    A = np.array([[1.3, -0.4, 12.0], [0.25, 0.8, -7.0]])
    d0 = pipeline.build(doc, [lo, hi], weights="shepard")
    c0 = {(i, j): Joint("C0" if jt.kind != "free" else "free")
          for i, js in enumerate(d0.joints) for j, jt in enumerate(js)}
    for kind in ("shepard", "bbw"):
        rig = Rig(handles=[Handle(lo + (hi - lo) * f, A) for f in (0.2, 0.5, 0.8)],
                  weights={"kind": kind}, joints=c0)
        X = np.concatenate(pipeline.deform(doc, rig))
        assert np.abs(X - affine.apply(A, rest)).max() <= 1e-6 * np.abs(rest).max()


@pytest.mark.parametrize("kind", ["shepard", "bbw", "harmonic"])
def test_lbs_target_of_the_clam_is_exactly_any_affine_image(paper_dir, kind):
    # The weights' part of the affine property, for any affine map (a shear too): the LBS
    # target itself is the exact image because every kind's weights sum to 1 everywhere.
    doc = svgdoc.load(paper_dir / "clam-songrun" / "clam-songrun.svg")
    rest = doc.rest_points()
    pos = clam_handles(rest, kind, 3)
    d = pipeline.build(doc, pos, weights=kind)
    A = np.array([[1.3, -0.4, 12.0], [0.25, 0.8, -7.0]])
    target = d.operator.lbs_target(np.tile(A, (len(pos), 1, 1)), samples=50)
    expect = affine.apply(A, bezier.evaluate(rest, np.linspace(0, 1, 50)))
    assert np.abs(target - expect).max() <= 1e-9 * np.abs(expect).max()


def test_a_build_from_the_previous_deformer_is_the_same(sample_dir):
    # the editor passes the deformer of the last handle set: inferred joints, constraints and
    # the factorisation are taken over, BBW starts from its weights; the result must not change
    doc = svgdoc.load(sample_dir / "legs.svg")
    H = np.array([[192.0, 130.0], [142.0, 480.0], [242.0, 480.0]])
    before = pipeline.build(doc, H[:2], weights="bbw", flexible=True)
    warm = pipeline.build(doc, H, weights="bbw", flexible=True, previous=before,
                          shape=before.field.shape.region)
    cold = pipeline.build(doc, H, weights="bbw", flexible=True)
    assert warm.operator.param is before.operator.param
    assert warm.inferred[1] is before.inferred[1]
    T = np.tile(np.eye(2, 3), (3, 1, 1))
    T[2, :, 2] = [30.0, -10.0]
    for mode in ("regular", "flexible"):
        np.testing.assert_allclose(warm.solve(T, mode), cold.solve(T, mode), atol=1e-6)
    # joints inferred for the regular solve (C1) are not taken for a flexible one (G1)
    regular = pipeline.build(doc, H, weights="shepard", previous=warm)
    assert regular.inferred[1] is not warm.inferred[1]
    assert regular.operator.param is not warm.operator.param
