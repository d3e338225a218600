"""SplineSkin core: SVG document model, weights, the spline-skinning solver, rigs and the CLI.

This package never imports Qt (``tests/core/test_no_qt.py`` checks it).
"""
import os as _os

# The solver's hot paths are many small dense/banded LAPACK calls (microseconds each). OpenBLAS'
# worker threads spin-wait between them and, on a 2-core machine with anything else running,
# make them up to 100x slower (measured: a 286-unknown banded solve 113 ms threaded, 30 µs
# single). One thread unless the user asked otherwise; it must be set before numpy loads.
_os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
from core.errors import (  # noqa: F401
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
