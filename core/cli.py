"""The ``splineskin`` command line.

``splineskin``                  opens the editor (with a bundled sample)
``splineskin FILE.svg``         opens the editor on FILE (``--screenshot OUT.png`` renders and exits)
``splineskin info|deform|bench|deform3d|bench3d ...``  headless subcommands (no Qt import)

Domain errors (``core.errors.SplineSkinError``) are printed as one line ``splineskin: error: ...``
and the process exits with code 2; nothing prints a traceback for bad input.
"""
from __future__ import annotations

import argparse
import sys
import warnings

from core.errors import SplineSkinError

SUBCOMMANDS = ("info", "deform", "bench", "deform3d", "bench3d")


def _build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="splineskin",
        description="Deform SVG art by skinning cubic Bezier splines (Liu, Jacobson, Gingold 2014).",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    # Each concept registers its own subcommands; the modules are imported here so that a
    # bare `splineskin --help` lists them all.
    from core import cli_svg, cli_skin, cli3d

    cli_svg.register(sub)
    cli_skin.register(sub)
    cli3d.register(sub)
    return parser


def _editor_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="splineskin",
        description="Open the SplineSkin editor. Headless subcommands: " + ", ".join(SUBCOMMANDS)
        + " (see `splineskin COMMAND --help`).",
    )
    parser.add_argument("file", nargs="?", help="SVG file (or a *.skin.json rig) to open")
    parser.add_argument("--rig", help="rig (*.skin.json or reference *-deformation.json) to load")
    parser.add_argument("--screenshot", metavar="OUT.png",
                        help="open offscreen, fit the drawing, save a screenshot of the window, exit")
    parser.add_argument("--size", default="1280x800", help="window size for --screenshot (WxH)")
    return parser


def _run_editor(argv: list[str]) -> int:
    args = _editor_parser().parse_args(argv)
    from app.main import run_editor  # Qt is imported only on this path

    return run_editor(file=args.file, rig=args.rig, screenshot=args.screenshot, size=args.size)


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        if not argv or (argv[0] not in SUBCOMMANDS and argv[0] not in ("-h", "--help")):
            return _run_editor(argv)
        parser = _build_parser()
        args = parser.parse_args(argv)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            rc = args.func(args)
        for w in caught:
            print(f"splineskin: warning: {w.message}", file=sys.stderr)
        return int(rc or 0)
    except SplineSkinError as err:
        print(f"splineskin: error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("splineskin: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
