"""Bounded biharmonic weights by our own active-set QP: one Q, cheap iterations.

BBW (Jacobson, Baran, Popović, Sorkine 2011) solves, for each handle j of k point handles,

    min_w ½ wᵀ Q w   s.t.  w = e_j at the handle vertices,  0 ≤ w ≤ 1,

with ``Q = Lᵀ M⁻¹ L`` (cotangent Laplacian ``L``, Voronoi mass matrix ``M``, both from libigl
through :mod:`core.weights.iglwrap`) — exactly the problem ``igl.bbw`` solves with
``partition_unity=False``; rows are normalised afterwards by the caller
(:func:`core.weights.rules.normalise_weights`).

``igl.bbw`` runs a primal–dual active-set loop per handle and refactorises the reduced system
at every iteration (~3 ms each at 2–3k vertices; 15–70 iterations per handle). Here:

* **one factorisation for all k starts**: every handle's problem has the same ``Q`` and the
  same constrained vertices, so the unconstrained biharmonic weights of all handles come from
  one sparse factorisation with k right-hand sides; the loop starts from them;
* **the same active-set rule as libigl** (add the vertices that leave [0,1], release the
  bound ones whose multiplier ``(Q w)_i`` has the wrong sign, stop when nothing changes), so
  the result is the same optimum (differences ~1e-7 on the paper's octopus);
* **cheap iterations**: the reduced system is factorised only now and then; between
  refactorisations the vertices released from or added to the active set since the last one
  are handled by a small dense Schur complement (bordered system), each new vertex costing one
  pair of triangular solves (block-LU update as in QP active-set codes, e.g. Bartlett &
  Biegler's QPSchur, 2006).

A handle whose loop does not settle within ``max_iter`` iterations (the rule can cycle on a
bad mesh; not seen on our meshes) is solved again by ``igl.bbw``, so the result is never worse
than libigl's.

Every other handle is solved in a helper process (:mod:`core.weights.bbwworker`) while this
process solves the rest, when the problem is big enough and the helper is already up.

Cost on the paper's octopus (2.4k vertices, this 2-core machine): 4 handles 0.5 s alone, 0.3 s
with the helper (igl.bbw 0.75 s); 18 handles 0.6 s alone, 0.35–0.4 s with the helper (igl.bbw
0.6 s). Any thread; a pure function of its input (numpy/scipy, libigl only for ``L`` and ``M``).

Example
-------
>>> import numpy as np
>>> V = np.array([[x, y] for y in np.linspace(0, 1, 6) for x in np.linspace(0, 1, 6)])
>>> F = np.array([[i + 6 * j, i + 1 + 6 * j, i + 7 + 6 * j] for j in range(5) for i in range(5)]
...              + [[i + 6 * j, i + 7 + 6 * j, i + 6 + 6 * j] for j in range(5) for i in range(5)])
>>> W = bbw(V, F, np.array([0, 35]))
>>> bool(W.min() >= 0.0 and W.max() <= 1.0), W[0].tolist(), W[35].tolist()
(True, [1.0, 0.0], [0.0, 1.0])
"""
from __future__ import annotations

import itertools
import os

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from splineskin.core.errors import WeightsError
from splineskin.core.weights import bbwworker, iglwrap

#: Changes of the active set since the last factorisation handled by the Schur complement;
#: past this many the reduced system is factorised again.
MAX_SCHUR = 60
#: Tolerance on bound violation, and (times the largest diagonal entry of Q) on the sign of
#: multipliers — libigl's active-set thresholds are 1e-14 too.
TOLERANCE = 1e-14


def biharmonic_operator(V: np.ndarray, F: np.ndarray) -> sp.csc_matrix:
    """``Q = Lᵀ M⁻¹ L`` (n,n) as libigl's bbw builds it (cotangent L, Voronoi mass M)."""
    L, mass = iglwrap.cotmatrix_and_mass(V, F)
    if (mass <= 0).any():
        raise WeightsError("BBW: the mesh has a vertex with zero area (degenerate triangles)")
    Q = (L.T @ sp.diags(1.0 / mass) @ L).tocsc()
    Q.sort_indices()
    return Q


def _factor(A: sp.spmatrix):
    """Sparse LU of a symmetric positive definite matrix (symmetric ordering, no pivoting)."""
    return spla.splu(sp.csc_matrix(A), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                     options={"SymmetricMode": True})


def bbw(V: np.ndarray, F: np.ndarray, b: np.ndarray, *, max_iter: int = 300,
        parallel: bool | None = None, start: np.ndarray | None = None) -> np.ndarray:
    """Raw BBW (n,c) of the c handle vertices ``b`` (boundary values: the identity).

    Parameters
    ----------
    V : (n,2) float64 array
    F : (m,3) int64 array
    b : (c,) int64 array
        Handle vertices, distinct, c ≥ 1.
    max_iter : int
        Active-set iterations per handle before that handle falls back to ``igl.bbw``.
    parallel : bool or None
        Solve every other handle in the helper process (:mod:`core.weights.bbwworker`) while
        this process solves the rest. None: when the problem is big enough
        (:data:`PARALLEL_WORK`), there are two CPUs or more and the helper is already up (the
        first call of a session starts it in the background and solves here alone, so it is
        never slower than serial). True waits for the helper; False never uses it.
    start : (n,c) float64 array, optional
        A guess of the raw weights (the previous handle set's, looked up on this mesh; a NaN
        column: no guess). Only where it is exactly 0 and exactly 1 is used: that handle's loop
        starts with those vertices at their bounds instead of from the unconstrained weights
        (:func:`_warm_starts`). The problem is strictly convex, so the optimum is the same
        whatever the start; a good one saves most iterations and factorisations.

    Returns
    -------
    (n,c) float64 array in [0,1] (up to rounding), exactly the identity at ``b``, *not*
    normalised.

    Raises
    ------
    WeightsError
        A singular system (a component without a handle), a library failure.
    """
    V, F, b, _ = iglwrap.prepare(V, F, b, np.eye(len(np.asarray(b).reshape(-1))))
    n, c = len(V), len(b)
    Q = biharmonic_operator(V, F)
    W = _warm_starts(Q, b, n, start)
    here = _Handles(Q, b, max_iter)
    # This process takes handles from the front, the helper chunks from the back, a new chunk
    # whenever it has answered (the handles' costs differ several-fold: no fixed split fits).
    todo = list(range(c))
    bad: list[int] = []
    share = None
    if c >= 2 and _use_worker(parallel, n * c):
        key = next(_KEYS)
        share = _send(todo, W, {"key": key, "V": V, "F": F, "b": b, "max_iter": int(max_iter)},
                      first=True)
    while todo:
        j = todo.pop(0)
        W[:, j], ok = here.solve(j, W[:, j])
        if not ok:
            bad.append(j)
        if share is not None and share[0].done():
            bad += _collect(share, W, here)
            share = _send(todo, W, {"key": key}) if todo else None
    if share is not None:
        bad += _collect(share, W, here)
    if bad:
        W[:, bad] = iglwrap.bbw(V, F, b, np.eye(c)[:, bad], max_iter=max_iter)
    if not np.isfinite(W).all():
        raise WeightsError("BBW solver failed: NaN or infinite weights")
    return W


def _unconstrained(Q: sp.csc_matrix, b: np.ndarray, n: int, cols=None) -> np.ndarray:
    """(n,c') biharmonic functions of the handles ``cols`` (default: all c), the identity at
    ``b``: one factorisation, c' right-hand sides."""
    c = len(b)
    cols = np.arange(c) if cols is None else np.asarray(cols, np.int64)
    free = np.setdiff1d(np.arange(n), b)
    W = np.zeros((n, len(cols)))
    W[b] = np.eye(c)[:, cols]
    if len(free) and len(cols):
        try:
            lu = _factor(Q[free][:, free])
        except RuntimeError as err:
            raise WeightsError(f"BBW: singular biharmonic system ({err})") from err
        W[free] = lu.solve(-(Q[free][:, b[cols]].toarray()))
    return W


def _warm_starts(Q: sp.csc_matrix, b: np.ndarray, n: int, start: np.ndarray | None) -> np.ndarray:
    """(n,c) start of every handle's loop (:func:`_active_set` binds what lies outside [0,1]).

    A handle with a guess (a column of ``start`` without NaN) starts with the vertices where
    the guess is exactly 0 at the lower bound and exactly 1 at the upper one, all others free
    (the column written as -1 / 2 / ½); the others start from the unconstrained solution.
    """
    c = len(b)
    if start is None:
        return _unconstrained(Q, b, n)
    start = np.asarray(start, dtype=np.float64)
    if start.shape != (n, c):
        raise WeightsError(f"BBW: the start has shape {start.shape}, expected {(n, c)}")
    guessed = ~np.isnan(start).any(axis=0)
    W = np.empty((n, c))
    cold = np.flatnonzero(~guessed)
    if len(cold):
        W[:, cold] = _unconstrained(Q, b, n, cold)
    g = start[:, guessed]
    W[:, guessed] = np.where(g <= 0.0, -1.0, np.where(g >= 1.0, 2.0, 0.5))
    W[b[:, None], np.flatnonzero(guessed)[None, :]] = np.eye(c)[:, guessed]
    return W


class _Handles:
    """What every handle's loop shares: Q (both layouts), the handle vertices, tolerances."""

    def __init__(self, Q: sp.csc_matrix, b: np.ndarray, max_iter: int):
        self.Q, self.Qr, self.b, self.max_iter = Q, Q.tocsr(), b, int(max_iter)
        self.fixed = np.zeros(Q.shape[0], bool)
        self.fixed[b] = True
        self.gtol = TOLERANCE * max(1.0, float(np.abs(Q.diagonal()).max()))

    def solve(self, j: int, w0: np.ndarray) -> tuple[np.ndarray, bool]:
        """Handle ``j`` from start ``w0`` (n,) → (weights (n,), converged)."""
        return _active_set(self.Q, self.Qr, self.fixed, self.b, int(j), w0, self.max_iter,
                           self.gtol)


# --- the worker process -------------------------------------------------------------------------
#: n·c (mesh vertices × handles) from which every other handle goes to the worker process.
PARALLEL_WORK = 8000


_KEYS = itertools.count(1)
#: In the helper: the problem of the request in progress, {key: _Handles}.
_HELPER: dict = {}


def _solve_request(request: dict) -> tuple[np.ndarray, list[int]]:
    """In the helper: handles ``cols`` from starts ``W0`` → (weights, the indices into
    ``cols`` that did not settle). The first chunk of a problem carries the mesh."""
    if "V" in request:
        _HELPER.clear()
        _HELPER[request["key"]] = _Handles(biharmonic_operator(request["V"], request["F"]),
                                           request["b"], request["max_iter"])
    here = _HELPER[request["key"]]          # KeyError (a new helper): reported, solved there
    return _solve_chunk(here, request["cols"], request["W0"])


def _use_worker(parallel: bool | None, work: int) -> bool:
    if parallel is False or (parallel is None and (os.cpu_count() or 1) < 2):
        return False
    # (started, in the background, by any BBW solve: warm by the time one is big enough)
    up = bbwworker.WORKER.ready(wait=bool(parallel))
    return up and (bool(parallel) or work >= PARALLEL_WORK)


def _send(todo: list, W: np.ndarray, request: dict, first: bool = False):
    """Send the helper a chunk from the back of ``todo`` (removed from it) → (Pending, cols),
    or None when the helper takes nothing (the chunk goes back)."""
    k = max(1, len(todo) // (3 if first else 4))
    cols = np.array(todo[-k:], np.int64)
    request = dict(request, cols=cols, W0=np.ascontiguousarray(W[:, cols]))
    pending = bbwworker.WORKER.submit("splineskin.core.weights.bbwqp:_solve_request", request)
    if pending is None:
        return None
    del todo[-k:]
    return pending, cols


def _collect(share, W: np.ndarray, here: _Handles) -> list[int]:
    """Put the helper's answer in ``W`` (or solve its chunk here if it failed) → unsettled."""
    pending, cols = share
    result = pending.result()
    if result is None:
        result = _solve_chunk(here, cols, W[:, cols])
    W[:, cols], bad = result
    return [int(cols[i]) for i in bad]


def _solve_chunk(here: _Handles, cols: np.ndarray, W0: np.ndarray):
    """Handles ``cols`` from starts ``W0`` → (weights, the indices into ``cols`` unsettled)."""
    out = np.empty_like(W0)
    bad = []
    for i, j in enumerate(cols):
        out[:, i], ok = here.solve(int(j), W0[:, i])
        if not ok:
            bad.append(i)
    return out, bad


class _Base:
    """A factorised reduced system on the free set ``Fb`` and the Schur columns cached on it.

    ``Y[:, :used]`` holds Kb⁻¹ c for each cached change, c = Q[:,v] (v released since the
    factorisation) or e_v (v newly bound); ``slot[kind][v]`` is its column.
    """

    def __init__(self, Q: sp.csc_matrix, free_mask: np.ndarray, capacity: int):
        self.mask = free_mask.copy()
        self.Fb = np.flatnonzero(free_mask)
        self.lu = _factor(Q[self.Fb][:, self.Fb]) if len(self.Fb) else None
        self.n = len(free_mask)
        self.Y = np.zeros((self.n, capacity))
        self.used = 0
        self.slot = (np.full(self.n, -1, np.int64), np.full(self.n, -1, np.int64))

    def apply(self, r: np.ndarray) -> np.ndarray:
        """Kb⁻¹ r on the base's free set, zero elsewhere: (n,) or (n,p) → same shape."""
        out = np.zeros(r.shape)
        if self.lu is not None:
            out[self.Fb] = self.lu.solve(np.ascontiguousarray(r[self.Fb]))
        return out

    def columns(self, Q: sp.csc_matrix, R: np.ndarray, N: np.ndarray, r: np.ndarray):
        """Column indices into ``Y`` of the changes R (released) then N (bound), and Kb⁻¹ r (one
        solve for both); None when the cache is full (refactorise)."""
        newR = R[self.slot[0][R] < 0]
        newN = N[self.slot[1][N] < 0]
        p = len(newR) + len(newN)
        if self.used + p > self.Y.shape[1]:
            return None
        rhs = np.zeros((self.n, p + 1))
        if len(newR):
            rhs[:, :len(newR)] = Q[:, newR].toarray()
        rhs[newN, len(newR) + np.arange(len(newN))] = 1.0
        rhs[:, p] = r
        sol = self.apply(rhs)
        if p:
            self.Y[:, self.used:self.used + p] = sol[:, :p]
            self.slot[0][newR] = self.used + np.arange(len(newR))
            self.slot[1][newN] = self.used + len(newR) + np.arange(len(newN))
            self.used += p
        return np.concatenate([self.slot[0][R], self.slot[1][N]]), sol[:, p]


def _active_set(Q, Qr, fixed, b, j, w0, max_iter, gtol) -> tuple[np.ndarray, bool]:
    """libigl's active-set rule for handle ``j`` from start ``w0``; → (w, converged)."""
    n = len(w0)
    xf = np.zeros(n)
    xf[b[j]] = 1.0
    lo = (w0 < -TOLERANCE) & ~fixed
    hi = (w0 > 1.0 + TOLERANCE) & ~fixed
    base = None
    x = w0.copy()
    for _ in range(max_iter):
        free = ~(fixed | lo | hi)
        val = xf.copy()
        val[hi] = 1.0
        if base is not None:
            R = np.flatnonzero(free & ~base.mask)
            N = np.flatnonzero(base.mask & ~free)
            if len(R) + len(N) > MAX_SCHUR:
                base = None
        got = None
        if base is not None:
            outside = ~(base.mask | free)          # bound or handle, and not in the base
            r = -(Q @ np.where(outside, val, 0.0))
            got = base.columns(Q, R, N, r)
        if got is None:
            base = _Base(Q, free, 2 * MAX_SCHUR)
            R = N = np.zeros(0, np.int64)
            outside = ~free
            r = -(Q @ np.where(outside, val, 0.0))
            y0 = base.apply(r)
        else:
            idx, y0 = got
        if len(R) + len(N) == 0:
            x = np.where(outside, val, y0)
        else:
            Yu = base.Y[:, :base.used]
            QR = Qr[R]
            S = -np.vstack([(QR @ Yu)[:, idx], Yu[N][:, idx]])
            if len(R):
                S[:len(R), :len(R)] += QR[:, R].toarray()
            rhs = np.concatenate([r[R] - QR @ y0, val[N] - y0[N]])
            try:
                yy = np.linalg.solve(S, rhs)
            except np.linalg.LinAlgError:
                base = None
                continue
            coef = np.zeros(base.used)
            coef[idx] = yy
            x = y0 - Yu @ coef
            x[R] = yy[:len(R)]
            x[outside] = val[outside]
            x[N] = val[N]
        g = Q @ x
        add_lo = (x < -TOLERANCE) & free
        add_hi = (x > 1.0 + TOLERANCE) & free
        rel_lo = lo & (g < -gtol)
        rel_hi = hi & (g > gtol)
        if not (add_lo.any() or add_hi.any() or rel_lo.any() or rel_hi.any()):
            return x, True
        lo = (lo & ~rel_lo) | add_lo
        hi = (hi & ~rel_hi) | add_hi
    return x, False
