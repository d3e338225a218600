"""The path-data tokenizer: command letters, number runs, and errors that quote the bad token.

Owns the lexical side of SVG path data (``d``, SVG 1.1 §8.3.9): splitting the text at command
letters (:data:`SPLIT_RE`), the arity of each command (:data:`ARGS`), reading the numbers after
a command in one regular-expression match (:data:`RUN_RE`, :func:`long_run_numbers` for very
long runs) and the :class:`PathReader` cursor, which reads numbers and arc flags one at a time
and builds the :class:`~splineskin.core.errors.SvgError` naming the element, the command and
the character position. Numbers and separators follow :mod:`splineskin.core.svg.numbers`.
Every regular expression here matches without backtracking blow-up, so bad data of any length
is rejected in linear time. The commands' meaning is :mod:`splineskin.core.svg.pathdata`'s.

Example
-------
>>> rd = PathReader("M0 0 L1", "<path id='t'>")
>>> rd.pos = 1
>>> rd.numbers("M", ARGS["M"])
[0.0, 0.0]
"""
from __future__ import annotations

import math
import re

from splineskin.core.errors import SvgError
from splineskin.core.svg.numbers import COMMA_WSP, COMMA_WSP_RE, NUMBER, NUMBER_RE

#: Splits path data at its command letters (the letters kept, at the odd indices).
SPLIT_RE = re.compile(r"([MmZzLlHhVvCcSsQqTtAa])")
#: Separators only: white space with at most one comma.
SEPARATORS_RE = re.compile(COMMA_WSP)
#: str.translate table deleting the ASCII separators, and two commas within one separator
_ASCII_SEPARATORS = str.maketrans("", "", " \t\n\r\f\v,")
_TWO_COMMAS_RE = re.compile(r",\s*,")
_NUMBER_AT_RE = re.compile(COMMA_WSP + "(" + NUMBER + ")")
#: A run of numbers, each after optional separators (greedy, never backtracks).
RUN_RE = re.compile("(?:" + COMMA_WSP + NUMBER + ")+")
#: Numbers each command takes (its repeats take as many again).
ARGS = {"M": 2, "L": 2, "H": 1, "V": 1, "C": 6, "S": 4, "Q": 4, "T": 2, "A": 7, "Z": 0}
#: Argument texts longer than this are checked by :func:`long_run_numbers`.
LONG_ARGS = 4096


class PathReader:
    """Cursor over path data that reports errors with the element and the bad token."""

    def __init__(self, d: str, element: str):
        self.d = d
        self.pos = 0
        self.element = element

    def error(self, expected: str, after: str | None = None) -> SvgError:
        rest = self.d[self.pos:].strip()
        token = re.match(r",?[^\s,]*", rest).group()[:20] if rest else ""
        where = f" after {after!r}" if after else ""
        got = repr(token) if token else "the end of the data"
        return SvgError(f"bad path data in {self.element}: expected {expected}{where}, got {got} "
                        f"at character {self.pos}")

    def skip(self) -> None:
        self.pos = COMMA_WSP_RE.match(self.d, self.pos).end()

    def starts_number(self) -> bool:
        return _NUMBER_AT_RE.match(self.d, self.pos) is not None

    def _finite(self, text: str, at: int) -> float:
        v = float(text)
        if not math.isfinite(v):
            raise SvgError(f"bad path data in {self.element}: non-finite number {text!r} "
                           f"at character {at}")
        return v

    def number(self, after: str) -> float:
        m = _NUMBER_AT_RE.match(self.d, self.pos)
        if not m:
            self.skip()
            raise self.error("a number", after)
        self.pos = m.end()
        return self._finite(m.group(1), m.start(1))

    def numbers(self, cmd: str, arity: int) -> list[float]:
        """All numbers after command ``cmd`` (its implicit repeats too): a non-empty list whose
        length is a multiple of ``arity``. One regular-expression match for the whole run."""
        m = RUN_RE.match(self.d, self.pos)
        if m is None:
            self.skip()
            raise self.error("a number", cmd)
        tokens = NUMBER_RE.findall(m.group())
        try:
            values = [float(t) for t in tokens]
        except ValueError:  # pragma: no cover - the grammar only lets float literals through
            raise self.error("a number", cmd) from None
        if not all(map(math.isfinite, values)):
            for t in NUMBER_RE.finditer(self.d, m.start(), m.end()):
                self._finite(t.group(), t.start())
        self.pos = m.end()
        if len(values) % arity:
            self.skip()
            raise self.error("a number", cmd if len(values) < arity else f"{cmd} (repeated)")
        return values

    def flag(self, after: str) -> bool:
        self.skip()
        if self.pos < len(self.d) and self.d[self.pos] in "01":
            self.pos += 1
            return self.d[self.pos - 1] == "1"
        raise self.error("an arc flag 0 or 1", after)


def long_run_numbers(args: str) -> list[float] | None:
    """The numbers of a long argument text, or None when it is not numbers and
    separators only: the same language as ``RUN_RE`` (a separator cannot start a
    number, so both read the same tokens), checked on the distinct separators only."""
    tokens = NUMBER_RE.findall(args)
    # Fast check: every character outside the numbers is ASCII white space or a comma, and
    # no separator holds two commas — then every separator matches COMMA_WSP. Anything else
    # (Unicode spaces, stray text) takes the exact check on the distinct separators.
    outside = len(args) - sum(map(len, tokens))
    if outside != len(args) - len(args.translate(_ASCII_SEPARATORS)) \
            or _TWO_COMMAS_RE.search(args) is not None:
        seps = set(NUMBER_RE.split(args))
        if not all(SEPARATORS_RE.fullmatch(sep) for sep in seps):
            return None
    return [float(t) for t in tokens]
