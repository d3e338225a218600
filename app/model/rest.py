"""Rest and pose helpers of the editor's document (pure numpy, no Qt, no state).

:func:`pull_back` maps points of a baked rest drawing back onto the drawing as in its file (what
"Revert to Original" needs for handles added after a bake); :func:`cage_order` decides whether
the handles form a harmonic cage, in their order or in their angular order.
"""
from __future__ import annotations

import numpy as np

from splineskin.core.errors import SplineSkinError
from splineskin.core.weights import cage as wcage


def pull_back(bakes, P: np.ndarray, iterations: int = 12) -> np.ndarray:
    """Points ``P`` (q,2) of the current rest drawing mapped back onto the original drawing.

    ``bakes`` is the sequence of (deformer, transforms (k,2,3)) of each bake, oldest first; each
    maps its rest drawing to the next by (approximately) linear blend skinning, inverted here by
    a fixed-point iteration x ← A(x)⁻¹ (p − t(x)) with A, t the blended affine map at x.
    Cost: ``iterations`` weight evaluations per bake.
    """
    X = np.array(P, dtype=np.float64).reshape(-1, 2)
    for deformer, T in reversed(tuple(bakes)):
        if deformer is None or len(X) == 0:
            continue
        p = X.copy()
        for _ in range(iterations):
            W = np.asarray(deformer.field.evaluate(X), dtype=np.float64)   # (q,k)
            B = np.einsum("qk,kij->qij", W, T)                              # (q,2,3)
            A, t = B[:, :, :2], B[:, :, 2]
            if np.any(np.abs(np.linalg.det(A)) < 1e-12):
                break
            X = np.linalg.solve(A, (p - t)[..., None])[..., 0]
    return X


def cage_order(H: np.ndarray) -> tuple[np.ndarray | None, str]:
    """For harmonic weights: (permutation of the handles (k,) or None, problem text or "").

    None and "" when ``H`` (k,2) in its order is a valid cage; a permutation (the angular
    order around the centroid) when only the click order was wrong; None and a sentence saying
    what is missing otherwise.
    """
    k = len(H)
    if k < 3:
        return None, (f"harmonic weights: the handles form a cage — {k} placed, "
                      f"add {3 - k} more")
    try:
        wcage.validate_cage(H)
        return None, ""
    except SplineSkinError as err:
        first = str(err)
    c = H.mean(axis=0)
    perm = np.argsort(np.arctan2(H[:, 1] - c[1], H[:, 0] - c[0]), kind="stable")
    try:
        wcage.validate_cage(H[perm])
    except SplineSkinError:
        return None, f"{first}; move a handle so that they form a polygon"
    return perm, ""
