"""SVG numbers, number lists and lengths: the one grammar every SVG reader here uses.

- A *number* is SVG 1.1's ``number`` token (§4.2, the path-data grammar of §8.3.9):
  ``[+-]? (digits [. digits?] | . digits) ([eE] [+-]? digits)?``. Tokens may abut where the
  grammar is unambiguous: ``1-2`` is two numbers, ``.5.5`` is ``0.5 0.5``, ``1e`` is the
  number ``1`` followed by a stray ``e``. ``inf``, ``nan`` and ``1_000`` are not numbers.
- Numbers in a list are separated by *comma-wsp*: white space, at most one comma, white space
  (SVG 1.1 §4.2 and the ``points``, ``viewBox`` and ``transform`` grammars).
- A *length* is a number with an optional unit (§7.10): the absolute units convert at CSS's
  96 px per inch (``in`` 96, ``cm`` 96/2.54, ``mm`` 96/25.4, ``pt`` 96/72, ``pc`` 16); ``em``
  and ``ex`` use CSS's initial font size ``medium`` = 16 px (ex = em/2, the fallback CSS
  allows when the font has no x-height); ``%`` is relative to a reference length the caller
  passes (a viewport side, its normalised diagonal, or 1 for gradient fractions).

Example
-------
>>> scan_numbers("10,20 -.5e-3-1")
([10.0, 20.0, -0.0005, -1.0], None)
>>> scan_numbers("1 2 x 3")
([1.0, 2.0], 'x')
>>> parse_length("2in"), parse_length("50%", percent_of=40.0), parse_length("2 parsecs")
(192.0, 20.0, None)
>>> format_number(0.1 + 0.2), format_number(-0.0), format_number(1.5e-12)
('0.3', '0', '1.5e-12')
"""
from __future__ import annotations

import math
import re

import numpy as np

#: The SVG number token as a regular expression source (no groups).
NUMBER = r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?"
NUMBER_RE = re.compile(NUMBER)
#: comma-wsp between two numbers: white space, at most one comma, white space. Written so that
#: a string splits into separators one way only (no backtracking blow-up on bad input).
COMMA_WSP = r"\s*(?:,\s*)?"
COMMA_WSP_RE = re.compile(COMMA_WSP)
_WS_RE = re.compile(r"\s*")

#: User units (px) per unit; ``""`` is a plain number. ``%`` is handled by the caller's reference.
UNITS = {"": 1.0, "px": 1.0, "in": 96.0, "cm": 96.0 / 2.54, "mm": 96.0 / 25.4,
         "pt": 96.0 / 72.0, "pc": 16.0, "em": 16.0, "ex": 8.0}
_UNIT_RE = re.compile(r"\s*(" + "|".join(u for u in UNITS if u) + r"|%)?\s*")


def scan_numbers(text: str | None) -> tuple[list[float], str | None]:
    """The numbers of a comma-wsp separated list, and the first bad token (``None`` if none).

    Reading stops at the first text that is not a number; the values read before it are
    returned with that token (up to the next white space, at most 20 characters). Values may be
    infinite when a literal overflows (``1e999``); callers that need finite numbers check.
    Cost: one regular-expression match per number.
    """
    values: list[float] = []
    if not text:
        return values, None
    pos = _WS_RE.match(text, 0).end()
    end = len(text)
    while pos < end:
        m = NUMBER_RE.match(text, pos)
        if m is None:
            return values, re.match(r"\S*", text[pos:]).group()[:20]
        values.append(float(m.group()))
        pos = COMMA_WSP_RE.match(text, m.end()).end()
    return values, None


def parse_length(text: str | None, *, percent_of: float | None = None) -> float | None:
    """An SVG length in user units, or ``None`` when ``text`` is not a length.

    Parameters
    ----------
    text : str or None
        A number with an optional unit from :data:`UNITS` or ``%`` (``"2mm"``, ``" 1.5 px "``).
    percent_of : float, optional
        What 100% is; without it a percentage is not a length (``None``).

    Returns
    -------
    float or None
        The length in px (may be infinite when the literal overflows); ``None`` for a missing,
        blank or malformed value or an unknown unit.
    """
    if text is None:
        return None
    # match, then fullmatch of the rest: linear time whatever the input
    m = NUMBER_RE.match(text, _WS_RE.match(text).end())
    u = _UNIT_RE.fullmatch(text, m.end()) if m else None
    if u is None:
        return None
    value, unit = float(m.group()), u.group(1) or ""
    if unit == "%":
        return None if percent_of is None else value * percent_of / 100.0
    return value * UNITS[unit]


def format_numbers(values, digits: int = 10) -> list[str]:
    """:func:`format_number` of each of ``values`` (any shape, read flat), in one pass: path
    data of a big drawing has millions of numbers (100k curves: 800k, 1.5 s one by one).
    ``%g`` already writes what :func:`format_number` keeps for all but exponents and ``-0``,
    which go through it. ``ValueError`` for NaN or infinity, as there."""
    v = np.asarray(values, dtype=np.float64).reshape(-1)
    if not np.isfinite(v).all():
        bad = v[~np.isfinite(v)][0]
        raise ValueError(f"cannot write a non-finite number, got {bad!r}")
    vals = v.tolist()
    if not vals:
        return []
    # one %-formatting of all of them (a C loop), split at the spaces it put between them
    text = " ".join([f"%.{digits}g"] * len(vals)) % tuple(vals)
    out = text.split(" ")
    if "e" in text or "-0" in out:
        out = [s if "e" not in s and s != "-0" else format_number(x, digits)
               for s, x in zip(out, vals)]
    return out


def format_number(v: float, digits: int = 10) -> str:
    """Shortest SVG number text for ``v`` with up to ``digits`` significant digits.

    Trailing zeros are stripped and ``-0`` is written ``0``; exponents use SVG's ``e``
    syntax, which every SVG parser accepts. ``ValueError`` for NaN or infinity (a bug of the
    caller: there is no SVG text for them).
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
