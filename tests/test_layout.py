"""The rooms of the code: size limits, no mixins, and the editor's packages in layers.

Read from the AST (nothing imported), function bodies included, like ``test_imports.py``:
- no module of ``core/`` or ``app/`` over 500 lines, no function over 80 (STYLE.md: split a
  module at ~500 lines, a function at ~80);
- no class is, or derives from, a ``*Mixin`` (composition: every piece of state has one owner);
- ``app/`` has its packages by concept, the model imports no widget and no other room of the
  editor, and the canvas and the panels never import each other.
"""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

from tests.test_imports import MODULES, ROOT, _imports

MAX_MODULE_LINES = 500
MAX_FUNCTION_LINES = 80
APP = "splineskin.app"
#: the rooms the model must not reach (it emits signals; these mirror it)
VIEW_ROOMS = ("canvas", "drag", "graphics", "animation", "panels", "shell")
#: Qt's widget modules (QtGui stays allowed: QUndoCommand lives there in Qt 6)
WIDGET_MODULES = ("PySide6.QtWidgets", "PySide6.QtSvgWidgets", "PySide6.QtOpenGLWidgets")


def _tree(path: Path) -> ast.Module:
    return ast.parse(path.read_text(encoding="utf-8"), str(path))


def _room(name: str) -> str | None:
    """``splineskin.app.canvas.items`` → ``canvas``; top-level app modules have no room."""
    parts = name.split(".")
    return parts[2] if name.startswith(APP + ".") and len(parts) > 3 else None


def test_no_module_over_the_limit():
    long = [f"{p.relative_to(ROOT)}: {n} lines" for p in MODULES.values()
            if (n := len(p.read_text(encoding="utf-8").splitlines())) > MAX_MODULE_LINES]
    assert not long, f"modules over {MAX_MODULE_LINES} lines:\n" + "\n".join(long)


def test_no_function_over_the_limit():
    long = []
    for path in MODULES.values():
        for node in ast.walk(_tree(path)):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                n = node.end_lineno - node.lineno + 1
                if n > MAX_FUNCTION_LINES:
                    long.append(f"{path.relative_to(ROOT)}:{node.lineno} {node.name}: {n} lines")
    assert not long, f"functions over {MAX_FUNCTION_LINES} lines:\n" + "\n".join(long)


def _base_names(node: ast.ClassDef) -> list[str]:
    out = []
    for b in node.bases:
        while isinstance(b, ast.Subscript):
            b = b.value
        out.append(b.attr if isinstance(b, ast.Attribute) else getattr(b, "id", ""))
    return out


def test_no_mixins():
    found = []
    for path in MODULES.values():
        for node in ast.walk(_tree(path)):
            if isinstance(node, ast.ClassDef):
                names = [node.name, *_base_names(node)]
                if any(n.endswith("Mixin") for n in names):
                    found.append(f"{path.relative_to(ROOT)}:{node.lineno} {node.name}")
    assert not found, "classes built from mixins (compose owned objects instead):\n" + "\n".join(found)


def test_the_limits_are_checked_for_real(tmp_path):
    """The scans above see what they must: a long function, a mixin base, a long module."""
    src = "class A(FooMixin):\n    pass\n\ndef f():\n" + "    x = 1\n" * 90
    tree = ast.parse(src)
    classes = [n for n in ast.walk(tree) if isinstance(n, ast.ClassDef)]
    funcs = [n for n in ast.walk(tree) if isinstance(n, ast.FunctionDef)]
    assert _base_names(classes[0]) == ["FooMixin"]
    assert funcs[0].end_lineno - funcs[0].lineno + 1 > MAX_FUNCTION_LINES


def test_app_has_packages_by_concept():
    rooms = {p.name for p in (ROOT / "app").iterdir() if (p / "__init__.py").is_file()}
    assert {"model", "canvas", "drag", "animation", "panels", "shell"} <= rooms
    for room in rooms:
        doc = ast.get_docstring(_tree(ROOT / "app" / room / "__init__.py"))
        assert doc and len(doc) > 80, f"app/{room}/__init__.py must say what the room owns"


def _app_edges():
    for name, path in MODULES.items():
        if name.startswith(APP):
            for target, line in _imports(name, path):
                yield name, path, target, line


@pytest.mark.parametrize("room, forbidden", [
    ("model", VIEW_ROOMS),
    ("canvas", ("panels", "shell", "animation")),
    ("panels", ("canvas", "drag", "shell")),
    ("drag", ("canvas", "panels", "shell", "animation", "model")),
    ("graphics", ("canvas", "drag", "panels", "shell", "animation", "model")),
])
def test_rooms_import_only_what_lies_below(room, forbidden):
    bad = [f"{path.relative_to(ROOT)}:{line} imports {target}"
           for name, path, target, line in _app_edges()
           if _room(name) == room and _room(target) in forbidden]
    assert not bad, f"app/{room} reaches rooms it must not:\n" + "\n".join(bad)


def test_the_model_imports_no_widget():
    bad = [f"{path.relative_to(ROOT)}:{line} imports {target}"
           for name, path, target, line in _app_edges()
           if _room(name) == "model" and target in WIDGET_MODULES]
    assert not bad, "the model must not import widgets:\n" + "\n".join(bad)
