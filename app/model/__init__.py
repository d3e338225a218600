"""The editor's model: the live document and everything it owns (no widget is imported here).

:class:`~splineskin.app.model.document.EditorDocument` is the single source of truth of an editing
session: the drawing, the handles (rest positions and transforms), joints, settings, the operator
and its solves, the animation keys, and the background jobs that build weights and operators.
It emits Qt signals; the canvas, panels and shell mirror it and send requests back through its
methods. Undo commands (``commands``) only call document methods. Immutable values
(``values``), the rest/pose helpers (``rest``), the worker thread (``workers``) and the job
builders (``jobs``) live beside it.
"""
