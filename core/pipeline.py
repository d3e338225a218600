"""From a document and handles to a ready deformer: weights, joints, precompute.

This is what the CLI and the editor call. :func:`build` is slow (mesh, weights, integrals,
factorisation: run it in a worker); :meth:`Deformer.solve` is cheap.

Example
-------
>>> from splineskin.core import pipeline                                # doctest: +SKIP
>>> from splineskin.core.svg import document                            # doctest: +SKIP
>>> doc = document.load("sample_svgs/shell.svg")                        # doctest: +SKIP
>>> d = pipeline.build(doc, [[10, 10], [90, 40]], weights="shepard")     # doctest: +SKIP
>>> X = d.solve(np.tile(np.eye(2, 3), (2, 1, 1)))                       # doctest: +SKIP
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field as dc_field, replace

import numpy as np

from splineskin.core import limits, parallel
from splineskin.core.errors import RigError, SolverError
from splineskin.core.progress import IsCancelled, Progress, subrange
from splineskin.core.rig import Rig, apply_joint_overrides, native_rig
from splineskin.core.skin2d import baselines, puppet as puppets
from splineskin.core.skin2d.joints import infer_all_joints
from splineskin.core.skin2d.operator import (SkinningOperator, per_spline, precompute,
                                             same_curves, structure)
from splineskin.core.svg import outlines
from splineskin.core.weights.fields import compute_weights


@dataclass
class Deformer:
    """A drawing's rest splines with their weights and precomputed skinning operator.

    Attributes: ``rest`` (S,4,2), ``offsets`` (nsplines+1,), ``closed`` (nsplines,) — as the
    loader decided (``Z``, or ends that coincide), ``joints`` (per spline lists of Joint, those
    in effect: the operator's), ``handles`` (k,2), ``field`` (WeightField), ``operator``
    (SkinningOperator), ``timings`` (seconds per part), ``inferred`` ((flexible, joints): the
    inferred joints before overrides, which :func:`build` takes over from a ``previous``
    deformer of the same curves), ``shape_source`` (the drawing or its shape region: the
    puppet energy's mesh for Shepard and harmonic weights).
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
    inferred: tuple | None = None
    shape_source: object = None
    _puppets: dict = dc_field(default_factory=dict, repr=False)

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
        raise SolverError(f"mode must be 'regular' or 'flexible', got {mode!r}")

    def solve_curves(self, T: np.ndarray, curves) -> np.ndarray:
        """The regular solve's control points (n,4,2) of the curves ``curves`` (n,) only
        (:meth:`SkinningOperator.solve_curves`)."""
        return self.operator.solve_curves(T, curves)

    def prepare_flexible(self) -> None:
        """Build the flexible solve's structure and load its kernels now (thread-safe; the
        first flexible solve does it otherwise): :meth:`SkinningOperator.flexible_solver`."""
        self.operator.flexible_solver()

    @property
    def flexible_ready(self) -> bool:
        """True once the flexible structure is built (a flexible solve starts at once)."""
        return self.operator.flexible_ready

    def curve_errors(self, X: np.ndarray, T: np.ndarray) -> np.ndarray:
        """(S,) max distance of each curve of ``X`` to its LBS target."""
        return self.operator.curve_errors(X, T)

    def puppet(self, kinds=None) -> puppets.Puppet:
        """The puppet solve (:func:`splineskin.core.skin2d.puppet.precompute`) of these handles
        with ``kinds`` (one of ``pin | posed | starch`` per handle; default all pins), made on
        the first call and remembered per kind list (its time goes into
        ``timings["puppet"]``). Thread: any; ~0.02–0.2 s the first time (a worker's job: the
        UI thread checks :meth:`has_puppet` and drags as manual until it is ready)."""
        key = tuple(kinds) if kinds is not None else ("pin",) * len(self.handles)
        pp = self._puppets.get(key)
        if pp is None:
            t0 = time.perf_counter()
            pp = puppets.precompute(self.field, key, shape_source=self.shape_source)
            self.timings["puppet"] = time.perf_counter() - t0
            self._puppets[key] = pp
        return pp

    def has_puppet(self, kinds=None) -> bool:
        """True once :meth:`puppet` of ``kinds`` is made (the UI thread asks this before a
        drag instead of making it there; cheap, any thread)."""
        key = tuple(kinds) if kinds is not None else ("pin",) * len(self.handles)
        return key in self._puppets

    def per_spline(self, X: np.ndarray) -> list[np.ndarray]:
        """Per-spline views (s_i,4,2) of flat control points ``X`` (S,4,2)."""
        return per_spline(X, self.offsets)


def _rest_of(doc_or_rest):
    if isinstance(doc_or_rest, tuple):
        rest, offsets, closed = doc_or_rest
        return (np.ascontiguousarray(rest, dtype=np.float64), np.asarray(offsets, dtype=np.int64),
                np.asarray(closed, dtype=bool))
    return doc_or_rest.rest_points(), doc_or_rest.spline_offsets(), doc_or_rest.closed_flags()


def default_joints(rest, offsets, closed, *, flexible: bool = False) -> list[list]:
    """Inferred joints of every spline (:func:`splineskin.core.skin2d.joints.infer_joints`)."""
    return infer_all_joints(rest, offsets, closed, flexible=flexible)


def build(doc_or_rest, handles, *, weights: str = "bbw", vertex_budget: int = 3000,
          region: str = "shape", expand: float | None = None, mesh_density: float = 1.0,
          joint_overrides=(), measure: str = "length", flexible: bool = False, shape=None,
          previous: Deformer | None = None, progress: Progress | None = None,
          cancelled: IsCancelled | None = None) -> Deformer:
    """Compute weights and the skinning operator for a drawing and rest handles.

    Parameters
    ----------
    doc_or_rest : splineskin.core.svg.document.Document or (rest (S,4,2), offsets, closed)
    handles : (k,2) array-like
        Rest positions of the handles.
    weights : "bbw" | "shepard" | "harmonic"
    region : "shape" | "rectangle"
        BBW's domain: the drawing's painted shape (default) or a padded rectangle
        (:mod:`splineskin.core.weights.fields`); ``expand`` (user units, None: the default
        margin) and ``mesh_density`` tune the shape region.
    joint_overrides : splineskin.core.rig.JointMap
        ``{(spline, joint): Joint}`` laid over the inferred joints.
    flexible : bool
        Smooth joints default to G1 instead of C1 (the flexible solve keeps their angle).
    shape : splineskin.core.weights.shape.ShapeRegion, optional
        The drawing's shape region, already computed for this drawing and ``expand`` (the
        editor reuses it across handle edits: it does not depend on the handles).
    previous : Deformer, optional
        This drawing's deformer before a handle edit. What does not depend on the handles is
        taken over when it still holds (inferred joints, constraints, for the ``length``
        measure the factorised normal matrix), and BBW starts from its weights: the result is
        the same as without it (up to rounding), only sooner.

    Raises WeightsError, SolverError, RigError (bad overrides), Cancelled.
    Thread: any; slow (run it off the UI thread).
    """
    t0 = time.perf_counter()
    rest, offsets, closed = _rest_of(doc_or_rest)
    handles = np.asarray(handles, dtype=np.float64).reshape(-1, 2)
    limits.check_drawing(rest, len(handles))         # before any heavy work
    limits.check_vertex_budget(vertex_budget, "vertex budget")
    # what does not depend on the weights (joints, constraints, the length measure's
    # factorisation) is made on a second thread while the weights are computed
    side = parallel.side_thread().submit(_weight_free, rest, offsets, closed, flexible,
                                         joint_overrides, measure, previous)
    try:
        field = compute_weights(
            weights, handles, rest.reshape(-1, 2), vertex_budget=vertex_budget, region=region,
            shape_source=doc_or_rest if shape is None else shape, density=mesh_density,
            warm=getattr(previous, "field", None),
            **({} if expand is None else {"expand": float(expand)}),
            progress=subrange(progress, 0.0, 0.5), cancelled=cancelled)
    except BaseException:
        side.cancel()
        raise
    t_weights = time.perf_counter() - t0
    inferred, joints, struct, t_joints, t_struct = side.result()
    op = precompute(rest, offsets, closed, joints, field, measure=measure, reuse=struct,
                    progress=subrange(progress, 0.5, 1.0), cancelled=cancelled)
    timings = {f"weights_{k}": v for k, v in getattr(field, "timings", {}).items()}
    timings["weights"] = t_weights
    timings["joints"] = t_joints
    timings["structure"] = t_struct
    timings.update({f"solver_{k}": v for k, v in op.timings.items()})
    timings["precompute"] = time.perf_counter() - t0
    return Deformer(rest=rest, offsets=offsets, closed=closed, joints=op.param.joints, handles=handles,
                    field=field, operator=op, weights=weights, measure=measure, timings=timings,
                    inferred=(bool(flexible), inferred),
                    shape_source=doc_or_rest if shape is None else shape)


def _weight_free(rest, offsets, closed, flexible, joint_overrides, measure, previous):
    """(inferred joints, joints in effect, Structure, seconds for the joints, for the rest):
    taken over from ``previous`` where they hold (same curves, same flexible default, same
    joints and measure), else made (:func:`splineskin.core.skin2d.operator.structure`)."""
    t0 = time.perf_counter()
    same = previous is not None and same_curves(
        (previous.rest, previous.offsets, previous.closed), (rest, offsets, closed))
    if same and previous.inferred is not None and previous.inferred[0] == bool(flexible):
        inferred = previous.inferred[1]
    else:
        inferred = default_joints(rest, offsets, closed, flexible=flexible)
    joints = apply_joint_overrides(inferred, dict(joint_overrides or {}))
    t1 = time.perf_counter()
    struct = previous.operator._structure if same else None
    if struct is None or not struct.fits(rest, offsets, closed, joints, measure):
        struct = structure(rest, offsets, closed, joints, measure=measure)
    return inferred, joints, struct, t1 - t0, time.perf_counter() - t1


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


def rig_transforms(d: Deformer, rig: Rig) -> np.ndarray:
    """The transforms (k,2,3) a replay of ``rig`` applies: its handles' own under
    ``"rotations": "manual"``; under ``"auto"`` the puppet solve of its pins' targets and posed
    handles, started from the transforms the rig stores and iterated until converged
    (:meth:`splineskin.core.skin2d.puppet.Puppet.solve_pose`)."""
    T = rig.transforms()
    if rig.rotations != "auto":
        return T
    return d.puppet(rig.kinds()).solve_pose(T, previous=T, max_iterations=puppets.COLD_ITERATIONS,
                                            tol=puppets.TOLERANCE)


def deform(doc, rig: Rig, *, mode: str | None = None, deformer: Deformer | None = None) -> list[np.ndarray]:
    """Headless replay: the deformed control points of every spline, [(s_i,4,2)].

    ``rig.engine`` other than ``ours`` runs the reference's naive baseline of that name
    (for comparisons; see :mod:`splineskin.core.skin2d.baselines`).
    """
    d = deformer or build_from_rig(doc, rig)
    return d.per_spline(solve_checked(d, rig, rig_transforms(d, rig), mode))


@dataclass(frozen=True)
class TextOutlines:
    """A drawing read again with its text as glyph outlines, and the operator of a rig's
    handles on it: the slow half of :func:`with_text_outlines` (a new precompute, as the
    outlines are curves of their own), made once per rest state; :meth:`points` poses it.

    ``drawing`` the outlined document; ``deformer`` its operator (None: the rig has no
    handles, the outlines stay at rest). Thread: any (immutable once made)."""

    drawing: object
    deformer: Deformer | None

    def points(self, rig: Rig | None, *, mode: str | None = None) -> list[np.ndarray]:
        """The outlined drawing's per-spline points [(s_i,4,2)] at ``rig``'s pose (its
        transforms, rotations and solve; the joints were taken when it was made). Cost: one
        solve (under automatic rotations, a puppet solve first)."""
        if self.deformer is None or rig is None or not rig.handles:
            return [s.points for s in self.drawing.splines]
        return deform(self.drawing, rig, mode=mode, deformer=self.deformer)


def text_outlines(doc, rig: Rig | None, *, cancelled: IsCancelled | None = None,
                  notes: list | None = None) -> TextOutlines | None:
    """``doc`` with its text as glyph outlines (:func:`splineskin.core.svg.outlines.load`) and
    the operator of ``rig``'s handles on them (its joints moved onto the outlines' splines,
    :func:`moved_joints`); None when no text of ``doc`` becomes outlines (none, or every one
    left as text): the drawing is itself. ``notes``: a list that gets one line for each text
    left as text (``<text id='t'>: left as text (why)``). Thread: any; slow (weights,
    precompute); ``cancelled`` stops the precompute (Cancelled)."""
    drawing = outlines.load(doc.source, name=doc.name)
    drawing.path = doc.path
    if notes is not None:
        notes.extend(w for w in drawing.warnings if outlines.LEFT_AS_TEXT in w)
    if drawing.source == doc.source:
        return None
    if rig is None or not rig.handles:
        return TextOutlines(drawing, None)
    rig = replace(rig, joints=moved_joints(doc, drawing, rig.joints))
    return TextOutlines(drawing, build_from_rig(drawing, rig, cancelled=cancelled))


def with_text_outlines(doc, rig: Rig | None, *, mode: str | None = None):
    """(drawing, per-spline points): ``doc`` read again with its text as glyph outlines and
    deformed by ``rig`` (None or no handles: its rest) — :func:`text_outlines` posed; ``doc``
    deformed by ``rig`` itself when it has no text to outline. What the editor exports with
    File ▸ Export Settings ▸ Text as outlines. Thread: any; slow (weights, precompute)."""
    made = text_outlines(doc, rig)
    if made is not None:
        return made.drawing, made.points(rig, mode=mode)
    if rig is None or not rig.handles:
        return doc, [s.points for s in doc.splines]
    return doc, deform(doc, rig, mode=mode)


def moved_joints(old, new, joints: dict) -> dict:
    """``joints`` (a JointMap on the splines of ``old``) on the splines of ``new``, the same
    drawing read with its text as outlines: each element found by its tag and rest points
    (the joints of elements not found are dropped). Cost: linear in the elements."""
    where: dict = {}
    for r in new.elements:
        if r.subpaths:
            key = (r.tag, new.splines[r.first_spline].points.tobytes())
            where.setdefault(key, []).append(r.first_spline)
    moved = {}
    for r in old.elements:
        hits = where.get((r.tag, old.splines[r.first_spline].points.tobytes())) \
            if r.subpaths else None
        if hits:
            first = hits.pop(0)
            moved.update({r.first_spline + j: first + j for j in range(len(r.subpaths))})
    return {(moved[s], j): jt for (s, j), jt in joints.items() if s in moved}


def solve_checked(d: Deformer, rig: Rig, T: np.ndarray, mode: str | None = None) -> np.ndarray:
    """Control points (S,4,2) of ``d`` for transforms ``T`` (k,2,3) with the rig's engine and
    solve mode (``mode`` overrides it); SolverError when they are not finite."""
    if rig.engine != "ours":
        X = baselines.run(rig.engine, d.rest, d.field, T)
    else:
        mode = mode or rig.solve
        X = d.solve(T, mode)
    if not np.isfinite(X).all():
        raise SolverError("the solve produced non-finite control points")
    return X
