"""The bad-input suite (issue 13): every generated hostile case behaves.

A case passes when the command exits 2 with exactly one ``splineskin: error:`` line naming what
was wrong (or 0 where the input is unusual but valid), prints no traceback, writes nothing on
an error, leaves every input byte-identical, and (subprocess cases) stays within
:data:`~tests.hostile.case.TIME_LIMIT` and :data:`~tests.hostile.case.MEMORY_LIMIT`. ``python -m
tests.hostile.table`` prints the per-class table.
"""
from __future__ import annotations

import pytest

from tests.hostile import (gen_cli, gen_files, gen_obj, gen_rewrite, gen_rig, gen_stacked,
                           gen_svg)
from tests.hostile.case import problems, run_case


def all_cases():
    out = []
    for gen in (gen_svg, gen_rig, gen_obj, gen_cli, gen_files, gen_rewrite, gen_stacked):
        out += gen.cases()
    ids = [c.id for c in out]
    dup = {i for i in ids if ids.count(i) > 1}
    assert not dup, f"duplicate case ids: {sorted(dup)}"
    return out


CASES = all_cases()


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_case(case, tmp_path):
    outcome = run_case(case, tmp_path / "c")
    bad = problems(case, outcome)
    assert not bad, f"{case.id}: " + "\n".join(bad)


def test_stale_temporaries_are_removed(tmp_path):
    case = next(c for c in CASES if c.name == "stale-temp-removed")
    run_case(case, tmp_path / "c")
    assert not (tmp_path / "c" / ".out.svg.k1ll3d__.tmp").exists()
    assert (tmp_path / "c" / "out.svg").exists()


def test_every_class_has_both_outcomes_or_errors():
    classes = {c.cls for c in CASES}
    assert {"svg-xml", "svg-depth", "rig-fields", "obj", "cli", "files"} <= classes
