"""``splineskin inkscape install|uninstall [--dir DIR]``: the extension in Inkscape's folder.

Writes :data:`FILES` into the user's Inkscape extensions folder (:func:`default_dir`, or DIR):
two ``.inx`` descriptions (Extensions ▸ SplineSkin ▸ Deform… and ▸ Re-apply, from the templates
beside this module) and ``splineskin_launch.py``, which Inkscape runs with its own Python and
which runs :mod:`splineskin.core.inkscape.extension` with *this* SplineSkin's Python
(``sys.executable`` at install time), so nothing is installed into Inkscape's Python.
Uninstall removes exactly those files (and nothing it did not write).
"""
from __future__ import annotations

import os
import sys
from pathlib import Path

from splineskin.core.errors import SplineSkinError
from splineskin.core.fileio import write_atomic

INX = ("splineskin_deform.inx", "splineskin_reapply.inx")
LAUNCHER = "splineskin_launch.py"
FILES = (*INX, LAUNCHER)
_TEMPLATES = {"splineskin_deform.inx": "deform.inx", "splineskin_reapply.inx": "reapply.inx"}
_MARK = "# written by `splineskin inkscape install`"

_LAUNCHER = '''#!/usr/bin/env python3
{mark}: Inkscape runs this with its own Python; it hands
# the document and Inkscape's options to SplineSkin's Python, whose output Inkscape reads.
import subprocess
import sys

PYTHON = {python!r}
if __name__ == "__main__":
    sys.exit(subprocess.call([PYTHON, "-m", "splineskin.core.inkscape.extension", *sys.argv[1:]]))
'''


def default_dir() -> Path:
    """Inkscape 1.x's user extensions folder (``$INKSCAPE_PROFILE_DIR/extensions``, else
    ``%APPDATA%\\inkscape\\extensions`` on Windows, else ``~/.config/inkscape/extensions``)."""
    if os.environ.get("INKSCAPE_PROFILE_DIR"):
        return Path(os.environ["INKSCAPE_PROFILE_DIR"]) / "extensions"
    if sys.platform == "win32" and os.environ.get("APPDATA"):
        return Path(os.environ["APPDATA"]) / "inkscape" / "extensions"
    base = os.environ.get("XDG_CONFIG_HOME") or str(Path.home() / ".config")
    return Path(base) / "inkscape" / "extensions"


def launcher_text(python: str | None = None) -> str:
    """The launcher script for the interpreter ``python`` (default: this one)."""
    return _LAUNCHER.format(mark=_MARK, python=python or sys.executable)


def install(folder=None, python: str | None = None) -> list[Path]:
    """Write :data:`FILES` into ``folder`` (default :func:`default_dir`); the paths written."""
    folder = Path(folder) if folder else default_dir()
    try:
        folder.mkdir(parents=True, exist_ok=True)
        out = []
        for name in INX:
            text = (Path(__file__).parent / _TEMPLATES[name]).read_bytes()
            write_atomic(folder / name, text)
            out.append(folder / name)
        write_atomic(folder / LAUNCHER, launcher_text(python).encode("utf-8"))
        os.chmod(folder / LAUNCHER, 0o755)
    except OSError as err:
        raise SplineSkinError(f"cannot install into {folder}: {err.strerror or err}") from None
    return [*out, folder / LAUNCHER]


def uninstall(folder=None) -> list[Path]:
    """Remove the files :func:`install` wrote from ``folder``; the paths removed. A launcher
    that this command did not write is left alone."""
    folder = Path(folder) if folder else default_dir()
    removed = []
    for name in FILES:
        p = folder / name
        if not p.is_file():
            continue
        if name == LAUNCHER and _MARK not in p.read_text("utf-8", "replace"):
            continue
        if name != LAUNCHER and b"org.splineskin." not in p.read_bytes():
            continue
        p.unlink()
        removed.append(p)
    return removed


def register(sub) -> None:
    """The ``inkscape`` subcommand of ``splineskin``."""
    p = sub.add_parser("inkscape", help="install or remove the Inkscape extension",
                       description="Write (install) or remove (uninstall) the Inkscape extension "
                       "(Extensions ▸ SplineSkin ▸ Deform… and Re-apply) in Inkscape's user "
                       f"extensions folder (default {default_dir()}).")
    p.add_argument("action", choices=("install", "uninstall"))
    p.add_argument("--dir", help="the extensions folder (default: Inkscape's user folder)")
    p.set_defaults(func=_run)


def _run(args) -> int:
    if args.action == "install":
        for path in install(args.dir):
            print(f"wrote {path}")
        print("restart Inkscape: Extensions ▸ SplineSkin")
    else:
        removed = uninstall(args.dir)
        for path in removed:
            print(f"removed {path}")
        if not removed:
            print("nothing to remove")
    return 0
