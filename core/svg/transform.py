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
from splineskin.core.geometry.affine import (IDENTITY, compose, matrix, rotate, scale,
                                             skew_x, skew_y, translate)

# --- the SVG transform attribute --------------------------------------------------------

_NUMBER = r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?"
_FUNC_RE = re.compile(r"\s*,?\s*([A-Za-z]+)\s*\(([^()]*)\)\s*")
_NUM_RE = re.compile(_NUMBER)
# SVG function names are case-sensitive.
_ARG_COUNTS = {"matrix": (6,), "translate": (1, 2), "scale": (1, 2), "rotate": (1, 3),
               "skewX": (1,), "skewY": (1,)}
_SEP_RE = re.compile(r"\s*,?\s*")


def _parse_args(name: str, body: str, text: str) -> list[float]:
    args = []
    pos = 0
    body_stripped = body.strip()
    while pos < len(body_stripped):
        m = _NUM_RE.match(body_stripped, pos)
        if not m:
            bad = body_stripped[pos:].split()[0] if body_stripped[pos:].split() else body_stripped[pos:]
            raise SvgError(f"bad transform {text!r}: expected a number in {name}(), got {bad!r}")
        args.append(float(m.group()))
        pos = m.end()
        pos = _SEP_RE.match(body_stripped, pos).end()
    return args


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
    while pos < len(text):
        if not text[pos:].strip():
            break
        m = _FUNC_RE.match(text, pos)
        if not m:
            raise SvgError(f"bad transform {text!r}: cannot parse {text[pos:].strip()[:30]!r}")
        key = name = m.group(1)
        if key not in _ARG_COUNTS:
            raise SvgError(f"bad transform {text!r}: unknown function {name!r}")
        args = _parse_args(name, m.group(2), text)
        if len(args) not in _ARG_COUNTS[key]:
            raise SvgError(f"bad transform {text!r}: {name}() takes "
                           f"{' or '.join(map(str, _ARG_COUNTS[key]))} numbers, got {len(args)}")
        if not all(math.isfinite(a) for a in args):
            raise SvgError(f"bad transform {text!r}: non-finite number in {name}()")
        if key == "matrix":
            step = matrix(*args)
        elif key == "translate":
            step = translate(*args)
        elif key == "scale":
            step = scale(*args)
        elif key == "rotate":
            step = rotate(*args)
        elif key == "skewX":
            step = skew_x(*args)
        else:
            step = skew_y(*args)
        T = compose(T, step)
        pos = m.end()
    return T


def to_svg(T: np.ndarray, digits: int = 10) -> str:
    """Format ``T`` (2,3) as an SVG ``matrix(a b c d e f)`` string."""
    T = np.asarray(T, dtype=np.float64)
    vals = (T[0, 0], T[1, 0], T[0, 1], T[1, 1], T[0, 2], T[1, 2])
    return "matrix(" + " ".join(format_number(v, digits) for v in vals) + ")"


def format_number(v: float, digits: int = 10) -> str:
    """Shortest SVG number text for ``v`` with up to ``digits`` significant digits.

    Trailing zeros are stripped and ``-0`` is written ``0``; exponents use SVG's ``e``
    syntax, which every SVG parser accepts.
    """
    if not math.isfinite(v):
        raise ValueError(f"cannot write a non-finite number, got {v!r}")
    s = f"{v:.{digits}g}"
    if "e" in s:
        mant, exp = s.split("e")
        if "." in mant:
            mant = mant.rstrip("0").rstrip(".")
        s = f"{mant}e{int(exp)}"
    elif "." in s:
        s = s.rstrip("0").rstrip(".")
    if s in ("-0", ""):
        s = "0"
    return s


# --- viewBox ----------------------------------------------------------------------------

def parse_viewbox(text: str | None) -> tuple[float, float, float, float] | None:
    """``viewBox="minx miny w h"`` → 4 floats, or ``None`` when absent/invalid (as renderers do)."""
    if text is None:
        return None
    parts = [p for p in re.split(r"[\s,]+", text.strip()) if p]
    if len(parts) != 4:
        return None
    try:
        vals = tuple(float(p) for p in parts)
    except ValueError:
        return None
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
