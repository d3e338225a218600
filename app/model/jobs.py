"""The editor's background jobs: one builder per kind of :class:`splineskin.app.model.workers.Request`.

Each builder runs on the UI thread, takes what the job needs from the document, copies the
arrays that the document goes on mutating (handles, transforms), and returns a request whose job
closes over those values only, never over the live document (``app/model/workers.py`` describes the
pattern, after napari's layer slicer). The request's ``context`` is what
:meth:`splineskin.app.model.solving.DocumentSolver._on_job_finished` compares with the state at delivery time to
drop a stale result. Applying results stays in the document's solver, which owns the operator
and the points.

They sit apart from the document so that what runs off the UI thread can be read in one place.

Thread: builders on the UI thread; the returned job functions on the worker thread.
"""
from __future__ import annotations

import time

import numpy as np

from splineskin.app.model.values import EditorSettings
from splineskin.app.model.workers import Request
from splineskin.core import pipeline
from splineskin.core.skin2d import adaptive


def precompute_request(source, handles: np.ndarray, settings: EditorSettings, overrides: dict,
                       key: tuple, shape=None, previous=None) -> Request:
    """Build the skinning operator (:func:`splineskin.core.pipeline.build`) for one rest state.

    ``handles`` (k,2) rest positions (copied here), ``overrides`` the document's
    :data:`splineskin.core.rig.JointMap` (copied here), ``key`` the document's ``rest_key()`` for this state (the
    request's context). ``shape``: the drawing's shape region when already known (immutable; it
    does not depend on the handles, so a new handle skips it). ``previous``: the deformer in
    use (of the last handle set): what does not depend on the handles is taken over and BBW
    starts from its weights (``pipeline.build``'s ``previous``; the same result, sooner). Cost
    of the job: the meshing, weights and precompute, seconds.
    """
    handles, overrides = handles.copy(), dict(overrides)
    s = settings

    def job(progress, cancelled):
        return pipeline.build(source, handles, weights=s.weights,
                              vertex_budget=int(s.vertex_budget), region=s.region,
                              expand=float(s.expand),
                              joint_overrides=overrides, measure=s.measure,
                              flexible=s.flexible, shape=shape if s.region == "shape" else None,
                              previous=previous, progress=progress, cancelled=cancelled)

    label = f"Computing {s.weights} weights for {len(handles)} handles"
    return Request("precompute", job, label, context=key)


def flexible_request(deformer, transforms: np.ndarray, key: tuple | None) -> Request:
    """Flexible (G1) solve of ``deformer`` for ``transforms`` (k,2,3), copied here.

    The result: ``(points (S,4,2), solve ms)`` — the solve's own time, without the one-time
    build of the flexible structure (which "auto" must not mistake for the cost of a drag step).
    Context: ``(key, T)``, the operator's rest key and the transforms solved for.
    """
    d, T = deformer, transforms.copy()

    def job(progress, cancelled):
        d.prepare_flexible()
        t0 = time.perf_counter()
        X = np.asarray(d.solve(T, mode="flexible"), dtype=np.float64)
        return X, (time.perf_counter() - t0) * 1e3

    return Request("flexible", job, "Flexible (G1) solve", context=(key, T))


def refine_request(deformer, transforms: np.ndarray, key: tuple | None,
                   settings: EditorSettings) -> Request:
    """Adaptive refinement (:func:`splineskin.core.skin2d.adaptive.refine`) of ``deformer`` for ``transforms``
    (k,2,3), copied here, with the error bound and curve cap of ``settings``.

    Context: ``(key, T)``, as for :func:`flexible_request`.
    """
    d, T, s = deformer, transforms.copy(), settings

    def job(progress, cancelled):
        return adaptive.refine(d, T, max_error=float(s.max_error),
                               max_curves=int(s.max_curves),
                               mode="flexible" if s.flexible else "regular",
                               progress=progress, cancelled=cancelled)

    return Request("refine", job, "Adaptive refinement", context=(key, T))


def animation_export_request(source, deformer, poses: np.ndarray, path: str, *, fps: float,
                             mode: str, options: dict) -> Request:
    """Write every frame of ``poses`` (F,k,2,3), copied here, to ``path``
    (:func:`splineskin.core.anim.export.export_animation`; the format from the extension, a
    folder of frames for a path ending in ``/``).

    ``source`` (the rest drawing) and ``deformer`` are immutable; ``options`` the export's
    keyword options (paint, ``png``, ``fit_page``, ``max_error``, ``max_curves``), copied.
    Context: ``path``. The result is core's one-line description of what was written.
    Cost of the job: one solve product plus the writing or rendering of every frame, seconds.
    """
    from splineskin.core.anim import export as anim_export

    P, options = np.array(poses, dtype=np.float64), dict(options)

    def job(progress, cancelled):
        return anim_export.export_animation(source, deformer, P, path, fps=float(fps),
                                            mode=mode, progress=progress, cancelled=cancelled,
                                            **options)

    return Request("export-animation", job, f"Exporting {len(P)} frames", context=path)
