"""The headless ``splineskin`` subcommands: info, deform, bench, animate, deform3d, bench3d,
inkscape.

The console entry (``splineskin.app.shell.launch``) hands these to :func:`main` and opens the editor
for anything else. Domain errors (:class:`~splineskin.core.errors.SplineSkinError`) are printed
as one line ``splineskin: error: ...`` and the process exits with code 2; nothing prints a
traceback for bad input.
"""
from __future__ import annotations

import argparse
import sys
import warnings

from splineskin.core.cli import animate, info, skin, surface
from splineskin.core.errors import SplineSkinError, SplineSkinWarning
from splineskin.core.inkscape import install as inkscape

SUBCOMMANDS = ("info", "deform", "bench", "animate", "deform3d", "bench3d", "inkscape")


class Parser(argparse.ArgumentParser):
    """An argument parser whose own errors are one line ``splineskin: error: ...`` and exit
    code 2, like every other bad input (no usage block; ``--help`` still prints it)."""

    def error(self, message: str):
        sub = self.prog.split(" ", 1)[1] + ": " if " " in self.prog else ""
        print(f"splineskin: error: {sub}{message}", file=sys.stderr)
        raise SystemExit(2)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every headless subcommand (each concept registers its own)."""
    parser = Parser(
        prog="splineskin",
        description="Deform SVG art by skinning cubic Bezier splines (Liu, Jacobson, Gingold "
        "2014). Without a subcommand, `splineskin [FILE]` opens the editor.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    info.register(sub)
    skin.register(sub)
    animate.register(sub)
    surface.register(sub)
    inkscape.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run one headless subcommand with ``argv`` (default ``sys.argv[1:]``); the exit code."""
    argv = list(sys.argv[1:] if argv is None else argv)
    args = build_parser().parse_args(argv)
    if getattr(args, "func", None) is None:
        build_parser().print_help()
        return 2
    return run_reporting(args.func, args)


def run_reporting(fn, *args, capture_warnings: bool = True) -> int:
    """``fn(*args)`` as a command, returning its exit code: a domain error becomes one line
    ``splineskin: error: ...`` and exit code 2, Ctrl-C exit code 130; with
    ``capture_warnings`` the warnings are printed after it as ``splineskin: warning: ...``.
    The console entry runs the editor through it too (without capturing warnings)."""
    try:
        if not capture_warnings:
            return int(fn(*args) or 0)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            rc = fn(*args)
        for w in caught:
            print(f"splineskin: warning: {w.message}", file=sys.stderr)
        return int(rc or 0)
    except SplineSkinError as err:
        _quiet_abandoned_work()
        print(f"splineskin: error: {err}", file=sys.stderr)
        return 2
    except OSError as err:   # a file the command was told to read or write
        _quiet_abandoned_work()
        name = f"{err.filename}: " if err.filename else ""
        print(f"splineskin: error: {name}{err.strerror or err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("splineskin: interrupted", file=sys.stderr)
        return 130


def _quiet_abandoned_work() -> None:
    """After an error the command's one line is all it says: work a helper thread still runs
    for it (a build's weight-free half, :func:`splineskin.core.parallel.side_thread`) finishes
    unheard, instead of printing its warnings raw after the error (seen in bench/fuzz.py)."""
    warnings.filterwarnings("ignore", category=SplineSkinWarning)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
