"""Dock panels: the drawing's settings and the handle inspector.

Panels own no state: they show the document's values and send edits back as undo commands or
document calls. They never import the canvas.
"""
