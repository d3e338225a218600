"""Dock panels and small windows: the drawing's settings (``settings``), the handle inspector
(``inspector``), the Problems log (``problems``) and the gestures help (``gestures``).

Panels own no state of the drawing: they show the document's values and send edits back as
signals that the window turns into undo commands or document calls. They never import the
canvas (nor the canvas them).
"""
