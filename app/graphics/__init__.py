"""Qt drawing primitives shared by the canvas, the drag renderer and the animation widgets.

Paths from control points (``paths``), Qt pens and brushes from core's paint values (``paint``)
and the exact resvg render into a ``QImage`` (``render``). Nothing here owns document state or
imports another room of the editor.
"""
