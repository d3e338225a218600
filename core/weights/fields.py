"""Skinning weight fields w_j(x): bounded biharmonic, Shepard and harmonic coordinates.

A :class:`WeightField` maps any points (q,2) to weights (q,k) that are non-negative and sum to
1 per row; the solver (:mod:`core.skinning`) evaluates it at the Gauss–Legendre points of every
curve, so :meth:`WeightField.evaluate` is fully vectorised (~50 ms for 200k points).

* ``bbw`` (default) — bounded biharmonic weights (Jacobson, Baran, Popović, Sorkine 2011),
  solved by our active-set QP (:mod:`core.weights.bbwqp`, the same optimum as ``igl.bbw``),
  clipped to [0,1] and normalised (:mod:`core.weights.rules`),
  interpolated barycentrically, on one of two regions (:data:`REGIONS`):

  - ``shape`` (the default when the drawing is given): the painted area of the art grown by a
    gap-aware margin (:mod:`core.weights.shape`), meshed per component
    (:mod:`core.weights.shapemesh`), solved per component with the lookup rules of
    :mod:`core.weights.shapefield` (weights never cross a gap of the art). When the art paints
    no usable area (only hairlines, degenerate input) the rectangle is used instead and
    :attr:`WeightField.messages` says so;
  - ``rectangle``: a padded rectangle around the art and the handles
    (:func:`core.weights.mesh.rectangle_mesh`); points outside it take the value at the
    nearest rectangle point.
* ``shepard`` — inverse-distance weights of power 2, as in the paper's reference implementation:
  ``w_j(x) = ‖x−h_j‖⁻² / Σ_i ‖x−h_i‖⁻²``, exactly 1/0 at a handle. No mesh.
* ``harmonic`` — harmonic coordinates (Joshi, Meyer, DeRose, Green, Sanocki 2007): the handles
  in order are the vertices of a closed cage; weights are piecewise linear on the cage and
  harmonic inside (cotangent Laplacian via ``igl.harmonic``); points outside take the value of
  the nearest cage point.

Example
-------
>>> import numpy as np
>>> field = compute_weights("shepard", np.array([[0.0, 0.0], [2.0, 0.0]]), np.zeros((0, 2)))
>>> field.evaluate(np.array([[1.0, 0.0], [0.0, 0.0]])).tolist()
[[0.5, 0.5], [1.0, 0.0]]
"""
from __future__ import annotations

import time
from typing import Callable

import numpy as np
from scipy.spatial import cKDTree

from splineskin.core.weights import bbwqp, iglwrap
from splineskin.core.weights import mesh as region
from splineskin.core.weights import shape as shapemod
from splineskin.core.weights import shapefield
from splineskin.core.weights.cage import cage_mesh, nearest_on_polygon
from splineskin.core.weights.rules import normalise_weights, shepard_weights
from splineskin.core.errors import Cancelled, WeightsError

WEIGHT_KINDS = ("bbw", "shepard", "harmonic")
#: Domains of the BBW weights: the drawing's own painted shape, or a padded rectangle.
REGIONS = ("shape", "rectangle")
#: Handles closer than this fraction of the drawing's diagonal are rejected (a double click,
#: not a rig: two point constraints that close make the weights meaningless).
HANDLE_SEPARATION = 1e-3
#: Shepard has no mesh; the solver's quadrature density uses this fraction of the diagonal.
SHEPARD_EDGE_FRACTION = 1.0 / 64.0


class WeightField:
    """Weights of ``k`` handles over the plane (immutable after construction).

    Attributes
    ----------
    kind : str
        One of :data:`WEIGHT_KINDS`.
    handles : (k,2) float64 array
        Rest positions of the handles (read-only copy).
    mesh : core.region.RegionMesh or None
        The triangulated domain (``None`` for Shepard).
    vertex_weights : (n,k) float64 array or None
        Weights at ``mesh.V`` (rows sum to 1, values in [0,1]).
    mesh_edge_length : float
        Typical edge length of the mesh near the art (Shepard: diagonal / 64); the solver sizes
        its quadrature with it.
    timings : dict[str, float]
        Seconds spent in ``"mesh"`` and ``"weights"``.
    bound_violation : float
        How far the raw solver output left [0,1] before clipping (0 for Shepard).
    region : str or None
        ``"shape"`` or ``"rectangle"`` for BBW (the region actually used), None otherwise.
    messages : list of str
        What the user should know (a handle that joined the nearest part, a fallback to the
        rectangle); the editor shows them in its status bar, the CLI prints them.

    Thread: ``evaluate`` is a pure function of its input; call it from any thread.
    """

    def __init__(self, kind: str, handles: np.ndarray, *, mesh=None, vertex_weights=None,
                 mesh_edge_length: float, timings: dict[str, float], bound_violation: float = 0.0,
                 cage: np.ndarray | None = None, region: str | None = None,
                 shape: shapefield.ShapeWeights | None = None, messages=()):
        self.kind = kind
        self.handles = np.array(handles, dtype=np.float64)
        self.handles.flags.writeable = False
        self.mesh = mesh
        self.vertex_weights = vertex_weights
        if vertex_weights is not None:
            vertex_weights.flags.writeable = False
        self.mesh_edge_length = float(mesh_edge_length)
        self.timings = dict(timings)
        self.bound_violation = float(bound_violation)
        self._cage = cage
        self.region = region
        self.shape = shape
        self.messages = list(messages)

    def __repr__(self) -> str:
        n = None if self.mesh is None else len(self.mesh.V)
        return f"WeightField(kind={self.kind!r}, k={len(self.handles)}, mesh_vertices={n})"

    def evaluate(self, points: np.ndarray) -> np.ndarray:
        """Weights at ``points``.

        Parameters
        ----------
        points : (q,2) float64 array

        Returns
        -------
        (q,k) float64 array, rows summing to 1, values in [0,1].

        Cost: O(q k) plus, for mesh kinds, a spatial sort and point location (~50 ms for 200k
        points at the default budget).
        """
        P = np.asarray(points, dtype=np.float64)
        if P.ndim != 2 or P.shape[1] != 2:
            raise ValueError(f"points must be (q,2), got {P.shape}")
        if not np.isfinite(P).all():
            raise ValueError("points must be finite (got NaN or inf)")
        if self.kind == "shepard":
            return shepard_weights(P, self.handles)
        if self.shape is not None:
            return self.shape.evaluate(P)
        if self.kind == "bbw":
            # The nearest point of a rectangle is the coordinate-wise clamp.
            lo, hi = self.mesh.bounds[:2], self.mesh.bounds[2:]
            faces, bary = self.mesh.locate(np.clip(P, lo, hi))
            lost = faces < 0
            if lost.any():
                # Only rounding on the rectangle's rim can miss; take the nearest vertex there.
                faces[lost], bary[lost] = self._nearest_vertex_face(P[lost])
            return self._interpolate(faces, bary)
        return self._evaluate_harmonic(P)

    def _interpolate(self, faces: np.ndarray, bary: np.ndarray) -> np.ndarray:
        W = self.vertex_weights
        tri = self.mesh.F[faces]
        out = bary[:, 0:1] * W[tri[:, 0]]
        out += bary[:, 1:2] * W[tri[:, 1]]
        out += bary[:, 2:3] * W[tri[:, 2]]
        return out

    def _nearest_vertex_face(self, P: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        vertex = cKDTree(self.mesh.V).query(P)[1]
        face_of_vertex = np.empty(len(self.mesh.V), np.int64)
        F = self.mesh.F
        for col in (2, 1, 0):       # every vertex is in some face (RegionMesh guarantees it)
            face_of_vertex[F[:, col]] = np.arange(len(F))
        faces = face_of_vertex[vertex]
        bary = (F[faces] == vertex[:, None]).astype(np.float64)
        return faces, bary

    def _evaluate_harmonic(self, P: np.ndarray) -> np.ndarray:
        k = len(self.handles)
        out = np.empty((len(P), k))
        faces, bary = self.mesh.locate(P)
        inside = faces >= 0
        out[inside] = self._interpolate(faces[inside], bary[inside])
        outside = ~inside
        if outside.any():
            # Outside the cage: the piecewise-linear cage value at the nearest cage point.
            edge, t, _ = nearest_on_polygon(P[outside], self._cage)
            vals = np.zeros((len(edge), k))
            rows = np.arange(len(edge))
            vals[rows, edge] = 1.0 - t
            vals[rows, (edge + 1) % k] += t
            out[outside] = vals
        return out


def min_handle_distance(handles, art_points) -> float:
    """The least distance two of ``handles`` (k,2) may be apart on a drawing whose control
    points are ``art_points`` (p,2): :data:`HANDLE_SEPARATION` times the diagonal of the
    bounding box of both (:func:`compute_weights` refuses closer pairs). Cost O(k + p).

    >>> min_handle_distance(np.array([[0.0, 0.0], [3.0, 4.0]]), np.zeros((0, 2)))
    0.005
    """
    H = np.asarray(handles, dtype=np.float64).reshape(-1, 2)
    A = np.asarray(art_points, dtype=np.float64).reshape(-1, 2)
    return HANDLE_SEPARATION * _extent(H, A)


def _check_inputs(kind, handles, art_points, vertex_budget) -> tuple[np.ndarray, np.ndarray]:
    if kind not in WEIGHT_KINDS:
        raise WeightsError(f"unknown weight kind {kind!r}; expected one of {', '.join(WEIGHT_KINDS)}")
    H = np.asarray(handles, dtype=np.float64)
    if H.ndim != 2 or H.shape[1] != 2:
        raise ValueError(f"handles must be (k,2), got {H.shape}")
    A = np.asarray(art_points, dtype=np.float64)
    if A.size == 0:
        A = np.zeros((0, 2))
    if A.ndim != 2 or A.shape[1] != 2:
        raise ValueError(f"art_points must be (p,2), got {A.shape}")
    if isinstance(vertex_budget, bool) or int(vertex_budget) != vertex_budget or vertex_budget < 50:
        raise ValueError(f"vertex_budget must be an integer ≥ 50, got {vertex_budget!r}")
    if len(H) == 0:
        raise WeightsError("no handles: place at least one handle to compute weights")
    bad = np.flatnonzero(~np.isfinite(H).all(axis=1))
    if len(bad):
        raise WeightsError(f"handle {bad[0]} has a non-finite position {H[bad[0]].tolist()}")
    if not np.isfinite(A).all():
        raise WeightsError("the drawing has non-finite (NaN or inf) control points")
    close = close_handles(H, A)
    if close is not None:
        i, j, dist, tol = close
        raise WeightsError(f"handles {i} and {j} are {dist:.3g} apart (at {H[i, 0]:.6g},"
                           f"{H[i, 1]:.6g}); handles must be at least {tol:.3g} apart")
    return H, A


def close_handles(handles: np.ndarray, art_points: np.ndarray):
    """The first pair of handles closer than the weights allow, as (i, j, distance, minimum),
    or None. The minimum is :data:`HANDLE_SEPARATION` of the diagonal of handles (k,2) and art
    points (p,2) together; the weights refuse closer handles, and a rig loader can say so
    before any work (:func:`splineskin.core.rig.load_drawing`).

    >>> close_handles(np.array([[0.0, 0], [5e-4, 0], [1, 1]]), np.zeros((0, 2)))[:2]
    (0, 1)
    """
    H = np.asarray(handles, dtype=np.float64).reshape(-1, 2)
    if len(H) < 2 or not np.isfinite(H).all():
        return None
    A = np.asarray(art_points, dtype=np.float64).reshape(-1, 2)
    tol = min_handle_distance(H, A if np.isfinite(A).all() else np.zeros((0, 2)))
    pairs = sorted(cKDTree(H).query_pairs(tol))
    if not pairs:
        return None
    i, j = pairs[0]
    return i, j, float(np.hypot(*(H[i] - H[j]))), tol


def _extent(H: np.ndarray, A: np.ndarray) -> float:
    """Diagonal of the bbox of handles and art; :data:`core.region.MIN_SIZE` when it is ~0."""
    allp = np.vstack([H, A])
    extent = float(np.hypot(*np.ptp(allp, axis=0)))
    if extent <= 1e-9 * (1.0 + float(np.abs(allp).max())):
        extent = region.MIN_SIZE
    return extent


def shape_region(source, *, expand: float = shapemod.DEFAULT_EXPAND) -> shapemod.ShapeRegion:
    """The shape region of a Document, or of bare splines ``(rest, offsets, closed)``."""
    if isinstance(source, shapemod.ShapeRegion):
        return source
    if isinstance(source, tuple):
        rest, offsets, closed = source
        return shapemod.from_curves(np.asarray(rest, dtype=np.float64), np.asarray(offsets),
                                    np.asarray(closed, dtype=bool), expand=expand)
    return shapemod.from_document(source, expand=expand)


def compute_weights(kind: str, handles: np.ndarray, art_points: np.ndarray, *,
                    vertex_budget: int = 3000, region: str | None = None, shape_source=None,
                    expand: float = shapemod.DEFAULT_EXPAND, density: float = 1.0,
                    warm: WeightField | None = None,
                    progress: Callable[[float, str], None] | None = None,
                    cancelled: Callable[[], bool] | None = None) -> WeightField:
    """Compute the weight field of ``handles`` for the drawing whose control points are ``art_points``.

    Parameters
    ----------
    kind : str
        ``"bbw"``, ``"shepard"`` or ``"harmonic"`` (:data:`WEIGHT_KINDS`).
    handles : (k,2) float64 array
        Handle rest positions; for ``harmonic``, the cage polygon in order.
    art_points : (p,2) float64 array
        Every control point of the drawing (the rectangle must contain them).
    vertex_budget : int
        Maximum mesh vertices (bbw, harmonic), independent of the number of curves.
    region : "shape" | "rectangle" | None
        BBW's domain (:data:`REGIONS`); None: ``shape`` when ``shape_source`` is given, else
        ``rectangle``. Harmonic coordinates always use their cage, Shepard no domain.
    shape_source : core.svg.document.Document, (rest, offsets, closed) or ShapeRegion, optional
        The drawing whose painted shape is the region (needed for ``region="shape"``).
    expand : float
        The shape region's margin, user units (never closes a gap of the art).
    density : float
        Multiplies the shape mesh's vertex count (the editor's mesh density), ≤ the budget.
    warm : WeightField, optional
        An earlier field of this drawing (before a handle edit): BBW on the shape region starts
        its solver from it (:func:`core.weights.shapefield.solve`). Same weights, sooner.
    progress : callable(fraction, label), optional
    cancelled : callable() -> bool, optional
        Checked between stages; when it returns True, :class:`core.errors.Cancelled` is raised.

    Returns
    -------
    WeightField
        For ``region="shape"`` on art that paints no usable area, the rectangle's field with a
        message in :attr:`WeightField.messages` (a fallback, never an error).

    Raises
    ------
    WeightsError
        Unknown kind or region, no handles, handles closer than 0.1% of the drawing's size,
        NaN/inf, an invalid harmonic cage, or a solver failure.
    ValueError
        ``handles`` or ``art_points`` not (·,2), a bad ``vertex_budget``.

    Cost: bbw ≈ 0.1–0.5 s mesh + 0.3 s solve at 3000 vertices and 4 handles; harmonic ≈ 0.1 s;
    shepard ≈ 0. Slow kinds belong in a worker thread.
    """
    H, A = _check_inputs(kind, handles, art_points, vertex_budget)
    region = region or ("shape" if shape_source is not None else "rectangle")
    if region not in REGIONS:
        raise WeightsError(f"unknown region {region!r}; expected one of {', '.join(REGIONS)}")
    if region == "shape" and shape_source is None and kind == "bbw":
        raise WeightsError("the shape region needs the drawing (shape_source)")

    def stage(fraction: float, label: str) -> None:
        if cancelled is not None and cancelled():
            raise Cancelled(f"weights computation cancelled ({label})")
        if progress is not None:
            progress(fraction, label)

    stage(0.0, "weights: start")
    if kind == "shepard":
        diag = _extent(H, A)
        stage(1.0, "weights: done")
        return WeightField(kind, H, mesh_edge_length=diag * SHEPARD_EDGE_FRACTION,
                           timings={"mesh": 0.0, "weights": 0.0})
    if kind == "bbw" and region == "shape":
        try:
            return _shape_bbw(H, shape_source, vertex_budget, expand, density, stage,
                              getattr(warm, "shape", None))
        except WeightsError as err:
            message = f"shape region unavailable ({err}); using the rectangle instead"
            field = _mesh_weights(kind, H, A, vertex_budget, stage)
            field.messages.append(message)
            return field
    return _mesh_weights(kind, H, A, vertex_budget, stage)


def _shape_bbw(H, source, vertex_budget, expand, density, stage, warm) -> WeightField:
    t0 = time.perf_counter()
    reg = shape_region(source, expand=expand)
    t_region = time.perf_counter() - t0
    sw = shapefield.solve(reg, H, vertex_budget=int(vertex_budget), density=density, stage=stage,
                          warm=warm)
    timings = {"region": t_region, "mesh": sw.timings["mesh"], "weights": sw.timings["weights"]}
    stage(1.0, "weights: done")
    # The solver sizes its quadrature with this: never finer than a rectangle mesh of the same
    # budget would be (a few small parts holding the handles must not multiply the quadrature
    # of thousands of curves that take constant weights).
    span = np.ptp(reg.curve_samples, axis=0)
    rect_spacing = float(np.sqrt(2.0 * max(span[0] * span[1], 1e-12) / (np.sqrt(3.0) * vertex_budget)))
    return WeightField("bbw", H, mesh=sw.mesh, vertex_weights=sw.vertex_weights,
                       mesh_edge_length=max(sw.mesh.edge_length, rect_spacing), timings=timings,
                       bound_violation=sw.violation, region="shape", shape=sw,
                       messages=reg.messages + sw.messages)


def _mesh_weights(kind, H, A, vertex_budget, stage) -> WeightField:
    """BBW on the rectangle, or harmonic coordinates on the handles' cage."""
    k = len(H)
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    cage = None
    if kind == "bbw":
        mesh = region.rectangle_mesh(H, A, vertex_budget=int(vertex_budget))
    else:
        cage = H
        mesh, boundary_values = cage_mesh(H, vertex_budget=int(vertex_budget))
    timings["mesh"] = time.perf_counter() - t0
    stage(0.3, f"weights: mesh of {len(mesh.V)} vertices")
    t0 = time.perf_counter()
    if kind == "bbw":
        if k == 1:
            W, violation = np.ones((len(mesh.V), 1)), 0.0    # one handle moves everything
        else:
            raw = bbwqp.bbw(mesh.V, mesh.F, mesh.handle_vertices)
            W, violation = normalise_weights(raw, "BBW solver")
    else:
        raw = iglwrap.harmonic(mesh.V, mesh.F, mesh.boundary, boundary_values, power=1)
        W, violation = normalise_weights(raw, "harmonic solver")
    timings["weights"] = time.perf_counter() - t0
    stage(1.0, "weights: done")
    return WeightField(kind, H, mesh=mesh, vertex_weights=W, mesh_edge_length=mesh.edge_length,
                       timings=timings, bound_violation=violation, cage=cage,
                       region="rectangle" if kind == "bbw" else None)
