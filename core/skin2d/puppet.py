"""Puppet pins: the handles' transforms that bend the art as rigidly as it can around the pins.

FAST — Jacobson, Baran, Kavan, Popović, Sorkine, "Fast Automatic Skinning Transformations",
SIGGRAPH 2012 — in 2D: the as-rigid-as-possible energy of the weights' mesh, restricted to the
linear-blend-skinning subspace of the handles (:mod:`.puppetmesh` builds its reduced terms),
minimised by local/global iterations whose cost depends on the handles and rotation clusters,
not on the art. The spline fit (:mod:`.operator`) then follows the LBS of the result as always.

Handle kinds (:data:`KINDS`):

* ``pin`` — its position is given (``α_j p_j + β_j p̄_j + e_j = q_j``, the handle's own map at
  its rest position; with interpolating weights also the LBS there); its linear part is solved;
* ``posed`` — its whole affine is given (all three coefficients fixed);
* ``starch`` — constrains nothing, solved like the rest; the triangles it weighs stiffen.

:func:`precompute` (a worker thread; ~0.1 s for 18 BBW handles on the octopus) builds a
:class:`Puppet` for one handle set and one kind per handle: the reduced energy and one
prefactored equality-constrained system (eliminated on the constraints' null space, its free
directions — a part with nothing pinned — kept at rest). :meth:`Puppet.solve` is then a
function of the pins' targets, the posed transforms and where to start: warm-started from the
previous transforms, a local step (each cluster's best rotation, ``r = s/|s|``), a global step
(``c = G r + g₀``, two small products), accelerated by Anderson mixing with an energy safeguard
(a mixed step is taken only where it lowers the energy, else the plain step, which never raises
it), until the transforms stop changing or the iteration budget is spent. Deterministic.

Complex notation, as in :mod:`splineskin.core.geometry.affine`: ``c = (α, β, e)`` (3k,).

Example
-------
>>> import numpy as np
>>> from splineskin.core.weights.fields import compute_weights
>>> H = np.array([[0.0, 0.0], [10.0, 0.0]])
>>> field = compute_weights("bbw", H, np.array([[-2.0, -2.0], [12.0, 2.0]]), vertex_budget=200)
>>> pp = precompute(field, ["pin", "pin"])
>>> T = pp.solve(np.array([[0.0, 0.0], [0.0, 10.0]]))      # the second pin swings up 90°
>>> bool(np.allclose(T[1, :, :2], [[0, -1], [1, 0]], atol=1e-3))
True
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from splineskin.core.errors import SolverError
from splineskin.core.geometry.affine import complex_coefficients
from splineskin.core.skin2d.operator import _check_transforms   # one check of (k,2,3) input
from splineskin.core.skin2d.puppetmesh import EnergyMesh, ReducedEnergy, energy_mesh, reduce

KINDS = ("pin", "posed", "starch")
#: Iterations of one drag step (the editor's budget; it warm-starts from the last step).
DRAG_ITERATIONS = 32
#: Iterations of a solve from no history (CLI replay, an animation key): until converged.
COLD_ITERATIONS = 5000
#: Convergence: one round changes no coefficient by more than this (normalised units, a
#: fraction of the energy mesh's half diagonal): a solve from no history, and a drag step.
TOLERANCE = 1e-9
DRAG_TOLERANCE = 1e-7
_WINDOW = 6                         # Anderson history


@dataclass(frozen=True)
class PuppetSolve:
    """One :meth:`Puppet.solve_info`: ``transforms`` (k,2,3), ``iterations`` (rounds run),
    ``converged`` (bool), ``energies`` (iterations+1,) the energy after each round (never
    rising), ``accelerated`` (rounds whose Anderson step was taken)."""

    transforms: np.ndarray
    iterations: int
    converged: bool
    energies: np.ndarray
    accelerated: int


class Puppet:
    """The precomputed puppet solve of one handle set and kind list (see the module docstring).

    Attributes: ``handles`` (k,2) rest positions, ``kinds`` tuple of :data:`KINDS`, ``pins``
    and ``posed`` (int64 index arrays, in handle order), ``energy`` (ReducedEnergy),
    ``mesh`` (EnergyMesh).

    Thread: immutable after construction; :meth:`solve` is a pure function of its arguments,
    safe from any thread (the editor calls it on the UI thread on every drag move).
    """

    def __init__(self, handles: np.ndarray, kinds, energy: ReducedEnergy, mesh: EnergyMesh):
        self.handles = np.array(handles, dtype=np.float64).reshape(-1, 2)
        self.kinds = tuple(kinds)
        self.energy = energy
        self.mesh = mesh
        kind = np.array(self.kinds)
        self.pins = np.flatnonzero(kind == "pin")
        self.posed = np.flatnonzero(kind == "posed")
        self._prefactor()

    @property
    def k(self) -> int:
        return len(self.handles)

    # -- normalised coordinates --------------------------------------------------------------
    def _to_coefficients(self, T: np.ndarray) -> np.ndarray:
        """Normalised coefficients (3k',) of real maps ``T`` (k',2,3)."""
        k = len(T)
        c = complex_coefficients(T)
        o, s = self.energy.origin, self.energy.scale
        c[2 * k:] = (c[:k] * o + c[k:2 * k] * np.conj(o) + c[2 * k:] - o) / s
        return c

    def _to_transforms(self, c: np.ndarray) -> np.ndarray:
        """Real maps (k,2,3) of normalised coefficients ``c`` (3k,)."""
        k = self.k
        al, be, en = c[:k], c[k:2 * k], c[2 * k:]
        o, s = self.energy.origin, self.energy.scale
        e = s * en + o - al * o - be * np.conj(o)
        lin_x, lin_y = al + be, 1j * (al - be)            # images of 1 and i
        T = np.empty((k, 2, 3))
        T[:, 0, 0], T[:, 1, 0] = lin_x.real, lin_x.imag
        T[:, 0, 1], T[:, 1, 1] = lin_y.real, lin_y.imag
        T[:, 0, 2], T[:, 1, 2] = e.real, e.imag
        return T

    # -- the constrained global step, prefactored ----------------------------------------------
    def _constraints(self) -> np.ndarray:
        """(p + 3·posed, 3k) complex constraint rows: each pin's own map at its rest position,
        then the three coefficients of each posed handle."""
        k = self.k
        rows = []
        o, s = self.energy.origin, self.energy.scale
        for j in self.pins:
            z = (complex(*self.handles[j]) - o) / s
            r = np.zeros(3 * k, np.complex128)
            r[j], r[k + j], r[2 * k + j] = z, np.conj(z), 1.0
            rows.append(r)
        for j in self.posed:
            for part in range(3):
                r = np.zeros(3 * k, np.complex128)
                r[part * k + j] = 1.0
                rows.append(r)
        return np.array(rows, np.complex128).reshape(-1, 3 * k)

    def _prefactor(self) -> None:
        """``c = G r + L q + l0`` solves the global step for rotations ``r`` and constraint
        values ``q``: the Hermitian quadratic on the constraints' null space ``Z``, its
        eigenvectors, and the directions that neither the energy nor a constraint fixes kept
        at the identity (a part of the drawing with nothing pinned stays where it is)."""
        k, H, Q = self.k, self.energy.H, self.energy.Q
        C = self._constraints()
        n3 = 3 * k
        if len(C):
            _u, sv, vh = np.linalg.svd(C)
            rank = int((sv > 1e-12 * sv[0]).sum())
            Z = vh[rank:].conj().T
            Cp = np.linalg.pinv(C, rcond=1e-12)
        else:
            Z, Cp = np.eye(n3, dtype=np.complex128), np.zeros((n3, 0), np.complex128)
        A = Z.conj().T @ H @ Z
        lam, U = np.linalg.eigh(0.5 * (A + A.conj().T))
        B = Z @ U
        free = lam <= 1e-10 * max(float(lam.max(initial=0.0)), 1.0)
        Bg, Bn = B[:, ~free], B[:, free]
        Ainv = (Bg / lam[~free]) @ Bg.conj().T
        self._G = Ainv @ Q                                        # (3k,G)
        self._PH = np.ascontiguousarray(np.vstack([self.energy.P, H]))  # (G+3k,3k)
        self._real = tuple(np.ascontiguousarray(a) for a in
                           (self._PH.real, self._PH.imag, self._G.real, self._G.imag))
        self._L = (np.eye(n3) - Ainv @ H - Bn @ Bn.conj().T) @ Cp  # (3k,ncons)
        rest = self._to_coefficients(np.tile(np.eye(2, 3), (k, 1, 1)))
        self._l0 = Bn @ (Bn.conj().T @ rest)
        self._rest = rest
        self._free = int(free.sum())

    def _targets(self, targets, posed) -> np.ndarray:
        """Constraint values (ncons,) from pin targets (p,2) and posed maps (q,2,3)."""
        q = np.asarray(targets, dtype=np.float64).reshape(-1, 2) if targets is not None \
            else np.zeros((0, 2))
        if len(q) != len(self.pins):
            raise ValueError(f"targets must be ({len(self.pins)},2) for the pins "
                             f"{self.pins.tolist()}, got {np.shape(targets)}")
        o, s = self.energy.origin, self.energy.scale
        out = [((q[:, 0] + 1j * q[:, 1]) - o) / s]
        if len(self.posed):
            P = np.asarray(posed, dtype=np.float64) if posed is not None else None
            if P is None or P.shape != (len(self.posed), 2, 3):
                raise ValueError(f"posed must be ({len(self.posed)},2,3) for the posed handles "
                                 f"{self.posed.tolist()}, got {None if P is None else P.shape}")
            cp = self._to_coefficients(P)
            m = len(self.posed)
            out.append(np.stack([cp[:m], cp[m:2 * m], cp[2 * m:]], axis=1).ravel())
        values = np.concatenate(out)
        if not np.isfinite(values).all():
            raise ValueError("pin targets and posed transforms must be finite")
        return values

    # -- the iterations -----------------------------------------------------------------------
    def energy_of(self, c: np.ndarray) -> float:
        """The energy min_r E(c, r) of normalised coefficients ``c`` (3k,): ≥ 0, and 0 for a
        rigid motion (:mod:`.puppetmesh`; what :class:`PuppetSolve` records)."""
        y = self._PH @ c                                  # s = P c and H c in one product
        g = self.energy.clusters
        return float(np.vdot(c, y[g:]).real) - 2.0 * float(np.abs(y[:g]).sum()) + self.energy.E0

    def coefficients(self, T: np.ndarray) -> np.ndarray:
        """Normalised coefficients (3k,) of transforms ``T`` (k,2,3) (:meth:`energy_of`'s)."""
        return self._to_coefficients(_check_transforms(T, self.k))

    def solve_info(self, targets=None, posed=None, previous=None, *,
                   max_iterations: int | None = None, tol: float | None = None) -> PuppetSolve:
        """Solve for every handle's transform; see :meth:`solve` for the arguments.

        Returns a :class:`PuppetSolve` (the transforms and how the iterations went).
        """
        g0 = self._L @ self._targets(targets, posed) + self._l0
        if max_iterations is None:
            max_iterations = DRAG_ITERATIONS if previous is not None else COLD_ITERATIONS
        if tol is None:
            tol = DRAG_TOLERANCE if previous is not None else TOLERANCE
        start = self._rest if previous is None else self._to_coefficients(
            _check_transforms(previous, self.k))
        return self._iterate(start, g0, int(max_iterations), float(tol))

    def _iterate(self, start: np.ndarray, g0: np.ndarray, budget: int, tol: float
                 ) -> PuppetSolve:
        """Local/global rounds from ``start`` with Anderson mixing, safeguarded: a mixed
        iterate is taken only where its energy is no higher than the current one, else the
        plain round (which never raises it) and the history restarts
        (:func:`splineskin.core.skin2d.puppet_kernel.iterate`)."""
        from splineskin.core.skin2d import puppet_kernel as kernel    # numba: loaded on first use
        PHr, PHi, Gr, Gi = self._real
        g0r, g0i = np.ascontiguousarray(g0.real), np.ascontiguousarray(g0.imag)
        xr, xi = np.empty(len(g0)), np.empty(len(g0))
        kernel._evaluate(PHr, PHi, Gr, Gi, g0r, g0i, self.energy.E0, self.energy.clusters,
                         np.ascontiguousarray(start.real), np.ascontiguousarray(start.imag),
                         xr, xi)                                # feasible from here on
        energies = np.empty(budget + 1)
        it, converged, taken = kernel.iterate(PHr, PHi, Gr, Gi, g0r, g0i, self.energy.E0,
                                              self.energy.clusters, xr, xi, budget, tol,
                                              _WINDOW, energies)
        x = xr + 1j * xi
        energies = energies[:it + 1].copy()
        return PuppetSolve(self._to_transforms(x), it, converged, np.array(energies), taken)

    def solve(self, targets=None, posed=None, previous=None, *,
              max_iterations: int | None = None, tol: float | None = None) -> np.ndarray:
        """The handles' transforms (k,2,3) that put the pins on ``targets`` as rigidly as it can.

        Parameters
        ----------
        targets : (p,2) float64 array
            Where each pin's rest position goes, pins in handle order (:attr:`pins`).
        posed : (q,2,3) float64 array, optional
            The full affine of each posed handle (:attr:`posed`), SVG matrix order.
        previous : (k,2,3) float64 array, optional
            Where to start: the last drag step's result (a warm start; the default budget is
            then :data:`DRAG_ITERATIONS`). None: from the rest pose, iterating until converged
            (up to :data:`COLD_ITERATIONS`) — a replay with no drag history.
        max_iterations : int, optional
            The budget of rounds (a round: local step, global step, Anderson mixing).
        tol : float, optional
            Converged when one round changes no coefficient by more than ``tol`` (normalised
            units: a fraction of the energy mesh's half diagonal); default
            :data:`DRAG_TOLERANCE` with ``previous``, else :data:`TOLERANCE`.

        Returns
        -------
        (k,2,3) float64 array
            Every handle's map: pins take their targets exactly (to rounding), posed handles
            their given maps. Feed it to the regular solve.

        Raises
        ------
        ValueError
            ``targets`` or ``posed`` of the wrong shape, or not finite.
        SolverError
            ``previous`` not (k,2,3) or not finite.

        Cost: per round three products of (3k × G) or (3k × 3k) complex matrices and a small
        least-squares (~15–30 µs at 18 handles, 144 clusters). Thread: any.
        """
        return self.solve_info(targets, posed, previous, max_iterations=max_iterations,
                               tol=tol).transforms

    def solve_pose(self, T: np.ndarray, previous=None, **options) -> np.ndarray:
        """:meth:`solve` with the constraints read from the handles' transforms ``T`` (k,2,3)
        as a rig or the editor's document holds them: a pin's target is ``T_j`` applied to its
        rest position, a posed handle keeps ``T_j``, starch is ignored."""
        T = _check_transforms(T, self.k)
        p = self.handles[self.pins]
        targets = np.einsum("kij,kj->ki", T[self.pins, :, :2], p) + T[self.pins, :, 2]
        return self.solve(targets, T[self.posed], previous, **options)


def precompute(field, kinds=None, *, shape_source=None, vertex_budget: int = 3000,
               clusters: int | None = None) -> Puppet:
    """The :class:`Puppet` of a weight field's handles with per-handle ``kinds``.

    Parameters
    ----------
    field : splineskin.core.weights.fields.WeightField
        The weights (BBW: the energy lives on their mesh; Shepard and harmonic: on the
        drawing's shape region, meshed here from ``shape_source``).
    kinds : sequence of str, optional
        One of :data:`KINDS` per handle (default: every handle a pin).
    shape_source : Document, (rest, offsets, closed) or ShapeRegion, optional
        The drawing, for Shepard and harmonic weights.
    vertex_budget : int
        The energy mesh's budget where it is made here.
    clusters : int, optional
        Rotation clusters (default :func:`splineskin.core.skin2d.puppetmesh.cluster_count`).

    Raises SolverError (bad kinds), WeightsError (nothing to mesh).
    Cost: BBW ≈ 0.05–0.2 s (the reduction and k-means); Shepard/harmonic add a shape mesh.
    Thread: any (the editor runs it in its worker, after the weights).
    """
    k = len(field.handles)
    kinds = ("pin",) * k if kinds is None else tuple(kinds)
    if len(kinds) != k:
        raise SolverError(f"kinds must name one kind per handle ({k}), got {len(kinds)}")
    bad = [x for x in kinds if x not in KINDS]
    if bad:
        raise SolverError(f"handle kind must be one of {', '.join(KINDS)}, got {bad[0]!r}")
    from splineskin.core.skin2d import puppet_kernel
    puppet_kernel.warm()                # compiled (or loaded) here, in the worker
    mesh = energy_mesh(field, shape_source, vertex_budget=vertex_budget)
    starch = [j for j, x in enumerate(kinds) if x == "starch"]
    return Puppet(field.handles, kinds, reduce(mesh, starch, clusters), mesh)
