"""Drag clusters: neighbouring elements that follow a drag under one map of their parent item.

During a drag most elements of a big drawing are drawn as their rest path under an affine map
(``app/drag/frames.py``), and on a glyph page thousands of them get a new map on every step
(100k curves: ~3,400 ``setTransform`` calls, a third of a drag step in Python and Qt; ~600
with the clusters, the step's work before painting 16.7–22.9 → 12.8–17.5 ms). Yet
neighbouring glyphs move almost as one: a run of consecutive elements (a word) is drawn well
by *one* affine map. So each element's item is the child of a *cluster* item — a run of at
most :data:`MAX_MEMBERS` consecutive elements (paint order: document order) whose rest
extent is within :data:`EXTENT_REL` of the drawing's — and where one map draws every element
of a cluster within the tolerance, that map goes on the cluster item (one call) and its
elements stay at the identity. Elsewhere the cluster item stays at the identity and its
elements get their own maps or exact paths, as without clusters. At rest every cluster item
is at the identity.

Paint order is kept exactly: a cluster's items are consecutive in document order, the cluster
item sits at its first element's z among the root's children, and its items keep their order
inside it. Thread: UI thread.
"""
from __future__ import annotations

import numpy as np
from PySide6.QtCore import Qt
from PySide6.QtGui import QPainterPath, QTransform
from PySide6.QtWidgets import QGraphicsItem, QGraphicsPathItem

from splineskin.app.graphics.paths import ART_Z_STEP

#: The identity map in SVG matrix order [[a, c, e], [b, d, f]].
IDENTITY = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
#: Most elements under one cluster item (more: one bad element sends more to their own maps).
MAX_MEMBERS = 16
#: Largest rest extent of a cluster (the diagonal of its elements' box) as a fraction of the
#: drawing's diagonal: a larger cluster bends more within itself, so one map fits it less often.
EXTENT_REL = 0.05


class ClusterItem(QGraphicsPathItem):
    """A cluster's parent item: draws nothing itself (no contents, so the view neither asks
    its bounding rect nor culls by it); its children are the cluster's element items."""

    def __init__(self, parent: QGraphicsItem, z: float):
        super().__init__(QPainterPath(), parent)
        self.setFlag(QGraphicsItem.ItemHasNoContents, True)
        self.setAcceptedMouseButtons(Qt.NoButton)
        self.setZValue(z)


def partition(lo: np.ndarray, hi: np.ndarray, max_members: int = MAX_MEMBERS,
              max_extent: float | None = None) -> np.ndarray:
    """(k+1,) int64 first element of each cluster (and the element count at the end): runs of
    consecutive elements, greedy, of at most ``max_members`` whose union box (of the elements'
    rest boxes ``lo``, ``hi``, (e,2) each) has a diagonal of at most ``max_extent`` (default
    :data:`EXTENT_REL` of the union of all boxes). An element larger than that is a cluster
    of its own; elements without points (a box with ``lo > hi``) join any cluster."""
    lo, hi = np.asarray(lo, dtype=np.float64), np.asarray(hi, dtype=np.float64)
    n = len(lo)
    if n == 0:
        return np.zeros(1, dtype=np.int64)
    valid = (lo <= hi).all(axis=1)
    if max_extent is None:
        if valid.any():
            diag = float(np.hypot(*(hi[valid].max(axis=0) - lo[valid].min(axis=0))))
        else:
            diag = 0.0
        max_extent = EXTENT_REL * diag
    starts = [0]
    blo, bhi, count = lo[0].copy(), hi[0].copy(), 1
    for e in range(1, n):
        nlo, nhi = np.minimum(blo, lo[e]), np.maximum(bhi, hi[e])
        if count < max_members and (not valid[e] or
                                    float(np.hypot(*(nhi - nlo))) <= max_extent):
            if valid[e]:
                blo, bhi = nlo, nhi
            count += 1
            continue
        starts.append(e)
        blo, bhi, count = lo[e].copy(), hi[e].copy(), 1
    starts.append(n)
    return np.asarray(starts, dtype=np.int64)


class Clusters:
    """The cluster items of one drawing (module docstring).

    ``starts`` (k+1,) from :func:`partition`; ``of`` (e,) the cluster of each element;
    ``items`` the k :class:`ClusterItem` (children of ``parent``, at their first element's z);
    ``shown`` (k,2,3) the map each cluster item shows (SVG matrix order, identity at rest);
    ``whole`` (k,) bool: the cluster item carries a map and all its elements show their rest
    path at the identity under it; ``pinned`` (k,) bool: never whole (it holds a live picture,
    ``app/drag/pictures.py``, which bends inside its box)."""

    def __init__(self, starts: np.ndarray, parent: QGraphicsItem):
        self.starts = np.asarray(starts, dtype=np.int64)
        k = len(self.starts) - 1
        self.of = np.repeat(np.arange(k), np.diff(self.starts))
        self.items = [ClusterItem(parent, a * ART_Z_STEP) for a in self.starts[:-1].tolist()]
        self.shown = np.tile(IDENTITY, (k, 1, 1))
        self.whole = np.zeros(k, dtype=bool)
        self.pinned = np.zeros(k, dtype=bool)

    def __len__(self) -> int:
        return len(self.items)

    def remove(self) -> None:
        """Take the cluster items (and so the element items) out of their scene."""
        for item in self.items:
            scene = item.scene()
            if scene is not None:
                scene.removeItem(item)
        self.items = []

    def show_maps(self, clusters: np.ndarray, maps: np.ndarray) -> None:
        """Put ``maps`` (c,2,3) on the items of ``clusters`` (c,)."""
        set_maps(self.items, clusters, maps)
        self.shown[clusters] = maps

    def reset(self, clusters: np.ndarray) -> None:
        """Cluster items ``clusters`` back to the identity."""
        clusters = np.asarray(clusters, dtype=np.int64)
        set_maps(self.items, clusters, np.broadcast_to(IDENTITY, (len(clusters), 2, 3)))
        self.shown[clusters] = IDENTITY
        self.whole[clusters] = False


def set_maps(items: list, which: np.ndarray, maps: np.ndarray) -> None:
    """Put ``maps`` (c,2,3, SVG matrix order) on ``items[which]`` (c,): the drag step's hot
    loop, one refilled QTransform (setMatrix costs half of constructing one per item)."""
    q = QTransform()
    fill, put = q.setMatrix, QGraphicsItem.setTransform
    for i, (a, c, tx, b, d, ty) in zip(which.tolist(), maps.reshape(-1, 6).tolist()):
        fill(a, b, 0.0, c, d, 0.0, tx, ty, 1.0)
        put(items[i], q)


def moved(maps: np.ndarray) -> np.ndarray:
    """(k,) bool: which maps (k,2,3) are not the identity."""
    return (maps != IDENTITY).any(axis=(1, 2))

