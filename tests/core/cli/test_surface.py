"""``splineskin deform3d`` / ``bench3d`` (the 3D rig format: tests/core/surface/test_rig.py)."""
from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from splineskin.core.cli.main import main
from splineskin.core.surface.obj import load_obj
from splineskin.core.surface.skinning import farthest_point_handles
from tests.core.surface.test_rig import rig

CAGES = Path(__file__).resolve().parents[3] / "resources" / "cages"


@pytest.fixture
def creature(tmp_path):
    path = tmp_path / "creature.obj"
    shutil.copy(CAGES / "creature.obj", path)
    return path


def write_rig(tmp_path, data) -> Path:
    path = tmp_path / "rig.json"
    path.write_text(json.dumps(data) if isinstance(data, dict) else data)
    return path


def test_deform3d_identity_reproduces_the_4k_cage(tmp_path, creature, capsys):
    mesh = load_obj(creature)
    H = farthest_point_handles(mesh.vertices, 6)
    out = tmp_path / "out.obj"
    limit = tmp_path / "limit.obj"
    rc = main(["deform3d", str(creature), "--rig", str(write_rig(tmp_path, rig(H))),
               "-o", str(out), "--levels", "2", "--limit-mesh", str(limit)])
    assert rc == 0
    assert "wrote" in capsys.readouterr().out
    new = load_obj(out)
    assert np.array_equal(new.face_vertices, mesh.face_vertices)
    assert np.array_equal(new.face_offsets, mesh.face_offsets)
    assert np.abs(new.vertices - mesh.vertices).max() <= 1e-9 * np.ptp(mesh.vertices)
    lim = load_obj(limit)
    assert set(lim.face_sizes.tolist()) == {4} and lim.n_vertices > 15 * mesh.n_vertices


def test_deform3d_affine_gives_the_affine_image_with_bbw(tmp_path, creature):
    mesh = load_obj(creature)
    H = farthest_point_handles(mesh.vertices, 6)
    A = np.array([[0.9, -0.3, 0.1], [0.35, 0.95, 0.0], [0.05, 0.1, 1.2]])
    t = np.array([0.5, -1.0, 2.0])
    T = np.concatenate([A, t[:, None]], axis=1)
    out = tmp_path / "out.obj"
    rc = main(["deform3d", str(creature), "--rig",
               str(write_rig(tmp_path, rig(H, [T.ravel()] * 6, kind="bbw"))), "-o", str(out)])
    assert rc == 0
    expect = mesh.vertices @ A.T + t
    assert np.abs(load_obj(out).vertices - expect).max() <= 1e-6 * np.ptp(expect)


def test_deform3d_refuses_to_overwrite_the_input(tmp_path, capsys):
    src = tmp_path / "torus.obj"
    shutil.copy(CAGES / "torus.obj", src)
    before = src.read_bytes()
    H = farthest_point_handles(load_obj(src).vertices, 2)
    rc = main(["deform3d", str(src), "--rig", str(write_rig(tmp_path, rig(H))), "-o", str(src)])
    assert rc == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("splineskin: error:") and "overwrite the input cage" in err
    assert "\n" not in err
    assert src.read_bytes() == before


def test_bad_cage_and_bad_rig_exit_2_with_one_line(tmp_path, capsys):
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3 3\n")
    good_rig = write_rig(tmp_path, rig([[0, 0, 0]]))
    assert main(["deform3d", str(bad), "--rig", str(good_rig), "-o", str(tmp_path / "o.obj")]) == 2
    assert "uses vertex 2 more than once" in capsys.readouterr().err
    torus = CAGES / "torus.obj"
    bad_rig = write_rig(tmp_path, rig([[0, 0, 0]], [[0] * 12]))
    assert main(["deform3d", str(torus), "--rig", str(bad_rig), "-o", str(tmp_path / "o.obj")]) == 2
    assert "singular" in capsys.readouterr().err
    assert not (tmp_path / "o.obj").exists()


def test_bench3d_json(capsys):
    assert main(["bench3d", str(CAGES / "torus.obj"), "--handles", "3", "--levels", "1",
                 "--weights", "shepard", "--updates", "20", "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["control_vertices"] == 96 and res["faces"] == 96 and res["levels"] == 1
    assert res["samples"] == 96 * 4          # torus: v = e/2 = f, one level → v + e + f
    parts = sum(res[k] for k in ("refine_s", "limit_masks_s", "areas_s", "assemble_K_s",
                                 "factorise_s", "X_j_s"))
    assert abs(parts - res["precompute_s"]) < 1e-9
    assert res["update_ms"] > 0 and res["weights_s"] >= 0


def test_bench3d_table_and_bad_handle_count(capsys):
    assert main(["bench3d", str(CAGES / "pyramid.obj"), "--handles", "2", "--weights",
                 "shepard", "--updates", "5"]) == 0
    out = capsys.readouterr().out
    for key in ("control_vertices", "faces", "levels", "samples", "weights_s", "precompute_s",
                "update_ms"):
        assert key in out
    assert main(["bench3d", str(CAGES / "pyramid.obj"), "--handles", "9"]) == 2
    assert "--handles must be in [1, 5]" in capsys.readouterr().err
