"""The shape of the code: no import cycle among our modules, ``core`` never reaches ``app`` or Qt.

Every import statement counts, those inside functions too (the AST is read, nothing imported),
so a lazy import cannot hide a cycle or a layer break. One more check imports every core module
in a fresh interpreter and asserts that no Qt module got loaded.
"""
from __future__ import annotations

import ast
import subprocess
import sys

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
FOLDERS = {"core": "splineskin.core", "app": "splineskin.app"}
QT = ("PySide6", "shiboken6", "PyQt5", "PyQt6")


def _modules() -> dict[str, Path]:
    """Dotted name → file for every module of the library and the editor."""
    out = {}
    for folder, dotted in FOLDERS.items():
        for path in sorted((ROOT / folder).rglob("*.py")):
            rel = path.relative_to(ROOT / folder).with_suffix("")
            parts = [p for p in rel.parts if p != "__init__"]
            out[".".join([dotted, *parts])] = path
    return out


MODULES = _modules()


def _imports(name: str, path: Path) -> list[tuple[str, int]]:
    """(imported dotted name, line) of every import in the module, function bodies included."""
    tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(a.name, node.lineno) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")
                anchor = anchor[: len(anchor) - (node.level - 1)]
                base = ".".join(anchor + ([base] if base else []))
            for a in node.names:
                sub = f"{base}.{a.name}"
                found.append((sub if sub in MODULES else base, node.lineno))
    return found


def _graph() -> dict[str, set[str]]:
    return {name: {target for target, _ in _imports(name, path) if target in MODULES and target != name}
            for name, path in MODULES.items()}


def test_every_module_is_seen():
    assert {"splineskin.core.svg.document", "splineskin.core.skin2d.operator",
            "splineskin.core.weights.fields", "splineskin.app.shell.window"} <= set(MODULES)


def test_core_never_imports_app_or_qt():
    bad = []
    for name, path in MODULES.items():
        if not name.startswith("splineskin.core"):
            continue
        for target, line in _imports(name, path):
            top = target.split(".")[0]
            if top in QT or target.startswith("splineskin.app") or top in ("app", "core"):
                bad.append(f"{path.relative_to(ROOT)}:{line} imports {target}")
    assert not bad, "core must import neither the editor, Qt, nor itself by its folder name:\n" \
        + "\n".join(bad)


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one node (Tarjan), each sorted."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_no_import_cycle_among_modules():
    cycles = _cycles(_graph())
    assert not cycles, "import cycles:\n" + "\n".join(" ↔ ".join(c) for c in cycles)


def test_no_import_cycle_among_packages():
    """Packages form layers too (geometry ← svg, weights ← skin2d ← pipeline, …): with each
    sub-package one node and each top-level module (rig, pipeline, …) one node, no cycle."""
    def node(name):
        path = MODULES[name]
        parent = name.rsplit(".", 1)[0]
        if path.name == "__init__.py" or parent in FOLDERS.values():
            return name
        return parent

    graph: dict[str, set[str]] = {}
    for a, targets in _graph().items():
        for b in targets:
            na, nb = node(a), node(b)
            if na != nb:
                graph.setdefault(na, set()).add(nb)
    cycles = _cycles(graph)
    assert not cycles, "package cycles:\n" + "\n".join(" ↔ ".join(c) for c in cycles)


def test_the_cycle_finder_finds_cycles():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert _cycles({"a": {"b"}, "b": set()}) == []


def test_importing_all_of_core_loads_no_qt():
    names = sorted(n for n in MODULES if n.startswith("splineskin.core") and not n.endswith("__main__"))
    code = (
        "import importlib, sys\n"
        f"for name in {names!r}:\n"
        "    importlib.import_module(name)\n"
        f"print(','.join(sorted(m for m in sys.modules if m.split('.')[0] in {QT!r})))\n"
    )
    res = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True,
                         timeout=120)
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip() == "", f"Qt modules imported by core: {res.stdout.strip()}"


@pytest.mark.parametrize("folder", sorted(FOLDERS))
def test_the_folder_names_are_not_importable(folder):
    """``import core`` from the checkout must fail: the library is ``splineskin.core``."""
    res = subprocess.run([sys.executable, "-c", f"import {folder}"], cwd=ROOT,
                         capture_output=True, text=True, timeout=60)
    assert res.returncode != 0 and "ModuleNotFoundError" in res.stderr, res.stderr
    assert f"splineskin.{folder}" in res.stderr


def test_pyproject_lists_every_package():
    """setuptools installs only the packages pyproject.toml names; a new folder must be added."""
    if sys.version_info < (3, 11):
        pytest.skip("tomllib needs Python 3.11")
    import tomllib

    conf = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    listed = set(conf["packages"])
    for name, path in MODULES.items():
        if path.name == "__init__.py":
            assert name in listed, f"{name} ({path.relative_to(ROOT)}) is missing from pyproject.toml"
