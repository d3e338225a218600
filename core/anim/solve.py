"""Every frame of an animation at once: poses → control points (F,S,4,2).

The curve topology never changes between poses, so an animation is the same list of cubics
with new control points per frame. The regular solve of F frames is one matrix product of the
precomputed operator with the F stacked transform vectors
(:meth:`~splineskin.core.skin2d.operator.SkinningOperator.solve_frames`); the flexible solve runs
per frame, each from its own regular start (deterministic: a frame's result depends only on its
pose). Adaptive refinement for an animation splits a curve where *any* frame misses the
tolerance (:func:`splineskin.core.skin2d.adaptive.refine` with every frame's pose), so all
frames keep one topology.
"""
from __future__ import annotations

import numpy as np

from splineskin.core.anim.keys import Animation
from splineskin.core.errors import RigError, SolverError
from splineskin.core.progress import checkpoint


def frame_poses(rig, animation: Animation | None = None) -> np.ndarray:
    """(F,k,2,3) the pose of every frame of ``animation`` (default: the rig's own block).

    RigError when the rig has no animation. Without keys, every frame is the rig's pose.
    """
    anim = animation if animation is not None else rig.animation
    if anim is None:
        raise RigError("the rig has no 'animation' block (keyframed poses); "
                       "save one from the editor's timeline or add it to the rig file")
    return anim.all_poses(rig.rest_handles(), rig.transforms())


def solve_frames(deformer, poses: np.ndarray, mode: str = "regular", *, progress=None,
                 cancelled=None) -> np.ndarray:
    """Control points (F,S,4,2) of every pose of ``poses`` (F,k,2,3).

    ``regular``: one matrix product for all frames. ``flexible``: one Gauss–Newton solve per
    frame (G1/A joints keep their rest angle), ``progress``/``cancelled`` checked per frame.
    Raises SolverError for bad poses or a non-finite result.
    """
    poses = np.asarray(poses, dtype=np.float64)
    op = deformer.operator
    if mode == "regular":
        X = op.solve_frames(poses)
    elif mode == "flexible":
        X = np.empty((len(poses),) + deformer.rest.shape)
        for f, T in enumerate(poses):
            checkpoint(progress, cancelled, f / max(len(poses), 1), f"frame {f + 1}/{len(poses)}",
                       "flexible solve")
            X[f] = op.solve_flexible(T).points
    else:
        raise SolverError(f"mode must be 'regular' or 'flexible', got {mode!r}")
    if not np.isfinite(X).all():
        bad = int(np.argmax(~np.isfinite(X).reshape(len(X), -1).all(axis=1)))
        raise SolverError(f"the solve of frame {bad} produced non-finite control points")
    return X
