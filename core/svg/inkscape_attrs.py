"""Inkscape's shape parameters: attributes from which Inkscape rebuilds an element's geometry.

Inkscape draws an element with ``sodipodi:type="arc"`` (``star``, ``spiral``,
``inkscape:offset``) or a live path effect (``inkscape:path-effect``, ``inkscape:original-d``)
from these parameters, not from its ``d``: a deformed ``d`` next to them comes out undeformed
there (issue 26). The splice writer (:func:`splineskin.core.svg.tags.rewrite_element`) leaves
them out of every element whose geometry it rewrites; every other program draws the ``d``
alone, so nothing else changes. The names are as Inkscape writes them, prefix included.

Example
-------
>>> shape_parameter("sodipodi:type"), shape_parameter(b"inkscape:original-d"), shape_parameter("d")
(True, True, False)
"""
from __future__ import annotations

#: Arcs, stars and polygons, spirals, offsets, live path effects; and the node types of the
#: old path data (stale once the curves are re-fitted or split).
SHAPE_PARAMETERS = frozenset(
    [f"sodipodi:{a}" for a in ("type", "cx", "cy", "rx", "ry", "start", "end", "open",
                               "arc-type", "sides", "r1", "r2", "arg1", "arg2", "argument",
                               "revolution", "expansion", "radius", "t0", "original",
                               "nodetypes")]
    + [f"inkscape:{a}" for a in ("flatsided", "rounded", "randomized", "original-d",
                                 "path-effect", "original", "radius", "href")])


def shape_parameter(name: str | bytes) -> bool:
    """Whether attribute ``name`` (as written, ``prefix:local``) is one of
    :data:`SHAPE_PARAMETERS`."""
    if isinstance(name, bytes):
        name = name.decode("utf-8", "replace")
    return name in SHAPE_PARAMETERS
