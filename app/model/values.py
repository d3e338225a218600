"""Immutable value types of an editing session and the handle-pose math (no Qt, no state).

:class:`EditorSettings` is what the settings panel edits (the document's solver settings),
:class:`ExportSettings` what File ▸ Export Settings edits (the user's, kept across sessions),
:class:`Snapshot` is what undo restores, and :func:`similarity_transform` / :func:`decompose`
convert between a handle's (2,3) transform and the (position, angle, scale) the inspector and
the selection ring show. They live
apart from :class:`app.model.document.EditorDocument` because they are plain values that the panels,
the undo commands and the canvas use without the live document. The weight kinds and measures
are core's (:data:`splineskin.core.weights.fields.WEIGHT_KINDS`,
:data:`splineskin.core.skin2d.operator.MEASURES`).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from splineskin.core.rig import ROTATIONS
from splineskin.core.skin2d.operator import MEASURES
from splineskin.core.svg.picture import check_dpi
from splineskin.core.weights.fields import REGIONS, WEIGHT_KINDS

IDENTITY = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
#: When the flexible solve runs during a drag (see ``EditorDocument.preview_transforms``).
FLEXIBLE_LIVE = ("auto", "live", "release")
#: "auto" runs the flexible solve live while one solve takes at most this long (one 60 Hz frame).
FRAME_MS = 16.0


@dataclass(frozen=True)
class EditorSettings:
    """Everything the user can tune in the settings panel (immutable; replace() to edit)."""

    weights: str = "bbw"
    vertex_budget: int = 3000
    region: str = "shape"
    expand: float = 2.0
    flexible: bool = False
    measure: str = "length"
    adaptive: bool = False
    max_error: float = 0.5
    max_curves: int = 20000
    #: the flexible solve during a drag: "auto" (live when it fits a frame), "live", "release"
    flexible_live: str = "auto"
    #: "auto": dragged pins bend the art as rigidly as it can (puppet, app/model/puppet.py);
    #: "manual": a handle's transform is what the artist gives it. New drawings start in auto.
    rotations: str = "auto"

    def __post_init__(self) -> None:
        if self.weights not in WEIGHT_KINDS:
            raise ValueError(f"weights must be one of {WEIGHT_KINDS}, got {self.weights!r}")
        if self.measure not in MEASURES:
            raise ValueError(f"measure must be one of {MEASURES}, got {self.measure!r}")
        if self.region not in REGIONS:
            raise ValueError(f"region must be one of {REGIONS}, got {self.region!r}")
        if not float(self.expand) >= 0:
            raise ValueError(f"expand must be >= 0, got {self.expand}")
        if int(self.vertex_budget) < 50:
            raise ValueError(f"vertex_budget must be >= 50, got {self.vertex_budget}")
        if not float(self.max_error) > 0:
            raise ValueError(f"max_error must be > 0, got {self.max_error}")
        if self.rotations not in ROTATIONS:
            raise ValueError(f"rotations must be one of {ROTATIONS}, got {self.rotations!r}")
        if self.flexible_live not in FLEXIBLE_LIVE:
            raise ValueError(f"flexible_live must be one of {FLEXIBLE_LIVE}, "
                             f"got {self.flexible_live!r}")

    def build_key(self) -> tuple:
        """The settings that change the precompute (adaptive ones do not)."""
        return (self.weights, int(self.vertex_budget), bool(self.flexible), self.measure,
                self.region, float(self.expand))


@dataclass(frozen=True)
class ExportSettings:
    """How the editor writes the bent drawing (File ▸ Export Settings; immutable).

    ``image_dpi``: pixels per inch of the page for pictures that bend (None: each picture's own
    resolution), as ``--image-dpi``: every SVG written, the exact view, frames and movies;
    ``text_outlines``: Export Deformed / Plain SVG write ``<text>`` as glyph outlines bent with
    the art (``--text-to-paths``), and the exact view shows them so. Not part of the rig: a
    user preference, not the document's."""

    image_dpi: float | None = None
    text_outlines: bool = False

    def __post_init__(self) -> None:
        check_dpi(self.image_dpi)      # (SvgError naming the bounds, as the command line)


@dataclass(frozen=True)
class Snapshot:
    """A complete, immutable copy of the document state (what undo restores)."""

    source: Any
    serial: int
    baked: bool
    handles: np.ndarray
    transforms: np.ndarray
    overrides: tuple
    settings: EditorSettings
    deformer: Any
    deformer_key: tuple | None
    points: np.ndarray
    offsets: np.ndarray
    #: the drawing as in its file, the handles' positions on it (k,2), the bakes since
    original: Any = None
    origins: np.ndarray | None = None
    bakes: tuple = ()
    #: the animation (a private copy: core's Animation is mutable) and the current frame
    animation: Any = None
    frame: int = 0
    #: each handle's kind (pin | posed | starch; app/model/puppet.py)
    kinds: tuple = ()


def similarity_transform(rest: np.ndarray, position: np.ndarray, angle: float,
                         scale: float) -> np.ndarray:
    """The (2,3) transform that rotates by ``angle`` (radians) and scales by ``scale`` about the
    handle and carries its rest position ``rest`` (2,) to ``position`` (2,)."""
    c, s = np.cos(angle) * scale, np.sin(angle) * scale
    A = np.array([[c, -s], [s, c]])
    t = np.asarray(position, float) - A @ np.asarray(rest, float)
    return np.column_stack([A, t])


def decompose(T: np.ndarray, rest: np.ndarray) -> tuple[np.ndarray, float, float]:
    """(position (2,), angle radians, uniform scale) of a handle with rest ``rest`` under ``T``.

    For a general affine ``T`` the angle is that of its first column and the scale
    sqrt(|det|) — what the inspector shows.
    """
    A = T[:, :2]
    pos = A @ rest + T[:, 2]
    return pos, float(np.arctan2(A[1, 0], A[0, 0])), float(np.sqrt(abs(np.linalg.det(A))))
