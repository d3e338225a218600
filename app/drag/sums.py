"""The per-element sums of a drag frame's affine fits, compiled (numba).

:meth:`app.drag.affines.ElementAffines.fit` needs, on every drag step, seven sums per element
over its control points (``Σ x q̄ᵀ``, ``Σ y q̄ᵀ``, ``Σ |x|²`` with ``q̄ = [q; 1]``). In numpy
that is a dozen passes over the 4s points (~10 ms at 100k curves, a sixth of a drag step); one
compiled loop over the points does it in ~0.5 ms. Loaded on a daemon thread
(:func:`warm_up`: ~0.5 s to import numba and load the cached kernel, a few seconds the first
time it compiles); until it is loaded the fit uses the numpy sums, which give the same values
up to rounding. The drag clusters' checks (``ElementAffines.sse_under`` and ``group_fits``:
a few dozen numpy passes over the elements, ~4 ms a step at 5k elements) are compiled here too,
with the same numpy fallback. No Qt here: plain numpy in, numpy out.
"""
from __future__ import annotations

import threading

import numpy as np

from splineskin.core.parallel import in_halves

#: Fewest points for which :func:`element_sums` splits its runs between two threads.
SPLIT_POINTS = 100_000

_kernel = None          # the compiled sums once loaded (None: use numpy)
_solve = None
_sse = None
_groups = None
_moments = None
_lock = threading.Lock()
_started = False


def element_sums(X: np.ndarray, bounds: np.ndarray, run_elem: np.ndarray, qx: np.ndarray,
                 qy: np.ndarray, centre: np.ndarray, n_elements: int) -> np.ndarray | None:
    """(7,e) sums per element of ``x qx, x qy, x, y qx, y qy, y, x²+y²`` with ``(x, y)`` the
    points ``X`` (N,2) minus their element's ``centre`` (e,2); points
    ``bounds[r]:bounds[r+1]`` ((r+1,) int64) belong to element ``run_elem[r]``, ``qx, qy``
    (N,) are the centred rest points. None while the kernel is not loaded (the caller uses
    numpy). Cost ~1–2 ns per point; any thread (releases the GIL)."""
    k = _kernel
    if k is None:
        return None
    X = np.ascontiguousarray(X, dtype=np.float64)

    def run(lo: int, hi: int) -> np.ndarray:   # runs lo:hi into their own sums
        out = np.zeros((n_elements, 7))
        k(X, bounds[lo:hi + 1], run_elem[lo:hi], qx, qy, centre, out)
        return out

    # a big drawing's points are shared by two threads (100k curves: ~1.5 -> ~0.8 ms)
    parts = in_halves(run, bounds, SPLIT_POINTS)   # (bounds[0] is 0)
    return parts[0] if len(parts) == 1 else parts[0] + parts[1]


def element_fits(S: np.ndarray, Minv: np.ndarray, centre: np.ndarray):
    """(A (e,2,3), sse (e,)) from :func:`element_sums`' ``S`` (e,7): per element the least
    squares map ``A`` of its rest points onto the points (``[x;y] ≈ A [p;1]``, rest
    coordinates, from its moment inverse ``Minv`` (e,3,3) and rest ``centre`` (e,2)) and the
    sum of its squared misses (before rounding is accounted for). Compiled; None while not
    loaded."""
    k = _solve
    if k is None:
        return None
    A = np.empty((len(S), 2, 3))
    sse = np.empty(len(S))
    k(S, Minv, centre, A, sse)
    return A, sse


def sse_under(S: np.ndarray, M: np.ndarray, centre: np.ndarray, maps: np.ndarray):
    """(sse (e,), |quad| (e,)) of ``ElementAffines.sse_under`` before its rounding slack, from
    the element sums ``S`` (e,7), moments ``M`` (e,3,3), rest ``centre`` (e,2) and ``maps``
    (e,2,3); compiled, None while not loaded."""
    k = _sse
    if k is None:
        return None
    out = np.empty((len(S), 2))
    k(S, M, centre, np.ascontiguousarray(maps, dtype=np.float64), out)
    return out[:, 0], out[:, 1]


def group_fits(S: np.ndarray, M: np.ndarray, centre: np.ndarray, starts: np.ndarray):
    """(C (k,2,3), usable (k,) bool) of ``ElementAffines.group_fits`` for the runs
    ``starts`` (k+1,) of elements; compiled, None while not loaded."""
    k = _groups
    if k is None:
        return None
    g = len(starts) - 1
    C, usable = np.empty((g, 2, 3)), np.empty(g, dtype=np.bool_)
    k(S, M, centre, np.ascontiguousarray(starts, dtype=np.int64), C, usable)
    return C, usable


def moment_sums(moments, T: np.ndarray) -> np.ndarray:
    """``moments.sums(T)`` (:class:`splineskin.core.skin2d.moments.GroupMoments`, (g,7)) with
    its per-group products compiled and, on a big drawing, shared by two threads (100k
    curves, 4 handles: ~7 ms in numpy, ~1 ms compiled); numpy until loaded."""
    k = _moments
    u = moments.local_coefficients(T)
    if k is None:
        return moments.assemble(*moments.parts(u))
    g = moments.n_groups
    Z = np.empty((g, 3), dtype=np.complex128)
    quad, size = np.empty(g), np.empty(g)

    def run(lo: int, hi: int) -> None:
        k(moments.upper, moments.H, moments.root_diag, u, lo, hi, Z, quad, size)

    in_halves(run, np.arange(g + 1) * moments.upper.shape[1], SPLIT_POINTS)
    return moments.assemble(Z, quad, size)


def warm_up(wait: bool = False) -> None:
    """Load the compiled kernel on a daemon thread (once); ``wait``: in this thread instead."""
    global _started
    with _lock:
        if _kernel is not None or (_started and not wait):
            return
        _started = True
    if wait:
        _load()
    else:
        threading.Thread(target=_load, name="dragsums-warm-up", daemon=True).start()


def _load() -> None:
    global _kernel
    with _lock:
        if _kernel is not None:
            return
        from splineskin.app.drag.sums_kernel import (group_fits,   # imports numba
                                                    moment_parts, solve, sse_under, sums)

        X = np.zeros((4, 2))
        q = np.zeros(4)
        sums(X, np.array([0, 4]), np.zeros(1, dtype=np.int64), q, q, np.zeros((1, 2)),
             np.zeros((1, 7)))
        solve(np.zeros((1, 7)), np.zeros((1, 3, 3)), np.zeros((1, 2)), np.zeros((1, 2, 3)),
              np.zeros(1))
        M, c = np.zeros((1, 3, 3)), np.zeros((1, 2))
        sse_under(np.zeros((1, 7)), M, c, np.zeros((1, 2, 3)), np.zeros((1, 2)))
        group_fits(np.zeros((1, 7)), M, c, np.array([0, 1]), np.zeros((1, 2, 3)),
                   np.zeros(1, dtype=np.bool_))
        c1 = np.zeros((1, 1), dtype=np.complex128)
        moment_parts(np.zeros((1, 1), dtype=np.complex128), np.zeros((1, 3, 1), np.complex128),
                     np.zeros((1, 1)), c1, 0, 1, np.zeros((1, 3), np.complex128), np.zeros(1),
                     np.zeros(1))
        # the moments' build kernel too (core), so that its first build, beside an edit,
        # does not load numba's cache then
        from splineskin.core.skin2d.moments import GroupMoments
        GroupMoments(np.zeros((4, 3), np.complex128), np.zeros(4, np.complex128),
                     np.zeros((1, 4, 2)), np.zeros(1, dtype=np.int64), np.zeros((1, 2)))
        global _solve, _sse, _groups, _moments
        _solve, _sse, _groups, _moments = solve, sse_under, group_fits, moment_parts
        _kernel = sums   # compiled (or loaded from the cache) by the calls above
