"""The ``splineskin`` console entry: the editor, or a headless subcommand of ``splineskin.core.cli``.

``splineskin``                  opens the editor (with a bundled sample)
``splineskin FILE.svg``         opens the editor on FILE (``--screenshot OUT.png`` renders and exits)
``splineskin info|deform|bench|deform3d|bench3d ...``  headless subcommands (no Qt import)

This module lives in ``app`` so that the library never imports the editor: core's CLI knows
only the headless subcommands, and Qt is imported only on the editor's path.
"""
from __future__ import annotations

import argparse
import sys

from splineskin.app.shell.main import parse_size, run_editor  # no Qt at import: Qt loads in run_editor
from splineskin.core.cli.main import (SUBCOMMANDS, Parser, build_parser, main as headless_main,
                                      run_reporting)


def _size(text: str) -> str:
    """``--size``: checked while parsing, so a bad value is an argparse error (exit 2)."""
    try:
        parse_size(text)
    except ValueError as err:
        raise argparse.ArgumentTypeError(str(err)) from None
    return text


def _editor_parser() -> argparse.ArgumentParser:
    parser = Parser(
        prog="splineskin",
        description="Open the SplineSkin editor. Headless subcommands: " + ", ".join(SUBCOMMANDS)
        + " (see `splineskin COMMAND --help`).",
    )
    parser.add_argument("file", nargs="?", help="SVG file (or a *.skin.json rig) to open")
    parser.add_argument("--rig", help="rig (*.skin.json or reference *-deformation.json) to load")
    parser.add_argument("--screenshot", metavar="OUT.png",
                        help="open offscreen, fit the drawing, save a screenshot of the window, exit")
    parser.add_argument("--size", default="1280x800", type=_size,
                        help="window size for --screenshot (WxH)")
    return parser


def _bench_gui(args) -> int:
    # Lazy on purpose: bench_gui imports Qt at its top, and the headless path must not load it.
    from splineskin.app.shell.bench_gui import run

    return run(args)


def _editor(args) -> int:
    return run_editor(file=args.file, rig=args.rig, screenshot=args.screenshot, size=args.size)


def main(argv: list[str] | None = None) -> int:
    """Run ``splineskin`` with ``argv`` (default ``sys.argv[1:]``) and return the exit code."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] == "bench" and "--gui" in argv:
        # ``splineskin bench FILE --gui``: core's bench arguments, timed in the real editor.
        return run_reporting(_bench_gui, build_parser().parse_args(argv))
    if "--inkscape-apply" in argv:   # Extensions ▸ SplineSkin ▸ Deform… (app/shell/inkscape.py)
        from splineskin.app.shell import inkscape
        return run_reporting(inkscape.main, argv, capture_warnings=False)
    if argv and (argv[0] in SUBCOMMANDS or argv[0] in ("-h", "--help")):
        return headless_main(argv)
    return run_reporting(_editor, _editor_parser().parse_args(argv), capture_warnings=False)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
