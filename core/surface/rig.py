"""The 3D rig format: handles on a Catmull-Clark cage, their transforms and the weight kind.

JSON::

    {"format": "splineskin-rig-3d", "version": 1,
     "handles": [{"position": [x, y, z], "transform": [a11, a12, a13, t1,
                                                       a21, a22, a23, t2,
                                                       a31, a32, a33, t3]}, ...],
     "weights": {"kind": "bbw" | "shepard"}}

``transform`` is a 3×4 row-major affine map ``x' = A x + t`` applied about the origin (not about
the handle). ``weights`` may be left out (BBW). ``splineskin deform3d`` replays such a rig
(:mod:`splineskin.core.cli.surface`).

Example
-------
>>> import numpy as np
>>> rig = parse_rig3d(rig3d_json(np.zeros((1, 3)), np.eye(3, 4)[None], "shepard"))
>>> rig.transforms.shape, rig.weights
((1, 3, 4), 'shepard')
"""
from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from splineskin.core import jsonio, limits
from splineskin.core.errors import RigError
from splineskin.core.surface.skinning import WEIGHT_KINDS_3D

RIG3D_FORMAT = "splineskin-rig-3d"
RIG3D_VERSION = 1
#: Largest 3D rig file accepted, in bytes.
MAX_RIG3D_BYTES = 20 * 2**20


@dataclass(frozen=True)
class Rig3D:
    """A validated 3D rig: ``positions`` (k,3), ``transforms`` (k,3,4), ``weights`` kind."""

    positions: np.ndarray
    transforms: np.ndarray
    weights: str


def _numbers(value, count: int, what: str) -> list[float]:
    if not isinstance(value, list) or len(value) != count:
        got = f"{len(value)} items" if isinstance(value, list) else type(value).__name__
        raise RigError(f"{what} must be a list of {count} numbers, got {got}")
    out = []
    for i, x in enumerate(value):
        if isinstance(x, bool) or not isinstance(x, (int, float)):
            raise RigError(f"{what}[{i}] must be a number, got {json.dumps(x)}")
        if not abs(x) <= limits.MAX_RIG_NUMBER:   # NaN, inf and the float-overflowing ints too
            raise RigError(f"{what}[{i}] must be a finite number within "
                           f"±{limits.MAX_RIG_NUMBER:g}, got {float(min(abs(x), 1e308)):g}")
        out.append(float(x))
    return out


def parse_rig3d(text: str) -> Rig3D:
    """Validate 3D rig JSON ``text`` → :class:`Rig3D`. Raises ``RigError`` naming the bad key."""
    data = jsonio.loads(text, "rig", RigError)
    if not isinstance(data, dict):
        raise RigError(f"rig must be a JSON object, got {type(data).__name__}")
    for key in ("format", "version", "handles"):
        if key not in data:
            raise RigError(f"rig is missing the key {key!r}")
    if data["format"] != RIG3D_FORMAT:
        raise RigError(f"rig format must be {RIG3D_FORMAT!r}, got {data['format']!r}")
    if data["version"] != RIG3D_VERSION or isinstance(data["version"], bool):
        raise RigError(f"rig version must be {RIG3D_VERSION}, got {data['version']!r}")
    handles = data["handles"]
    if not isinstance(handles, list) or not handles:
        raise RigError("rig 'handles' must be a non-empty list")
    if len(handles) > limits.MAX_HANDLES:
        raise RigError(f"rig has {len(handles)} handles; the limit is {limits.MAX_HANDLES}")
    positions, transforms = [], []
    for i, h in enumerate(handles):
        if not isinstance(h, dict):
            raise RigError(f"handles[{i}] must be an object, got {type(h).__name__}")
        for key in ("position", "transform"):
            if key not in h:
                raise RigError(f"handles[{i}] is missing the key {key!r}")
        positions.append(_numbers(h["position"], 3, f"handles[{i}].position"))
        T = np.array(_numbers(h["transform"], 12, f"handles[{i}].transform")).reshape(3, 4)
        A = T[:, :3]
        scale = float(np.abs(A).max())
        if scale == 0.0 or abs(np.linalg.det(A)) <= 1e-12 * scale ** 3:
            raise RigError(f"handles[{i}].transform is singular (its 3×3 part has determinant "
                           f"{np.linalg.det(A):.3g})")
        transforms.append(T)
    kind = "bbw"
    if "weights" in data:
        w = data["weights"]
        if not isinstance(w, dict) or "kind" not in w:
            raise RigError("rig 'weights' must be an object with a 'kind'")
        kind = w["kind"]
        if kind not in WEIGHT_KINDS_3D:
            raise RigError(f"unknown weights kind {kind!r}; expected one of "
                           f"{', '.join(WEIGHT_KINDS_3D)}")
    P = np.array(positions)
    if np.unique(P, axis=0).shape[0] != P.shape[0]:
        raise RigError("two handles have the same position")
    return Rig3D(P, np.array(transforms), kind)


def load_rig3d(path: str | os.PathLike) -> Rig3D:
    """Read and validate a 3D rig file. Raises ``RigError``."""
    text = jsonio.read_text(path, MAX_RIG3D_BYTES, RigError)
    try:
        return parse_rig3d(text)
    except RigError as err:
        raise RigError(f"{Path(path).name}: {err}") from err


def rig3d_json(positions: np.ndarray, transforms: np.ndarray, weights: str = "bbw") -> str:
    """JSON text of a 3D rig (the inverse of :func:`parse_rig3d`)."""
    return json.dumps({
        "format": RIG3D_FORMAT, "version": RIG3D_VERSION,
        "handles": [{"position": np.asarray(p, float).tolist(),
                     "transform": np.asarray(T, float).reshape(12).tolist()}
                    for p, T in zip(positions, transforms)],
        "weights": {"kind": weights}}, indent=1)
