"""The editor's session ↔ :class:`splineskin.core.rig.Rig` (pure functions, no Qt, no state).

:func:`settings_of_rig` is what opening a rig does to the settings; :func:`rig_of` writes the
session's handles, transforms, joints, settings and animation as a rig. The document
(``EditorDocument.apply_rig`` / ``to_rig``) owns the state and calls these.

Thread: any (the document calls them on the UI thread).
"""
from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from splineskin.app.model.values import EditorSettings
from splineskin.core import rig as crig


def settings_of_rig(settings: EditorSettings, rig) -> EditorSettings:
    """``settings`` with the weights, solve, measure and adaptive refinement of ``rig`` (a
    native :class:`~splineskin.core.rig.Rig`); what the rig does not say stays."""
    w = dict(rig.weights or {})
    adaptive = dict(getattr(rig, "adaptive", None) or {})
    kind = w.get("kind", "bbw")
    budget = int(w.get("vertex_budget", settings.vertex_budget))
    settings = replace(settings, weights=kind, vertex_budget=budget,
                       region=w.get("region", "shape"),
                       expand=float(w.get("expand", settings.expand)),
                       flexible=(rig.solve == "flexible"), measure=rig.measure,
                       rotations=rig.rotations)
    if adaptive.get("max_error") is not None:
        settings = replace(settings, adaptive=True,
                           max_error=float(adaptive["max_error"]),
                           max_curves=int(adaptive.get("max_curves") or settings.max_curves))
    return settings


def rig_of(handles: np.ndarray, transforms: np.ndarray, settings: EditorSettings,
           overrides: crig.JointMap, source=None, source_info: dict | None = None,
           animation=None, kinds=None) -> crig.Rig:
    """The rig of a session: ``handles`` (k,2) rest positions, ``transforms`` (k,2,3) (under
    automatic rotations the solved ones, so a manual replay reproduces the pose), joint
    ``overrides``, ``settings``, the drawing ``source`` (named in the rig unless
    ``source_info`` is given), ``animation`` (copied) and the handles' ``kinds``."""
    kinds = tuple(kinds) if kinds is not None else ("pin",) * len(handles)
    src = source_info
    if src is None and source is not None:
        src = {"name": Path(source.name or "drawing.svg").name, "sha256": source.sha256}
    return crig.Rig(
        handles=[crig.Handle(position=handles[j].copy(), transform=transforms[j].copy(),
                             kind=kinds[j]) for j in range(len(handles))],
        rotations=settings.rotations,
        weights={"kind": settings.weights, "vertex_budget": int(settings.vertex_budget),
                 "region": settings.region, "expand": float(settings.expand)},
        solve="flexible" if settings.flexible else "regular",
        joints=dict(overrides),
        measure=settings.measure,
        source=src,
        adaptive=({"max_error": float(settings.max_error), "max_curves": int(settings.max_curves)}
                  if settings.adaptive else None),
        animation=None if animation is None else animation.copy())
