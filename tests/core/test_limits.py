"""core/limits.py and core/jsonio.py: the limits refuse with the caller's error type."""
from __future__ import annotations

import numpy as np
import pytest

from splineskin.core import jsonio, limits
from splineskin.core.errors import RigError, SolverError, SvgError


def test_quadrature_cap_keeps_every_curve_and_the_total():
    panels = np.full(200_000, 256, dtype=np.int64)
    capped = limits.cap_panels(panels, 4)
    assert capped.min() >= 1 and capped.sum() * 4 <= limits.MAX_QUADRATURE_POINTS
    small = np.array([1, 5, 9])
    assert limits.cap_panels(small, 4) is small


def test_drawing_checks_name_the_limit():
    square = np.array([[[0, 0], [1, 0], [2, 0], [3, 3]]], dtype=float)
    limits.check_drawing(square, 3)
    with pytest.raises(SolverError, match="across"):
        limits.check_drawing(square * 1e-12, 3)
    with pytest.raises(SolverError, match="beyond"):
        limits.check_drawing(square * 1e13, 3)
    with pytest.raises(RigError, match="handles"):
        limits.check_drawing(square, limits.MAX_HANDLES + 1)
    with pytest.raises(SvgError, match="nested"):
        limits.check_depth(limits.MAX_DEPTH + 1, "x.svg")


@pytest.mark.parametrize("value", [10, True, 1.5, "3000", limits.MAX_VERTEX_BUDGET + 1])
def test_vertex_budget_out_of_range(value):
    with pytest.raises(RigError, match="vertex_budget"):
        limits.check_vertex_budget(value)


@pytest.mark.parametrize("data, message", [
    (b"\xef\xbb\xbf{}", None), ('{"a": 1}'.encode("utf-16"), None),
    ('{"a": "é"}'.encode("latin-1"), "not UTF-8"),
])
def test_decode_by_bom_else_strict_utf8(data, message):
    if message is None:
        assert jsonio.loads(jsonio.decode(data, "r", RigError), "r", RigError) in ({}, {"a": 1})
    else:
        with pytest.raises(RigError, match=message):
            jsonio.decode(data, "r", RigError)


@pytest.mark.parametrize("text, message", [
    ("[" * 100_000 + "]" * 100_000, "nested"), ('{"a": ' + "9" * 5000 + "}", "digits"),
    ('{"a": NaN}', "finite"), ('{"a": "[[[[' + "[" * 100 + '"}', None),
])
def test_loads_limits(text, message):
    if message is None:
        assert jsonio.loads(text, "r", RigError)["a"].startswith("[")
    else:
        with pytest.raises(RigError, match=message):
            jsonio.loads(text, "r", RigError)
