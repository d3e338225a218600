"""The 3D rig format (:mod:`splineskin.core.surface.rig`): validation and round trip."""
from __future__ import annotations

import json

import numpy as np
import pytest

from splineskin.core.errors import RigError
from splineskin.core.surface.rig import parse_rig3d, rig3d_json

ID12 = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0]


def rig(handles, transforms=None, kind="shepard", **extra) -> dict:
    """A 3D rig as a JSON-ready dict (identity transforms unless given)."""
    transforms = transforms if transforms is not None else [ID12] * len(handles)
    data = {"format": "splineskin-rig-3d", "version": 1,
            "handles": [{"position": list(map(float, p)), "transform": list(map(float, t))}
                        for p, t in zip(handles, transforms)],
            "weights": {"kind": kind}}
    data.update(extra)
    return data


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
    with pytest.raises(RigError, match="finite"):
        parse_rig3d(text)
    with pytest.raises(RigError, match="not JSON"):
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
