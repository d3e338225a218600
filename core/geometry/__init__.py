"""Plane geometry on numpy arrays, no SVG and no solver.

- :mod:`.bezier` — cubic Bézier curves (s,4,2): Bernstein basis, evaluation, Gram matrix,
  splitting, lines and quadratics raised to cubics
- :mod:`.affine` — 2D affine maps (2,3): construction, composition, inversion, application
- :mod:`.compare` — geometric distances between splines (tests, benchmarks)
"""
