"""``splineskin deform3d`` / ``bench3d`` and 3D rig validation."""
from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from splineskin.core.cli.main import main
from splineskin.core.cli.surface import parse_rig3d, rig3d_json
from splineskin.core.errors import RigError
from splineskin.core.surface.obj import load_obj
from splineskin.core.surface.skinning import farthest_point_handles

CAGES = Path(__file__).resolve().parents[2] / "resources" / "cages"
ID12 = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0]


def rig(handles, transforms=None, kind="shepard", **extra) -> dict:
    transforms = transforms if transforms is not None else [ID12] * len(handles)
    data = {"format": "splineskin-rig-3d", "version": 1,
            "handles": [{"position": list(map(float, p)), "transform": list(map(float, t))}
                        for p, t in zip(handles, transforms)],
            "weights": {"kind": kind}}
    data.update(extra)
    return data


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


@pytest.mark.parametrize("mutate, message", [
    (lambda d: d.pop("format"), "missing the key 'format'"),
    (lambda d: d.pop("handles"), "missing the key 'handles'"),
    (lambda d: d.update(format="splineskin-rig"), "format must be 'splineskin-rig-3d'"),
    (lambda d: d.update(version=2), "version must be 1"),
    (lambda d: d.update(handles=[]), "non-empty list"),
    (lambda d: d["handles"][0].pop("transform"), r"handles\[0\] is missing the key 'transform'"),
    (lambda d: d["handles"][0].update(position=[1, 2]), r"position must be a list of 3 numbers"),
    (lambda d: d["handles"][1].update(transform=ID12[:9]), "list of 12 numbers, got 9 items"),
    (lambda d: d["handles"][0].update(position=[1, "2", 3]), r"position\[1\] must be a number"),
    (lambda d: d["handles"][0].update(position=[1, True, 3]), r"position\[1\] must be a number"),
    (lambda d: d["handles"][0].update(transform=[2, 0, 0, 0, 0, 2, 0, 0, 4, 0, 0, 0]),
     "transform is singular"),
    (lambda d: d.update(weights={"kind": "harmonic"}), "unknown weights kind 'harmonic'"),
    (lambda d: d.update(weights="bbw"), "'weights' must be an object"),
    (lambda d: d["handles"][1].update(position=d["handles"][0]["position"]), "same position"),
])
def test_rig_validation(mutate, message):
    data = rig([[0, 0, 0], [1, 0, 0]])
    mutate(data)
    with pytest.raises(RigError, match=message):
        parse_rig3d(json.dumps(data))


def test_rig_nan_and_non_json():
    text = json.dumps(rig([[0, 0, 0]])).replace("0.0]", "NaN]", 1)
    with pytest.raises(RigError, match="must be finite"):
        parse_rig3d(text)
    with pytest.raises(RigError, match="not valid JSON"):
        parse_rig3d("{ nope")
    with pytest.raises(RigError, match="must be a JSON object"):
        parse_rig3d("[1, 2]")


def test_rig_round_trip():
    P = np.array([[0, 1, 2], [3, 4, 5.5]])
    T = np.tile(np.eye(3, 4), (2, 1, 1))
    T[1, :, 3] = [1, 2, 3]
    back = parse_rig3d(rig3d_json(P, T, "bbw"))
    assert np.array_equal(back.positions, P) and np.array_equal(back.transforms, T)
    assert back.weights == "bbw"
    assert parse_rig3d(json.dumps({k: v for k, v in rig(P).items() if k != "weights"})).weights \
        == "bbw"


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
