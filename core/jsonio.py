"""Reading JSON files of any origin safely: the one place both rig formats decode and parse.

:func:`read_text` reads a file as text: UTF-8 (a byte-order mark is dropped), or UTF-16/UTF-32
when a byte-order mark says so; anything else is refused, as is a folder or a file over the
size limit. :func:`loads` parses JSON text; nesting beyond :data:`MAX_NESTING`, integers
longer than :data:`MAX_INT_DIGITS` digits and ``NaN``/``Infinity`` literals are refused with
the caller's error type instead of a RecursionError or ValueError.

Example
-------
>>> loads('{"a": [1, 2.5]}', "rig", ValueError)
{'a': [1, 2.5]}
>>> loads('[' * 200 + ']' * 200, "rig", ValueError)
Traceback (most recent call last):
ValueError: rig: JSON nested more than 64 deep
"""
from __future__ import annotations

import codecs
import json
import re
from pathlib import Path

#: Deepest nesting of arrays and objects accepted (a rig needs 4).
MAX_NESTING = 64
#: Longest integer literal accepted, in digits (a rig needs under 20).
MAX_INT_DIGITS = 100

_BOMS = ((codecs.BOM_UTF32_LE, "utf-32"), (codecs.BOM_UTF32_BE, "utf-32"),
         (codecs.BOM_UTF8, "utf-8-sig"), (codecs.BOM_UTF16_LE, "utf-16"),
         (codecs.BOM_UTF16_BE, "utf-16"))
_LONG_INT = re.compile(r"\d{%d,}" % (MAX_INT_DIGITS + 1))


def decode(data: bytes, where: str, error: type[Exception]) -> str:
    """``data`` as text: by its byte-order mark, else strict UTF-8; ``error`` otherwise."""
    encoding = next((enc for bom, enc in _BOMS if data.startswith(bom)), "utf-8")
    try:
        return data.decode(encoding)
    except UnicodeDecodeError as err:
        raise error(f"{where}: not UTF-8 text (byte {err.start} is 0x{data[err.start]:02x}; "
                    "save the file as UTF-8)") from None


def read_text(path, max_bytes: int, error: type[Exception], what: str = "rig") -> str:
    """The text of file ``path`` (see :func:`decode`); ``error`` for a missing file, a folder,
    an unreadable or oversized file."""
    p = Path(path)
    try:
        if p.is_dir():
            raise error(f"{p}: is a folder, not a {what} file")
        size = p.stat().st_size
        if size > max_bytes:
            raise error(f"{p}: {what} files are limited to {max_bytes // 2**20} MiB "
                        f"({size} bytes)")
        data = p.read_bytes()
    except FileNotFoundError:
        raise error(f"{p}: no such {what} file") from None
    except OSError as err:
        raise error(f"{p}: cannot read the {what} ({err.strerror or err})") from None
    return decode(data, str(p), error)


def _depth_ok(text: str) -> bool:
    """Whether brackets outside strings nest at most :data:`MAX_NESTING` deep (a fast scan)."""
    if text.count("[") + text.count("{") <= MAX_NESTING:
        return True
    depth = 0
    for tok in re.finditer(r'"(?:[^"\\]|\\.)*"|[\[\]{}]', text):
        c = tok.group()
        if c in "[{":
            depth += 1
            if depth > MAX_NESTING:
                return False
        elif c in "]}":
            depth -= 1
    return True


def _constant(name: str):
    raise ValueError(f"{name} is not a finite JSON number")


def loads(text: str, where: str, error: type[Exception]):
    """Parse JSON ``text``; ``error`` (naming ``where``) when it is not JSON or beyond the
    limits of this module."""
    if not _depth_ok(text):
        raise error(f"{where}: JSON nested more than {MAX_NESTING} deep")
    if _LONG_INT.search(text):
        for m in re.finditer(r'"(?:[^"\\]|\\.)*"|\d+', text):
            if m.group()[0] != '"' and len(m.group()) > MAX_INT_DIGITS:
                raise error(f"{where}: a number with {len(m.group())} digits (the limit is "
                            f"{MAX_INT_DIGITS})")
    try:
        return json.loads(text, parse_constant=_constant)
    except json.JSONDecodeError as err:
        raise error(f"{where}: not JSON ({err.msg} at line {err.lineno} column "
                    f"{err.colno})") from None
    except (ValueError, RecursionError) as err:
        raise error(f"{where}: not JSON ({err})") from None
