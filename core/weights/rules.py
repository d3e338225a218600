"""The weight rules shared by the 2D fields and the 3D surfaces: one place each.

* :func:`shepard_weights` — inverse-distance weights of power ``p`` (2 as the paper's
  reference), any dimension;
* :func:`normalise_weights` — how raw solver weights (BBW, harmonic) become weights: clipped
  to [0,1] and made to sum to 1, with a warning when the solver left [0,1] by more than
  :data:`BOUND_TOLERANCE` and a :class:`~core.errors.WeightsError` beyond :data:`FAIL_BOUND`.

Example
-------
>>> import numpy as np
>>> shepard_weights(np.array([[1.0, 0.0], [0.0, 0.0]]), np.array([[0.0, 0.0], [2.0, 0.0]])).tolist()
[[0.5, 0.5], [1.0, 0.0]]
"""
from __future__ import annotations

import warnings

import numpy as np

from splineskin.core.errors import SplineSkinWarning, WeightsError

#: Raw solver weights outside [0,1] by more than this are reported with a warning; by more
#: than :data:`FAIL_BOUND` the solve is treated as failed.
BOUND_TOLERANCE = 1e-6
FAIL_BOUND = 1e-2


def shepard_weights(points: np.ndarray, handles: np.ndarray, power: float = 2.0) -> np.ndarray:
    """Shepard weights ``‖x−h_j‖⁻ᵖ / Σ_i ‖x−h_i‖⁻ᵖ`` at points (q,d) for handles (k,d) → (q,k).

    Rows sum to 1; a point on a handle gets exactly 1 there and 0 elsewhere (the first handle
    when two coincide). Distances are scaled by the nearest one, so nothing overflows near a
    handle. Any dimension d (the 2D field and the 3D surfaces both use it).
    """
    X = np.asarray(points, dtype=np.float64)
    H = np.asarray(handles, dtype=np.float64)
    if X.ndim != 2 or H.ndim != 2 or X.shape[1] != H.shape[1] or H.shape[0] == 0:
        raise ValueError(f"points must be (q,d) and handles (k,d) with k >= 1 and the same d, "
                         f"got {X.shape} and {H.shape}")
    d2 = ((X[:, None, :] - H[None, :, :]) ** 2).sum(axis=2)          # (q,k)
    dmin = d2.min(axis=1, keepdims=True)
    at_handle = dmin[:, 0] == 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.where(at_handle[:, None], 0.0, (dmin / d2) ** (0.5 * power))
    if at_handle.any():
        hit = d2[at_handle] == 0.0
        first = np.zeros_like(hit)
        first[np.arange(len(hit)), np.argmax(hit, axis=1)] = True
        r[at_handle] = first
    return r / r.sum(axis=1, keepdims=True)


def normalise_weights(W: np.ndarray, what: str, *, hint: str = "") -> tuple[np.ndarray, float]:
    """Clip raw weights (n,k) to [0,1] and make rows sum to 1 → (weights, violation).

    Warns (:class:`SplineSkinWarning`) when the raw values left [0,1] by more than
    :data:`BOUND_TOLERANCE`; raises WeightsError beyond :data:`FAIL_BOUND` or when a row is all
    zero (``hint`` is added to that message).
    """
    violation = float(max(0.0, -W.min(), W.max() - 1.0))
    if violation > FAIL_BOUND:
        raise WeightsError(f"{what} did not converge: weights leave [0,1] by {violation:.3g}")
    if violation > BOUND_TOLERANCE:
        warnings.warn(f"{what}: weights left [0,1] by {violation:.3g} before clipping",
                      SplineSkinWarning, stacklevel=3)
    W = np.clip(W, 0.0, 1.0) + 0.0          # + 0.0 turns clipped -0.0 into 0.0
    sums = W.sum(axis=1, keepdims=True)
    if (sums <= 1e-12).any():
        raise WeightsError(f"{what} failed: some mesh vertices have all weights zero{hint}")
    return np.ascontiguousarray(W / sums), violation
