"""Junction constraints as an exact parameterisation of all control points.

Instead of Lagrange multipliers, every control-point *slot* (curve ``c``, index ``i``; flat
index ``4c+i``) is written in terms of free complex variables ``y`` (a point ``x+iy``), so every
constraint holds for *any* value of the variables:

* a free slot is its own variable;
* C0 (and stronger) joints share one variable for ``P3`` of the previous curve and ``Q0`` of the
  next; a pinned joint is a constant (its rest position);
* a tangent joint (C1, G1, A) *eliminates* one tangent slot ``e`` next to the joint point ``J``::

      x_e = J + s (J - x_ref)            (complex numbers)

  where ``x_ref`` is the tangent slot on the other side of the joint. C1 uses the rest
  similarity ``s`` (rest angle and length ratio); G1/A use ``s = σ ρ`` with ``ρ`` the rest
  rotation and ``σ > 0`` a free real length ratio (the flexible solve's extra unknown).
* zero-length handles next to a tangent joint are tied to the joint point (they stay
  degenerate), and the tangent is taken from the next distinct control point — so degenerate
  handles never make the system singular.

The eliminated slot is chosen so that it takes part in no other constraint (no nested
substitutions); a joint where that is impossible is kept C0 with a warning.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from splineskin.core.errors import SolverError, SplineSkinWarning
from splineskin.core.skin2d.joints import (
    JOINT_KINDS,
    TANGENT_KINDS,
    Joint,
    degenerate_tolerance,
    end_tangent_slot,
    joint_count,
    joint_curves,
    start_tangent_slot,
)


@dataclass
class Parameterization:
    """All slots of all curves as functions of free variables (see module docstring).

    Attributes
    ----------
    n_vars : int
        Number of free complex variables.
    var : (4S,) int64
        Variable of each non-eliminated slot, -1 for a constant slot (and for eliminated ones).
    const : (4S,) complex128
        Constant value of constant slots (pinned joints), 0 elsewhere.
    e_slot : (E,) int64
        Eliminated slots.
    e_jvar, e_rvar : (E,) int64
        Variable of the joint point / the reference tangent slot (-1: constant).
    e_jconst, e_rconst : (E,) complex128
        Their constants where the variable is -1.
    e_s : (E,) complex128
        Rest similarity (C1) of each eliminated slot.
    e_flex : (E,) bool
        True for G1/A joints (free length ratio in the flexible solve).
    e_joint : (E,2) int64
        (spline, joint) of each eliminated slot.
    var_pos, e_pos : (n_vars,), (E,) int64
        Position of the owning curve in a chain order (cyclic splines zig-zagged) — used to
        give the flexible solve's normal matrix a narrow band.
    kinds : list of list of str
        Effective joint kinds after degenerate-tangent downgrades.
    """

    n_vars: int
    var: np.ndarray
    const: np.ndarray
    e_slot: np.ndarray
    e_jvar: np.ndarray
    e_jconst: np.ndarray
    e_rvar: np.ndarray
    e_rconst: np.ndarray
    e_s: np.ndarray
    e_flex: np.ndarray
    e_joint: np.ndarray
    var_pos: np.ndarray
    e_pos: np.ndarray
    kinds: list = field(default_factory=list)
    pinned: list = field(default_factory=list)

    # -- evaluation -------------------------------------------------------------------
    def slots(self, y: np.ndarray, s: np.ndarray | None = None) -> np.ndarray:
        """All slot values (4S,) complex from variables ``y`` (n_vars,) and similarities ``s`` (E,)."""
        x = np.where(self.var >= 0, y[np.maximum(self.var, 0)], self.const)
        if len(self.e_slot):
            s = self.e_s if s is None else s
            J = np.where(self.e_jvar >= 0, y[np.maximum(self.e_jvar, 0)], self.e_jconst)
            R = np.where(self.e_rvar >= 0, y[np.maximum(self.e_rvar, 0)], self.e_rconst)
            x[self.e_slot] = J + s * (J - R)
        return x

    def first_slot_of_var(self) -> np.ndarray:
        """(n_vars,) a slot holding each variable (to read variables back from slot values)."""
        out = np.full(self.n_vars, -1, dtype=np.int64)
        idx = np.flatnonzero(self.var >= 0)
        # reversed assignment keeps the first occurrence
        out[self.var[idx][::-1]] = idx[::-1]
        if (out < 0).any():  # pragma: no cover - every variable lives in a slot by construction
            raise AssertionError("a variable appears in no slot")
        return out


def chain_positions(offsets: np.ndarray, closed: np.ndarray) -> np.ndarray:
    """(S,) position of each curve in a banded order: open splines in order, closed ones zig-zag.

    Zig-zag (0, n-1, 1, n-2, ...) puts cyclic neighbours at most two positions apart, so a
    cyclic chain has a band about twice that of an open one instead of a full corner block.
    """
    S = int(offsets[-1])
    pos = np.empty(S, dtype=np.int64)
    for i in range(len(offsets) - 1):
        a, b = int(offsets[i]), int(offsets[i + 1])
        n = b - a
        if closed[i] and n > 2:
            order = np.empty(n, dtype=np.int64)
            order[0::2] = np.arange((n + 1) // 2)
            order[1::2] = np.arange(n - 1, (n + 1) // 2 - 1, -1)
            p = np.empty(n, dtype=np.int64)
            p[order] = np.arange(n)
            pos[a:b] = a + p
        else:
            pos[a:b] = np.arange(a, b)
    return pos


def build_parameterization(rest: np.ndarray, offsets: np.ndarray, closed: np.ndarray,
                           joints: list[list[Joint]]) -> Parameterization:
    """Build the exact constraint parameterisation of all splines.

    Parameters
    ----------
    rest : (S,4,2) numpy array
        Rest control points of all curves, splines concatenated.
    offsets : (nsplines+1,) int array
        Curves of spline ``i`` are ``offsets[i]:offsets[i+1]``.
    closed : (nsplines,) bool array
    joints : list of list of Joint
        Per spline, :func:`core.joints.joint_count` joints (reference index convention).

    Cost: one Python pass over the joints (precompute only).
    """
    rest = np.asarray(rest, dtype=np.float64)
    S = rest.shape[0]
    z = rest[..., 0] + 1j * rest[..., 1]  # (S,4)
    zf = z.reshape(-1)
    offsets = np.asarray(offsets, dtype=np.int64)
    closed = np.asarray(closed, dtype=bool)
    if len(joints) != len(offsets) - 1:
        raise SolverError(f"expected joints for {len(offsets) - 1} splines, got {len(joints)}")
    tol = degenerate_tolerance(rest)
    pos = chain_positions(offsets, closed)

    var = np.full(4 * S, -1, dtype=np.int64)
    const = np.zeros(4 * S, dtype=np.complex128)
    var_owner: list[int] = []

    def new_var(owner_curve: int) -> int:
        var_owner.append(int(pos[owner_curve]))
        return len(var_owner) - 1

    kinds_out: list[list[str]] = []
    pinned_out: list[list[bool]] = []
    tangent: list[tuple] = []  # (spline, joint, prev, nxt, k, m, flex)
    for sp in range(len(offsets) - 1):
        a, b = int(offsets[sp]), int(offsets[sp + 1])
        n = b - a
        jl = joints[sp]
        nj = joint_count(n, bool(closed[sp]))
        if len(jl) != nj:
            raise SolverError(f"spline {sp}: expected {nj} joints, got {len(jl)}")
        kinds = []
        pins = []
        for j, jt in enumerate(jl):
            if jt.kind not in JOINT_KINDS:
                raise SolverError(f"spline {sp} joint {j}: unknown kind {jt.kind!r}")
            prev, nxt = joint_curves(j, n, bool(closed[sp]))
            prev = None if prev is None else a + prev
            nxt = None if nxt is None else a + nxt
            kind = jt.kind
            sides = [4 * prev + 3] if prev is not None else []
            sides += [4 * nxt] if nxt is not None else []
            if kind == "free" or prev is None or nxt is None:
                for slot in sides:  # each side on its own
                    if jt.pinned:
                        const[slot] = zf[slot]
                    else:
                        var[slot] = new_var(slot // 4)
                kind = "free" if (prev is None or nxt is None or kind == "free") else kind
            else:
                if jt.pinned:
                    for slot in sides:
                        const[slot] = zf[slot]
                else:
                    v = new_var(nxt)
                    for slot in sides:
                        var[slot] = v
                if kind in TANGENT_KINDS:
                    k = end_tangent_slot(rest[prev], tol)
                    m = start_tangent_slot(rest[nxt], tol)
                    if k is None or m is None:
                        warnings.warn(f"spline {sp} joint {j}: a curve there has no tangent "
                                      f"(all control points coincide); kept C0", SplineSkinWarning)
                        kind = "C0"
                    else:
                        tangent.append((sp, j, prev, nxt, k, m, kind in ("G1", "A")))
            kinds.append(kind)
            pins.append(bool(jt.pinned))
        kinds_out.append(kinds)
        pinned_out.append(pins)
        for c in range(a, b):  # inner control points start as free variables
            for i in (1, 2):
                var[4 * c + i] = new_var(c)

    # Tie zero-length handles next to tangent joints to their joint point; count how many
    # constraints touch each slot so that eliminated slots take part in exactly one.
    involve = np.zeros(4 * S, dtype=np.int64)
    tied = np.zeros(4 * S, dtype=bool)
    for (_sp, _j, prev, nxt, k, m, _f) in tangent:
        involve[4 * prev + k] += 1
        involve[4 * nxt + m] += 1
        for i in range(k + 1, 3):
            tied[4 * prev + i] = True
            involve[4 * prev + i] += 1
            var[4 * prev + i] = var[4 * prev + 3]
            const[4 * prev + i] = const[4 * prev + 3]
        for i in range(1, m):
            tied[4 * nxt + i] = True
            involve[4 * nxt + i] += 1
            var[4 * nxt + i] = var[4 * nxt]
            const[4 * nxt + i] = const[4 * nxt]

    e_rows = []
    for (sp, j, prev, nxt, k, m, flex) in tangent:
        q_slot, p_slot = 4 * nxt + m, 4 * prev + k
        J_slot = 4 * nxt

        def eliminable(slot):
            return slot % 4 in (1, 2) and involve[slot] == 1 and not tied[slot]

        if eliminable(q_slot):
            e, r = q_slot, p_slot
        elif eliminable(p_slot):
            e, r = p_slot, q_slot
        else:
            warnings.warn(f"spline {sp} joint {j}: its tangent handles are shared with a "
                          f"neighbouring joint (degenerate handles); kept C0", SplineSkinWarning)
            kinds_out[sp][j] = "C0"
            continue
        s = (zf[e] - zf[J_slot]) / (zf[J_slot] - zf[r])
        e_rows.append((e, var[J_slot], const[J_slot], var[r], const[r], s, flex, sp, j))
        var[e] = -1
        const[e] = 0.0

    E = len(e_rows)
    cols = list(zip(*e_rows)) if E else [[]] * 9
    e_slot = np.array(cols[0], dtype=np.int64)
    # variables orphaned by elimination are renumbered away
    used = np.unique(np.concatenate([var[var >= 0], np.array(cols[1], dtype=np.int64),
                                     np.array(cols[3], dtype=np.int64)]))
    used = used[used >= 0]
    remap = np.full(len(var_owner), -1, dtype=np.int64)
    remap[used] = np.arange(len(used))

    def rm(a):
        a = np.asarray(a, dtype=np.int64)
        return np.where(a >= 0, remap[np.maximum(a, 0)], -1)

    owner = np.asarray(var_owner, dtype=np.int64)
    return Parameterization(
        n_vars=len(used),
        var=rm(var),
        const=const,
        e_slot=e_slot,
        e_jvar=rm(cols[1]),
        e_jconst=np.array(cols[2], dtype=np.complex128),
        e_rvar=rm(cols[3]),
        e_rconst=np.array(cols[4], dtype=np.complex128),
        e_s=np.array(cols[5], dtype=np.complex128),
        e_flex=np.array(cols[6], dtype=bool),
        e_joint=np.array([cols[7], cols[8]], dtype=np.int64).T.reshape(-1, 2),
        var_pos=owner[used],
        e_pos=pos[e_slot // 4] if E else np.zeros(0, dtype=np.int64),
        kinds=kinds_out,
        pinned=pinned_out,
    )
