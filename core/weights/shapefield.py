"""Bounded biharmonic weights on the shape region: per component, with the lookup rules.

:func:`solve` takes a :class:`core.weights.shape.ShapeRegion` and the handles and returns a
:class:`ShapeWeights`:

* **handles** — a handle inside a component is a vertex of its mesh; a handle outside every
  component joins the nearest one (it moves onto it, just inside; a message says so); a
  handle closer to the boundary than a small clearance moves inside by that clearance;
* **components with handles** are meshed together (:func:`core.weights.shapemesh.shape_mesh`)
  and BBW is solved on each one separately (weights of a handle are 0 on other components);
* **components without handles** take, everywhere, the weights at their nearest point on a
  component that has handles (a loose eye follows the head and keeps its shape);
* **lookup** (:meth:`ShapeWeights.evaluate`) — a point on a rest curve (within the curve
  sampling distance) is looked up in its own spline's component, never across a gap: when it
  lies outside that component's mesh (the margin or the polygon fit leaves it just outside) it
  is clamped to the nearest point of that component's mesh boundary. Other points use the
  component they lie in, else the nearest one.
"""
from __future__ import annotations

import time

import numpy as np
import shapely
from scipy.spatial import cKDTree

from splineskin.core.errors import WeightsError
from splineskin.core.weights import bbwqp, shapemesh
from splineskin.core.weights.rules import normalise_weights
from splineskin.core.weights.shape import ShapeRegion, part_of_points

_SQRT3 = np.sqrt(3.0)


class ShapeWeights:
    """Weights on a shape region (see the module docstring). Immutable after :func:`solve`.

    Attributes: ``region`` (ShapeRegion), ``mesh`` (RegionMesh of the components with handles),
    ``face_part`` (m,) component of each triangle, ``vertex_weights`` (n,k), ``raw_weights``
    (n,k) the solver's weights before normalisation (warm starts of the next handle set),
    ``meshed`` (P,) bool, ``constant`` (P,k) weights of the components without handles,
    ``handles`` (k,2) where each handle's vertex is, ``handle_part`` (k,), ``messages`` [str],
    ``timings`` {str: s}.
    """

    def __init__(self, region: ShapeRegion, mesh, face_part, vertex_weights, handles, handle_part,
                 messages, timings, violation, raw_weights=None):
        self.region = region
        self.mesh = mesh
        self.face_part = face_part
        self.vertex_weights = vertex_weights
        self.raw_weights = vertex_weights if raw_weights is None else raw_weights
        self.handles = handles
        self.handle_part = handle_part
        self.messages = list(messages)
        self.timings = dict(timings)
        self.violation = violation
        P = len(region.parts)
        self.meshed = np.zeros(P, bool)
        self.meshed[np.unique(face_part)] = True
        self._boundary = _boundary_edges(mesh.F, face_part)
        self._edge_trees: dict[int, tuple] = {}
        self._curve_tree = cKDTree(region.curve_samples) if len(region.curve_samples) else None
        rims = [shapely.get_coordinates(shapely.boundary(p)) for p in region.parts]
        self._rim_tree = cKDTree(np.vstack(rims))
        self._rim_part = np.repeat(np.arange(P), [len(r) for r in rims])
        self.constant = np.zeros((P, vertex_weights.shape[1]))
        self._loose_constants()

    # -- lookup -------------------------------------------------------------------------------
    def evaluate(self, P: np.ndarray) -> np.ndarray:
        """Weights (q,k) at points ``P`` (q,2): the rules of the module docstring."""
        faces, bary = self.mesh.locate(P)
        fpart = np.where(faces >= 0, self.face_part[np.maximum(faces, 0)], -1)
        target = np.full(len(P), -1, np.int64)
        if self._curve_tree is not None:
            d, j = self._curve_tree.query(P, distance_upper_bound=self.region.spacing)
            near = np.isfinite(d)
            target[near] = self.region.curve_sample_part[j[near]]
        free = target < 0
        target[free] = fpart[free]
        free = target < 0
        if free.any():
            target[free] = part_of_points(self.region.parts, P[free])
            free = target < 0
            if free.any():       # outside every part: the part of the nearest rim vertex
                _, j = self._rim_tree.query(P[free])
                target[free] = self._rim_part[j]
        out = np.empty((len(P), self.vertex_weights.shape[1]))
        inside = (fpart == target) & (faces >= 0)
        out[inside] = _interpolate(self.mesh.F, self.vertex_weights, faces[inside], bary[inside])
        loose = ~self.meshed[target]
        out[loose] = self.constant[target[loose]]
        clamp = ~inside & ~loose
        for part in np.unique(target[clamp]):
            rows = np.flatnonzero(clamp & (target == part))
            out[rows] = self._clamped(P[rows], int(part))
        return out

    def start_for(self, V: np.ndarray, part: int, handles: np.ndarray) -> np.ndarray:
        """A guess of the raw weights (n,c) at vertices ``V`` (n,2) of a new mesh of component
        ``part`` for its handles ``handles`` (c,2): this solve's raw weights of the same handle
        (one placed at the same point), interpolated — clamped to the mesh boundary outside
        it — and NaN columns for handles it did not have (:func:`bbwqp.bbw`'s ``start``)."""
        out = np.full((len(V), len(handles)), np.nan)
        if not self.meshed[part]:
            return out
        mine = np.flatnonzero(self.handle_part == part)
        cols, olds = [], []
        for i, h in enumerate(handles):
            same = mine[np.all(self.handles[mine] == h, axis=1)]
            if len(same):
                cols.append(i)
                olds.append(int(same[0]))
        if not cols:
            return out
        raw = self.raw_weights[:, olds]
        faces, bary = self.mesh.locate(V)
        inside = faces >= 0
        inside[inside] = self.face_part[faces[inside]] == part
        guess = np.empty((len(V), len(olds)))
        guess[inside] = _interpolate(self.mesh.F, raw, faces[inside], bary[inside])
        if (~inside).any():
            guess[~inside] = self._clamped(V[~inside], int(part), raw)
        out[:, cols] = guess
        return out

    def _clamped(self, P: np.ndarray, part: int, values: np.ndarray | None = None) -> np.ndarray:
        """Weights (or other ``values`` (n,·) per mesh vertex) at the nearest point of component
        ``part``'s mesh boundary to each of P."""
        if part not in self._edge_trees:
            E = self._boundary[self._boundary[:, 2] == part, :2]
            V = self.mesh.V
            self._edge_trees[part] = (E, cKDTree((V[E[:, 0]] + V[E[:, 1]]) / 2.0))
        E, tree = self._edge_trees[part]
        kk = min(8, len(E))
        _, cand = tree.query(P, k=kk)
        cand = cand.reshape(len(P), kk)
        V = self.mesh.V
        W = self.vertex_weights if values is None else values
        a, b = V[E[cand, 0]], V[E[cand, 1]]                       # (q,kk,2)
        v = b - a
        t = np.clip(np.einsum("qkd,qkd->qk", P[:, None, :] - a, v)
                    / np.maximum(np.einsum("qkd,qkd->qk", v, v), 1e-300), 0.0, 1.0)
        dist = np.hypot(*(P[:, None, :] - a - t[..., None] * v).transpose(2, 0, 1))
        best = np.argmin(dist, axis=1)
        rows = np.arange(len(P))
        e, tb = E[cand[rows, best]], t[rows, best][:, None]
        return (1.0 - tb) * W[e[:, 0]] + tb * W[e[:, 1]]

    def _loose_constants(self) -> None:
        loose = np.flatnonzero(~self.meshed)
        if len(loose) == 0:
            return
        parts = np.array(self.region.parts, dtype=object)
        meshed = np.flatnonzero(self.meshed)
        # (an R-tree of the meshed parts: exact distances only where the boxes are near)
        which, near = shapely.STRtree(parts[meshed]).query_nearest(parts[loose],
                                                                    all_matches=False)
        nearest = np.empty(len(loose), np.int64)
        nearest[which] = meshed[near]
        lines = shapely.shortest_line(parts[loose], parts[nearest])
        ends = shapely.get_coordinates(shapely.get_point(lines, 1))
        for part in np.unique(nearest):
            rows = nearest == part
            self.constant[loose[rows]] = self._clamped(ends[rows], int(part))


def _interpolate(F, W, faces, bary) -> np.ndarray:
    tri = F[faces]
    return (bary[:, 0:1] * W[tri[:, 0]] + bary[:, 1:2] * W[tri[:, 1]]
            + bary[:, 2:3] * W[tri[:, 2]])


def _boundary_edges(F: np.ndarray, face_part: np.ndarray) -> np.ndarray:
    """(e,3) [vertex, vertex, component] of the edges that belong to one triangle only."""
    E = np.vstack([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
    owner = np.tile(face_part, 3)
    key = np.sort(E, axis=1)
    _, inv, counts = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    single = counts[inv.ravel()] == 1
    return np.column_stack([E[single], owner[single]]).astype(np.int64)


# --- handles --------------------------------------------------------------------------------

def place_handles(region: ShapeRegion, H: np.ndarray, clearance: float
                  ) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """Where each handle's vertex goes, its component, and messages (module docstring)."""
    parts = region.parts
    where = part_of_points(parts, H)
    placed = H.copy()
    messages = []
    tree = shapely.STRtree(parts)
    for i in range(len(H)):
        pt = shapely.Point(H[i])
        if where[i] < 0:
            where[i] = int(tree.query_nearest(pt, all_matches=False)[0])
            dist = shapely.distance(pt, parts[where[i]])
            messages.append(f"handle {i + 1} is outside the drawing: it joins the nearest part "
                            f"({dist:.3g} units away)")
        part = parts[where[i]]
        edge = shapely.get_coordinates(shapely.shortest_line(pt, part.boundary))[1]
        if where[i] >= 0 and part.contains(pt) and np.hypot(*(H[i] - edge)) >= clearance:
            continue
        placed[i] = _inside_near(part, edge, H[i], clearance)
    order = np.lexsort(placed.T)
    same = np.flatnonzero(np.all(np.diff(placed[order], axis=0) == 0, axis=1))
    if len(same):
        i, j = sorted((int(order[same[0]]), int(order[same[0] + 1])))
        raise WeightsError(f"handles {i} and {j} join the drawing at the same point; "
                           "move one of them onto the art")
    return placed, where, messages


def _inside_near(part, edge: np.ndarray, h: np.ndarray, clearance: float) -> np.ndarray:
    """A point inside ``part`` about ``clearance`` from its boundary point ``edge``, on the side
    away from ``h`` when ``h`` is outside, towards it when inside."""
    inside = part.contains(shapely.Point(h))
    u = (h - edge) if inside else (edge - h)
    n = np.hypot(*u)
    if n == 0:
        return np.asarray(shapely.get_coordinates(part.point_on_surface())[0])
    u = u / n
    for step in (1.0, 0.5, 0.25, 0.1):
        q = edge + step * clearance * u
        if part.contains(shapely.Point(q)):
            return q
    return np.asarray(shapely.get_coordinates(part.point_on_surface())[0])


# --- solve ------------------------------------------------------------------------------------

def solve(region: ShapeRegion, H: np.ndarray, *, vertex_budget: int = 3000, density: float = 1.0,
          stage=None, warm: ShapeWeights | None = None) -> ShapeWeights:
    """BBW of handles ``H`` (k,2) on ``region`` → :class:`ShapeWeights`. Raises WeightsError.

    ``warm``: the weights of an earlier handle set on the same region (the editor's, before a
    handle was added, moved or removed); its solve of the handles both sets share starts the
    solver (:meth:`ShapeWeights.start_for`). The weights are the same with or without it (the
    solver's optimum is unique), only sooner.
    """
    t0 = time.perf_counter()
    k = len(H)
    parts = region.parts
    where0 = part_of_points(parts, H)
    own = sorted(set(where0[where0 >= 0].tolist())) or None
    area = sum(parts[j].area for j in own) if own else max(p.area for p in parts)
    clearance = 0.1 * np.sqrt(2.0 * area / (_SQRT3 * vertex_budget))
    placed, hpart, messages = place_handles(region, H, clearance)
    meshed = sorted(set(hpart.tolist()))
    mesh, local_part = shapemesh.shape_mesh([parts[j] for j in meshed], placed,
                                            vertex_budget=vertex_budget, density=density)
    face_part = np.asarray(meshed, np.int64)[local_part]
    timings = {"mesh": time.perf_counter() - t0}
    if stage is not None:
        stage(0.3, f"weights: shape mesh of {len(mesh.V)} vertices, {len(meshed)} of "
                   f"{len(parts)} parts")
    t1 = time.perf_counter()
    W = np.zeros((len(mesh.V), k))
    raw_all = np.zeros((len(mesh.V), k))
    warm = warm if warm is not None and warm.region is region else None
    violation = 0.0
    for part in meshed:
        faces = face_part == part
        verts = np.unique(mesh.F[faces])
        local = np.full(len(mesh.V), -1, np.int64)
        local[verts] = np.arange(len(verts))
        hs = np.flatnonzero(hpart == part)
        if len(hs) == 1:
            W[verts, hs[0]] = raw_all[verts, hs[0]] = 1.0
            continue
        start = None if warm is None else warm.start_for(mesh.V[verts], part, placed[hs])
        raw = bbwqp.bbw(mesh.V[verts], local[mesh.F[faces]], local[mesh.handle_vertices[hs]],
                        start=start)
        Wp, v = normalise_weights(raw, "BBW solver")
        W[np.ix_(verts, hs)] = Wp
        raw_all[np.ix_(verts, hs)] = raw
        violation = max(violation, v)
    timings["weights"] = time.perf_counter() - t1
    W = np.ascontiguousarray(W)
    W.flags.writeable = False
    raw_all.flags.writeable = False
    return ShapeWeights(region, mesh, face_part, W, placed, hpart, messages, timings, violation,
                        raw_all)
