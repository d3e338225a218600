"""The selected handle's values and kind: the inspector dock bound to the document and canvas.

:class:`HandleEditing` is built beside the window and owns no state: it shows the selected
handle's position, angle, scale and kind in the inspector whenever the document or the
selection changes, and turns typed values and chosen kinds into undo commands. Under automatic
rotations (``app/model/puppet.py``) a typed angle or scale makes the handle *posed*, a typed
position of a pin re-solves the pose around it, and Auto-rotate makes posed handles pins again.

Thread: UI thread.
"""
from __future__ import annotations

import numpy as np

from splineskin.app.model import commands
from splineskin.app.model.values import decompose, similarity_transform


class HandleEditing:
    """The inspector of ``doc``'s selected handle on ``canvas``; edits go to ``undo``;
    ``guard(fn)`` runs an edit and reports its error in one line."""

    def __init__(self, doc, canvas, inspector, undo, guard) -> None:
        self.doc, self.canvas, self.inspector = doc, canvas, inspector
        self._undo, self._guard = undo, guard
        doc.transformsChanged.connect(self.show)
        doc.handlesChanged.connect(self.show)
        doc.settingsChanged.connect(self.show)
        canvas.selectionChanged.connect(lambda i: self.show())
        inspector.valuesEdited.connect(self.edit_values)
        inspector.kindChosen.connect(self.set_kind)

    def show(self) -> None:
        """The inspector shows the selected handle (or nothing)."""
        i, d = self.canvas.selected, self.doc
        if 0 <= i < d.handle_count:
            pos, ang, sc = decompose(d.transforms[i], d.handles[i])
            self.inspector.show_values((i, float(pos[0]), float(pos[1]),
                                        float(np.degrees(ang)), sc),
                                       d.kinds[i] if d.puppet.auto else None)
        else:
            self.inspector.show_values(None)

    def edit_values(self, x: float, y: float, angle_deg: float, scale: float) -> None:
        """Typed values of the selected handle: one undo step."""
        i, d = self.canvas.selected, self.doc
        if not 0 <= i < d.handle_count:
            return
        T = similarity_transform(d.handles[i], [x, y], np.radians(angle_deg), scale)
        if not d.puppet.auto:
            self._guard(lambda: self._undo.push(commands.TransformHandleCommand(
                d, i, d.transforms[i], T, "Edit Handle")))
            return
        _, ang, sc = decompose(d.transforms[i], d.handles[i])
        kinds = list(d.kinds)
        if not (np.isclose(np.degrees(ang), angle_deg, atol=5e-3) and np.isclose(sc, scale)):
            kinds[i] = "posed"
        new = d.transforms.copy()
        new[i] = T
        if tuple(kinds) == d.kinds and d.puppet.ready():
            new = d.puppet.solve(new, d.transforms, settle=True)
        self._guard(lambda: self._undo.push(commands.SetPoseCommand(d, new, kinds,
                                                                    "Edit Handle")))

    def set_kind(self, kind: str) -> None:
        """The selected handles become ``kind`` (the inspector, the handle menu; one undo step;
        ``"pin"`` is Auto-rotate)."""
        d = self.doc
        chosen = [i for i in self.canvas.selection if 0 <= i < d.handle_count]
        kinds = list(d.kinds)
        for i in chosen:
            kinds[i] = kind
        if chosen and tuple(kinds) != d.kinds:
            text = "Auto-rotate" if kind == "pin" else f"Make {kind.capitalize()}"
            self._guard(lambda: self._undo.push(commands.SetPoseCommand(d, d.transforms, kinds,
                                                                        text)))
