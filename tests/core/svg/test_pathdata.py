"""core.svg.pathdata (with core.svg.arcs, core.svg.pathtokens, core.svg.subpaths): path data →
cubics (lines, quadratics, arcs, closing rules), errors, writing back."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial import cKDTree
from svgpathtools import Arc

from splineskin.core.geometry import bezier
from splineskin.core.svg import arcs, pathdata
from splineskin.core.errors import SvgError


def curves(d: str) -> list[np.ndarray]:
    return [s.points for s in pathdata.parse_path(d, element="<path id='t'>").subpaths]


def dense(P: np.ndarray, n: int = 200) -> np.ndarray:
    return bezier.evaluate(P, np.linspace(0, 1, n)).reshape(-1, 2)


# --- lines, quadratics, cubics --------------------------------------------------------------

def test_line_becomes_thirds_cubic_never_zero_handles():
    (P,) = curves("M1 2 L7 11")
    np.testing.assert_allclose(P, [bezier.line_to_cubic([1, 2], [7, 11])])
    np.testing.assert_allclose(P[0, 1], [3, 5])
    np.testing.assert_allclose(P[0, 2], [5, 8])


def test_quadratic_is_raised_exactly():
    (P,) = curves("M0 0 Q10 20 30 0")
    t = np.linspace(0, 1, 11)
    q = ((1 - t) ** 2)[:, None] * [0, 0] + (2 * t * (1 - t))[:, None] * [10, 20] + (t ** 2)[:, None] * [30, 0]
    np.testing.assert_allclose(bezier.evaluate(P, t)[0], q, atol=1e-12)


@pytest.mark.parametrize("d_abs, d_rel", [
    # each pair draws the same thing with absolute and relative/implicit/shorthand commands
    ("M10 10 L20 10 L20 20 L10 20 Z", "m10 10 h10 v10 h-10 z"),
    ("M10 10 L20 10 L20 20", "M10 10 20 10 20 20"),             # implicit lineto after M
    ("M10 10 L20 10 L20 20", "m10 10 10 0 0 10"),               # implicit relative lineto
    ("M0 0 C1 2 3 2 4 0 C5 -2 7 -2 8 0", "M0 0 C1 2 3 2 4 0 S7 -2 8 0"),
    ("M0 0 C1 2 3 2 4 0 C5 -2 7 -2 8 0", "m0 0 c1 2 3 2 4 0 s3 -2 4 0"),
    ("M0 0 C1 2 3 2 4 0 C5 -2 7 -2 8 0", "M0 0 C1 2 3 2 4 0 5 -2 7 -2 8 0"),  # repeated C
    ("M0 0 Q5 5 10 0 Q15 -5 20 0", "M0 0 Q5 5 10 0 T20 0"),
    ("M0 0 Q5 5 10 0 Q15 -5 20 0", "m0 0 q5 5 10 0 t10 0"),
    ("M0 0 L0 5 L5 5", "M0 0 V5 H5"),
    ("M0 0 L1 1 M5 5 L6 6", "M0 0 L1 1 m4 4 l1 1"),
    ("M1.5 .5 L-1 -2", "M1.5.5L-1-2"),                          # compact number syntax
    ("M0 0 A5 5 0 0 1 10 0", "M0,0a5,5,0,0,1,10,0"),
    ("M0 0 A5 5 0 0 1 10 0", "M0 0 A5 5 0 0110 0"),             # packed arc flags
])
def test_relative_implicit_and_shorthand_commands(d_abs, d_rel):
    a, b = curves(d_abs), curves(d_rel)
    assert len(a) == len(b)
    for x, y in zip(a, b):
        np.testing.assert_allclose(x, y, atol=1e-12)


def test_smooth_cubic_without_previous_cubic_uses_current_point():
    (P,) = curves("M0 0 S3 2 4 0")
    np.testing.assert_allclose(P[0, 1], [0, 0])


def test_segment_counts_before_conversion():
    r = pathdata.parse_path("M0 0 L1 0 H2 V2 Q3 3 4 2 T6 2 C7 3 8 3 9 2 S11 1 12 2 A1 1 0 0 1 14 2 Z")
    assert r.segments == {"line": 4, "quad": 2, "cubic": 2, "arc": 1}


# --- closing rules ------------------------------------------------------------------------------

def test_z_at_start_point_adds_nothing_and_closes_exactly():
    (sub,) = pathdata.parse_path("M0 0 C1 1 2 1 3 0 C2 -1 1 -1 0 0 Z").subpaths
    assert len(sub.points) == 2 and sub.closed and sub.closepath
    np.testing.assert_array_equal(sub.points[-1, 3], sub.points[0, 0])


def test_z_away_from_start_adds_a_closing_line():
    (sub,) = pathdata.parse_path("M0 0 L3 0 L3 3 Z").subpaths
    assert len(sub.points) == 3 and sub.closed
    np.testing.assert_allclose(sub.points[2], bezier.line_to_cubic([3, 3], [0, 0]))


def test_z_with_rounding_noise_snaps_instead_of_adding_a_tiny_line():
    (sub,) = pathdata.parse_path("m0 0 l0.1 0 l0.2 0 l-0.3 0.3 l0 -0.3 z").subpaths
    assert len(sub.points) == 4
    np.testing.assert_array_equal(sub.points[-1, 3], [0, 0])


def test_end_equal_to_start_without_z_is_closed_like_the_reference():
    (sub,) = pathdata.parse_path("M0 0 C1 1 2 1 3 0 C2 -1 1 -1 0 0").subpaths
    assert sub.closed and not sub.closepath


def test_drawing_after_z_starts_at_the_closed_start():
    subs = pathdata.parse_path("M1 1 L4 1 L4 4 Z L0 9").subpaths
    assert len(subs) == 2
    np.testing.assert_allclose(subs[1].points[0], bezier.line_to_cubic([1, 1], [0, 9]))
    assert not subs[1].closed


def test_lone_moveto_and_empty_data_draw_nothing():
    assert pathdata.parse_path("M5 5").subpaths == []
    assert pathdata.parse_path("M5 5 Z").subpaths == []
    assert pathdata.parse_path("").subpaths == [] and pathdata.parse_path(None).subpaths == []


def test_zero_length_segments_load_without_crashing():
    (sub,) = pathdata.parse_path("M0 0 L0 0").subpaths
    assert sub.points.shape == (1, 4, 2) and not sub.closed
    r = pathdata.parse_path("M0 0 L0 0 L5 0 L5 0 L5 5")
    assert len(r.subpaths[0].points) == 2 and r.zero_length == 2
    assert np.isfinite(r.subpaths[0].points).all()


# --- arcs ------------------------------------------------------------------------------------

def true_arc_points(p0, rx, ry, rot, large, sweep, p1, n=100000) -> np.ndarray:
    """Dense samples of the exact arc, from svgpathtools' independent centre conversion."""
    arc = Arc(complex(*p0), complex(rx, ry), rot, large, sweep, complex(*p1))
    z = arc.point(np.linspace(0, 1, n))
    return np.stack([z.real, z.imag], axis=-1)


def distance_to_polyline(pts: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Distance of each point (p,2) to a dense polyline (n,2): exact to the segments next to
    the nearest vertex (sampling error of a dense polyline ~ h²/8r, negligible here)."""
    keep = np.concatenate([[True], np.any(poly[1:] != poly[:-1], axis=1)])
    poly = poly[keep]  # joined pieces repeat their shared point
    idx = cKDTree(poly).query(pts)[1]
    best = np.full(len(pts), np.inf)
    for lo in (idx - 1, idx):
        lo = np.clip(lo, 0, len(poly) - 2)
        a, b = poly[lo], poly[lo + 1]
        ab = b - a
        t = np.clip(np.einsum("ij,ij->i", pts - a, ab) / np.maximum(
            np.einsum("ij,ij->i", ab, ab), 1e-300), 0, 1)
        best = np.minimum(best, np.linalg.norm(a + t[:, None] * ab - pts, axis=-1))
    return best


ARC_CASES = [
    # p0, rx, ry, rotation, large, sweep, p1
    ((0, 0), 50, 30, 0, False, False, (60, 20)),
    ((0, 0), 50, 30, 0, False, True, (60, 20)),
    ((0, 0), 50, 30, 0, True, False, (60, 20)),
    ((0, 0), 50, 30, 0, True, True, (60, 20)),
    ((10, -5), 80, 20, 30, True, True, (40, 50)),       # rotated ellipse
    ((10, -5), 80, 20, -135, False, True, (40, 50)),
    ((0, 0), 5, 5, 0, False, True, (100, 0)),           # radii too small: scaled up
    ((0, 0), 3, 1, 60, True, False, (50, 40)),          # scaled up, rotated
    ((0, 0), 2000, 1500, 10, True, True, (300, 100)),   # huge radius: more than 4 pieces
    ((0, 0), -50, -30, 0, False, True, (60, 20)),       # negative radii mean their absolute value
]


@pytest.mark.parametrize("case", ARC_CASES)
def test_arc_within_tolerance_of_true_ellipse(case):
    p0, rx, ry, rot, large, sweep, p1 = case
    cub = arcs.arc_to_cubics(p0, rx, ry, rot, large, sweep, p1)
    np.testing.assert_array_equal(cub[0, 0], p0)
    np.testing.assert_array_equal(cub[-1, 3], p1)
    np.testing.assert_allclose(cub[1:, 0], cub[:-1, 3])   # pieces chain
    ours = dense(cub, 2000)
    truth = true_arc_points(p0, abs(rx), abs(ry), rot, large, sweep, p1)
    d_ours = distance_to_polyline(ours, truth).max()
    d_truth = distance_to_polyline(truth[::50], ours).max()   # and the whole arc is covered
    assert d_ours <= 1e-3 and d_truth <= 1e-3, (d_ours, d_truth)


def test_arc_pieces_span_at_most_90_degrees():
    cub = arcs.arc_to_cubics((0, 0), 10, 10, 0, True, True, (0, 0.001))
    # almost a full circle: at least 4 pieces, each chord at most the 90° chord r·√2
    chords = np.linalg.norm(cub[:, 3] - cub[:, 0], axis=-1)
    assert len(cub) >= 4 and chords.max() <= 10 * math.sqrt(2) + 1e-9


def test_parse_path_arc_uses_the_tolerance_argument():
    d = "M0 0 A100 100 0 0 1 200 0"
    coarse = pathdata.parse_path(d, tolerance=1.0).subpaths[0].points
    fine = pathdata.parse_path(d, tolerance=1e-6).subpaths[0].points
    assert len(coarse) == 2 and len(fine) > len(coarse)


def test_degenerate_arcs():
    line = arcs.arc_to_cubics((0, 0), 0, 10, 0, False, True, (5, 5))   # zero radius: line
    np.testing.assert_allclose(line, [bezier.line_to_cubic([0, 0], [5, 5])])
    assert len(arcs.arc_to_cubics((3, 3), 5, 5, 0, False, True, (3, 3))) == 0  # no-op
    (P,) = curves("M0 0 A0 0 0 0 1 4 0")
    np.testing.assert_allclose(P, [bezier.line_to_cubic([0, 0], [4, 0])])


# --- errors ---------------------------------------------------------------------------------------

@pytest.mark.parametrize("d, token", [
    # each case: bad data and the token the message must quote
    ("M0 0 L10 x", "'x'"),
    ("M0 0 L10", "the end of the data"),
    ("L0 0", "'L0'"),
    ("M0 0 A5 5 0 2 1 9 9", "'2'"),
    ("M0 0 Z 5 5", "'5'"),
    ("M0 0 K 5 5", "'K'"),
    ("M0 0 L nan 5", "'nan'"),
    ("M0 0 L 1e999 5", "'1e999'"),
    ("M0 0 L1,,2", "',2'"),                 # at most one comma between numbers
])
def test_bad_path_data_names_element_and_token(d, token):
    with pytest.raises(SvgError) as info:
        pathdata.parse_path(d, element="<path id='leaf'>")
    msg = str(info.value)
    assert "<path id='leaf'>" in msg and token in msg and "\n" not in msg


# --- writing ------------------------------------------------------------------------------------------

def test_format_path_round_trips():
    src = "M0 0 C1 2 3 2 4 0 S7 -2 8 0 Z M20 20 L30 25 A5 5 0 0 1 40 25"
    subs = pathdata.parse_path(src).subpaths
    text = pathdata.format_path([(s.points, s.closepath) for s in subs])
    again = pathdata.parse_path(text).subpaths
    assert [s.closed for s in again] == [s.closed for s in subs]
    for a, b in zip(subs, again):
        np.testing.assert_allclose(a.points, b.points, rtol=1e-9, atol=1e-9)


def test_format_path_bridges_gaps_and_rejects_bad_input():
    P = np.array([bezier.line_to_cubic([0, 0], [1, 0]), bezier.line_to_cubic([2, 0], [3, 0])])
    text = pathdata.format_path([(P, False)])
    assert "L2,0" in text
    with pytest.raises(ValueError, match="finite"):
        pathdata.format_path([(P * np.nan, False)])
    with pytest.raises(ValueError, match=r"\(s,4,2\)"):
        pathdata.format_path([(np.zeros((2, 3, 2)), False)])


@pytest.mark.parametrize("d, token", [
    # long runs that a backtracking regular expression would take ages to reject (the suite's
    # timeout catches a regression); the message still quotes the bad token
    ("M0 0 L" + "1" * 60 + "x", "'x'"),
    ("M0 0 L" + "1.5" * 60 + "x", "'x'"),
    ("M0 0 L1" + " " * 60 + "x", "'x'"),
])
def test_long_bad_runs_fail_fast(d, token):
    with pytest.raises(SvgError, match=token):
        pathdata.parse_path(d)


# --- short path data (issue 27) -----------------------------------------------------------

def _walk(n: int, seed: int, offset: float = 0.0) -> np.ndarray:
    """A joined random walk of ``n`` cubics (n,4,2)."""
    rng = np.random.default_rng(seed)
    P = np.cumsum(rng.normal(size=(n, 4, 2)), axis=0) * 0.37 + offset
    P[1:, 0] = P[:-1, 3]
    return P


@pytest.mark.parametrize("offset", [0.0, 1234.5, -3e7])   # near the origin, and far from it
def test_compact_path_data_reads_back_within_its_grid(offset):
    P = _walk(5000, 1, offset)
    d = pathdata.format_path_compact([(P, False)])
    (back,) = curves(d)
    extent = float(np.ptp(P.reshape(-1, 2), axis=0).max())
    grid = 10.0 ** math.floor(math.log10(max(1e-7 * extent, 1e-15 * abs(P).max())))
    # every point within half a grid step on each axis: relative steps never accumulate
    assert back.shape == P.shape
    assert np.abs(back - P).max() <= 0.5 * grid * (1 + 1e-9) + 1e-12 * abs(P).max()
    assert len(d) < len(pathdata.format_path([(P, False)]))


def test_compact_path_data_writes_straight_cubics_as_lines_and_keeps_gaps_and_z():
    line = bezier.line_to_cubic(np.array([0.0, 0.0]), np.array([3.0, 3.0]))
    back_and_forth = np.array([[3.0, 3.0], [4.0, 4.0], [3.5, 3.5], [5.0, 5.0]])  # t₁ > t₂
    bulge = np.array([[5.0, 5.0], [5.0, 6.0], [6.0, 6.0], [6.0, 5.0]])
    apart = bulge + 10.0                                              # a gap before it
    d = pathdata.format_path_compact([(np.stack([line, back_and_forth, bulge, apart]), True)])
    assert d.startswith("M0 0l3 3c") and d.endswith("z") and d.count("l") == 2
    (back,) = curves(d)
    np.testing.assert_allclose(back[0, 3], [3, 3])
    np.testing.assert_allclose(back[1], back_and_forth)     # not a line: it runs back
    np.testing.assert_allclose(back[-2], apart)            # then Z's closing line
    np.testing.assert_allclose(back[-1, 3], [0, 0])


def test_compact_path_data_refuses_what_format_path_refuses():
    with pytest.raises(ValueError, match="finite"):
        pathdata.format_path_compact([(np.full((1, 4, 2), np.nan), False)])
    with pytest.raises(ValueError, match="s,4,2"):
        pathdata.format_path_compact([(np.zeros((0, 4, 2)), False)])


def test_arc_budget_refuses_before_drawing():
    budget = arcs.ArcBudget("art.svg", limit=100)
    budget.element = "<path id='big'>"
    # a nearly full circle of radius 1e11 needs hundreds of pieces at the default tolerance
    with pytest.raises(SvgError, match=r"art.svg: <path id='big'>: .*more than 100 cubics"):
        pathdata.parse_path("M0 0 A1e11 1e11 0 1 1 1 0", budget=budget)
    assert budget.left == 100      # nothing was taken by the arc refused
    small = pathdata.parse_path("M0 0 A5 5 0 1 1 1 0", budget=budget)
    assert 100 - budget.left == len(small.subpaths[0].points)
