"""``splineskin deform3d`` and ``splineskin bench3d``: skinning Catmull-Clark cages headless.

    splineskin deform3d CAGE.obj --rig RIG.json -o OUT.obj [--levels K] [--limit-mesh LIMIT.obj]
                        [--weights bbw|shepard]
    splineskin bench3d CAGE.obj --handles K [--levels L] [--weights bbw|shepard] [--json]

The 3D rig is JSON::

    {"format": "splineskin-rig-3d", "version": 1,
     "handles": [{"position": [x, y, z], "transform": [a11, a12, a13, t1,
                                                       a21, a22, a23, t2,
                                                       a31, a32, a33, t3]}, ...],
     "weights": {"kind": "bbw" | "shepard"}}

``transform`` is a 3×4 row-major affine map ``x' = A x + t`` applied about the origin (not about
the handle). ``weights`` may be left out (BBW); ``--weights`` overrides it.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from splineskin.core.errors import ObjError, RigError
from splineskin.core.surface.obj import load_obj, save_obj
from splineskin.core.surface.skinning import WEIGHT_KINDS_3D, farthest_point_handles, precompute
from splineskin.core.surface.subdiv import PolyMesh

RIG3D_FORMAT = "splineskin-rig-3d"
RIG3D_VERSION = 1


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
        if not math.isfinite(x):
            raise RigError(f"{what}[{i}] must be finite, got {x}")
        out.append(float(x))
    return out


def parse_rig3d(text: str) -> Rig3D:
    """Validate 3D rig JSON ``text`` → :class:`Rig3D`. Raises ``RigError`` naming the bad key."""
    try:
        data = json.loads(text, parse_constant=lambda c: float("nan"))
    except json.JSONDecodeError as err:
        raise RigError(f"rig is not valid JSON: {err.msg} at line {err.lineno} column "
                       f"{err.colno}") from None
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
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as err:
        raise RigError(f"cannot read rig {str(path)!r}: {err}") from err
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


def register(subparsers) -> None:
    """Add ``deform3d`` and ``bench3d`` to the ``splineskin`` sub-command parsers."""
    p = subparsers.add_parser("deform3d", help="deform a Catmull-Clark OBJ cage with a 3D rig",
                              description="Fit a new OBJ cage whose Catmull-Clark limit surface "
                              "follows the rig's skinning of the rest surface.")
    p.add_argument("cage", help="input OBJ control cage (never overwritten)")
    p.add_argument("--rig", required=True, help="3D rig JSON (format splineskin-rig-3d)")
    p.add_argument("-o", "--output", required=True, help="output OBJ: the new cage")
    p.add_argument("--levels", type=int, default=2, help="refinement levels (default 2)")
    p.add_argument("--limit-mesh", metavar="LIMIT.obj",
                   help="also write the deformed limit surface (refined quads)")
    p.add_argument("--weights", choices=WEIGHT_KINDS_3D, help="override the rig's weight kind")
    p.set_defaults(func=run_deform3d)

    b = subparsers.add_parser("bench3d", help="time 3D precompute and updates on an OBJ cage")
    b.add_argument("cage", help="OBJ control cage")
    b.add_argument("--handles", type=int, required=True,
                   help="number of handles, spread by farthest-point sampling")
    b.add_argument("--levels", type=int, default=2, help="refinement levels (default 2)")
    b.add_argument("--weights", choices=WEIGHT_KINDS_3D, default="bbw")
    b.add_argument("--updates", type=int, default=500, help="random updates timed (median)")
    b.add_argument("--seed", type=int, default=0, help="seed of the random transforms")
    b.add_argument("--json", action="store_true", help="print one JSON object")
    b.set_defaults(func=run_bench3d)


def _check_levels(levels: int) -> int:
    if not 0 <= levels <= 4:
        raise ObjError(f"--levels must be in [0, 4], got {levels}")
    return levels


def _precompute(cage: PolyMesh, handles: np.ndarray, levels: int, weights: str):
    try:
        return precompute(cage, handles, levels=levels, weights=weights)
    except ValueError as err:          # levels 0 on a non-quad cage, handle arrays
        raise ObjError(str(err)) from err


def run_deform3d(args: argparse.Namespace) -> int:
    """``deform3d``: write the fitted cage (same vertex order and faces) and optionally the
    limit mesh. Returns 0."""
    levels = _check_levels(args.levels)
    cage_path = Path(args.cage)
    cage = load_obj(cage_path)
    rig = load_rig3d(args.rig)
    for out in filter(None, (args.output, args.limit_mesh)):
        if Path(out).exists() and os.path.samefile(out, cage_path):
            raise ObjError(f"refusing to overwrite the input cage {args.cage!r}")
    kind = args.weights or rig.weights
    op = _precompute(cage, rig.positions, levels, kind)
    new = op.solve(rig.transforms)
    header = f"deformed by splineskin deform3d from {cage_path.name} ({kind}, {levels} levels)"
    save_obj(cage.with_vertices(new), args.output, comment=header, forbid=cage_path)
    if args.limit_mesh:
        quads = op.surface.quads
        limit = PolyMesh(op.limit_points(new), quads.ravel(),
                         np.arange(0, quads.size + 1, 4, dtype=np.int64))
        save_obj(limit, args.limit_mesh, comment=f"limit surface, {header}", forbid=cage_path)
    print(f"wrote {args.output}: {cage.n_vertices} vertices, {cage.n_faces} faces "
          f"({len(rig.positions)} handles, {kind} weights, {levels} levels, "
          f"{op.surface.n_samples} samples, precompute {op.timings['precompute']:.2f} s + "
          f"weights {op.timings['weights']:.2f} s)")
    return 0


def random_transforms(rng: np.random.Generator, k: int, scale: float) -> np.ndarray:
    """(k,3,4) rotations up to ~0.3 rad about random axes plus translations up to ``scale``/10."""
    axes = rng.normal(size=(k, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    angles = rng.uniform(-0.3, 0.3, size=k)
    Kx = np.zeros((k, 3, 3))
    Kx[:, 0, 1], Kx[:, 0, 2], Kx[:, 1, 2] = -axes[:, 2], axes[:, 1], -axes[:, 0]
    Kx -= Kx.transpose(0, 2, 1)
    s, c = np.sin(angles)[:, None, None], np.cos(angles)[:, None, None]
    R = np.eye(3) + s * Kx + (1 - c) * (Kx @ Kx)                    # Rodrigues
    t = rng.uniform(-0.1, 0.1, size=(k, 3, 1)) * scale
    return np.concatenate([R, t], axis=2)


def bench3d(cage: PolyMesh, k: int, *, levels: int = 2, weights: str = "bbw",
            updates: int = 500, seed: int = 0) -> dict:
    """Time one precompute and ``updates`` solves → dict of the bench3d keys (seconds, ms)."""
    if k < 1 or k > cage.n_vertices:
        raise ObjError(f"--handles must be in [1, {cage.n_vertices}], got {k}")
    if updates < 1:
        raise ObjError(f"--updates must be >= 1, got {updates}")
    handles = farthest_point_handles(cage.vertices, k)
    op = _precompute(cage, handles, levels, weights)
    rng = np.random.default_rng(seed)
    scale = float(np.ptp(cage.vertices, axis=0).max())
    Ts = [random_transforms(rng, k, scale) for _ in range(min(updates, 64))]
    times = []
    for i in range(updates):
        T = Ts[i % len(Ts)]
        t0 = time.perf_counter()
        op.solve(T)
        times.append(time.perf_counter() - t0)
    tm = op.timings
    return {
        "control_vertices": cage.n_vertices, "faces": cage.n_faces, "handles": k,
        "levels": levels, "samples": op.surface.n_samples, "weights": weights,
        "weights_s": tm["weights"], "precompute_s": tm["precompute"],
        "refine_s": tm["refine"], "limit_masks_s": tm["limit_masks"], "areas_s": tm["areas"],
        "assemble_K_s": tm["assemble_K"], "factorise_s": tm["factorise"], "X_j_s": tm["X_j"],
        "update_ms": 1e3 * float(np.median(times)), "updates": updates,
    }


def run_bench3d(args: argparse.Namespace) -> int:
    """``bench3d``: print the timing table (or one JSON object with ``--json``). Returns 0."""
    levels = _check_levels(args.levels)
    cage = load_obj(args.cage)
    res = bench3d(cage, args.handles, levels=levels, weights=args.weights,
                  updates=args.updates, seed=args.seed)
    if args.json:
        print(json.dumps(res))
        return 0
    rows = [("cage", Path(args.cage).name)] + [
        (key, f"{val:.4f}" if isinstance(val, float) else str(val)) for key, val in res.items()]
    width = max(len(r[0]) for r in rows)
    print("\n".join(f"{key:<{width}}  {val}" for key, val in rows))
    return 0


if __name__ == "__main__":  # pragma: no cover
    parser = argparse.ArgumentParser(prog="splineskin")
    register(parser.add_subparsers(dest="command", required=True))
    ns = parser.parse_args()
    sys.exit(ns.func(ns))
