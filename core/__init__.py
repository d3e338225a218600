"""SplineSkin core: SVG document model, weights, the spline-skinning solver, rigs and the CLI.

This package never imports Qt or ``splineskin.app`` (``tests/test_imports.py`` checks it).

It is installed as ``splineskin.core`` (pyproject.toml maps the folder ``core/`` onto that
name), so the distribution puts no generic top-level ``core`` into site-packages.
"""
import os as _os

if __name__ != "splineskin.core":
    # Importing the folder under a second name (``import core`` from the checkout) would load
    # every module twice, with two copies of each class and error type; refuse it early.
    raise ModuleNotFoundError(
        f"No module named {__name__!r}: SplineSkin's library is imported as 'splineskin.core'",
        name=__name__)

# The solver's hot paths are many small dense/banded LAPACK calls (microseconds each). OpenBLAS'
# worker threads spin-wait between them and, on a 2-core machine with anything else running,
# make them up to 100x slower (measured: a 286-unknown banded solve 113 ms threaded, 30 µs
# single). One thread unless the user asked otherwise; it must be set before numpy loads.
_os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
from splineskin.core.errors import (  # noqa: F401
    Cancelled,
    ObjError,
    RigError,
    SolverError,
    SplineSkinError,
    SplineSkinWarning,
    SvgError,
    WeightsError,
)

__version__ = "0.1.0"
