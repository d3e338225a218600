"""Geometric comparison of splines (for tests, benchmarks and the paper's cases).

Control points are compared as *curves*: the reference implementation parameterises lines
differently (``(A,A,B,B)``), so only the traced geometry is meaningful.
"""
from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from splineskin.core.geometry import bezier


def sample(P: np.ndarray, samples: int = 200) -> np.ndarray:
    """Points along curves ``P`` (s,4,2), ``samples`` per curve → (s·samples, 2)."""
    return bezier.evaluate(np.asarray(P, dtype=np.float64), np.linspace(0, 1, samples)).reshape(-1, 2)


def hausdorff(A: np.ndarray, B: np.ndarray, samples: int = 200) -> float:
    """Symmetric Hausdorff distance between the curves of ``A`` (s,4,2) and ``B`` (t,4,2).

    Densely sampled (``samples`` per curve); exact up to the sample spacing.
    """
    a, b = sample(A, samples), sample(B, samples)
    return float(max(cKDTree(b).query(a)[0].max(), cKDTree(a).query(b)[0].max()))


def parametric_l2(X: np.ndarray, target: np.ndarray) -> float:
    """RMS distance between curves ``X`` (S,4,2) sampled like ``target`` (S,n,2) and the target."""
    n = target.shape[1]
    fit = bezier.evaluate(X, np.linspace(0, 1, n))
    return float(np.sqrt(np.mean(np.sum((fit - target) ** 2, axis=-1))))
