"""The rest drawing of the editor's document, its bake history and their helpers (no Qt).

:class:`RestDrawing` (``EditorDocument.rest``) owns the rest drawing, what is derived from it
(closed flags, elements, inferred joints, the art mask) and its history: the drawing as in its
file (``original``), each handle's position on it (``origins`` (k,2)) and the bakes since;
:func:`pull_back` maps points of a baked rest drawing back onto the drawing as in its file (what
"Revert to Original" needs for handles added after a bake); :func:`cage_order` decides whether
the handles form a harmonic cage, in their order or in their angular order.

Thread: UI thread (the document's).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from splineskin.core import pipeline
from splineskin.core.errors import SplineSkinError
from splineskin.core.svg import document as svgdoc
from splineskin.core.svg import writer as svgwriter
from splineskin.core.weights import cage as wcage


def pull_back(bakes, P: np.ndarray, iterations: int = 12) -> np.ndarray:
    """Points ``P`` (q,2) of the current rest drawing mapped back onto the original drawing.

    ``bakes`` is the sequence of (deformer, transforms (k,2,3)) of each bake, oldest first; each
    maps its rest drawing to the next by (approximately) linear blend skinning, inverted here by
    a fixed-point iteration x ← A(x)⁻¹ (p − t(x)) with A, t the blended affine map at x.
    Cost: ``iterations`` weight evaluations per bake.
    """
    X = np.array(P, dtype=np.float64).reshape(-1, 2)
    for deformer, T in reversed(tuple(bakes)):
        if deformer is None or len(X) == 0:
            continue
        p = X.copy()
        for _ in range(iterations):
            W = np.asarray(deformer.field.evaluate(X), dtype=np.float64)   # (q,k)
            B = np.einsum("qk,kij->qij", W, T)                              # (q,2,3)
            A, t = B[:, :, :2], B[:, :, 2]
            if np.any(np.abs(np.linalg.det(A)) < 1e-12):
                break
            X = np.linalg.solve(A, (p - t)[..., None])[..., 0]
    return X


def cage_order(H: np.ndarray) -> tuple[np.ndarray | None, str]:
    """For harmonic weights: (permutation of the handles (k,) or None, problem text or "").

    None and "" when ``H`` (k,2) in its order is a valid cage; a permutation (the angular
    order around the centroid) when only the click order was wrong; None and a sentence saying
    what is missing otherwise.
    """
    k = len(H)
    if k < 3:
        return None, (f"harmonic weights: the handles form a cage — {k} placed, "
                      f"add {3 - k} more")
    try:
        wcage.validate_cage(H)
        return None, ""
    except SplineSkinError as err:
        first = str(err)
    c = H.mean(axis=0)
    perm = np.argsort(np.arctan2(H[:, 1] - c[1], H[:, 0] - c[0]), kind="stable")
    try:
        wcage.validate_cage(H[perm])
    except SplineSkinError:
        return None, f"{first}; move a handle so that they form a polygon"
    return perm, ""


class RestDrawing:
    """The document's rest drawing, what is derived from it, and where it came from.

    Owns ``source`` (a :class:`splineskin.core.svg.document.Document`, None before a file),
    ``serial`` (counts the rest drawings of the session: a new one on open, bake, revert),
    ``baked`` (the rest drawing is not the file on disk), per spline ``closed`` (S,) bool and
    ``element_of_spline`` (S,) int64, the inferred joints and the art mask (cached per drawing);
    and the history: ``original`` (the drawing as in its file), ``origins`` (k,2) one row per
    handle of the document, in its order (the document calls :meth:`add`, :meth:`delete`,
    :meth:`move`, :meth:`permute` whenever its handles change), and ``bakes``: ((deformer,
    T (k,2,3), joint overrides), ...) oldest first, one per bake since ``original``.
    """

    def __init__(self) -> None:
        self.source = None
        self.serial = 0
        self.baked = False
        self.closed = np.zeros(0, dtype=bool)
        self.element_of_spline = np.zeros(0, dtype=np.int64)
        self._joints: list | None = None          # inferred joints of ``source``
        self._art: np.ndarray | None = None       # (S,) bool: the splines of the art itself
        self.original = None
        self.origins = np.zeros((0, 2))
        self.bakes: tuple = ()

    # ------------------------------------------------------------------ the drawing
    def new_source(self, source, baked: bool, serial: int | None = None) -> None:
        """``source`` is the rest drawing (``serial``: the next one unless given, as by undo)."""
        self.serial = self.serial + 1 if serial is None else serial
        self.source = source
        self.baked = bool(baked)
        self._joints = self._art = None
        self.element_of_spline = np.array([sp.element for sp in source.splines], dtype=np.int64)
        self.closed = np.asarray(source.closed_flags(), dtype=bool)

    def default_joints(self, flexible: bool) -> list:
        """Joint kinds inferred from the rest drawing (cached until :meth:`forget_joints`).
        Uses the loader's closed flags (as the operator does), so joint indices match."""
        if self._joints is None:
            rest, o = self.source.rest_points(), self.source.spline_offsets()
            self._joints = pipeline.default_joints(rest, o, self.source.closed_flags(),
                                                   flexible=flexible)
        return self._joints

    def forget_joints(self) -> None:
        """The inferred joints depend on a setting that changed (flexible)."""
        self._joints = None

    def art_mask(self) -> np.ndarray:
        """(S,) bool: the splines of the art itself (not its clips, masks, clones, text boxes)."""
        if self._art is None:
            self._art = np.array([r == "art" for r in self.source.spline_roles()], dtype=bool)
        return self._art

    def _read_back(self, new, offsets: np.ndarray, what: str):
        """``new`` (a re-read of the deformed drawing) if its spline ``offsets`` are the current
        ones; else SplineSkinError ``what``."""
        new_o = np.asarray(new.spline_offsets())
        if len(new_o) != len(offsets) or not np.array_equal(new_o, offsets):
            raise SplineSkinError(what)
        return new

    def bake(self, per_spline: list, offsets: np.ndarray, deformer, T: np.ndarray,
             overrides: dict) -> None:
        """The deformed drawing (control points ``per_spline``, spline ``offsets``) of the pose
        ``T`` (k,2,3) of ``deformer`` (None when none could solve), with joint ``overrides``,
        becomes the rest drawing (SplineSkinError if it reads back with another structure)."""
        new = self._read_back(svgdoc.load(svgwriter.save(self.source, per_spline),
                                          name=self.source.name), offsets,
                              "baking the deformed drawing changed its structure; reset the "
                              "handles' transforms before adding or removing one")
        self.bakes = self.bakes + ((deformer, T.copy(), dict(overrides)),)
        self.new_source(new, baked=True)

    def adopt(self, path, offsets: np.ndarray, positions: np.ndarray) -> None:
        """The deformed drawing was written to ``path``: it becomes the rest drawing and the
        original, the handles at ``positions`` (k,2) on it (SplineSkinError if it reads back
        with another structure than ``offsets``)."""
        new = self._read_back(svgdoc.load(str(path)), offsets,
                              f"{Path(path).name} was written but reads back with another "
                              "structure; it was not made the document")
        self.new_source(new, baked=False)
        self.start(new, positions)

    def revert(self, overrides: dict) -> tuple[np.ndarray, dict]:
        """Revert to Original: the original becomes the rest drawing; returns (the handles'
        places on it (k,2), the joint overrides it had — those of the first bake, else
        ``overrides``); the bakes are forgotten."""
        before = self.bakes[0][2] if self.bakes else overrides
        self.new_source(self.original, baked=False)
        self.bakes = ()
        return self.origins.copy(), dict(before)

    # ------------------------------------------------------------------ the history
    def start(self, original, origins) -> None:
        """``original`` is the drawing as in its file, ``origins`` (k,2) the handles' places on
        it (copied), no bakes: a file opened, a rig applied, the drawing saved and adopted."""
        self.original = original
        self.origins = np.array(origins, dtype=np.float64).reshape(-1, 2)
        self.bakes = ()

    def restore(self, original, origins: np.ndarray, bakes: tuple) -> None:
        """Undo: exactly this history (``origins`` copied)."""
        self.original, self.origins, self.bakes = original, np.array(origins), bakes

    def pull_back(self, P: np.ndarray) -> np.ndarray:
        """Points ``P`` (q,2) of the current rest drawing on the original (:func:`pull_back`)."""
        return pull_back([(d, T) for d, T, _ in self.bakes], P)

    def add(self, P: np.ndarray) -> None:
        """Handles were appended at ``P`` (q,2) on the current rest drawing."""
        self.origins = np.vstack([self.origins, self.pull_back(P)])

    def delete(self, indices) -> None:
        """The handles ``indices`` were removed."""
        self.origins = np.delete(self.origins, indices, axis=0)

    def move(self, index: int, position: np.ndarray) -> None:
        """Handle ``index``'s rest position is now ``position`` (2,)."""
        self.origins = self.origins.copy()
        self.origins[index] = self.pull_back(np.reshape(position, (1, 2)))[0]

    def permute(self, perm: np.ndarray) -> None:
        """The handles were reordered (new index i was old index ``perm[i]``)."""
        self.origins = self.origins[perm]
