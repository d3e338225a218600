"""One hostile case and how to run it: in-process through the console entry, or in a
subprocess under a time and memory limit.

A :class:`Case` is a set of input files (bytes, written into a fresh folder), a command line
(``{d}`` stands for that folder) and what must happen: ``"error"`` (exit code 2, exactly one
``splineskin: error:`` line, containing each of ``says``) or ``"ok"`` (exit code 0). Either
way: no traceback, every input file byte-identical afterwards, on an error no new file, and
every SVG written readable by an independent reader (libxml2 through lxml, with its default
limits: no attribute of 10 MB or more); a case's own ``check`` can look at what was written.
:func:`run_case` returns an :class:`Outcome`; :func:`problems` lists what went wrong with it,
:func:`failures` sorts it into the columns of the suite's table.
"""
from __future__ import annotations

import contextlib
import io
import os
import resource
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

#: Memory cap of a subprocess case (address space, bytes).
MEMORY_LIMIT = 3 * 2**30
#: Wall-clock limit of a subprocess case (s).
TIME_LIMIT = 60.0

_ENTRY = ("import sys; from splineskin.app.shell.launch import main; "
          "sys.exit(main(sys.argv[1:]))")


@dataclass
class Case:
    """A hostile input and its expected outcome (see the module docstring)."""

    cls: str
    name: str
    files: dict
    argv: list
    expect: str = "error"
    says: tuple = ()
    subprocess: bool = False
    setup: Callable | None = None    # setup(folder) after the files are written
    keep: tuple = ()                 # files the command may legitimately change (none so far)
    check: Callable | None = None    # check(folder) -> problems with what was written
    memory: int = 0                  # a subprocess case's own memory cap (default MEMORY_LIMIT)

    @property
    def id(self) -> str:
        return f"{self.cls}:{self.name}"


@dataclass
class Outcome:
    rc: int | None
    out: str
    err: str
    seconds: float
    traceback: str = ""
    timed_out: bool = False
    changed: list = field(default_factory=list)   # input files not byte-identical afterwards
    new_files: list = field(default_factory=list)
    unreadable: list = field(default_factory=list)  # SVGs written that libxml2 refuses
    checked: list = field(default_factory=list)     # what the case's own check found

    @property
    def error_lines(self) -> list[str]:
        return [ln for ln in self.err.splitlines() if ln.startswith("splineskin: error:")]


def _limit_memory(limit: int = MEMORY_LIMIT):
    def preexec() -> None:  # pragma: no cover - runs in the child
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    return preexec


def _in_process(argv: list[str]) -> tuple[int | None, str, str, str]:
    from splineskin.app.shell.launch import main

    out, err = io.StringIO(), io.StringIO()
    tb = ""
    rc = None
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = main(argv)
        except SystemExit as exc:
            rc = exc.code if isinstance(exc.code, int) else 1
        except BaseException as exc:  # noqa: BLE001 - recorded as the failure it is
            import traceback
            tb = "".join(traceback.format_exception(exc))
    return rc, out.getvalue(), err.getvalue(), tb


def _in_subprocess(argv: list[str], folder: Path,
                   memory: int = MEMORY_LIMIT) -> tuple[int | None, str, str, bool]:
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", QT_QPA_PLATFORM="offscreen")
    try:
        p = subprocess.run([sys.executable, "-c", _ENTRY, *argv], cwd=folder, env=env,
                           capture_output=True, text=True, timeout=TIME_LIMIT,
                           preexec_fn=_limit_memory(memory))
    except subprocess.TimeoutExpired as exc:
        return None, _text(exc.stdout), _text(exc.stderr), True
    return p.returncode, p.stdout, p.stderr, False


def _text(b) -> str:
    if b is None:
        return ""
    return b.decode("utf-8", "replace") if isinstance(b, bytes) else b


def run_case(case: Case, folder: Path) -> Outcome:
    """Write ``case``'s files into ``folder``, run its command, compare the files."""
    folder.mkdir(parents=True, exist_ok=True)
    for name, data in case.files.items():
        p = folder / name
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_bytes(data)
    if case.setup is not None:
        case.setup(folder)
    before = {str(p.relative_to(folder)): _read(p) for p in folder.rglob("*") if p.is_file()}
    argv = [a.format(d=folder) for a in case.argv]
    t0 = time.perf_counter()
    if case.subprocess:
        rc, out, err, timed_out = _in_subprocess(argv, folder, case.memory or MEMORY_LIMIT)
        tb = err if "Traceback (most recent call last)" in err else ""
    else:
        rc, out, err, tb = _in_process(argv)
        timed_out = False
        if "Traceback (most recent call last)" in err:
            tb = err
    seconds = time.perf_counter() - t0
    after = {str(p.relative_to(folder)): p for p in folder.rglob("*") if p.is_file()}
    changed = [n for n, data in before.items()
               if n not in case.keep and (n not in after or _read(after[n]) != data)]
    new = sorted(n for n in after if n not in before)
    written = [n for n in new + changed if n in after and n.endswith((".svg", ".svgz"))]
    unreadable = [f"{n}: {why}" for n in written if (why := unreadable_svg(after[n]))]
    checked = list(case.check(folder)) if case.check is not None and rc == 0 else []
    return Outcome(rc, out, err, seconds, tb, timed_out, changed, new, unreadable, checked)


def unreadable_svg(path: Path) -> str:
    """Why libxml2 (lxml with its default limits, entities off) cannot read the SVG at
    ``path``, or "" when it can."""
    from lxml import etree
    try:
        etree.parse(str(path), etree.XMLParser(resolve_entities=False, no_network=True))
    except etree.XMLSyntaxError as exc:
        return str(exc)[:300]
    return ""


def _read(p: Path) -> bytes | None:
    try:
        return p.read_bytes()
    except PermissionError:
        return None


def problems(case: Case, o: Outcome) -> list[str]:
    """What ``o`` got wrong for ``case`` (empty: it behaved)."""
    bad = []
    if o.timed_out:
        bad.append(f"hang: no exit within {TIME_LIMIT:g} s")
    if o.traceback:
        bad.append("traceback:\n" + o.traceback[-3000:])
    if o.changed:
        bad.append(f"inputs changed or lost: {o.changed}")
    if case.expect == "error":
        if o.rc != 2:
            bad.append(f"exit code {o.rc}, expected 2")
        lines = o.error_lines
        if len(lines) != 1:
            bad.append(f"{len(lines)} 'splineskin: error:' lines, expected 1; stderr: {o.err!r}")
        else:
            other = [ln for ln in o.err.splitlines()
                     if ln.strip() and not ln.startswith("splineskin: ")]
            if other:
                bad.append(f"stderr has more than the error line: {other[:5]}")
            for s in case.says:
                if s.lower() not in lines[0].lower():
                    bad.append(f"the error does not say {s!r}: {lines[0]!r}")
        if o.new_files:
            bad.append(f"files written despite the error: {o.new_files}")
    else:
        if o.rc != 0:
            bad.append(f"exit code {o.rc}, expected 0; stderr: {o.err[-800:]!r}")
    if o.rc is not None and o.rc < 0:
        bad.append(f"killed by signal {-o.rc} (memory limit?)")
    if o.unreadable:
        bad.append(f"unreadable output (libxml2): {o.unreadable}")
    bad.extend(o.checked)
    return bad


#: The failure columns of the suite's table, in order.
FAILURES = ("traceback", "hang", "memory", "lost input", "unreadable output")


def failures(case: Case, o: Outcome) -> set[str]:
    """Which of :data:`FAILURES` ``o`` shows (a memory failure is a MemoryError or a child
    killed by a signal, as the address-space limit does)."""
    out = set()
    if o.traceback:
        out.add("memory" if "MemoryError" in o.traceback else "traceback")
    if o.timed_out:
        out.add("hang")
    if o.rc is not None and o.rc < 0:
        out.add("memory")
    if o.changed:
        out.add("lost input")
    if o.unreadable:
        out.add("unreadable output")
    return out


def outcome_class(case: Case, o: Outcome) -> str:
    """"clear error" / "ok" / "other" for the table of the suite."""
    if problems(case, o):
        return "other"
    return "clear error" if case.expect == "error" else "ok"
