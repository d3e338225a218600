"""`core` never imports Qt: checked in a fresh interpreter over every core module present."""
from __future__ import annotations

import pkgutil
import subprocess
import sys
from pathlib import Path

import core

ROOT = Path(__file__).resolve().parents[2]


def test_core_modules_do_not_import_pyside6():
    names = sorted(m.name for m in pkgutil.iter_modules(core.__path__) if m.name != "__main__")
    assert {"svgdoc", "svgpath", "transform", "svgstyle", "fileio", "cli", "cli_svg"} <= set(names)
    code = (
        "import importlib, sys\n"
        "import core\n"
        f"for name in {names!r}:\n"
        "    importlib.import_module('core.' + name)\n"
        "qt = sorted(m for m in sys.modules if m.split('.')[0] in ('PySide6', 'shiboken6', 'PyQt5', 'PyQt6'))\n"
        "print(','.join(qt))\n"
    )
    res = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True,
                         timeout=120)
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip() == "", f"Qt modules imported by core: {res.stdout.strip()}"
