"""``splineskin deform3d`` and ``splineskin bench3d``: skinning Catmull-Clark cages headless.

    splineskin deform3d CAGE.obj --rig RIG.json -o OUT.obj [--levels K] [--limit-mesh LIMIT.obj]
                        [--weights bbw|shepard]
    splineskin bench3d CAGE.obj --handles K [--levels L] [--weights bbw|shepard] [--json]

The rig format is :mod:`splineskin.core.surface.rig`; ``--weights`` overrides its weight kind.
The timing harness is :func:`splineskin.core.benchmark.bench3d`.
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from splineskin.core import benchmark, limits
from splineskin.core.errors import ObjError
from splineskin.core.fileio import check_writable, refuse_overwrite, same_file
from splineskin.core.surface.obj import load_obj, save_obj
from splineskin.core.surface.rig import load_rig3d
from splineskin.core.surface.skinning import WEIGHT_KINDS_3D, precompute
from splineskin.core.surface.subdiv import PolyMesh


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


def run_deform3d(args: argparse.Namespace) -> int:
    """``deform3d``: write the fitted cage (same vertex order and faces) and optionally the
    limit mesh. Returns 0."""
    levels = _check_levels(args.levels)
    cage_path = Path(args.cage)
    for out in filter(None, (args.output, args.limit_mesh)):
        check_writable(out, ObjError)
        refuse_overwrite(out, cage_path, error=ObjError, what="input cage")
        refuse_overwrite(out, args.rig, error=ObjError, what="rig")
    if args.limit_mesh and same_file(args.limit_mesh, args.output):
        raise ObjError(f"--limit-mesh and -o name the same file {args.output!r}")
    cage = load_obj(cage_path)
    rig = load_rig3d(args.rig)
    kind = args.weights or rig.weights
    op = precompute(cage, rig.positions, levels=levels, weights=kind)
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


def run_bench3d(args: argparse.Namespace) -> int:
    """``bench3d``: print the timing table (or one JSON object with ``--json``). Returns 0."""
    levels = _check_levels(args.levels)
    limits.check_count(args.handles, "--handles", 1, limits.MAX_HANDLES, ObjError)
    limits.check_count(args.updates, "--updates", 1, limits.MAX_STEPS, ObjError)
    limits.check_count(args.seed, "--seed", 0, 2**63 - 1, ObjError)
    cage = load_obj(args.cage)
    res = benchmark.bench3d(cage, args.handles, levels=levels, weights=args.weights,
                            updates=args.updates, seed=args.seed)
    if args.json:
        print(json.dumps(res))
        return 0
    rows = [("cage", Path(args.cage).name)] + [
        (key, f"{val:.4f}" if isinstance(val, float) else str(val)) for key, val in res.items()]
    width = max(len(r[0]) for r in rows)
    print("\n".join(f"{key:<{width}}  {val}" for key, val in rows))
    return 0

