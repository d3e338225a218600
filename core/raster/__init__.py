"""Pixels: the forward triangle rasteriser that warps a picture through a deformation
(:mod:`.triangles`) and the picture codec with its limits (:mod:`.codec`). No SVG here: the
SVG side (which picture, where, through which map) is :mod:`splineskin.core.svg.picture`."""
