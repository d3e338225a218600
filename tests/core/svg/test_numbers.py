"""core.svg.numbers: the number grammar, number lists, lengths, number text."""
from __future__ import annotations

import math

import pytest

from splineskin.core.svg import numbers
from splineskin.core.svg.numbers import format_number, parse_length, scan_numbers


@pytest.mark.parametrize("text, values, bad", [
    ("1,2", [1.0, 2.0], None),                 # comma separator
    (" 1 ,\t2\n", [1.0, 2.0], None),           # comma-wsp with blanks on both sides
    ("-.5e-3", [-0.0005], None),               # leading dot, signed exponent
    (".5.5", [0.5, 0.5], None),                # a second dot starts a new number
    ("1-2+3", [1.0, -2.0, 3.0], None),         # a sign starts a new number
    ("1e", [1.0], "e"),                        # exponent without digits: 1, then a stray 'e'
    ("1e+", [1.0], "e+"),
    ("1E2", [100.0], None),                    # capital E
    ("5.", [5.0], None),                       # trailing dot
    ("1,,2", [1.0], ",2"),                     # at most one comma between numbers
    (",1", [], ",1"),                          # no comma before the first number
    ("1 2,", [1.0, 2.0], None),                # a trailing comma is tolerated
    ("inf", [], "inf"), ("nan", [], "nan"),    # not SVG numbers (float() would take them)
    ("1_000", [1.0], "_000"),                  # nor Python's digit groups
    ("", [], None), (None, [], None), ("  ", [], None),
])
def test_scan_numbers_follows_the_svg_grammar(text, values, bad):
    assert scan_numbers(text) == (values, bad)


def test_number_regex_matches_whole_tokens_only():
    for token in ("0", "+1", "-1.", ".5", "1e10", "-2.5E-3"):
        assert numbers.NUMBER_RE.fullmatch(token)
    for token in (".", "e5", "+", "1e", "--1", "1.2.3"):
        assert not numbers.NUMBER_RE.fullmatch(token)


def test_overflowing_literals_scan_as_infinity():
    vals, bad = scan_numbers("1e999 -1e999")
    assert bad is None and vals == [math.inf, -math.inf]


@pytest.mark.parametrize("text, px", [
    ("12", 12.0), ("12px", 12.0), ("1in", 96.0), ("2.54cm", 96.0), ("25.4mm", 96.0),
    ("72pt", 96.0), ("6pc", 96.0), ("1em", 16.0), ("1ex", 8.0), (" 1.5 px ", 1.5),
    ("-1e1mm", -100 * 96 / 254),
])
def test_every_unit_converts_at_96_px_per_inch(text, px):
    assert parse_length(text) == pytest.approx(px)


def test_unit_table_is_the_css_one():
    # CSS Values 3 §6.2: 1in = 2.54cm = 25.4mm = 72pt = 6pc = 96px
    U = numbers.UNITS
    for unit, per_inch in (("in", 1), ("cm", 2.54), ("mm", 25.4), ("pt", 72), ("pc", 6), ("px", 96)):
        assert U[unit] * per_inch == pytest.approx(96.0)
    assert U["ex"] == U["em"] / 2


@pytest.mark.parametrize("text", [None, "", "px", "1 2", "1 parsec", "1PX", "1e", "inf", "1%%"])
def test_non_lengths_give_none(text):
    assert parse_length(text, percent_of=100.0) is None


def test_percentages_need_a_reference():
    assert parse_length("50%") is None
    assert parse_length("50%", percent_of=40.0) == 20.0
    assert parse_length("12.5 %", percent_of=1.0) == 0.125


@pytest.mark.parametrize("value, text", [
    (1.0, "1"), (-0.0, "0"), (0.1 + 0.2, "0.3"), (100.0000001, "100.0000001"),
    (123456.789012345, "123456.789"), (1e-12, "1e-12"), (2.5e20, "2.5e20"),
])
def test_format_number_keeps_ten_significant_digits(value, text):
    assert format_number(value) == text
    assert abs(float(format_number(value)) - value) <= 1e-9 * max(1.0, abs(value))
    assert scan_numbers(format_number(value)) == ([float(text)], None)  # reads back as one number


def test_format_number_refuses_non_finite():
    with pytest.raises(ValueError, match="non-finite"):
        format_number(math.nan)


def test_format_numbers_writes_each_number_as_format_number_does():
    import numpy as np
    rng = np.random.default_rng(5)
    values = np.concatenate([
        rng.normal(size=5000) * 10.0 ** rng.integers(-15, 25, size=5000),
        [0.0, -0.0, 1e-5, -1e-5, 9999999999.5, 99999.99999, 1e10, 1e-4, -1e-300, 5e-324,
         123456789012.0, 0.1 + 0.2]])
    for digits in (3, 10, 17):
        assert numbers.format_numbers(values, digits) == \
            [format_number(float(v), digits) for v in values]
    assert numbers.format_numbers(values[:16].reshape(2, 4, 2)) == \
        [format_number(float(v)) for v in values[:16]]          # any shape, read flat
    assert numbers.format_numbers([]) == []
    with pytest.raises(ValueError, match="non-finite"):
        numbers.format_numbers([1.0, math.inf])
