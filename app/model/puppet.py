"""Puppet pins in the editor: the pose solved as rigidly as the art allows around the pins.

Under Settings ▸ Rotations ▸ Automatic (``EditorSettings.rotations == "auto"``) a dragged pin
does not only translate: FAST (:mod:`splineskin.core.skin2d.puppet`; Jacobson, Baran, Kavan,
Popović, Sorkine, SIGGRAPH 2012) solves every handle's transform so that the pins land where
the artist put them and the art between them bends as rigidly as it can; the spline fit then
follows that pose as always. Each handle has a *kind* (the document's ``kinds``): a ``pin``
gives its position (its linear part is solved), a ``posed`` handle its whole affine (rotating
or scaling a handle makes it posed), a ``starch`` handle constrains nothing and stiffens the
art around it.

:class:`PuppetPose` is the document's part for this (``doc.puppet``). It owns no per-handle
state — the document owns the handles, transforms and kinds — only the request of a puppet
build in flight. The puppet itself (its reduced energy and prefactored system, ~0.1 s for 18
handles on the octopus) is cached on the operator (``Deformer.puppet``) per kind list and built
on :func:`splineskin.core.parallel.build_thread`, never on the UI thread; until it is ready a
drag runs as manual, and a drag keeps the mode it started in (no jump mid-drag).

:meth:`PuppetPose.pull_back` maps a click on a posed drawing back to the rest drawing (the
LBS map inverted by :func:`splineskin.app.model.rest.pull_back`), so a pin added there keeps
the rest drawing, as Puppet Warp does.

Thread: UI thread (the solve is a few small products: ~1 ms for 18 handles).
"""
from __future__ import annotations

import numpy as np

from splineskin.app.model.rest import pull_back
from splineskin.core import parallel
from splineskin.core.errors import SplineSkinError
from splineskin.core.skin2d import puppet as cpuppet

KINDS = cpuppet.KINDS
#: Fixed-point rounds mapping a click back to rest (converges to ~1e-9 in well under this)
PULL_BACK_ITERATIONS = 30


class PuppetPose:
    """Automatic rotations of one document (module docstring). ``doc`` is the document: it
    reads ``settings``, ``kinds``, ``transforms`` and ``solver.usable_deformer()``."""

    def __init__(self, doc) -> None:
        self._doc = doc
        self._building: tuple | None = None   # (deformer id, kinds) submitted to the build thread

    @property
    def auto(self) -> bool:
        """Settings ▸ Rotations is Automatic."""
        return self._doc.settings.rotations == "auto"

    def _deformer(self):
        """The final operator of the current handles (a preview has no puppet), or None."""
        solver = self._doc.solver
        d = solver.usable_deformer()
        return d if d is not None and solver.operator_ready else None

    def ready(self) -> bool:
        """Automatic rotations and the puppet of the current kinds is built: a drag that starts
        now solves the pose (else it runs as manual)."""
        d = self._deformer() if self.auto else None
        return d is not None and d.has_puppet(self._doc.kinds)

    def prepare(self) -> None:
        """Build the puppet of the current operator and kinds on the build thread (no-op when
        it is built, building, or rotations are manual). Called when the operator or the kinds
        change."""
        d = self._deformer() if self.auto else None
        kinds = tuple(self._doc.kinds)
        if d is None or d.has_puppet(kinds) or self._building == (id(d), kinds):
            return
        self._building = (id(d), kinds)
        if self._doc.solver.worker.synchronous:   # tests: as the worker, in the caller
            _build(d, kinds)
        else:
            parallel.build_thread().submit(_build, d, kinds)

    def solve(self, T: np.ndarray, previous: np.ndarray, *, settle: bool = False) -> np.ndarray:
        """The whole pose (k,2,3) for handle transforms ``T`` (k,2,3) as the drag gives them: a
        pin's target is ``T_j`` applied to its rest position, a posed handle keeps ``T_j``.
        Warm-started from ``previous`` (k,2,3) with the drag budget; ``settle`` iterates until
        converged (a drag's release). Not :meth:`ready` (the operator changed under the drag):
        ``T`` itself, as a manual drag step."""
        d = self._deformer() if self.auto else None
        if d is None or not d.has_puppet(self._doc.kinds):
            return np.array(T, dtype=np.float64)
        pp = d.puppet(self._doc.kinds)
        if settle:
            return pp.solve_pose(T, previous, max_iterations=cpuppet.COLD_ITERATIONS,
                                 tol=cpuppet.TOLERANCE)
        return pp.solve_pose(T, previous)

    def pull_back(self, P: np.ndarray) -> np.ndarray | None:
        """Rest positions (q,2) that the current pose carries to ``P`` (q,2), or None when
        there is nothing to map through (rotations manual, no operator, the rest pose)."""
        d = self._deformer()
        doc = self._doc
        if not self.auto or d is None or doc.is_identity():
            return None
        # the LBS map's own inverse, as for handles added after a bake (app/model/rest.py)
        return pull_back([(d, doc.transforms)], P, iterations=PULL_BACK_ITERATIONS)


def _build(deformer, kinds) -> None:
    try:
        deformer.puppet(kinds)
    except SplineSkinError:
        pass   # a drag then runs as manual; the weights' own messages already said why
