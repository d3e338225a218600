"""The drawing view: the scene that mirrors the document, its items, the gestures and the exact view.

:class:`~splineskin.app.canvas.canvas.Canvas` is a ``QGraphicsView`` that owns the scene (art,
handles, ring, rubber band) and the selection, and is built from objects it owns: the gesture
controller (``gestures``), the drag renderer (``splineskin.app.drag``), the exact view drawn by
resvg (``exact``) and the overlays (``overlays``); ``framing`` holds fit and zoom. It reads the
document and pushes undo commands; it never imports the panels or the shell.
"""
