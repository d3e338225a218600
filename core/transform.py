"""2D affine transforms as (2,3) arrays and the SVG ``transform`` / ``viewBox`` grammars.

A transform ``T`` (2,3) float64 is the SVG matrix ``[a c e; b d f]``, acting as
``x' = a x + c y + e``, ``y' = b x + d y + f`` (the same layout as ``core.bezier.apply_affine``
and the rig's handle transforms). ``compose(A, B)`` applies ``B`` first, like SVG's
``transform="A B"``.

Example
-------
>>> T = parse_transform("translate(10 0) scale(2)")
>>> apply(T, [[1.0, 1.0]]).tolist()
[[12.0, 2.0]]
"""
from __future__ import annotations

import math
import re

import numpy as np

from core.errors import SvgError

IDENTITY = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])


def matrix(a: float, b: float, c: float, d: float, e: float, f: float) -> np.ndarray:
    """The (2,3) transform of SVG ``matrix(a b c d e f)``."""
    return np.array([[a, c, e], [b, d, f]], dtype=np.float64)


def translate(tx: float, ty: float = 0.0) -> np.ndarray:
    """(2,3) translation by (tx, ty)."""
    return matrix(1.0, 0.0, 0.0, 1.0, tx, ty)


def scale(sx: float, sy: float | None = None) -> np.ndarray:
    """(2,3) scaling; ``sy`` defaults to ``sx`` as in SVG."""
    return matrix(sx, 0.0, 0.0, sx if sy is None else sy, 0.0, 0.0)


def rotate(degrees: float, cx: float = 0.0, cy: float = 0.0) -> np.ndarray:
    """(2,3) rotation by ``degrees`` (clockwise on screen, SVG's y-down sense) about (cx, cy)."""
    r = math.radians(degrees)
    c, s = math.cos(r), math.sin(r)
    R = matrix(c, s, -s, c, 0.0, 0.0)
    if cx == 0.0 and cy == 0.0:
        return R
    return compose(translate(cx, cy), compose(R, translate(-cx, -cy)))


def skew_x(degrees: float) -> np.ndarray:
    """(2,3) SVG ``skewX(degrees)``."""
    return matrix(1.0, 0.0, math.tan(math.radians(degrees)), 1.0, 0.0, 0.0)


def skew_y(degrees: float) -> np.ndarray:
    """(2,3) SVG ``skewY(degrees)``."""
    return matrix(1.0, math.tan(math.radians(degrees)), 0.0, 1.0, 0.0, 0.0)


def compose(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """``A ∘ B`` (2,3): apply ``B`` first, then ``A``."""
    A = np.asarray(A, dtype=np.float64)
    B = np.asarray(B, dtype=np.float64)
    if A.shape != (2, 3) or B.shape != (2, 3):
        raise ValueError(f"transforms must be (2,3), got {A.shape} and {B.shape}")
    out = np.empty((2, 3))
    out[:, :2] = A[:, :2] @ B[:, :2]
    out[:, 2] = A[:, :2] @ B[:, 2] + A[:, 2]
    return out


def determinant(T: np.ndarray) -> float:
    """Determinant of the linear part of ``T`` (2,3)."""
    T = np.asarray(T, dtype=np.float64)
    with np.errstate(over="ignore"):
        return float(T[0, 0] * T[1, 1] - T[0, 1] * T[1, 0])


def is_singular(T: np.ndarray) -> bool:
    """True when ``T`` (2,3) cannot be inverted reliably (|det| tiny relative to its entries)."""
    T = np.asarray(T, dtype=np.float64)
    size = float(np.abs(T[:, :2]).max())
    if size == 0.0 or not math.isfinite(size):
        return size == 0.0
    return abs(determinant(T[:, :2] / size)) <= 1e-12  # scale-free: no overflow


def invert(T: np.ndarray) -> np.ndarray:
    """Inverse of ``T`` (2,3) → (2,3); ``ValueError`` when it is singular."""
    T = np.asarray(T, dtype=np.float64)
    if T.shape != (2, 3):
        raise ValueError(f"transform must be (2,3), got {T.shape}")
    if is_singular(T):
        raise ValueError(f"transform {T.tolist()} is singular (det={determinant(T):g})")
    L = np.linalg.inv(T[:, :2])
    return np.concatenate([L, -(L @ T[:, 2])[:, None]], axis=1)


def apply(T: np.ndarray, pts) -> np.ndarray:
    """Apply ``T`` (2,3) to points (...,2) → (...,2)."""
    T = np.asarray(T, dtype=np.float64)
    pts = np.asarray(pts, dtype=np.float64)
    return pts @ T[:, :2].T + T[:, 2]


def max_scale(T: np.ndarray) -> float:
    """Largest singular value of the linear part of ``T`` (how much it can stretch a length)."""
    return float(np.linalg.norm(np.asarray(T, dtype=np.float64)[:, :2], 2))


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
