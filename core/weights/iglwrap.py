"""The only module that calls libigl (``import igl``).

It fixes dtypes at the boundary (float64 coordinates, int64 indices, C-contiguous), checks what
libigl does not (libigl 2.6.3's ``bbw`` silently accepts boundary conditions of the wrong size,
and out-of-range indices can crash the process), and turns library failures — exceptions,
NaN/inf output, wrong shapes — into :class:`core.errors.WeightsError`.

Known trap, avoided here: ``igl.AABB`` / ``igl.in_element`` on 2D meshes crash libigl 2.6.3's
Python bindings; point location is done with scipy in :mod:`core.region` instead.
"""
from __future__ import annotations

import numpy as np
import igl

from splineskin.core.errors import WeightsError


def prepare(V, F, b, bc) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    V = np.ascontiguousarray(V, dtype=np.float64)
    F = np.ascontiguousarray(F, dtype=np.int64)
    b = np.ascontiguousarray(b, dtype=np.int64).reshape(-1)
    bc = np.ascontiguousarray(bc, dtype=np.float64)
    if V.ndim != 2 or V.shape[1] not in (2, 3):
        raise ValueError(f"V must be (n,2) or (n,3), got {V.shape}")
    if F.ndim != 2 or F.shape[1] != 3 or len(F) == 0:
        raise ValueError(f"F must be (m,3) with m ≥ 1, got {F.shape}")
    n = len(V)
    if F.min() < 0 or F.max() >= n:
        raise ValueError(f"F indices must be in [0,{n}), got [{F.min()},{F.max()}]")
    if len(b) == 0 or b.min() < 0 or b.max() >= n:
        raise ValueError(f"b must be non-empty indices in [0,{n}), got {b.tolist()[:8]}")
    if len(np.unique(b)) != len(b):
        raise ValueError("b must not repeat a vertex")
    if bc.ndim != 2 or bc.shape[0] != len(b) or bc.shape[1] == 0:
        raise ValueError(f"bc must be ({len(b)},w) with w ≥ 1, got {bc.shape}")
    if not (np.isfinite(V).all() and np.isfinite(bc).all()):
        raise ValueError("V and bc must be finite")
    return V, F, b, bc


def cotmatrix_and_mass(V: np.ndarray, F: np.ndarray) -> tuple:
    """Cotangent Laplacian ``L`` (n,n) sparse and the diagonal of libigl's default mass matrix
    (Voronoi for triangles) (n,) — the two operators ``igl.bbw`` builds its energy from.

    Cost: ~2 ms at 3000 vertices. Raises WeightsError on a library failure or NaN output.
    """
    V = np.ascontiguousarray(V, dtype=np.float64)
    F = np.ascontiguousarray(F, dtype=np.int64)
    try:
        L = igl.cotmatrix(V, F)
        M = igl.massmatrix(V, F, igl.MASSMATRIX_TYPE_DEFAULT)
    except (RuntimeError, ValueError, TypeError, MemoryError) as err:
        raise WeightsError(f"BBW operators failed: {err}") from err
    mass = np.asarray(M.diagonal(), dtype=np.float64)
    if L.shape != (len(V), len(V)) or not (np.isfinite(L.data).all() and np.isfinite(mass).all()):
        raise WeightsError("BBW operators failed: NaN or infinite cotangent weights")
    return L, mass


def _check_output(W, n: int, w: int, what: str) -> np.ndarray:
    W = np.asarray(W)
    if W.shape != (n, w):
        raise WeightsError(f"{what} failed: expected weights of shape ({n},{w}), got {W.shape}")
    if not np.isfinite(W).all():
        raise WeightsError(f"{what} failed: the solver returned NaN or infinite weights")
    return np.ascontiguousarray(W, dtype=np.float64)


def bbw(V: np.ndarray, F: np.ndarray, b: np.ndarray, bc: np.ndarray, *,
        max_iter: int = 100) -> np.ndarray:
    """Bounded biharmonic weights (Jacobson et al. 2011) via ``igl.bbw`` (active-set QP).

    Parameters
    ----------
    V : (n,2) float64 array
    F : (m,3) int64 array
    b : (c,) int64 array
        Constrained vertices (the handles).
    bc : (c,w) float64 array
        Their values (identity for point handles).

    Returns
    -------
    (n,w) float64 array, *not* normalised (rows sum to ≈1 only).

    Cost: ~0.3 s for 3000 vertices and 4 handles here; grows with handles. Any thread (the GIL
    is held by the binding, so run it in a worker, not the UI thread).
    """
    V, F, b, bc = prepare(V, F, b, bc)
    try:
        W = igl.bbw(V, F, b, bc, partition_unity=False, verbosity=0, max_iter=int(max_iter))
    except (RuntimeError, ValueError, TypeError, MemoryError) as err:
        raise WeightsError(f"BBW solver failed: {err}") from err
    return _check_output(W, len(V), bc.shape[1], "BBW solver")


def harmonic(V: np.ndarray, F: np.ndarray, b: np.ndarray, bc: np.ndarray, *,
             power: int = 1) -> np.ndarray:
    """k-harmonic functions with Dirichlet values via ``igl.harmonic`` (cotangent Laplacian).

    Parameters
    ----------
    V : (n,2) float64 array
    F : (m,3) int64 array
    b : (c,) int64 array
        Dirichlet vertices.
    bc : (c,w) float64 array
        Their values.
    power : int
        1 for harmonic (Joshi et al. 2007 harmonic coordinates), 2 for biharmonic.

    Returns
    -------
    (n,w) float64 array. Cost: one sparse Cholesky, ~20 ms at 3000 vertices.
    """
    V, F, b, bc = prepare(V, F, b, bc)
    if power < 1:
        raise ValueError(f"power must be ≥ 1, got {power}")
    try:
        W = igl.harmonic(V, F, b, bc, int(power))
    except (RuntimeError, ValueError, TypeError, MemoryError) as err:
        raise WeightsError(f"harmonic solver failed: {err}") from err
    return _check_output(W, len(V), bc.shape[1], "harmonic solver")
