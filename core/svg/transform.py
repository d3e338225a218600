"""The SVG ``transform`` and ``viewBox`` grammars, read into (2,3) affine maps.

The maps are those of :mod:`splineskin.core.geometry.affine` (the SVG matrix ``[a c e; b d f]``);
``transform="A B"`` applies ``B`` first, as ``affine.compose(A, B)``.

Example
-------
>>> T = parse_transform("translate(10 0) scale(2)")
>>> T.tolist()
[[2.0, 0.0, 10.0], [0.0, 2.0, 0.0]]
"""
from __future__ import annotations

import math
import re

import numpy as np

from splineskin.core.errors import SvgError
from splineskin.core.svg.numbers import COMMA_WSP, scan_numbers
from splineskin.core.geometry.affine import (IDENTITY, compose, matrix, rotate, scale,
                                             skew_x, skew_y, translate)

# --- the SVG transform attribute --------------------------------------------------------

_FUNC_RE = re.compile(COMMA_WSP + r"([A-Za-z]+)\s*\(([^()]*)\)\s*")
# SVG function names are case-sensitive.
_ARG_COUNTS = {"matrix": (6,), "translate": (1, 2), "scale": (1, 2), "rotate": (1, 3),
               "skewX": (1,), "skewY": (1,)}
_STEPS = {"matrix": matrix, "translate": translate, "scale": scale, "rotate": rotate,
          "skewX": skew_x, "skewY": skew_y}


def _step(name: str, body: str, text: str) -> np.ndarray:
    """The (2,3) map of one transform function ``name(body)``; SvgError quoting ``text``."""
    if name not in _ARG_COUNTS:
        raise SvgError(f"bad transform {text!r}: unknown function {name!r}")
    args, bad = scan_numbers(body)
    if bad is not None:
        raise SvgError(f"bad transform {text!r}: expected a number in {name}(), got {bad!r}")
    if len(args) not in _ARG_COUNTS[name]:
        raise SvgError(f"bad transform {text!r}: {name}() takes "
                       f"{' or '.join(map(str, _ARG_COUNTS[name]))} numbers, got {len(args)}")
    if not all(math.isfinite(a) for a in args):
        raise SvgError(f"bad transform {text!r}: non-finite number in {name}()")
    return _STEPS[name](*args)


def parse_transform(text: str | None) -> np.ndarray:
    """Parse an SVG ``transform`` attribute into a (2,3) matrix.

    Supports ``matrix``, ``translate``, ``scale``, ``rotate`` (with optional centre),
    ``skewX`` and ``skewY`` separated by whitespace and/or commas; ``None`` or blank gives the
    identity. Raises ``SvgError`` quoting the bad part.
    """
    if text is None or not text.strip():
        return IDENTITY.copy()
    T = IDENTITY.copy()
    pos = 0
    while pos < len(text) and text[pos:].strip():
        m = _FUNC_RE.match(text, pos)
        if not m:
            raise SvgError(f"bad transform {text!r}: cannot parse {text[pos:].strip()[:30]!r}")
        T = compose(T, _step(m.group(1), m.group(2), text))
        pos = m.end()
    return T


# --- viewBox ----------------------------------------------------------------------------

def parse_viewbox(text: str | None) -> tuple[float, float, float, float] | None:
    """``viewBox="minx miny w h"`` → 4 floats, or ``None`` when absent/invalid (as renderers do)."""
    if text is None:
        return None
    numbers, bad = scan_numbers(text)
    if bad is not None or len(numbers) != 4:
        return None
    vals = tuple(numbers)
    if not all(math.isfinite(v) for v in vals) or vals[2] <= 0 or vals[3] <= 0:
        return None
    return vals  # type: ignore[return-value]


def viewbox_transform(viewbox: tuple[float, float, float, float] | None, width: float,
                      height: float, preserve_aspect_ratio: str | None = None) -> np.ndarray:
    """(2,3) map from user coordinates to a ``width`` × ``height`` viewport (SVG 1.1 §7.8).

    Implements every ``preserveAspectRatio`` alignment with ``meet`` (default) and ``slice``;
    no viewBox gives the identity.
    """
    if viewbox is None:
        return IDENTITY.copy()
    vx, vy, vw, vh = viewbox
    sx, sy = width / vw, height / vh
    par = (preserve_aspect_ratio or "xMidYMid meet").split()
    if par and par[0] == "defer":
        par = par[1:]
    align = par[0] if par else "xMidYMid"
    mode = par[1] if len(par) > 1 else "meet"
    if align == "none":
        return matrix(sx, 0.0, 0.0, sy, -vx * sx, -vy * sy)
    s = max(sx, sy) if mode == "slice" else min(sx, sy)
    tx, ty = -vx * s, -vy * s
    if "xMid" in align:
        tx += (width - vw * s) / 2.0
    elif "xMax" in align:
        tx += width - vw * s
    if "YMid" in align:
        ty += (height - vh * s) / 2.0
    elif "YMax" in align:
        ty += height - vh * s
    return matrix(s, 0.0, 0.0, s, tx, ty)
