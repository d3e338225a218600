"""The drawing view: the scene that mirrors the document, its items, the gestures and the exact view.

:class:`~splineskin.app.canvas.canvas.Canvas` is a ``QGraphicsView`` that owns the scene (art,
handles, overlays), the input handling (``gestures``), the drag rendering (``splineskin.app.drag``)
and the settled view drawn by resvg (``exact``, ``render``). It reads the document and pushes
undo commands; it never imports the panels or the shell.
"""
