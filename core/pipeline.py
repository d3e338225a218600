"""From a document and handles to a ready deformer: weights, joints, precompute.

This is what the CLI and the editor call. :func:`build` is slow (mesh, weights, integrals,
factorisation: run it in a worker); :meth:`Deformer.solve` is cheap.

Example
-------
>>> from core import svgdoc, pipeline                                   # doctest: +SKIP
>>> doc = svgdoc.load("sample_svgs/shell.svg")                          # doctest: +SKIP
>>> d = pipeline.build(doc, [[10, 10], [90, 40]], weights="shepard")     # doctest: +SKIP
>>> X = d.solve(np.tile(np.eye(2, 3), (2, 1, 1)))                       # doctest: +SKIP
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field as dc_field
from typing import Callable

import numpy as np

from splineskin.core.skin2d import baselines
from splineskin.core.errors import RigError, SolverError
from splineskin.core.skin2d.joints import infer_joints, joint_count
from splineskin.core.rig import JointOverride, Rig, apply_joint_overrides
from splineskin.core.skin2d.operator import SkinningOperator, precompute


@dataclass
class Deformer:
    """A drawing's rest splines with their weights and precomputed skinning operator.

    Attributes: ``rest`` (S,4,2), ``offsets`` (nsplines+1,), ``closed`` (nsplines,) — as the
    loader decided (``Z``, or ends that coincide: :mod:`core.svgpath`), ``joints`` (per spline, effective kinds
    after overrides), ``handles`` (k,2), ``field`` (WeightField), ``operator``
    (SkinningOperator), ``timings`` (seconds per part).
    """

    rest: np.ndarray
    offsets: np.ndarray
    closed: np.ndarray
    joints: list
    handles: np.ndarray
    field: object
    operator: SkinningOperator
    weights: str = "bbw"
    measure: str = "length"
    timings: dict = dc_field(default_factory=dict)

    @property
    def n_curves(self) -> int:
        return len(self.rest)

    def solve(self, T: np.ndarray, mode: str = "regular") -> np.ndarray:
        """Deformed control points (S,4,2) for transforms ``T`` (k,2,3).

        ``regular``: microseconds, safe on the UI thread. ``flexible``: G1/A exact (Gauss–Newton,
        milliseconds; run it off the UI thread for big drawings).
        """
        if mode == "regular":
            return self.operator.solve(T)
        if mode == "flexible":
            return self.operator.solve_flexible(T).points
        raise ValueError(f"mode must be 'regular' or 'flexible', got {mode!r}")

    def curve_errors(self, X: np.ndarray, T: np.ndarray) -> np.ndarray:
        """(S,) max distance of each curve of ``X`` to its LBS target."""
        return self.operator.curve_errors(X, T)

    def per_spline(self, X: np.ndarray) -> list[np.ndarray]:
        """Per-spline views (s_i,4,2) of flat control points ``X`` (S,4,2)."""
        return [X[self.offsets[i]:self.offsets[i + 1]] for i in range(len(self.offsets) - 1)]


def _rest_of(doc_or_rest):
    if isinstance(doc_or_rest, tuple):
        rest, offsets, closed = doc_or_rest
        return (np.ascontiguousarray(rest, dtype=np.float64), np.asarray(offsets, dtype=np.int64),
                np.asarray(closed, dtype=bool))
    return doc_or_rest.rest_points(), doc_or_rest.spline_offsets(), doc_or_rest.closed_flags()


def default_joints(rest, offsets, closed, *, flexible: bool = False) -> list[list]:
    """Inferred joints of every spline (:func:`core.joints.infer_joints`)."""
    return [infer_joints(rest[offsets[i]:offsets[i + 1]], bool(closed[i]), flexible=flexible)
            for i in range(len(offsets) - 1)]


def build(doc_or_rest, handles, *, weights: str = "bbw", vertex_budget: int = 3000,
          region: str = "shape", expand: float | None = None, mesh_density: float = 1.0,
          joint_overrides=(), measure: str = "length", flexible: bool = False,
          progress: Callable[[float, str], None] | None = None,
          cancelled: Callable[[], bool] | None = None) -> Deformer:
    """Compute weights and the skinning operator for a drawing and rest handles.

    Parameters
    ----------
    doc_or_rest : core.svgdoc.Document or (rest (S,4,2), offsets, closed)
    handles : (k,2) array-like
        Rest positions of the handles.
    weights : "bbw" | "shepard" | "harmonic"
    region : "shape" | "rectangle"
        BBW's domain: the drawing's painted shape (default) or a padded rectangle
        (:mod:`core.weights.fields`); ``expand`` (user units, None: the default margin) and
        ``mesh_density`` tune the shape region.
    joint_overrides : iterable of core.rig.JointOverride
    flexible : bool
        Smooth joints default to G1 instead of C1 (the flexible solve keeps their angle).

    Raises WeightsError, SolverError, RigError (bad overrides), Cancelled.
    Thread: any; slow (run it off the UI thread).
    """
    from splineskin.core.weights.fields import compute_weights

    t0 = time.perf_counter()
    rest, offsets, closed = _rest_of(doc_or_rest)
    handles = np.asarray(handles, dtype=np.float64).reshape(-1, 2)

    def sub(lo, hi):
        if progress is None:
            return None
        return lambda f, label: progress(lo + (hi - lo) * f, label)

    field = compute_weights(weights, handles, rest.reshape(-1, 2), vertex_budget=vertex_budget,
                            region=region, shape_source=doc_or_rest, density=mesh_density,
                            **({} if expand is None else {"expand": float(expand)}),
                            progress=sub(0.0, 0.5), cancelled=cancelled)
    t_weights = time.perf_counter() - t0
    joints = apply_joint_overrides(default_joints(rest, offsets, closed, flexible=flexible),
                                   joint_overrides)
    op = precompute(rest, offsets, closed, joints, field, measure=measure,
                    progress=sub(0.5, 1.0), cancelled=cancelled)
    timings = {f"weights_{k}": v for k, v in getattr(field, "timings", {}).items()}
    timings["weights"] = t_weights
    timings.update({f"solver_{k}": v for k, v in op.timings.items()})
    timings["precompute"] = time.perf_counter() - t0
    from splineskin.core.skin2d.joints import Joint

    effective = [[Joint(k, p) for k, p in zip(ks, ps)] for ks, ps in zip(op.param.kinds, op.param.pinned)]
    return Deformer(rest=rest, offsets=offsets, closed=closed, joints=effective, handles=handles,
                    field=field, operator=op, weights=weights, measure=measure, timings=timings)


def reference_path_splines(doc) -> list[int]:
    """Our spline indices of the reference's "paths": sub-paths of ``<path>`` elements, in order."""
    return [i for i, s in enumerate(doc.splines) if doc.elements[s.element].tag == "path"]


def native_rig(doc, rig: Rig) -> Rig:
    """``rig`` with reference joint indices mapped to this document's splines."""
    if not rig.reference_paths:
        return rig
    paths = reference_path_splines(doc)
    rest, offsets, closed = _rest_of(doc)
    counts = [joint_count(int(offsets[i + 1] - offsets[i]), bool(closed[i])) for i in range(len(closed))]
    joints = []
    for o in rig.joints:
        if o.spline >= len(paths):
            raise RigError(f"the rig constrains path {o.spline}, but the drawing has {len(paths)} paths")
        sp = paths[o.spline]
        # The reference decides open/closed and drops zero-length curves differently at times
        # (an open chain whose ends meet after a zero-length tail): one joint more or less than
        # ours. Its extra end entry is dropped; a missing one leaves our open end free.
        if o.joint >= counts[sp]:
            continue
        joints.append(JointOverride(sp, o.joint, o.kind, o.pinned))
    return Rig(handles=rig.handles, weights=dict(rig.weights), solve=rig.solve, joints=joints,
               measure=rig.measure, source=rig.source, adaptive=rig.adaptive, engine=rig.engine)


def build_from_rig(doc, rig: Rig, *, progress=None, cancelled=None) -> Deformer:
    """:func:`build` with the handles, weights, joints and measure of ``rig``."""
    rig = native_rig(doc, rig)
    if not rig.handles:
        raise RigError("the rig has no handles")
    return build(doc, rig.rest_handles(), weights=rig.weight_kind,
                 vertex_budget=int(rig.weights.get("vertex_budget", 3000)),
                 region=rig.weights.get("region", "shape"), expand=rig.weights.get("expand"),
                 joint_overrides=rig.joints, measure=rig.measure,
                 flexible=rig.solve == "flexible", progress=progress, cancelled=cancelled)


def deform(doc, rig: Rig, *, mode: str | None = None, deformer: Deformer | None = None) -> list[np.ndarray]:
    """Headless replay: the deformed control points of every spline, [(s_i,4,2)].

    ``rig.engine`` other than ``ours`` runs the reference's naive baseline of that name
    (for comparisons; see :mod:`core.baselines`).
    """
    d = deformer or build_from_rig(doc, rig)
    T = rig.transforms()
    if rig.engine != "ours":
        X = baselines.run(rig.engine, d.rest, d.offsets, d.field, T)
    else:
        mode = mode or rig.solve
        X = d.solve(T, mode)
    if not np.isfinite(X).all():
        raise SolverError("the solve produced non-finite control points")
    return d.per_spline(X)
