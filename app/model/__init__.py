"""The editor's model: the live document and everything it owns (no widget is imported here).

:class:`~splineskin.app.model.document.EditorDocument` is the single source of truth of an editing
session: the drawing, the handles (rest positions and transforms), joints, settings, the operator
and its solves, the animation keys, and the background jobs that build weights and operators.
It emits Qt signals; the canvas, panels and shell mirror it and send requests back through its
methods. It is built from parts it owns, each the single owner of its state: the solver
(``solving``: operator, points, solves, worker jobs), the animation track (``animation``: keys,
frame), the rest drawing and its bake history (``rest``) and the rest edits (``rest_edits``:
add / remove / move handles, bake, revert; no state). Undo commands (``commands``) only call
document methods. Immutable values (``values``), the rig conversions (``rigs``), the worker
thread (``workers``) and the job builders (``jobs``) live beside it.
"""
