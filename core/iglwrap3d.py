"""The 3D half's only calls into libigl (``import igl``), kept apart from :mod:`core.iglwrap`.

Fixes dtypes at the boundary (float64 coordinates, int64 indices, C-contiguous), checks what
libigl 2.6.3 does not (boundary conditions of the wrong size are accepted silently, indices out
of range can crash the process) and turns library failures — exceptions, NaN/inf output, wrong
shapes — into :class:`core.errors.WeightsError`.
"""
from __future__ import annotations

import igl
import numpy as np

from core.errors import WeightsError


def bbw_surface(V: np.ndarray, F: np.ndarray, b: np.ndarray, bc: np.ndarray, *,
                max_iter: int = 100) -> np.ndarray:
    """Bounded biharmonic weights (Jacobson et al. 2011) on a triangle surface in 3D.

    Parameters
    ----------
    V : (n,3) float64 array, surface vertices
    F : (m,3) int64 array, triangles
    b : (k,) int64 array, distinct constrained vertices (the handles)
    bc : (k,w) float64 array, their prescribed weights (identity for point handles)
    max_iter : int, active-set iterations

    Returns
    -------
    W : (n,w) float64 array, *unnormalised* weights in about [0,1].

    Cost: one sparse biharmonic QP per active-set iteration; ~1 s per 10⁴ vertices and handle
    here. Raises ``ValueError`` for malformed input, ``WeightsError`` when libigl fails.
    """
    V = np.ascontiguousarray(V, dtype=np.float64)
    F = np.ascontiguousarray(F, dtype=np.int64)
    b = np.ascontiguousarray(b, dtype=np.int64).reshape(-1)
    bc = np.ascontiguousarray(bc, dtype=np.float64)
    if V.ndim != 2 or V.shape[1] != 3:
        raise ValueError(f"V must be (n,3), got {V.shape}")
    n = V.shape[0]
    if F.ndim != 2 or F.shape[1] != 3 or F.shape[0] == 0:
        raise ValueError(f"F must be (m,3) with m >= 1, got {F.shape}")
    if F.min() < 0 or F.max() >= n:
        raise ValueError(f"F indices must be in [0,{n}), got [{F.min()},{F.max()}]")
    if b.size == 0 or b.min() < 0 or b.max() >= n or np.unique(b).size != b.size:
        raise ValueError(f"b must be distinct indices in [0,{n}), got {b.tolist()[:8]}")
    if bc.ndim != 2 or bc.shape[0] != b.size or bc.shape[1] == 0:
        raise ValueError(f"bc must be ({b.size},w) with w >= 1, got {bc.shape}")
    if not (np.isfinite(V).all() and np.isfinite(bc).all()):
        raise ValueError("V and bc must be finite")
    try:
        W = igl.bbw(V, F, b, bc, partition_unity=False, max_iter=int(max_iter))
    except (RuntimeError, ValueError, TypeError) as err:
        raise WeightsError(f"bounded biharmonic weights failed: {err}") from err
    W = np.asarray(W)
    if W.shape != (n, bc.shape[1]):
        raise WeightsError(f"bounded biharmonic weights failed: expected shape ({n},"
                           f"{bc.shape[1]}), got {W.shape}")
    if not np.isfinite(W).all():
        raise WeightsError("bounded biharmonic weights failed: the solver returned NaN or "
                           "infinite weights")
    return np.ascontiguousarray(W, dtype=np.float64)
