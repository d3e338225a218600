"""SplineSkin's PySide6 editor, installed as ``splineskin.app`` (imports ``splineskin.core``;
the library never imports this package).

Entry points: :func:`splineskin.app.shell.launch.main` (the ``splineskin`` command), which opens
:func:`splineskin.app.shell.main.run_editor` or runs a headless subcommand, and
:func:`splineskin.app.shell.bench_gui.run` (``splineskin bench FILE --gui``).
"""
from __future__ import annotations

import ctypes
import sys

if __name__ != "splineskin.app":
    # as core/__init__.py: the folder imported under a second name would load every module twice
    raise ModuleNotFoundError(
        f"No module named {__name__!r}: SplineSkin's editor is imported as 'splineskin.app'",
        name=__name__)


def _make_singletons_immortal() -> None:
    """Work around a refcount bug of the PySide6 6.12 wheels on CPython < 3.12.

    Every wrapped C++ method that returns ``None`` (all ``void`` methods: ``QPainterPath.cubicTo``,
    ``QObject.setObjectName``, ``QGraphicsItem.setPos`` ...) gives back a *borrowed* reference to
    ``None``; the interpreter then drops a reference it never got, so after a few thousand calls
    ``None``'s count reaches zero and the process aborts with "Fatal Python error: none_dealloc"
    (reproduced here: 1,000 ``cubicTo`` calls lower ``sys.getrefcount(None)`` by 1,000). CPython
    3.12 made ``None`` immortal (PEP 683), which is why the wheels work there. We do by hand what
    3.12 does: give ``None`` a reference count no program can exhaust. ``None`` is never freed
    anyway, so this changes nothing else.
    """
    if sys.version_info >= (3, 12):
        return
    try:  # pyproject.toml keeps 6.12 out; this guards an environment that has it anyway
        from importlib.metadata import version

        if not version("PySide6-Essentials").startswith("6.12"):
            return
    except Exception:  # metadata missing (e.g. the full PySide6 wheel): be safe
        pass
    # True/False suffer the same from some bool-returning wrappers ("bool_dealloc" at exit).
    for singleton in (None, True, False):
        count = ctypes.c_ssize_t.from_address(id(singleton))
        if count.value < (1 << 40):
            count.value += 1 << 50


_make_singletons_immortal()
