"""BBW never returns NaN because of the region mesh (issue 13: gartoon's gtk-media-stop.svg).

The cause was the rectangle lattice's right edge: even rows ended at ``x0 + nx·dx``, odd rows
at ``x1``, an ulp apart; Delaunay made zero-area slivers there whose cotangent weights turned
every BBW weight into NaN. The edge is straight now, and the weights stay BBW.
"""
from __future__ import annotations

import numpy as np
import pytest

from splineskin.core.weights import iglwrap, mesh as region


def _areas(V, F):
    e1, e2 = V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]
    return 0.5 * (e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])


# The icon's handles and bounding box (3 handles inside it), and a few boxes of odd sizes.
BOXES = [((3.5740874, 1.96573, 26.922667, 27.985573), 0)] + [
    (tuple(np.random.default_rng(s).uniform([-50, -50, 1, 1], [50, 50, 90, 90])), s)
    for s in range(1, 8)]


@pytest.mark.parametrize("box, seed", BOXES)
def test_rectangle_mesh_has_no_slivers_and_bbw_is_finite(box, seed):
    x0, y0, a, b = box
    x1, y1 = (a, b) if seed == 0 else (x0 + a, y0 + b)
    w, h = x1 - x0, y1 - y0
    handles = np.array([[x0 + .25 * w, y0 + .25 * h], [x0 + .75 * w, y0 + .5 * h],
                        [x0 + .4 * w, y0 + .75 * h]])
    art = np.array([[x0, y0], [x1, y1]])
    mesh = region.rectangle_mesh(handles, art, vertex_budget=3000)
    areas = _areas(mesh.V, mesh.F)
    assert areas.min() > 1e-6 * areas.max()
    assert region.triangle_min_angles(mesh.V, mesh.F).min() > 15.0
    W = iglwrap.bbw(mesh.V, mesh.F, mesh.handle_vertices, np.eye(3))
    assert np.isfinite(W).all()
    assert np.allclose(W[mesh.handle_vertices], np.eye(3), atol=1e-9)
    assert W.min() > -1e-6 and W.max() < 1 + 1e-6
