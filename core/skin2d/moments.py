"""Per-group moment sums of the regular solve, straight from the handle transforms (Qt-free).

The editor's drag frames (``app/drag/frames.py``) fit one affine map per element on every drag
step, from seven sums per element over its deformed control points ``x_i`` (centred on the
element's rest centre ``c``) and its centred rest points ``q_i``:
``Σ x q_x, Σ x q_y, Σ x, Σ y q_x, Σ y q_y, Σ y, Σ |x|²``. Computing them from the points costs
the regular solve itself (one pass over the dense ``(4S × 3k)`` operator, ~5 ms at 100k
curves) and a pass over the 4S points. But the regular solve is linear in the transforms'
complex coefficients ``c`` (:func:`splineskin.core.geometry.affine.complex_coefficients`):
``z = G c + z0`` per slot. So the six cross sums are linear and ``Σ |x|²`` is a Hermitian
quadratic form in ``c``, with per-element matrices made once per operator: a drag step then
costs about ``e · (3k+1)² / 2`` complex products (e elements), not ``4S · 3k``.

Conditioning. Written in the element's own frame the sums do not cancel: handle ``j``'s
target ``α_j z + β_j z̄ + γ_j`` is ``α_j (z − c) + β_j (z̄ − c̄) + (α_j c + β_j c̄ + γ_j)``, so
the slot ``z − c = g · u`` with the local columns ``g = [G_α − c G_γ, G_β − c̄ G_γ, G_γ,
z0 + c (Σ G_γ − 1)]`` and the local coefficients ``u = [α, β, α c + β c̄ + γ − c, 1]`` (the
last column is ``z0`` where the operator reproduces translations, as it does). The terms of
``g · u`` are then as large as the element and its displacement, not as its distance from
the origin.

Bound. ``Σ |x|²`` is reported as an upper bound (the quadratic form plus its rounding, from
``Σ_a |u_a| √K_aa``): what the drag frames derive from it (a bound on how far a mapped rest
element lies from its curves) stays a bound.
"""
from __future__ import annotations

import numpy as np

from splineskin.core.errors import SolverError
from splineskin.core.geometry.affine import complex_coefficients

#: Fewest entries of the dense operator (4S · 3k) for which drag steps from the moments pay:
#: below it a step's whole solve takes well under a millisecond and the moments' fixed costs
#: (~0.3 ms) do not pay (octopus, 1.7k curves: 0.25 → 0.9 ms; the 10k glyph page: even; the
#: 100k page: ~5 → ~3 ms).
MIN_SOLVE_ENTRIES = 1_000_000


class GroupMoments:
    """The seven moment sums of every group of curves as functions of the transforms.

    Parameters
    ----------
    G : (4S,3k) complex — the operator's dense regular solve (``slots = G c + z0``)
    z0 : (4S,) complex
    rest : (S,4,2) float — rest control points
    curve_group : (S,) int — the group (element) of each curve
    centre : (g,2) float — each group's rest centre (the mean of its control points)

    Memory: about ``g · (3k+1)²/2`` complex numbers (100k curves in 5.6k elements, 4 handles:
    ~12 MB). Build: one compiled pass over G without the GIL (:mod:`.moments_kernel`; ~0.1 s
    at 100k curves, any thread). :meth:`sums`: ~2 ms at 5.6k elements and 4 handles.
    """

    def __init__(self, G: np.ndarray, z0: np.ndarray, rest: np.ndarray, curve_group: np.ndarray,
                 centre: np.ndarray):
        G = np.asarray(G)
        n_slots, m3 = G.shape
        if m3 % 3 or n_slots != 4 * len(rest) or len(curve_group) != len(rest):
            raise SolverError(f"moments need a (4S,3k) operator for {len(rest)} curves, "
                              f"got {G.shape}")
        self.k = k = m3 // 3
        m = 3 * k + 1
        centre = np.asarray(centre, dtype=np.float64)
        self.n_groups = g = len(centre)
        self.centre = centre[:, 0] + 1j * centre[:, 1]                    # (g,) complex
        self._xy1 = np.c_[centre, np.ones(len(centre))]                  # (g,3)
        group = np.repeat(np.asarray(curve_group, dtype=np.int64), 4)     # (4S,) of each slot
        from splineskin.core.skin2d.moments_kernel import build   # numba: on this thread
        a, b = np.triu_indices(m)
        #: (g, m(m+1)/2) the upper triangle row by row of the Hermitian K = Σ conj(l) lᵀ per
        #: group: all a step reads (half the memory traffic, which is what a step costs)
        self.upper = np.zeros((g, len(a)), dtype=np.complex128)
        self.H = np.zeros((g, 3, m), dtype=np.complex128)   # Σ f l for f = q_x, q_y, 1
        build(np.ascontiguousarray(G, dtype=np.complex128),
              np.ascontiguousarray(z0, dtype=np.complex128), group, centre,
              np.ascontiguousarray(rest, dtype=np.float64).reshape(-1, 2), self.upper, self.H)
        points = np.bincount(group, minlength=g)
        # rounding of the quadratic form, per group: |Δ| ≤ γ (Σ_a |u_a| √K_aa)² with γ about
        # (points + terms) · eps; a factor 4 more covers the cross sums' own rounding
        self.root_diag = np.sqrt(np.maximum(self.upper[:, a == b].real, 0.0))
        self._gamma = 4.0 * (points + m + 2) * np.finfo(float).eps

    @staticmethod
    def worthwhile(n_curves: int, n_groups: int, k: int) -> bool:
        """True when the regular solve is big (:data:`MIN_SOLVE_ENTRIES`) and a step from the
        moments of ``n_groups`` groups costs at most a quarter of its product for ``n_curves``
        curves and ``k`` handles (the fit's pass over the points not even counted): few
        handles (memory and work grow as k²)."""
        m = 3 * k + 1
        solve = 4 * n_curves * 3 * k
        return solve >= MIN_SOLVE_ENTRIES and \
            4 * n_groups * (m * (m + 1) // 2 + 3 * m) <= solve

    @property
    def nbytes(self) -> int:
        return int(self.upper.nbytes + self.H.nbytes + self.root_diag.nbytes)

    def local_coefficients(self, T: np.ndarray) -> np.ndarray:
        """(g,3k+1) complex: each group's local coefficients ``u`` for transforms ``T``
        (k,2,3) (module docstring)."""
        T = np.asarray(T, dtype=np.float64)
        if T.shape != (self.k, 2, 3) or not np.isfinite(T).all():
            raise SolverError(f"transforms must be finite ({self.k},2,3), got {T.shape}")
        k, c = self.k, complex_coefficients(T)
        al, be, ga = c[:k], c[k:2 * k], c[2 * k:]
        # u is affine in the centre (x, y): one real product [x, y, 1] (g,3) · C (3, 2m), the
        # columns interleaving u's real and imaginary parts (numpy's complex broadcasting
        # over a short axis is ~10× slower than this)
        C = np.zeros((3, 3 * k + 1, 2))
        C[2, :k] = np.c_[al.real, al.imag]
        C[2, k:2 * k] = np.c_[be.real, be.imag]
        # α c + β c̄ + γ − c with c = x + iy, real and imaginary parts
        C[0, 2 * k:3 * k] = np.c_[al.real + be.real - 1.0, al.imag + be.imag]
        C[1, 2 * k:3 * k] = np.c_[be.imag - al.imag, al.real - be.real - 1.0]
        C[2, 2 * k:3 * k] = np.c_[ga.real, ga.imag]
        C[2, 3 * k] = (1.0, 0.0)
        return (self._xy1 @ C.reshape(3, -1)).view(np.complex128)

    def sums(self, T: np.ndarray) -> np.ndarray:
        """(g,7): per group ``Σ x q_x, Σ x q_y, Σ x, Σ y q_x, Σ y q_y, Σ y`` and an upper
        bound on ``Σ |x|²`` of the regular solve for ``T`` (k,2,3), ``x`` the solved control
        points minus the group's centre, ``q`` the rest points minus it (module docstring).
        In numpy; ``app/drag/sums.py`` computes :meth:`parts` compiled."""
        return self.assemble(*self.parts(self.local_coefficients(T)))

    def parts(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(Z (g,3) complex: ``H u``; quad (g,): ``Re uᴴ K u``; size (g,): ``Σ_a |u_a| √K_aa``)
        for local coefficients ``u`` (g,3k+1)."""
        a, b = np.triu_indices(u.shape[1])
        terms = (np.conj(u[:, a]) * self.upper * u[:, b]).real             # Re ū_a K_ab u_b
        quad = 2.0 * terms.sum(axis=1) - terms[:, a == b].sum(axis=1)
        Z = np.matmul(self.H, u[:, :, None])[:, :, 0]
        return Z, quad, np.einsum("ga,ga->g", np.abs(u), self.root_diag)

    def assemble(self, Z: np.ndarray, quad: np.ndarray, size: np.ndarray) -> np.ndarray:
        """The (g,7) of :meth:`sums` from its :meth:`parts`: the quadratic form plus its
        rounding bound."""
        out = np.empty((self.n_groups, 7))
        out[:, 0:3] = Z.real
        out[:, 3:6] = Z.imag
        out[:, 6] = np.maximum(quad, 0.0) + self._gamma * size ** 2
        return out
