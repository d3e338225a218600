"""Progress and cancellation of long computations: the one checkpoint every stage calls.

Slow functions (weights, the 2D and 3D precompute, adaptive refinement) take two optional
callables from their caller, usually the editor's worker:

``progress(fraction, label)``
    told the fraction done (0..1) and the name of the stage starting;
``cancelled() -> bool``
    polled between stages; when it answers True the computation raises
    :class:`~splineskin.core.errors.Cancelled` and leaves nothing half-built behind.

Thread: the callables are called on the computing thread; they must be cheap and thread-safe.
"""
from __future__ import annotations

from typing import Callable

from splineskin.core.errors import Cancelled

Progress = Callable[[float, str], None]
IsCancelled = Callable[[], bool]


def checkpoint(progress: Progress | None, cancelled: IsCancelled | None, fraction: float,
               label: str, what: str = "computation") -> None:
    """Raise ``Cancelled`` if the caller asked to stop, else report ``fraction`` and ``label``.

    Example
    -------
    >>> seen = []
    >>> checkpoint(lambda f, label: seen.append((f, label)), None, 0.5, "integrals")
    >>> seen
    [(0.5, 'integrals')]
    >>> checkpoint(None, lambda: True, 0.5, "integrals", "precompute")
    Traceback (most recent call last):
    splineskin.core.errors.Cancelled: precompute cancelled (before integrals)
    """
    if cancelled is not None and cancelled():
        raise Cancelled(f"{what} cancelled (before {label})")
    if progress is not None:
        progress(fraction, label)


def subrange(progress: Progress | None, lo: float, hi: float) -> Progress | None:
    """``progress`` rescaled so that a part reporting 0..1 moves the whole from ``lo`` to ``hi``."""
    if progress is None:
        return None
    return lambda f, label: progress(lo + (hi - lo) * f, label)
