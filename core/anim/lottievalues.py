"""Lottie property values: static and animated properties, linear keyframes, rounding.

Owns how a value becomes a Lottie property in the export (:mod:`splineskin.core.anim.lottie`):
:func:`static` (``a: 0``), :func:`animated` (one linearly eased keyframe per frame, or static
when every frame agrees), :func:`keyframes` (with rlottie's rule that the last keyframe has no
easing), a group's identity ``tr`` (:func:`identity_transform`) and the rounding of the written
file (:func:`rounded`, :data:`DECIMALS`). Pure, thread-safe (numpy and dicts only).

Example
-------
>>> animated(np.array([1.0, 1.0, 1.0]))
{'a': 0, 'k': 1.0}
>>> [k["t"] for k in animated(np.array([0.0, 1.0]))["k"]], rounded(0.123456)
([0, 1], 0.1235)
"""
from __future__ import annotations

import numpy as np

#: Decimals kept by :func:`~splineskin.core.anim.lottie.write_lottie` (1e-4 px: far below what a renderer resolves).
DECIMALS = 4
#: Linear easing: the out tangent of a keyframe at (0, 0), the in tangent of the next at (1, 1).
_EASE_OUT, _EASE_IN = {"x": 0.0, "y": 0.0}, {"x": 1.0, "y": 1.0}


def identity_transform() -> dict:
    """A group's ``tr``: the identity (group coordinates are document coordinates)."""
    return {"ty": "tr", "nm": "Transform", "p": static([0.0, 0.0]), "a": static([0.0, 0.0]),
            "s": static([100.0, 100.0]), "r": static(0.0), "o": static(100.0),
            "sk": static(0.0), "sa": static(0.0)}


def static(value) -> dict:
    if isinstance(value, np.ndarray):
        value = value.tolist()
    elif isinstance(value, (list, tuple)):
        value = [float(v) for v in value]
    else:
        value = float(value)
    return {"a": 0, "k": value}


def animated(values: np.ndarray) -> dict:
    """A property from per-frame values (F,) or (F,d): static when all frames agree."""
    values = np.asarray(values, dtype=np.float64)
    # fits leave rounding noise (a translation's scale is 1 ± 1e-15): that is not animation
    if np.allclose(values, values[:1], rtol=1e-9, atol=1e-12):
        return static(values[0])
    return {"a": 1, "k": keyframes([np.atleast_1d(v).tolist() for v in values], wrap=False)}


def keyframes(values: list, *, wrap: bool) -> list[dict]:
    """Linear keyframes at frames 0…F−1; a path value goes in a one-element list (``wrap``).
    The last keyframe has no easing (rlottie discards its value otherwise: module docstring)."""
    out = []
    for t, v in enumerate(values):
        key = {"t": t, "s": [v] if wrap else v}
        if t < len(values) - 1:
            key["i"], key["o"] = dict(_EASE_IN), dict(_EASE_OUT)
        out.append(key)
    return out


def rounded(obj):
    """``obj`` with every float rounded to :data:`DECIMALS` (−0.0 written as 0)."""
    if isinstance(obj, float):
        return round(obj, DECIMALS) + 0.0
    if isinstance(obj, dict):
        return {k: rounded(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [rounded(v) for v in obj]
    return obj
