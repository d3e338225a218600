"""SplineSkin core: SVG document model, weights, the spline-skinning solver, rigs and the CLI.

This package never imports Qt (``tests/core/test_no_qt.py`` checks it).
"""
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
