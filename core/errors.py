"""Domain errors of SplineSkin.

Every failure a user can cause (a bad file, a bad rig, a solver that cannot run) is one of
these; the CLI prints ``str(err)`` on one line and exits with code 2, the editor shows it in a
message box. Library bugs stay ordinary exceptions.
"""
from __future__ import annotations


class SplineSkinError(Exception):
    """Base of all domain errors; ``str()`` is a one-line message for the user."""


class SvgError(SplineSkinError):
    """The SVG input cannot be read or has nothing to deform."""


class WeightsError(SplineSkinError):
    """Skinning weights cannot be computed for these handles / this region."""


class RigError(SplineSkinError):
    """A rig file (ours or the reference's) is malformed or does not fit the drawing."""


class SolverError(SplineSkinError):
    """The skinning system cannot be built or solved."""


class ObjError(SplineSkinError):
    """An OBJ control cage cannot be read or is not a valid manifold cage."""


class Cancelled(SplineSkinError):
    """A long computation was cancelled by its caller (a newer request arrived)."""


class SplineSkinWarning(UserWarning):
    """Recoverable problems worth telling the user (tests turn these into errors)."""
