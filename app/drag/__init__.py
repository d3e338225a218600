"""Drag rendering: what the canvas draws while a handle moves, fast enough for 100k curves.

Per-element best-fit affine frames (``frames``), the frozen layers of still art (``layers``),
antialiased sprites of drag clusters (``sprites``, ``clusters``) and the per-element moment sums
with their compiled kernel (``sums``, ``sums_kernel``). The canvas owns one drag renderer; these
modules own no document state.
"""
