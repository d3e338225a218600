"""The spline-skinning solver (Liu, Jacobson, Gingold 2014, § 3–4).

Given rest splines, a weight field and one affine transform ``T_j`` (2,3) per handle, find new
control points whose curves match the linear-blend-skinning (LBS) target
``g(t) = Σ_j w_j(p(t)) T_j [p(t); 1]`` in the L2 sense, subject to the junction constraints.

Points are complex numbers ``x + iy``. An affine map is ``A z + e = α z + β z̄ + e`` with
``α = ((a+d) + i(b−c))/2``, ``β = ((a−d) + i(b+c))/2``, so the target is complex-linear in the
``3k`` coefficients ``c = (α_j, β_j, e_j)``. The constraint parameterisation
(:mod:`splineskin.core.skin2d.constraints`) is complex-linear too (C1's rest similarity is a complex factor), hence
the constrained optimum is ``x = G c + z₀`` with a dense complex ``G`` (4S, 3k): the regular
update is one complex matrix-vector product — half the memory traffic of the real (8S, 6k)
operator.

Energy per curve (measure ``length``, the reference's default)::

    E_c(X) = ℓ_c ∫₀¹ |Xᵀ b(t) − g(t)|² dt      (``arclength``: ∫ ... |p'(t)| dt)

Normal equations per curve: ``Gram_c X = Σ_j (α_j R^α_cj + β_j R^β_cj + e_j R^e_cj)`` where
``R^α_cj = ∫ μ w_j(p) b p dt`` etc. (the paper's Ŵ_j, complexified) — computed once by
composite Gauss–Legendre quadrature (:mod:`splineskin.core.skin2d.quadrature`).
"""
from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field as dc_field
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from splineskin.core.geometry import bezier
from splineskin.core.geometry.affine import complex_coefficients
from splineskin.core.skin2d import quadrature
from splineskin.core.skin2d.integrals import curve_integrals, length_gram
from splineskin.core.skin2d.constraints import Parameterization, build_parameterization
from splineskin.core.skin2d.flexible import FlexibleResult, FlexibleSolver
from splineskin.core.errors import SolverError
from splineskin.core.parallel import in_halves
from splineskin.core.progress import IsCancelled, Progress, checkpoint

MEASURES = ("length", "arclength")
#: Dense operator size (bytes) above which ``solve`` back-substitutes instead.
DENSE_LIMIT_BYTES = 256 * 2**20
#: Entries of the dense operator from which the regular solve's product is split between two
#: threads (about 40k curves with 4 handles; below it the hand-off costs more than it saves).
SPLIT_ENTRIES = 2_000_000


def _check_transforms(T, k: int) -> np.ndarray:
    T = np.asarray(T, dtype=np.float64)
    if T.shape != (k, 2, 3):
        raise SolverError(f"transforms must be ({k},2,3), got {T.shape}")
    if not np.isfinite(T).all():
        raise SolverError("transforms contain NaN or infinite values")
    return T


#: Guards the one-time construction of an operator's flexible solver.
_FLEX_LOCK = threading.Lock()


@dataclass
class SkinningOperator:
    """Precomputed skinning system; :meth:`solve` is a cheap pure function of the transforms.

    Built by :func:`precompute` (slow, run it off the UI thread). ``solve`` only reads the
    operator, so it may run on any thread while no other thread replaces it.
    """

    rest: np.ndarray                 # (S,4,2)
    offsets: np.ndarray              # (nsplines+1,)
    closed: np.ndarray               # (nsplines,)
    k: int
    measure: str
    param: Parameterization
    quad: quadrature.Quadrature
    mu: np.ndarray                   # (q,) measure weight of each quadrature node
    W: np.ndarray                    # (q,k) weights at quadrature nodes
    gram: np.ndarray                 # (S,4,4)
    R: np.ndarray                    # (4S,3k) complex right-hand sides
    B: sp.csr_matrix                 # (4S,n) complex slot parameterisation
    x0: np.ndarray                   # (4S,) complex constant part
    lu: object                       # splu of K = Bᴴ H B
    G: np.ndarray | None             # (4S,3k) complex dense operator (None: back-substitute)
    z0: np.ndarray                   # (4S,) complex
    field: object = None
    integrals: object = None         # splineskin.core.skin2d.integrals.CurveIntegrals (reused by refinement)
    timings: dict = dc_field(default_factory=dict)
    _flex: object = None
    _targets: dict = dc_field(default_factory=dict)
    _real: np.ndarray | None = None   # (6k+1,8S) real operator of solve_frames, made on first use
    _structure: object = None        # Structure: what precompute(reuse=...) takes over

    @property
    def n_curves(self) -> int:
        return len(self.rest)

    def slots_complex(self, T: np.ndarray) -> np.ndarray:
        """Regular solution as complex slots (4S,)."""
        c = complex_coefficients(_check_transforms(T, self.k))
        if self.G is not None:
            if self.G.size < SPLIT_ENTRIES:
                return self.G @ c + self.z0
            # a large operator: half of the rows on the helper thread (memory-bound: two cores
            # stream it ~1.6× faster), the same sums row by row
            out = np.empty(len(self.z0), dtype=np.complex128)
            rows = np.array([0, len(out) // 2, len(out)])

            def part(lo, hi):
                a, b = rows[lo], rows[hi]
                np.matmul(self.G[a:b], c, out=out[a:b])
                out[a:b] += self.z0[a:b]

            in_halves(part, rows * self.G.shape[1], 0)
            return out
        y = self.lu.solve(self.B.conj().T @ (self.R @ c) - self._Bh_H_x0)
        return self.B @ y + self.x0

    def solve(self, T: np.ndarray) -> np.ndarray:
        """Regular solve (C0, C1, pinned; G1/A as C1): control points (S,4,2) for ``T`` (k,2,3).

        Cost: one dense complex (4S × 3k) matrix-vector product (no factorisation, no Python
        loop over curves); with a very large operator, one sparse back-substitution.
        """
        return self.slots_complex(T).view(np.float64).reshape(-1, 4, 2)

    def solve_curves(self, T: np.ndarray, curves) -> np.ndarray:
        """Regular solve of the curves ``curves`` (n,) (indices) only: their control points
        (n,4,2), equal to ``solve(T)[curves]`` — the operator's rows of those curves, not all
        of it (a drag frame that draws most curves by affine maps needs the rest only)."""
        curves = np.asarray(curves, dtype=np.int64).reshape(-1)
        if self.G is None:
            return self.solve(T)[curves]
        c = complex_coefficients(_check_transforms(T, self.k))
        rows = (curves[:, None] * 4 + np.arange(4)).reshape(-1)
        return (self.G[rows] @ c + self.z0[rows]).view(np.float64).reshape(-1, 4, 2)

    def solve_frames(self, Ts: np.ndarray) -> np.ndarray:
        """Regular solve of F poses at once: control points (F,S,4,2) for ``Ts`` (F,k,2,3).

        One real matrix product ``(F × 6k+1) · (6k+1 × 8S)``: the transforms' entries a..f
        straight into the control points' x, y, the constant part as one more row (no complex
        coefficients, no second pass, no copy of the result). Equals
        :meth:`solve` per frame to rounding. With a very large operator, one sparse
        back-substitution with F right-hand sides.
        """
        Ts = np.asarray(Ts, dtype=np.float64)
        if Ts.ndim != 4 or Ts.shape[1:] != (self.k, 2, 3):
            raise SolverError(f"frame transforms must be (F,{self.k},2,3), got {Ts.shape}")
        if not np.isfinite(Ts).all():
            raise SolverError("frame transforms contain NaN or infinite values")
        F, k = len(Ts), self.k
        if self.G is None:
            C = np.stack([complex_coefficients(T) for T in Ts], axis=1)        # (3k,F)
            rhs = self.B.conj().T @ (self.R @ C) - self._Bh_H_x0[:, None]
            Y = self.B @ self.lu.solve(rhs) + self.x0[:, None]                 # (4S,F)
            return np.ascontiguousarray(Y.T).view(np.float64).reshape(F, -1, 4, 2)
        if self._real is None:
            self._real = np.vstack([_real_operator(self.G, k), self.z0.view(np.float64)[None]])
        # entries in the operator's row order — all a, all b, all c, all d, all e, all f — and
        # a 1 for the constant part (its row in the same product: no second pass over the result)
        coeffs = np.empty((F, 6 * k + 1))
        coeffs[:, :-1] = Ts.transpose(0, 3, 2, 1).reshape(F, 6 * k)
        coeffs[:, -1] = 1.0
        return (coeffs @ self._real).reshape(F, -1, 4, 2)

    def solve_flexible(self, T: np.ndarray, *, tol: float = 1e-9, max_iter: int = 30) -> FlexibleResult:
        """Flexible solve: G1/A joints keep their rest angle exactly, handle lengths free.

        Deterministic: Gauss–Newton from the regular solution for the same ``T``, so the result
        depends only on ``T``. See :mod:`splineskin.core.skin2d.flexible`.
        """
        T = _check_transforms(T, self.k)
        return self.flexible_solver().solve(T, tol=tol, max_iter=max_iter)

    @property
    def flexible_ready(self) -> bool:
        """True once :meth:`flexible_solver` has built the flexible structure."""
        return self._flex is not None

    def flexible_solver(self) -> FlexibleSolver:
        """The flexible solve's symbolic structure, made on first use (about 0.35 s for 10k
        curves) and its compiled kernels loaded; thread-safe — the editor prepares it on a
        background thread while a drag may already ask for it."""
        if self._flex is None:
            with _FLEX_LOCK:
                if self._flex is None:
                    solver = FlexibleSolver(self)
                    solver.warm_up()
                    self._flex = solver
        return self._flex

    # -- targets and errors -------------------------------------------------------------
    def target_nodes(self, T: np.ndarray) -> np.ndarray:
        """LBS target at the quadrature nodes (q,) complex."""
        c = complex_coefficients(_check_transforms(T, self.k))
        k = self.k
        z = self.quad.points[:, 0] + 1j * self.quad.points[:, 1]
        return self.W @ c[:k] * z + self.W @ c[k:2 * k] * np.conj(z) + self.W @ c[2 * k:]

    def energy(self, X: np.ndarray, T: np.ndarray) -> float:
        """L2 misfit Σ_c E_c(X) of control points ``X`` (S,4,2) to the LBS target of ``T``."""
        X = np.asarray(X, dtype=np.float64)
        if X.shape != self.rest.shape:
            raise SolverError(f"control points must be {self.rest.shape}, got {X.shape}")
        Xc = X[..., 0] + 1j * X[..., 1]
        fit = np.einsum("qi,qi->q", self.quad.basis, Xc[self.quad.curve])
        return float(np.sum(self.mu * np.abs(fit - self.target_nodes(T)) ** 2))

    def _samples(self, samples: int):
        if samples not in self._targets:
            t = np.linspace(0.0, 1.0, samples)
            pts = bezier.evaluate(self.rest, t)  # (S,n,2)
            w = self.field.evaluate(pts.reshape(-1, 2)).reshape(len(self.rest), samples, self.k)
            self._targets[samples] = (t, pts, w)
        return self._targets[samples]

    def lbs_target(self, T: np.ndarray, samples: int = 32) -> np.ndarray:
        """LBS of the rest curves sampled at ``samples`` uniform t → (S,samples,2)."""
        T = _check_transforms(T, self.k)
        _t, pts, w = self._samples(samples)
        moved = np.einsum("jab,snb->snja", T[:, :, :2], pts) + T[None, None, :, :, 2]
        return np.einsum("snj,snja->sna", w, moved)

    def curve_errors(self, X: np.ndarray, T: np.ndarray, samples: int = 64) -> np.ndarray:
        """Max distance (S,) between each curve of ``X`` and its LBS target (same parameter)."""
        t, _pts, _w = self._samples(samples)
        fit = bezier.evaluate(X, t)
        return np.linalg.norm(fit - self.lbs_target(T, samples), axis=-1).max(axis=1)



def _real_operator(G: np.ndarray, k: int) -> np.ndarray:
    """(6k,8S) real operator of the complex ``G`` (4S,3k): row block n holds the effect of the
    entry ``"abcdef"[n]`` of every handle's transform on x, y of every slot (interleaved, the
    layout of (S,4,2) control points). From ``α = ((a+d) + i(b−c))/2``, ``β = ((a−d) + i(b+c))/2``
    and ``e + i f`` (:func:`splineskin.core.geometry.affine.complex_coefficients`)."""
    Ga, Gb, Ge = G[:, :k], G[:, k:2 * k], G[:, 2 * k:]
    blocks = (0.5 * (Ga + Gb), 0.5j * (Ga + Gb), 0.5j * (Gb - Ga), 0.5 * (Ga - Gb), Ge, 1j * Ge)
    out = np.empty((6 * k, 2 * G.shape[0]))
    for n, M in enumerate(blocks):
        out[n * k:(n + 1) * k, 0::2] = M.T.real
        out[n * k:(n + 1) * k, 1::2] = M.T.imag
    return out


def per_spline(X: np.ndarray, offsets: np.ndarray) -> list[np.ndarray]:
    """Views (s_i,4,2) of flat control points ``X`` (S,4,2), one per spline of ``offsets``
    (nsplines+1,) — the form ``svg.document.save`` and ``export`` take.

    Example
    -------
    >>> [len(P) for P in per_spline(np.zeros((5, 4, 2)), np.array([0, 2, 5]))]
    [2, 3]
    """
    return [X[offsets[i]:offsets[i + 1]] for i in range(len(offsets) - 1)]


@dataclass(frozen=True, eq=False)
class Structure:
    """What an operator needs that does not depend on the weights, for curves ``rest``
    (S,4,2) with ``offsets``, ``closed``, the joints asked for (``requested``) and ``measure``:
    the constraint parameterisation ``param`` with its slot matrix ``B`` and constant ``x0``,
    and — for the ``length`` measure, whose Gram matrix ``gram`` (S,4,4) holds no weights —
    the factorised normal matrix ``system`` (None for ``arclength``)."""

    rest: np.ndarray
    offsets: np.ndarray
    closed: np.ndarray
    requested: list
    measure: str
    param: Parameterization
    B: sp.csr_matrix
    x0: np.ndarray
    gram: np.ndarray | None = None
    system: object = None

    def fits(self, rest, offsets, closed, joints, measure: str) -> bool:
        """True when this structure holds for these inputs."""
        return (self.measure == measure
                and same_curves((self.rest, self.offsets, self.closed), (rest, offsets, closed))
                and self.requested == [list(js) for js in joints])


def same_curves(a: tuple, b: tuple) -> bool:
    """Whether two (rest (S,4,2), offsets, closed) describe the same splines."""
    return (np.shape(a[0]) == np.shape(b[0]) and np.array_equal(a[1], b[1])
            and np.array_equal(a[2], b[2]) and np.array_equal(a[0], b[0]))


def structure(rest: np.ndarray, offsets, closed, joints, *, measure: str = "length") -> Structure:
    """The weight-free part of :func:`precompute` (the constraints and, for ``length``, the
    factorisation), on its own: the pipeline builds it while the weights are computed.
    Thread: any."""
    rest, offsets, closed = _check_rest(rest, offsets, closed, measure)
    param = build_parameterization(rest, offsets, closed, joints)
    B, x0 = slot_matrix(param, 4 * len(rest))
    gram = system = None
    if measure == "length":
        gram = length_gram(rest)
        system = _factorise(B, gram_matrix(gram), x0)
    return Structure(rest=rest, offsets=offsets, closed=closed,
                     requested=[list(js) for js in joints], measure=measure, param=param, B=B,
                     x0=x0, gram=gram, system=system)


def precompute(rest: np.ndarray, offsets, closed, joints, field, *, measure: str = "length",
               quad_density: float = 6.0, quad_order: int = 4, integrals=None,
               reuse=None, progress: Progress | None = None,
               cancelled: IsCancelled | None = None) -> SkinningOperator:
    """Build the skinning operator for rest splines and a weight field.

    Parameters
    ----------
    rest : (S,4,2) numpy array
        Rest control points of all curves (splines concatenated).
    offsets : (nsplines+1,) int array
    closed : (nsplines,) bool array
    joints : list of list of Joint
        Per spline (:mod:`splineskin.core.skin2d.joints`).
    field : splineskin.core.weights.fields.WeightField
        Anything with ``handles`` (k,2), ``evaluate(points (q,2)) -> (q,k)`` and optionally
        ``mesh_edge_length``.
    measure : "length" | "arclength"
    quad_density : float
        Quadrature panels per mesh edge length of arc length.
    integrals : splineskin.core.skin2d.integrals.CurveIntegrals, optional
        Precomputed per-curve integrals for ``rest`` and ``field`` (adaptive refinement reuses
        those of unchanged curves).
    reuse : Structure or SkinningOperator, optional
        The weight-free part (:func:`structure`), or an operator of the same curves, joints and
        measure with other weights (the editor's, before a handle edit): its constraint
        parameterisation and, for the ``length`` measure, its factorised normal matrix are
        taken over when they hold (:meth:`Structure.fits`; otherwise they are built).
    progress, cancelled : see :mod:`splineskin.core.progress`; raises ``Cancelled`` between
        stages.

    Returns
    -------
    SkinningOperator; its ``timings`` has the seconds of each part.

    Cost: O(q k) for the integrals, one sparse LU of the (n × n) constrained normal matrix and
    ``3k`` back-substitutions. Thread: any (pure; no Qt).
    """
    t0 = time.perf_counter()
    timings: dict[str, float] = {}
    rest, offsets, closed = _check_rest(rest, offsets, closed, measure)
    k, S = len(field.handles), len(rest)

    checkpoint(progress, cancelled, 0.05, "integrals", "precompute")
    integrals = _integrals_for(rest, field, integrals, measure, quad_density, quad_order, timings)
    R = integrals.R.reshape(4 * S, 3 * k)

    checkpoint(progress, cancelled, 0.5, "constraints", "precompute")
    t1 = time.perf_counter()
    param, B, x0, reuse = _constraints_for(rest, offsets, closed, joints, measure, reuse)
    timings["constraints"] = time.perf_counter() - t1

    checkpoint(progress, cancelled, 0.6, "factorisation", "precompute")
    t1 = time.perf_counter()
    system = _system_for(B, integrals.gram, x0, reuse)
    timings["factorise"] = time.perf_counter() - t1

    checkpoint(progress, cancelled, 0.8, "operator", "precompute")
    t1 = time.perf_counter()
    z0, G = _dense_operator(system, R)
    timings["operator"] = time.perf_counter() - t1
    timings["total"] = time.perf_counter() - t0
    op = SkinningOperator(rest=rest, offsets=offsets, closed=closed, k=k, measure=measure,
                          param=param, quad=integrals.quad, mu=integrals.mu, W=integrals.W,
                          gram=integrals.gram, R=R, B=B, x0=x0, lu=system.lu, G=G, z0=z0,
                          field=field, timings=timings, integrals=integrals,
                          _structure=Structure(
                              rest=rest, offsets=offsets, closed=closed,
                              requested=[list(js) for js in joints], measure=measure,
                              param=param, B=B, x0=x0, gram=integrals.gram, system=system))
    op._Bh_H_x0 = system.Bh_H_x0
    checkpoint(progress, cancelled, 1.0, "done", "precompute")
    return op


def _integrals_for(rest: np.ndarray, field, integrals, measure: str, quad_density: float,
                   quad_order: int, timings: dict[str, float]):
    """:func:`precompute`'s per-curve integrals: those given, checked against the curves and
    handles, or computed (their timings into ``timings``)."""
    if integrals is None:
        return curve_integrals(rest, field, measure=measure, quad_density=quad_density,
                               quad_order=quad_order, timings=timings)
    if integrals.n_curves != len(rest) or integrals.R.shape[2] != 3 * len(field.handles):
        raise SolverError("precomputed integrals do not match the curves and handles")
    return integrals


def _constraints_for(rest: np.ndarray, offsets, closed, joints, measure: str, reuse):
    """:func:`precompute`'s constraint parameterisation, slot matrix and constant
    ``(param, B, x0, structure)``: taken over from ``reuse`` (a :class:`Structure` or an
    operator) when it fits these curves (``structure`` is then that :class:`Structure`),
    else built (``structure`` None)."""
    reuse = reuse._structure if isinstance(reuse, SkinningOperator) else reuse
    if reuse is None or not reuse.fits(rest, offsets, closed, joints, measure):
        param = build_parameterization(rest, offsets, closed, joints)
        B, x0 = slot_matrix(param, 4 * len(rest))
        return param, B, x0, None
    return reuse.param, reuse.B, reuse.x0, reuse


def _system_for(B: sp.csr_matrix, gram: np.ndarray, x0: np.ndarray,
                reuse: Structure | None) -> _System:
    """The factorised ``K = Bᴴ H B`` (H the Gram matrix of the measure, weight-free for
    ``length``): the reused structure's when it has one for the same Gram matrices ``gram``
    (S,4,4), else factorised."""
    if reuse is not None and reuse.system is not None and np.array_equal(reuse.gram, gram):
        return reuse.system
    return _factorise(B, gram_matrix(gram), x0)


def _check_rest(rest, offsets, closed, measure: str):
    """The caller's rest curves (S,4,2), offsets and closed flags as checked arrays."""
    rest = np.ascontiguousarray(rest, dtype=np.float64)
    if rest.ndim != 3 or rest.shape[1:] != (4, 2) or len(rest) == 0:
        raise SolverError(f"rest control points must be (S,4,2) with S ≥ 1, got {rest.shape}")
    if not np.isfinite(rest).all():
        raise SolverError("rest control points contain NaN or infinite values")
    if measure not in MEASURES:
        raise SolverError(f"measure must be one of {', '.join(MEASURES)}, got {measure!r}")
    offsets = np.asarray(offsets, dtype=np.int64)
    if offsets[0] != 0 or offsets[-1] != len(rest) or np.any(np.diff(offsets) < 1):
        raise SolverError("spline offsets must rise from 0 to the number of curves")
    return rest, offsets, np.asarray(closed, dtype=bool)


@dataclass(frozen=True)
class _System:
    """The factorised constrained normal matrix ``K = Bᴴ H B`` and what the solves reuse."""

    B: sp.csr_matrix        # (4S,n) complex slot parameterisation
    Bh: sp.csr_matrix       # its conjugate transpose
    x0: np.ndarray          # (4S,) complex constant part
    lu: object              # splu of K
    Bh_H_x0: np.ndarray     # (n,) complex


def _factorise(B: sp.csr_matrix, H: sp.csr_matrix, x0: np.ndarray) -> _System:
    Bh = B.conj().T.tocsr()
    K = (Bh @ H @ B).tocsc()
    try:
        lu = spla.splu(K)
    except RuntimeError as err:  # singular: a variable no curve constrains
        raise SolverError(f"the constrained skinning system is singular ({err})") from err
    return _System(B, Bh, x0, lu, Bh @ (H @ x0))


def _dense_operator(system: _System, R: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
    """(z0 (4S,), G (4S,3k) or None when it would pass :data:`DENSE_LIMIT_BYTES`)."""
    B, lu = system.B, system.lu
    z0 = B @ lu.solve(-system.Bh_H_x0) + system.x0
    if R.shape[0] * R.shape[1] * 16 > DENSE_LIMIT_BYTES:
        return z0, None
    G = np.ascontiguousarray(B @ lu.solve(np.ascontiguousarray(system.Bh @ R)))
    if not np.isfinite(G).all():
        raise SolverError("the constrained skinning system is singular (non-finite operator)")
    return z0, G


def slot_matrix(param: Parameterization, n_slots: int) -> tuple[sp.csr_matrix, np.ndarray]:
    """Regular-mode slot map: slots = B y + x0, B (4S,n) complex sparse, x0 (4S,) complex."""
    rows = [np.flatnonzero(param.var >= 0)]
    cols = [param.var[rows[0]]]
    vals = [np.ones(len(rows[0]), dtype=np.complex128)]
    x0 = np.where(param.var >= 0, 0.0, param.const).astype(np.complex128)
    e, s = param.e_slot, param.e_s
    if len(e):
        x0[e] = 0.0
        for v, c, coef in ((param.e_jvar, param.e_jconst, 1.0 + s), (param.e_rvar, param.e_rconst, -s)):
            has = v >= 0
            rows.append(e[has])
            cols.append(v[has])
            vals.append(coef[has])
            np.add.at(x0, e[~has], coef[~has] * c[~has])
    B = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                      shape=(n_slots, param.n_vars))
    return B, x0


def gram_matrix(gram: np.ndarray) -> sp.csr_matrix:
    """Block-diagonal (4S,4S) matrix of the per-curve Gram matrices ``gram`` (S,4,4)."""
    S = len(gram)
    return sp.block_diag(list(gram), format="csr") if S < 64 else sp.bsr_matrix(
        (gram, np.arange(S), np.arange(S + 1)), shape=(4 * S, 4 * S)).tocsr()
