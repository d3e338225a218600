"""Keyframed poses: decomposed interpolation (never a matrix blend), easing, holds, the rig's
``animation`` block, and all frames solved at once."""
from __future__ import annotations

import json

import numpy as np
import pytest

from splineskin.core import pipeline
from splineskin.core import rig as rigmod
from splineskin.core.anim import easing, solve
from splineskin.core.anim.keys import Animation, Key
from splineskin.core.errors import RigError
from splineskin.core.geometry import affine, bezier
from splineskin.core.skin2d import adaptive
from splineskin.core.svg import document as svgdoc

ROT_ABOUT = lambda deg, c: affine.rotate(deg, c[0], c[1])      # noqa: E731


@pytest.fixture(scope="module")
def shell(sample_dir):
    doc = svgdoc.load(str(sample_dir / "shell.svg"))
    rest = doc.rest_points().reshape(-1, 2)
    lo, hi = rest.min(axis=0), rest.max(axis=0)
    handles = np.array([lo + (hi - lo) * f for f in ([0.2, 0.3], [0.8, 0.4], [0.5, 0.8], [0.4, 0.5])])
    return doc, pipeline.build(doc, handles, weights="shepard"), handles, (lo + hi) / 2


def _two_keys(T0, T1, frames=11, ease="linear"):
    k = len(T0)
    return Animation(fps=24, frames=frames, keys=[Key(0, np.asarray(T0), ease),
                                                  Key(frames - 1, np.asarray(T1))])


def test_half_turn_passes_through_exactly_a_quarter_turn(shell):
    doc, d, handles, c = shell
    k = len(handles)
    anim = _two_keys(np.tile(affine.IDENTITY, (k, 1, 1)), np.tile(ROT_ABOUT(180, c), (k, 1, 1)))
    poses = anim.all_poses(handles)
    X = solve.solve_frames(d, poses)
    quarter = affine.apply(ROT_ABOUT(90, c), d.rest.reshape(-1, 2)).reshape(d.rest.shape)
    np.testing.assert_allclose(X[5], quarter, atol=1e-9)
    np.testing.assert_allclose(X[0], d.rest, atol=1e-9)
    half = affine.apply(ROT_ABOUT(180, c), d.rest.reshape(-1, 2)).reshape(d.rest.shape)
    np.testing.assert_allclose(X[10], half, atol=1e-9)
    # never a blend of matrices: the art keeps its size at every frame
    for f in range(11):
        s = np.linalg.svd(poses[f, 0, :, :2], compute_uv=False)
        np.testing.assert_allclose(s, [1, 1], atol=1e-12)


@pytest.mark.parametrize("general", [False, True])
def test_one_affine_on_all_handles_is_the_exact_affine_image_between_keys(shell, general):
    doc, d, handles, c = shell
    k = len(handles)
    A = affine.compose(affine.translate(30, -10), affine.compose(ROT_ABOUT(-120, c), affine.scale(1.5)))
    if general:   # a shear changes angles: smooth joints keep theirs, so judge the LBS target
        A = affine.compose(A, affine.compose(affine.scale(1.0, 0.6), affine.skew_x(12)))
    anim = _two_keys(np.tile(affine.IDENTITY, (k, 1, 1)), np.tile(A, (k, 1, 1)), ease="ease-in-out")
    poses = anim.all_poses(handles)
    X = solve.solve_frames(d, poses)
    for f in range(11):
        assert np.allclose(poses[f], poses[f, 0], rtol=0, atol=1e-12), "same keys, same map"
        img = affine.apply(poses[f, 0], d.rest.reshape(-1, 2)).reshape(d.rest.shape)
        if general:
            t = np.linspace(0, 1, 32)
            want = affine.apply(poses[f, 0], bezier.evaluate(d.rest, t).reshape(-1, 2))
            np.testing.assert_allclose(d.operator.lbs_target(poses[f]).reshape(-1, 2), want, atol=1e-9)
        else:
            np.testing.assert_allclose(X[f], img, atol=1e-8)


def test_a_handle_turned_in_place_stays_in_place(shell):
    _doc, _d, handles, _c = shell
    h = handles[:1]
    anim = _two_keys([affine.IDENTITY], [ROT_ABOUT(170, h[0])])
    poses = anim.all_poses(h)
    where = np.einsum("fij,j->fi", poses[:, 0, :, :2], h[0]) + poses[:, 0, :, 2]
    np.testing.assert_allclose(where, np.tile(h[0], (11, 1)), atol=1e-9)


def test_pure_translation_moves_in_a_straight_line_at_the_eased_pace():
    anim = _two_keys([affine.IDENTITY], [affine.translate(100, 50)], ease=[0.1, 0.7, 0.3, 1.0])
    poses = anim.all_poses(np.zeros((1, 2)))
    u = np.arange(11) / 10
    s = easing.ease_progress([0.1, 0.7, 0.3, 1.0], u)
    np.testing.assert_allclose(poses[:, 0, :, 2], np.outer(s, [100, 50]), atol=1e-12)
    np.testing.assert_allclose(poses[:, 0, :, :2], np.tile(np.eye(2), (11, 1, 1)), atol=1e-12)


def test_easing_follows_its_curve():
    # CSS ease-in-out is cubic-bezier(0.42, 0, 0.58, 1): sample the curve itself at parameters t
    t = np.linspace(0, 1, 41)
    x = 3 * (1 - t) ** 2 * t * 0.42 + 3 * (1 - t) * t ** 2 * 0.58 + t ** 3
    y = 3 * (1 - t) * t ** 2 + t ** 3
    np.testing.assert_allclose(easing.ease_progress("ease-in-out", x), y, atol=1e-12)
    np.testing.assert_allclose(easing.ease_progress("linear", x), x)
    # overshoot (y outside [0, 1]) is allowed, as in CSS
    assert easing.ease_progress([0.3, 1.6, 0.7, 1.0], 0.6) > 1.0


def test_hold_keys_hold():
    anim = Animation(fps=24, frames=30, keys=[Key(0, np.array([affine.IDENTITY]), "hold"),
                                              Key(10, np.array([affine.translate(5, 0)]), "linear"),
                                              Key(20, np.array([affine.translate(5, 9)]))])
    poses = anim.all_poses(np.zeros((1, 2)))
    np.testing.assert_array_equal(poses[:10, 0], np.tile(affine.IDENTITY, (10, 1, 1)))
    np.testing.assert_allclose(poses[10, 0], affine.translate(5, 0))
    np.testing.assert_allclose(poses[15, 0], affine.translate(5, 4.5))
    np.testing.assert_allclose(poses[20:, 0], np.tile(affine.translate(5, 9), (10, 1, 1)))


def test_rotation_goes_the_shorter_way_unless_the_key_gives_angles():
    h = np.zeros((1, 2))
    anim = _two_keys([affine.rotate(170)], [affine.rotate(-170)])
    mid = anim.all_poses(h)[5, 0]
    np.testing.assert_allclose(mid, affine.rotate(180), atol=1e-12)      # not through 0°
    anim.keys[1].angles = np.array([550.0])                # −170° plus a turn: 380° from 170°
    poses = anim.all_poses(h)
    ang = np.degrees(np.unwrap(np.arctan2(poses[:, 0, 1, 0], poses[:, 0, 0, 0])))
    np.testing.assert_allclose(ang - ang[0], np.linspace(0, 380, 11), atol=1e-9)


def test_scale_interpolates_in_log_space():
    anim = _two_keys([affine.scale(2)], [affine.scale(8)], frames=3)
    np.testing.assert_allclose(anim.all_poses(np.zeros((1, 2)))[1, 0], affine.scale(4), atol=1e-12)


def test_batch_solve_equals_per_frame_solve(shell):
    _doc, d, handles, c = shell
    rng = np.random.default_rng(3)
    k = len(handles)
    keys = [Key(f, np.array([affine.compose(affine.translate(*rng.normal(0, 20, 2)),
                                            ROT_ABOUT(rng.uniform(-90, 90), h)) for h in handles]),
                ease) for f, ease in ((0, "ease-in"), (12, "hold"), (20, [0.2, 0.1, 0.3, 1.2]), (47, "linear"))]
    poses = Animation(24, 48, keys).all_poses(handles)
    X = solve.solve_frames(d, poses)
    one = np.stack([d.solve(T) for T in poses])
    scale = np.abs(one).max()
    assert np.abs(X - one).max() <= 1e-12 * scale
    flex = solve.solve_frames(d, poses[:3], "flexible")
    np.testing.assert_array_equal(flex[1], d.solve(poses[1], "flexible"))


def test_adaptive_over_frames_splits_where_any_frame_misses(shell):
    _doc, d, handles, c = shell
    k = len(handles)
    poses = np.stack([np.tile(affine.IDENTITY, (k, 1, 1)),
                      np.array([ROT_ABOUT(80 if j % 2 else -60, h) for j, h in enumerate(handles)])])
    tol = 0.5
    res = adaptive.refine(d, poses, max_error=tol, max_curves=4 * d.n_curves)
    assert res.points.shape == (2, res.curves_after, 4, 2)
    assert res.curves_after > res.curves_before
    op = res.deformer.operator
    worst = max(op.curve_errors(res.points[f], poses[f]).max() for f in range(2))
    assert worst <= tol * 1.01 or not res.converged


# -- the rig file's block ---------------------------------------------------------------------
def _rig_json(**animation):
    return json.dumps({"format": "splineskin-rig", "version": 1,
                       "handles": [{"position": [0, 0]}, {"position": [10, 0]}],
                       **({"animation": animation} if animation else {})})


def test_rig_without_animation_loads_as_before():
    assert rigmod.load_rig(_rig_json()).animation is None


def test_animation_block_round_trips(tmp_path):
    r = rigmod.load_rig(_rig_json(fps=30, frames=60, keys=[
        {"frame": 0, "transforms": [[1, 0, 0, 1, 0, 0]] * 2, "ease": "hold"},
        {"frame": 59, "transforms": [[-1, 0, 0, -1, 0, 0], [1, 0, 0, 1, 3, 4]],
         "ease": [0.25, 0.1, 0.25, 1], "angles": [-180, 0]}],
        poses=[{"name": "flip", "transforms": [[-1, 0, 0, -1, 0, 0]] * 2}]))
    a = r.animation
    assert (a.fps, a.frames, [k.frame for k in a.keys]) == (30, 60, [0, 59])
    assert a.keys[0].ease == "hold" and a.keys[1].ease == (0.25, 0.1, 0.25, 1.0)
    path = tmp_path / "a.skin.json"
    rigmod.save_rig(r, path)
    back = rigmod.load_rig(path)
    assert rigmod.rig_to_dict(back)["animation"] == rigmod.rig_to_dict(r)["animation"]
    np.testing.assert_array_equal(back.animation.poses["flip"], a.poses["flip"])
    np.testing.assert_array_equal(back.animation.keys[1].angles, [-180, 0])


@pytest.mark.parametrize("block, message", [
    ({"fps": 0}, "animation.fps"),
    ({"frames": 2.5}, "animation.frames"),
    ({"keys": [{"frame": 3}]}, "has no 'transforms'"),
    ({"frames": 5, "keys": [{"frame": 9, "transforms": [[1, 0, 0, 1, 0, 0]] * 2}]}, "outside"),
    ({"keys": [{"frame": 0, "transforms": [[1, 0, 0, 1, 0, 0]]}]}, "one [a, b, c, d, e, f] per handle (2)"),
    ({"keys": [{"frame": 0, "transforms": [[0, 0, 0, 0, 0, 0]] * 2}]}, "singular"),
    ({"keys": [{"frame": 0, "transforms": [[1, 0, 0, 1, 0, 0]] * 2, "ease": "bouncy"}]}, "ease must be one of"),
    ({"keys": [{"frame": 0, "transforms": [[1, 0, 0, 1, 0, 0]] * 2, "ease": [2, 0, 0, 1]}]}, "x1 and x2"),
    ({"keys": [{"frame": 0, "transforms": [[1, 0, 0, 1, 0, 0]] * 2, "angles": [90, 0]}]}, "not the rotation"),
    ({"keys": [{"frame": 1, "transforms": [[1, 0, 0, 1, 0, 0]] * 2}] * 2}, "a second key at frame 1"),
    ({"poses": [{"name": "", "transforms": []}]}, "non-empty 'name'"),
])
def test_bad_animation_blocks_say_what_is_wrong(block, message):
    with pytest.raises(RigError) as err:
        rigmod.load_rig(_rig_json(**block))
    assert message in str(err.value) and "\n" not in str(err.value)


def test_frame_poses_of_a_rig_without_keys_is_its_own_pose():
    r = rigmod.load_rig(json.dumps({"format": "splineskin-rig", "version": 1,
                                    "handles": [{"position": [0, 0], "transform": [1, 0, 0, 1, 7, 0]}],
                                    "animation": {"frames": 3}}))
    np.testing.assert_array_equal(solve.frame_poses(r), np.tile(affine.translate(7, 0), (3, 1, 1, 1)))
    with pytest.raises(RigError, match="no 'animation' block"):
        solve.frame_poses(rigmod.load_rig(_rig_json()))


def test_move_key_keeps_its_pose_and_ease_and_refuses_a_taken_frame():
    anim = Animation(24, 30, [Key(0, np.array([affine.IDENTITY]), "hold"),
                              Key(10, np.array([affine.translate(5, 0)]), "ease-in")])
    anim.move_key(10, 20)
    assert [k.frame for k in anim.keys] == [0, 20] and anim.keys[1].ease == "ease-in"
    np.testing.assert_array_equal(anim.keys[1].transforms[0], affine.translate(5, 0))
    with pytest.raises(RigError, match="already has a key"):
        anim.move_key(20, 0)
    with pytest.raises(RigError, match="outside"):
        anim.move_key(20, 30)
    with pytest.raises(RigError, match="no key at frame 7"):
        anim.move_key(7, 8)
