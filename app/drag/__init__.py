"""Drag rendering: what the canvas draws while a handle moves, fast enough for 100k curves.

The canvas owns one :class:`~splineskin.app.drag.frames.DragRenderer` (``frames``), which owns
the rest: the per-element affine fits (``affines``), the frozen layers of still art
(``layers``), antialiased sprites of drag clusters (``sprites``, ``clusters``) and the
per-element moment sums with their compiled kernel (``sums``, ``sums_kernel``). None of it
owns document state, and none of it imports ``splineskin.app.canvas``.
"""
