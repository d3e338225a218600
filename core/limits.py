"""The documented limits on inputs, checked before any heavy work (issue 13).

Every limit is a module constant here, and every check is a small function that raises the
caller-input error of its domain (:class:`~splineskin.core.errors.SvgError`,
:class:`~splineskin.core.errors.RigError`, :class:`~splineskin.core.errors.SolverError`) with a
message naming the limit and what came. Readers call them at their entry points (the SVG
reader while parsing, :func:`splineskin.core.pipeline.build` before the weights, the CLI before
loading), so that an input beyond a limit is refused in milliseconds instead of running out of
time or memory.

Example
-------
>>> check_depth(12, "art.svg")
>>> check_depth(MAX_DEPTH + 1, "art.svg")
Traceback (most recent call last):
splineskin.core.errors.SvgError: art.svg: elements nested more than 500 deep; the reader's limit is 500
"""
from __future__ import annotations

import math

import numpy as np

from splineskin.core.geometry import affine
from splineskin.core.errors import RigError, SolverError, SvgError

#: Deepest element nesting an SVG may have (the reader refuses deeper documents while
#: parsing; real drawings stay below 50, browsers stop far later but render nothing useful).
MAX_DEPTH = 500
#: Most drawable elements (paths and shapes, companions included) one SVG may hold.
MAX_ELEMENTS = 100_000
#: Most cubics the arcs of one drawing may become (path ``A`` commands, circles, ellipses,
#: rounded corners): an arc of huge radius needs up to 4,096 pieces to stay within the arc
#: tolerance, so 20,000 of them in a 440 KB file would ask for 80 M (7 GB). The reader refuses
#: a drawing before the arc that would pass it is drawn.
MAX_ARC_CUBICS = 1_000_000
#: Largest absolute coordinate, in user units after every transform: beyond it, squared
#: distances and areas lose all precision (and overflow near 1e154).
MAX_COORDINATE = 1e12
#: Smallest scale of an element's CTM (its smallest singular value): an element shrunk more
#: draws nothing a renderer can show, and the inverse that maps its deformed points back into
#: its own coordinates would take them beyond 1e112 (overflowing near 1e308 for ``scale(1e-310)``
#: or two nested ``scale(1e-160)``). The reader skips such elements with a warning.
MIN_CTM_SCALE = 1e-100
#: Smallest extent (bounding-box diagonal, user units) of a drawing that can be deformed.
MIN_EXTENT = 1e-6
#: Most cubic curves a drawing may have to be deformed (``deform``, ``bench``, the editor):
#: the precompute is linear in curves, about 10 µs and 1 KiB per curve and handle.
MAX_CURVES = 200_000
#: Most handles of one rig (the weights are one QP per handle, the operator 3 columns each).
MAX_HANDLES = 256
#: Region-mesh vertex budget range of BBW and harmonic weights.
MIN_VERTEX_BUDGET = 50
MAX_VERTEX_BUDGET = 50_000
#: Most curves adaptive refinement may reach (``--max-curves``), and its default factor.
MAX_ADAPTIVE_CURVES = 400_000
#: Smallest adaptive tolerance relative to the drawing's size (bounding-box diagonal):
#: below it the fit error is float noise and refinement would never stop.
MIN_RELATIVE_TOLERANCE = 1e-7
#: Most quadrature nodes of one precompute (all curves together); curves get fewer panels
#: when a drawing would need more (a 200k-segment path would otherwise ask for 180 M).
MAX_QUADRATURE_POINTS = 4_000_000
#: Most drag steps of ``bench`` (``--steps``) and random updates of ``bench3d`` (``--updates``).
MAX_STEPS = 100_000
#: Longest attribute value an export may hold (bytes, exclusive): libxml2 — librsvg, Inkscape,
#: most of the SVG ecosystem — refuses longer ones ("Couldn't find end of Start Tag") unless
#: told to read huge files. The writer writes long path data short and refuses what still is not.
MAX_ATTRIBUTE_BYTES = 10_000_000
#: Largest picture an ``<image>`` may carry to be warped (bytes of the file or of the decoded
#: data URI), and most pixels its source may have (a small PNG can declare 100k × 100k pixels:
#: refused from its header, before it is decoded). Beyond either the picture keeps its affine map.
MAX_PICTURE_BYTES = 50 * 1024 * 1024
MAX_PICTURE_PIXELS = 50_000_000
#: Most pixels a warped picture is drawn at (4096²): a larger one is drawn at a lower
#: resolution (a warning says so), as is one whose PNG data URI would reach
#: :data:`MAX_ATTRIBUTE_BYTES`.
MAX_WARPED_PIXELS = 16_777_216
#: Largest magnitude of a number in a rig file (positions, transform entries).
MAX_RIG_NUMBER = 1e12


def check_depth(depth: int, label: str) -> None:
    """SvgError when elements nest ``depth`` deep, more than :data:`MAX_DEPTH`."""
    if depth > MAX_DEPTH:
        raise SvgError(f"{label}: elements nested more than {MAX_DEPTH} deep; the reader's "
                       f"limit is {MAX_DEPTH}")


def check_elements(count: int, label: str) -> None:
    """SvgError when a drawing has more than :data:`MAX_ELEMENTS` drawable elements."""
    if count > MAX_ELEMENTS:
        raise SvgError(f"{label}: more than {MAX_ELEMENTS} drawable elements (the reader's "
                       "limit)")


def check_coordinates(points: np.ndarray, label: str, element: str) -> None:
    """SvgError when any of ``points`` (…,2) is beyond :data:`MAX_COORDINATE` (or not finite)."""
    if points.size == 0:
        return
    with np.errstate(invalid="ignore"):
        big = float(np.nanmax(np.abs(points))) if np.isfinite(points).all() else math.inf
    if not big <= MAX_COORDINATE:
        raise SvgError(f"{label}: {element} has coordinates beyond ±{MAX_COORDINATE:g} user "
                       "units after applying its transforms")


def ctm_degenerate(ctm: np.ndarray) -> str | None:
    """Why an element with CTM ``ctm`` (2,3) draws nothing and cannot be written back (its
    transform is singular, or shrinks it below :data:`MIN_CTM_SCALE`), or None when it can.

    >>> ctm_degenerate(np.array([[1e-310, 0, 0], [0, 1e-310, 0]]))
    'its transform shrinks it by 1e-310, below 1e-100 (it draws nothing)'
    """
    if affine.is_singular(ctm):
        return "its transform is singular (it draws nothing)"
    s = affine.min_scale(ctm)
    if s < MIN_CTM_SCALE:
        return f"its transform shrinks it by {s:.3g}, below {MIN_CTM_SCALE:g} (it draws nothing)"
    return None


def check_drawing(rest: np.ndarray, n_handles: int) -> None:
    """Before the weights: curves (s,4,2) within :data:`MAX_CURVES`, extent at least
    :data:`MIN_EXTENT`, coordinates within :data:`MAX_COORDINATE`, handles within
    :data:`MAX_HANDLES`. Raises SolverError / RigError."""
    S = len(rest)
    if S > MAX_CURVES:
        raise SolverError(f"the drawing has {S} curves; deforming is limited to {MAX_CURVES}")
    if n_handles > MAX_HANDLES:
        raise RigError(f"the rig has {n_handles} handles; the limit is {MAX_HANDLES}")
    if S:
        pts = rest.reshape(-1, 2)
        big = float(np.abs(pts).max())
        if not big <= MAX_COORDINATE:
            raise SolverError(f"the drawing has coordinates beyond ±{MAX_COORDINATE:g}")
        extent = float(np.hypot(*np.ptp(pts, axis=0)))
        if extent < MIN_EXTENT:
            raise SolverError(f"the drawing is {extent:.3g} user units across; deforming needs "
                              f"at least {MIN_EXTENT:g}")


def check_attribute(size: int, what: str) -> None:
    """SvgError when an attribute value of ``size`` bytes (``what``: which, of which element)
    would reach :data:`MAX_ATTRIBUTE_BYTES`."""
    if size >= MAX_ATTRIBUTE_BYTES:
        raise SvgError(f"{what} would be {size} bytes, and other programs (libxml2: librsvg, "
                       f"Inkscape) refuse attributes of {MAX_ATTRIBUTE_BYTES} bytes or more; "
                       "split the element into several or simplify it")


def check_vertex_budget(value, name: str = "vertex_budget", error=RigError) -> int:
    """The region-mesh vertex budget, an integer in [:data:`MIN_VERTEX_BUDGET`,
    :data:`MAX_VERTEX_BUDGET`]; ``error`` otherwise (naming ``name``)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) \
            or not MIN_VERTEX_BUDGET <= value <= MAX_VERTEX_BUDGET:
        raise error(f"{name} must be an integer from {MIN_VERTEX_BUDGET} to "
                    f"{MAX_VERTEX_BUDGET}, got {value!r}")
    return int(value)


def check_count(value, name: str, low: int, high: int, error=RigError) -> int:
    """An integer option within [low, high]; ``error`` naming ``name`` otherwise."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not low <= value <= high:
        raise error(f"{name} must be an integer from {low} to {high}, got {value!r}")
    return int(value)


def check_tolerance(max_error: float, diag: float, name: str = "max_error") -> None:
    """SolverError when an adaptive tolerance is below :data:`MIN_RELATIVE_TOLERANCE` times
    the drawing's size ``diag``."""
    floor = MIN_RELATIVE_TOLERANCE * diag
    if max_error < floor:
        raise SolverError(f"{name} ({max_error:g}) is below {MIN_RELATIVE_TOLERANCE:g} of the "
                          f"drawing's size ({floor:.3g} user units): float noise, refinement "
                          "would not stop")


def cap_panels(panels: np.ndarray, order: int) -> np.ndarray:
    """``panels`` (S,) scaled down so that ``order`` nodes each total at most
    :data:`MAX_QUADRATURE_POINTS` (every curve keeps at least one panel)."""
    total = int(panels.sum()) * order
    if total <= MAX_QUADRATURE_POINTS:
        return panels
    scale = MAX_QUADRATURE_POINTS / total
    return np.maximum(1, np.floor(panels * scale)).astype(np.int64)


def rig_number(x: float, what: str) -> float:
    """RigError when ``|x|`` is beyond :data:`MAX_RIG_NUMBER`."""
    if abs(x) > MAX_RIG_NUMBER:
        raise RigError(f"{what} is beyond ±{MAX_RIG_NUMBER:g}, got {x:g}")
    return x
