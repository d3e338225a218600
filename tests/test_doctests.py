"""Every example in the library's docstrings runs and gives what it says.

One test per module of ``splineskin.core`` (found by walking the package, so a new module is
covered without listing it). Examples that need files use inline data instead; a module whose
examples fail for a known reason is marked below (the list is empty: every example runs).
"""
from __future__ import annotations

import doctest
import importlib
import pkgutil

import pytest

import splineskin.core

#: module → why its examples fail today (kept short; remove the entry when fixed).
KNOWN_FAILURES: dict[str, str] = {}


def _module_names() -> list[str]:
    names = [splineskin.core.__name__]
    for info in pkgutil.walk_packages(splineskin.core.__path__, splineskin.core.__name__ + "."):
        if not info.name.endswith(".__main__"):  # running it would start the CLI
            names.append(info.name)
    return sorted(names)


MODULES = _module_names()
FINDER = doctest.DocTestFinder(exclude_empty=True)
FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE


def _tests(name: str) -> list[doctest.DocTest]:
    return [t for t in FINDER.find(importlib.import_module(name)) if t.examples]


def _param(name: str):
    reason = KNOWN_FAILURES.get(name)
    return pytest.param(name, id=name, marks=[pytest.mark.xfail(reason=reason, strict=False)]
                        if reason else [])


@pytest.mark.parametrize("name", [_param(n) for n in MODULES])
def test_examples_of(name):
    runner = doctest.DocTestRunner(optionflags=FLAGS)
    report: list[str] = []
    for test in _tests(name):
        runner.run(test, out=report.append)
    result = runner.summarize(verbose=False)
    assert result.failed == 0, "".join(report)


def test_the_library_has_examples():
    # guards against the walk finding nothing (a broken package path passes every test above)
    assert len(MODULES) > 20
    assert sum(len(t.examples) for n in MODULES for t in _tests(n)) > 10
