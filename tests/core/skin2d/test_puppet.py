"""Puppet pins (FAST in the LBS subspace): properties first, on sample_svgs/legs.svg."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from splineskin.core import pipeline
from splineskin.core.errors import SolverError
from splineskin.core.geometry.compare import region_distortion
from splineskin.core.skin2d import puppet
from splineskin.core.skin2d.puppetmesh import reduce
from splineskin.core.svg import document

LEGS = Path(__file__).resolve().parents[3] / "sample_svgs" / "legs.svg"
PINS = np.array([[142.0, 140.0], [237.0, 140.0], [237.0, 470.0], [142.0, 470.0]])
KNEE = np.array([142.0, 335.0])
LEFT_SHIN = (90, 300, 192, 430)
BUDGET = 1500


def rotation(deg: float) -> np.ndarray:
    a = np.radians(deg)
    return np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])


def rigid(R: np.ndarray, t, k: int) -> np.ndarray:
    return np.tile(np.concatenate([R, np.asarray(t, float)[:, None]], axis=1), (k, 1, 1))


def lbs(field, T: np.ndarray, P: np.ndarray) -> np.ndarray:
    """The LBS image (q,2) of points P (q,2) under transforms T (k,2,3)."""
    W = field.evaluate(P)
    per = np.einsum("kij,qj->qki", T[:, :, :2], P) + T[None, :, :, 2]
    return np.einsum("qk,qki->qi", W, per)


@pytest.fixture(scope="module")
def legs():
    return document.load(str(LEGS))


@pytest.fixture(scope="module")
def four(legs):
    """The deformer of the four pins (both hips, both feet)."""
    return pipeline.build(legs, PINS, weights="bbw", vertex_budget=BUDGET)


@pytest.fixture(scope="module")
def five(legs):
    """Four pins and a handle at the left knee."""
    return pipeline.build(legs, np.vstack([PINS, KNEE]), weights="bbw", vertex_budget=BUDGET)


def test_identity_stays_identity(four):
    T = four.puppet().solve(PINS)
    np.testing.assert_allclose(T, rigid(np.eye(2), [0, 0], 4), atol=1e-9)


def test_identity_with_every_kind(five):
    pp = five.puppet(["pin", "posed", "pin", "pin", "starch"])
    T = pp.solve(PINS[[0, 2, 3]], posed=np.eye(2, 3)[None])
    np.testing.assert_allclose(T, rigid(np.eye(2), [0, 0], 5), atol=1e-9)


@pytest.mark.parametrize("kinds", [
    ["starch", "starch", "starch", "pin"],      # one pin among handles that constrain nothing
    ["pin"],                                    # the only handle
])
def test_one_pin_dragged_alone_translates_the_art(legs, four, kinds):
    d = four if len(kinds) == 4 else pipeline.build(legs, PINS[3:], weights="bbw",
                                                    vertex_budget=BUDGET)
    pp = d.puppet(kinds)
    move = np.array([37.5, -61.25])
    T = pp.solve(PINS[3:] + move)
    np.testing.assert_allclose(T, rigid(np.eye(2), move, len(kinds)), atol=1e-9)
    # and so from a warm start too
    T2 = pp.solve(PINS[3:] + 2 * move, previous=T)
    np.testing.assert_allclose(T2, rigid(np.eye(2), 2 * move, len(kinds)), atol=1e-9)


def random_drag(pp, seed: int, spread: float, steps: int, **options):
    """(targets, PuppetSolve) of ``steps`` seeded random pin targets, each solve warm-started
    from the one before (the first from rest)."""
    rng = np.random.default_rng(seed)
    previous = None
    for _ in range(steps):
        targets = PINS + rng.uniform(-spread, spread, size=PINS.shape)
        info = pp.solve_info(targets, previous=previous, **options)
        yield targets, info
        previous = info.transforms


def test_pins_land_on_their_targets(four):
    for targets, info in random_drag(four.puppet(), 25, 60.0, 4):
        np.testing.assert_allclose(lbs(four.field, info.transforms, PINS), targets, atol=1e-9)


def test_posed_handles_keep_their_transform(four):
    rng = np.random.default_rng(3)
    pp = four.puppet(["posed", "pin", "pin", "posed"])
    posed = np.tile(np.eye(2, 3), (2, 1, 1)) + rng.uniform(-0.2, 0.2, size=(2, 2, 3))
    T = pp.solve(PINS[1:3] + [10, 5], posed=posed)
    np.testing.assert_allclose(T[[0, 3]], posed, atol=1e-12)


@pytest.mark.parametrize("deg, t", [(-30.0, (80.0, 25.0)), (55.0, (-40.0, 10.0)),
                                    (170.0, (300.0, 500.0))])
def test_one_rigid_motion_of_all_pins_reproduces_it(four, deg, t):
    R = rotation(deg)
    targets = PINS @ R.T + t
    T = four.puppet().solve(targets)                    # no drag history
    X = four.solve(T)
    np.testing.assert_allclose(X, four.rest @ R.T + t, atol=1e-4)


def test_two_pins_rotated_converge_from_no_history(legs):
    """The issue's rigid target: the whole drawing comes out as the exact −30° turn."""
    H = PINS[[0, 3]]
    d = pipeline.build(legs, H, weights="bbw", vertex_budget=BUDGET)
    R = rotation(-30.0)
    info = d.puppet().solve_info(np.vstack([H[0], H[0] + R @ (H[1] - H[0])]))
    assert info.converged
    exact = (d.rest - H[0]) @ R.T + H[0]
    assert np.abs(d.solve(info.transforms) - exact).max() < 0.05


def test_energy_never_rises(four):
    for _targets, info in random_drag(four.puppet(), 7, 120.0, 5, max_iterations=200):
        e = info.energies
        assert len(e) == info.iterations + 1
        assert np.all(np.diff(e) <= 1e-12 * max(e[0], 1.0)), np.diff(e).max()
        assert e[-1] >= -1e-9


def test_energy_of_a_rigid_motion_is_zero(four):
    pp = four.puppet()
    c = pp.coefficients(rigid(rotation(40), [3, 4], 4))
    assert abs(pp.energy_of(c)) < 1e-9 * pp.energy.E0
    assert pp.energy_of(pp.coefficients(rigid(np.diag([1.3, 0.8]), [0, 0], 4))) > 1e-3


def test_the_swing_bends_the_leg_instead_of_shearing_it(four):
    targets = PINS.copy()
    targets[3] = [307.0, 425.8]
    T = four.puppet().solve(targets)
    auto = region_distortion(four.rest, four.solve(T), LEFT_SHIN)
    manual_T = rigid(np.eye(2), [0, 0], 4)
    manual_T[3, :, 2] = targets[3] - PINS[3]
    manual = region_distortion(four.rest, four.solve(manual_T), LEFT_SHIN)
    assert auto[0] < 0.5 * manual[0]
    assert auto[1] < -20.0                       # turned (clockwise on screen)


def test_starch_lowers_the_distortion_near_it(five):
    kinds = ["pin", "pin", "pin", "pin", "starch"]
    stiff = five.puppet(kinds)
    plain = puppet.Puppet(five.handles, kinds, reduce(stiff.mesh, starch=()), stiff.mesh)
    targets = PINS.copy()
    targets[3] = [262.0, 320.0]                  # the kick
    knee = (100, 290, 185, 380)
    d_stiff = region_distortion(five.rest, five.solve(stiff.solve(targets)), knee)[0]
    d_plain = region_distortion(five.rest, five.solve(plain.solve(targets)), knee)[0]
    assert d_stiff < d_plain


def test_the_deformer_remembers_its_puppets(four):
    kinds = ["pin", "starch", "pin", "pin"]
    assert not four.has_puppet(kinds)
    pp = four.puppet(kinds)
    assert four.has_puppet(kinds) and four.puppet(kinds) is pp
    assert four.puppet() is not pp


def test_deterministic(four):
    targets = PINS + [[0, 0], [0, 0], [0, 0], [120, -80]]
    a = four.puppet().solve(targets)
    b = puppet.precompute(four.field).solve(targets)
    np.testing.assert_array_equal(a, b)


def test_shepard_weights_mesh_the_shape_region(legs):
    d = pipeline.build(legs, PINS, weights="shepard")
    pp = d.puppet()
    assert pp.mesh.source == "shape" and len(pp.mesh.F) > 100
    move = np.array([5.0, 9.0])
    np.testing.assert_allclose(pp.solve(PINS + move), rigid(np.eye(2), move, 4), atol=1e-9)


@pytest.mark.parametrize("call, message", [
    (lambda pp: pp.solve(PINS[:2]), r"targets must be \(4,2\)"),
    (lambda pp: pp.solve(PINS * np.nan), "finite"),
])
def test_bad_input_says_what_is_wrong(four, call, message):
    with pytest.raises(ValueError, match=message):
        call(four.puppet())


def test_bad_transforms_say_what_is_wrong(four):
    with pytest.raises(SolverError, match=r"transforms must be \(4,2,3\)"):
        four.puppet().solve(PINS, previous=np.zeros((3, 2, 3)))


def test_bad_kinds_are_rejected(four):
    with pytest.raises(SolverError, match="handle kind must be one of"):
        puppet.precompute(four.field, ["pin", "pin", "pin", "bone"])
    with pytest.raises(SolverError, match="one kind per handle"):
        puppet.precompute(four.field, ["pin"])


@pytest.mark.parametrize("name", ["legs-swing.skin.json", "legs-kick.skin.json"])
def test_sample_rigs_store_their_solved_pose(legs, name):
    """An auto replay of the sample rigs solves again to the transforms they store (so a
    manual replay shows the same pose), and their pins sit where the rig says."""
    from splineskin.core.rig import load_rig
    rig = load_rig(LEGS.parent / name)
    assert rig.rotations == "auto" and set(rig.kinds()) == {"pin"}
    d = pipeline.build(legs, rig.rest_handles(), weights="bbw")
    T = pipeline.rig_transforms(d, rig)
    X_auto, X_manual = d.solve(T), d.solve(rig.transforms())
    assert np.abs(X_auto - X_manual).max() < 1e-3
