"""Preview operators: a new handle is draggable at once, before its final weights exist.

Adding a handle changes every weight, and the final weights (BBW on the shape region) take
seconds. A preview answers the drag meanwhile: it starts from an operator that is already built
for the same rest drawing and a *prefix* of the handles (the ``base``, any weight kind), and
gives each new handle ``n`` a smooth compact bump ``s_n(x) = (1 − |x − h_n|²/r_n²)²`` around
its position, ``r_n`` half the distance to the nearest other handle (so every other handle keeps
weight 1 at its own position). The preview weights are

    ŝ_n = s_n / max(1, Σ_m s_m),     w'_j = (1 − Σ_n ŝ_n) w_j   (j a base handle)

non-negative and summing to 1, hence **any pose at rest reproduces the drawing exactly**, and
the swap to the final operator at rest shows no jump.

Because the skinning right-hand sides are linear in the weights (``R_cj = ∫ μ w_j b [z, z̄, 1]``,
:mod:`splineskin.core.skin2d.operator`), the preview's right-hand side is the base's plus a
correction ``ΔR`` that is non-zero only on curves that meet a bump. The constrained system
``K = Bᴴ H B`` does not depend on the weights, so the base's factorisation serves as is:

    x' = x_base(T_base) + B K⁻¹ Bᴴ (ΔR c)

Cost: build O(q m) distances plus O(q_b k) sums over the q_b quadrature nodes inside the bumps
(milliseconds); solve = the base's regular solve + one sparse back-substitution. With no base and
one handle the preview is exact: one handle moves everything affinely.

A preview has no flexible solve and is never exported: the editor swaps it for the final operator
when the worker delivers it (``app/model/solving.py``), and export waits for that.

Thread: build and solve on any thread; the preview only reads its base.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from splineskin.core.errors import SolverError
from splineskin.core.geometry.affine import complex_coefficients


def bump_radii(new: np.ndarray, handles: np.ndarray) -> np.ndarray:
    """(m,) radius of each new handle's bump: half the distance to the nearest other handle.

    ``new`` (m,2) positions among ``handles`` (k,2) (all of them, new ones included). With no
    other handle the radius is infinite (the bump is then the whole plane, weight 1).
    """
    d = np.linalg.norm(new[:, None, :] - handles[None, :, :], axis=2)
    d[d <= 0.0] = np.inf            # the handle itself
    return 0.5 * d.min(axis=1)


def bump_weights(points: np.ndarray, new: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """(q,m) normalised bumps ŝ_n of the new handles at ``points`` (q,2) (module docstring)."""
    s = np.zeros((len(points), len(new)))
    for n, (h, r) in enumerate(zip(new, radii)):
        if not np.isfinite(r):
            s[:, n] = 1.0
            continue
        u = 1.0 - ((points - h) ** 2).sum(axis=1) / (r * r)
        s[:, n] = np.where(u > 0.0, u * u, 0.0)
    total = s.sum(axis=1, keepdims=True)
    return s / np.maximum(total, 1.0)


class PreviewField:
    """Weights of a preview: the base field blended with the new handles' bumps (k = kb + m).

    ``evaluate(points (q,2)) -> (q,k)``, rows summing to 1, values in [0,1] (as WeightField).
    """

    kind = "preview"
    region = None
    messages: list = []

    def __init__(self, base_field, handles: np.ndarray):
        self.base = base_field
        self.handles = np.array(handles, dtype=np.float64)
        kb = 0 if base_field is None else len(base_field.handles)
        self.new = self.handles[kb:]
        self.radii = bump_radii(self.new, self.handles)
        self.mesh_edge_length = getattr(base_field, "mesh_edge_length", 1.0)

    def blend(self, base_w: np.ndarray, points: np.ndarray) -> np.ndarray:
        """(q,k) preview weights from the base weights ``base_w`` (q,kb) at ``points`` (q,2)."""
        s = bump_weights(points, self.new, self.radii)
        return np.hstack([base_w * (1.0 - s.sum(axis=1, keepdims=True)), s])

    def evaluate(self, points: np.ndarray) -> np.ndarray:
        P = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        base_w = (np.zeros((len(P), 0)) if self.base is None
                  else np.asarray(self.base.evaluate(P), dtype=np.float64))
        return self.blend(base_w, P)


class PreviewDeformer:
    """A stand-in for :class:`splineskin.core.pipeline.Deformer` while the final one is built.

    Same ``solve(T)`` (regular mode only), ``handles``, ``n_curves``, ``offsets``, ``rest``,
    ``field``; ``is_preview`` is True. Build with :func:`preview`.
    """

    is_preview = True

    def __init__(self, base, handles: np.ndarray, rest: np.ndarray, offsets: np.ndarray):
        self.base = base
        self.handles = np.array(handles, dtype=np.float64)
        self.rest, self.offsets = rest, offsets
        self.field = PreviewField(None if base is None else base.field, self.handles)
        self.kb = 0 if base is None else len(base.handles)
        self._slots = self._dR = self._Bh = None
        if base is not None:
            self._correction(base.operator)

    @property
    def n_curves(self) -> int:
        return len(self.rest)

    def _correction(self, op) -> None:
        """ΔR on the curves that meet a bump: rows ``_slots`` (r,), values ``_dR`` (r,3k)."""
        quad, k, kb = op.quad, len(self.handles), self.kb
        s = bump_weights(quad.points, self.field.new, self.field.radii)      # (q,m)
        sel = np.flatnonzero(s.sum(axis=1) > 0.0)
        curves, local = np.unique(quad.curve[sel], return_inverse=True)
        f = np.hstack([-s[sel].sum(axis=1, keepdims=True) * op.W[sel], s[sel]])   # (qs,k)
        f *= op.mu[sel, None]
        z = quad.points[sel, 0] + 1j * quad.points[sel, 1]
        P = sp.csr_matrix((np.ones(len(sel)), (local, np.arange(len(sel)))),
                          shape=(len(curves), len(sel)))
        dR = np.empty((len(curves), 4, 3 * k), dtype=np.complex128)
        for i in range(4):
            bi = quad.basis[sel, i:i + 1] * f
            dR[:, i, :k] = P @ (bi * z[:, None])
            dR[:, i, k:2 * k] = P @ (bi * np.conj(z)[:, None])
            dR[:, i, 2 * k:] = P @ bi
        # columns of the base's own handles are ordered (α_0..α_kb-1, β.., e..) like c
        self._slots = (curves[:, None] * 4 + np.arange(4)).ravel()
        self._dR = dR.reshape(-1, 3 * k)
        self._Bh = op.B.conj().T.tocsr()

    def solve(self, T: np.ndarray, mode: str = "regular") -> np.ndarray:
        """Control points (S,4,2) for ``T`` (k,2,3) under the preview weights (regular only).

        Cost: the base's regular solve plus one sparse back-substitution.
        """
        if mode != "regular":
            raise SolverError("a preview operator has only the regular solve; wait for the final weights")
        k = len(self.handles)
        T = np.asarray(T, dtype=np.float64)
        if T.shape != (k, 2, 3):
            raise SolverError(f"transforms must be ({k},2,3), got {T.shape}")
        if self.base is None:      # one handle: weight 1 everywhere, the exact affine image
            return self.rest @ T[0, :, :2].T + T[0, :, 2]
        op = self.base.operator
        x = op.slots_complex(T[:self.kb])
        if len(self._slots):
            rhs = np.zeros(len(x), dtype=np.complex128)
            rhs[self._slots] = self._dR @ complex_coefficients(T)
            x = x + op.B @ op.lu.solve(self._Bh @ rhs)
        return x.view(np.float64).reshape(-1, 4, 2)


def preview(base, handles: np.ndarray, rest: np.ndarray, offsets: np.ndarray) -> PreviewDeformer | None:
    """A preview for ``handles`` (k,2) from ``base`` (a Deformer for ``rest`` (S,4,2) whose
    handles are the first kb < k of ``handles``), or None when there is no usable base.

    ``base`` None works for one handle only (exact). Cost: milliseconds (module docstring).
    """
    H = np.asarray(handles, dtype=np.float64).reshape(-1, 2)
    if base is None:
        return PreviewDeformer(None, H, rest, offsets) if len(H) == 1 else None
    kb = len(base.handles)
    if not 0 < kb < len(H) or not np.array_equal(base.handles, H[:kb]) or \
            base.n_curves != len(rest) or getattr(base, "is_preview", False):
        return None
    return PreviewDeformer(base, H, rest, offsets)
