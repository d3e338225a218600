"""The Qt-free benchmark harness (:mod:`splineskin.core.benchmark`): deterministic inputs."""
from __future__ import annotations

import numpy as np
import pytest

from splineskin.core import benchmark
from splineskin.core.errors import ObjError, RigError
from splineskin.core.geometry import bezier
from splineskin.core.surface.obj import load_obj
from splineskin.core.svg import document as svgdoc
from tests.core.surface.test_obj import CAGES


@pytest.fixture(scope="module")
def shell(sample_dir):
    return svgdoc.load(sample_dir / "shell.svg")


@pytest.mark.parametrize("kind", ["bbw", "shepard", "harmonic"])
def test_spread_handles_is_deterministic_and_distinct(shell, kind):
    rest = shell.rest_points()
    H = benchmark.spread_handles(rest, 5, kind)
    assert H.shape == (5, 2) and np.array_equal(H, benchmark.spread_handles(rest, 5, kind))
    assert len(np.unique(H.round(9), axis=0)) == 5
    pts = bezier.evaluate(rest, np.linspace(0, 1, 5)).reshape(-1, 2)
    if kind != "harmonic":  # on the curves
        assert all(np.min(np.linalg.norm(pts - h, axis=1)) < 1e-12 for h in H)
    else:                   # a cage on an ellipse around the art, in angular order
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        u = (H - (lo + hi) / 2) / ((hi - lo) / 2 * 1.25 + 1e-3)
        np.testing.assert_allclose((u ** 2).sum(axis=1), 1.0)
        assert np.all(np.diff(np.unwrap(np.arctan2(u[:, 1], u[:, 0]))) > 0)


def test_spread_handles_rejects_a_bad_count(shell):
    with pytest.raises(RigError, match="handles must be an integer >= 1"):
        benchmark.spread_handles(shell.rest_points(), 0, "bbw")


def test_drag_moves_one_handle_only(shell):
    H = benchmark.spread_handles(shell.rest_points(), 3, "bbw")
    drag = benchmark.drag_transforms(H, 100.0, 4)
    assert len(drag) == 8
    for T in drag:
        np.testing.assert_array_equal(T[:2], np.tile(np.eye(2, 3), (2, 1, 1)))
    # the rotation phase turns about the moved handle: it stays where the translation left it
    moved = drag[3][2, :, :2] @ H[2] + drag[3][2, :, 2]
    for T in drag[4:]:
        np.testing.assert_allclose(T[2, :, :2] @ H[2] + T[2, :, 2], moved, atol=1e-9)


def test_run_bench_record_and_table(shell):
    rec = benchmark.run_bench(shell, 3, "shepard", steps=2, flexible=False)
    assert rec["curves"] == shell.curve_count() and rec["handles"] == 3
    assert rec["flexible_update_ms"] is None and rec["regular_update_ms"] > 0
    table = benchmark.format_table([rec]).splitlines()
    assert len(table) == 3 and table[2].startswith("| shell.svg | ") and "| — |" in table[2]
    assert rec["click_to_drag_ms"] > 0 and rec["bbw_final_s"] > 0
    assert benchmark.run_bench(shell, 2, "shepard", steps=1, flexible=False,
                               click=False)["click_to_drag_ms"] is None


@pytest.mark.parametrize("k", [1, 3])
def test_click_to_drag_figures(shell, k):
    rec = benchmark.click_to_drag(shell, k, "bbw", vertex_budget=300)
    assert rec["click_to_drag_ms"] > 0 and rec["bbw_final_s"] > 0
    assert benchmark.click_to_drag(shell, 4, "harmonic") == {"click_to_drag_ms": None,
                                                            "bbw_final_s": None}


def test_bench3d_checks_its_arguments():
    cage = load_obj(CAGES / "pyramid.obj")
    with pytest.raises(ObjError, match=r"--handles must be in \[1, 5\]"):
        benchmark.bench3d(cage, 9)
    with pytest.raises(ObjError, match="--updates must be >= 1"):
        benchmark.bench3d(cage, 2, updates=0)


def test_random_transforms_are_rotations_plus_translations():
    T = benchmark.random_transforms(np.random.default_rng(0), 4, 10.0)
    R = T[:, :, :3]
    np.testing.assert_allclose(R @ R.transpose(0, 2, 1), np.tile(np.eye(3), (4, 1, 1)), atol=1e-12)
    assert np.all(np.abs(T[:, :, 3]) <= 1.0)
