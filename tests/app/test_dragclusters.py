"""app.drag.clusters: neighbouring elements follow a drag under one map of their cluster item,
within the drag tolerance, in paint order, and every cluster item is the identity at rest."""
from __future__ import annotations

import numpy as np
import pytest

from splineskin.app.drag import clusters as dragclusters

from splineskin.app.drag import sums as dragsums
from splineskin.app.drag.frames import DRAG_TOL_PX, ElementAffines
from splineskin.core.skin2d.moments import GroupMoments
from tests.app.test_draglayers import _page
from tests.app.test_editor import _path_distance


def test_partition_makes_short_compact_runs_in_order():
    rng = np.random.default_rng(2)
    lo = np.cumsum(rng.uniform(0.0, 3.0, size=(200, 2)), axis=0)   # a wandering line of boxes
    hi = lo + rng.uniform(0.5, 2.0, size=lo.shape)
    lo[17], hi[17] = np.inf, -np.inf                                  # an element without points
    starts = dragclusters.partition(lo, hi, max_members=6, max_extent=12.0)
    assert starts[0] == 0 and starts[-1] == 200 and np.all(np.diff(starts) >= 1)
    assert np.all(np.diff(starts) <= 6)
    for a, b in zip(starts[:-1], starts[1:]):
        ok = (lo[a:b] <= hi[a:b]).all(axis=1)
        if b - a > 1:
            ext = np.hypot(*(hi[a:b][ok].max(axis=0) - lo[a:b][ok].min(axis=0)))
            assert ext <= 12.0 + 1e-12
    # greedy: a run ends only where the next element would break a limit
    for a, b in zip(starts[:-2], starts[1:-1]):
        grown = np.r_[a:b + 1]
        ok = (lo[grown] <= hi[grown]).all(axis=1)
        ext = np.hypot(*(hi[grown][ok].max(axis=0) - lo[grown][ok].min(axis=0)))
        assert b - a == 6 or ext > 12.0
    assert list(dragclusters.partition(np.zeros((0, 2)), np.zeros((0, 2)))) == [0]


@pytest.mark.parametrize("compiled", [False, True])
def test_group_fits_and_misses_under_any_map_match_their_definitions(compiled, monkeypatch):
    if compiled:
        dragsums.warm_up(wait=True)
    else:   # the numpy twins (what runs while the compiled loops load)
        for name in ("_kernel", "_solve", "_sse", "_groups"):
            monkeypatch.setattr(dragsums, name, None)
    rng = np.random.default_rng(4)
    centres = rng.uniform(-50, 50, size=(9, 1, 1, 2))
    rest = (rng.normal(scale=3.0, size=(9, 3, 4, 2)) + centres).reshape(-1, 4, 2)
    fits = ElementAffines(rest, np.arange(0, 28, 3), np.arange(9), 9)
    moved = rest + 0.02 * rest ** 2 / 50 + rng.normal(scale=0.05, size=rest.shape)
    fits.fit(moved, 0.1)
    P, X = rest.reshape(-1, 2), moved.reshape(-1, 2)
    elem = np.repeat(np.arange(9), 12)
    maps = np.array([[1.0, 0.1, 2.0], [-0.1, 0.95, -1.0]]) + \
        rng.normal(scale=0.01, size=(9, 2, 3))
    want = np.array([(((P[elem == e] @ maps[e, :, :2].T + maps[e, :, 2]) - X[elem == e]) ** 2)
                     .sum() for e in range(9)])
    got = fits.sse_under(maps)
    assert np.all(got >= want) and np.allclose(got, want, rtol=1e-9, atol=1e-9)
    starts = np.array([0, 2, 3, 7, 9])
    C, usable = fits.group_fits(starts)
    assert usable.all()
    for k, (a, b) in enumerate(zip(starts[:-1], starts[1:])):
        m = (elem >= a) & (elem < b)
        sol = np.linalg.lstsq(np.c_[P[m], np.ones(m.sum())], X[m], rcond=None)[0].T
        np.testing.assert_allclose(C[k], sol, atol=1e-9)
    # one affine of everything: every group's map is that affine exactly
    T = np.array([[0.8, -0.6, 10.0], [0.6, 0.8, -4.0]])
    fits.fit(rest @ T[:, :2].T + T[:, 2], 0.1)
    C, usable = fits.group_fits(starts)
    np.testing.assert_allclose(C, np.broadcast_to(T, C.shape), atol=1e-9)
    # (the bound keeps a rounding allowance, √(32 ε Σ|x|²) ~ 1e-5 here)
    assert np.all(np.sqrt(fits.sse_under(C[np.repeat(np.arange(4), np.diff(starts))])) < 1e-4)
    # a run whose points lie on one line has no unique map: not usable
    line = np.zeros((2, 4, 2))
    line[:, :, 0] = np.arange(8).reshape(2, 4)
    flat = ElementAffines(line, np.array([0, 1, 2]), [0, 1], 2)
    flat.fit(line, 0.1)
    C, usable = flat.group_fits(np.array([0, 2]))
    assert not usable[0] and np.array_equal(C[0], dragclusters.IDENTITY)


@pytest.mark.parametrize("sums", ["points", "moments"])
def test_a_drag_moves_whole_clusters_within_the_tolerance_and_rests_exact(make_window,
                                                                         mouse_for, tmp_path,
                                                                         monkeypatch, sums):
    page = tmp_path / "cells.svg"
    _page(page)
    # (this small page's cells are a twentieth of its size: allow clusters of a few cells)
    monkeypatch.setattr(dragclusters, "EXTENT_REL", 0.2)
    # "points": the steps fit the solved points; "moments": the elements' sums come straight
    # from the transforms (core/skin2d/moments.py) and only the exact elements are solved
    monkeypatch.setattr(GroupMoments, "worthwhile", staticmethod(lambda *a: sums == "moments"))
    win = make_window(page)
    canvas, doc = win.canvas, win.doc
    cl = canvas.drag.clusters
    assert 1 < len(cl) < len(canvas.art)             # neighbours share a cluster item
    # paint order: clusters are consecutive runs at their first element's z
    for k, item in enumerate(cl.items):
        a, b = cl.starts[k], cl.starts[k + 1]
        assert item.zValue() == a * 1e-6
        assert all(canvas.art[e].parentItem() is item for e in range(a, b))
    doc.add_handles(np.array([[20.0, 100.0], [500.0, 20.0], [500.0, 180.0]]))
    assert doc.operator_ready, win.messages
    if sums == "moments":
        canvas.drag.moments[2].result()            # built on its thread once the operator is final
    else:
        assert canvas.drag.moments is None
    mouse = mouse_for(canvas)
    start = mouse.press((20.0, 100.0))
    for k in range(1, 6):
        mouse.move_px(start + (1.5 * k, 0.7 * k))
        # with the moments nothing read all the points: the step's full solve never ran
        assert (doc.deferred() is not None) == (sums == "moments")
    assert cl.whole.any(), "some clusters follow the drag under one map"
    assert (dragclusters.moved(cl.shown) & cl.whole).any()
    t = canvas.user_to_view()
    px = float(np.linalg.norm([[t.m11(), t.m12()], [t.m21(), t.m22()]], 2))
    exact = canvas.ensure_builder().build(doc.points)
    for e, (item, want) in enumerate(zip(canvas.art, exact)):
        if cl.whole[cl.of[e]]:
            assert item.transform().isIdentity()       # its cluster item carries the map
        drawn = canvas.art_transform(e).map(item.path())
        assert _path_distance(drawn, want) * px <= DRAG_TOL_PX + 1e-3
        assert _path_distance(want, drawn) * px <= DRAG_TOL_PX + 1e-3
    mouse.release_px(start + (7.5, 3.5))
    assert not cl.whole.any() and not dragclusters.moved(cl.shown).any()
    assert all(item.transform().isIdentity() for item in cl.items)
    exact = canvas.ensure_builder().build(doc.points)
    for e, (item, want) in enumerate(zip(canvas.art, exact)):
        assert canvas.art_transform(e).isIdentity() and item.path() == want


def test_a_new_drawing_removes_the_old_cluster_items(make_window, tmp_path):
    page = tmp_path / "cells.svg"
    _page(page)
    win = make_window(page)
    old = list(win.canvas.drag.clusters.items)
    scene = win.canvas.scene()
    win.canvas.rebuild_art()
    assert all(item.scene() is None for item in old)
    assert all(item.scene() is scene for item in win.canvas.drag.clusters.items)
