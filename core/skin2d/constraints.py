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
from dataclasses import dataclass, field, replace

import numpy as np

from splineskin.core.errors import SolverError, SplineSkinWarning
from splineskin.core.skin2d.joints import (
    JOINT_KINDS,
    TANGENT_KINDS,
    Joint,
    degenerate_tolerance,
    tangent_slots,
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
    joints : list of list of Joint
        Per spline, the joints in effect: the requested ones, with open ends ``free`` and
        tangent joints that cannot hold (degenerate tangents) downgraded to ``C0``.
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
    joints: list = field(default_factory=list)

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
        Per spline, :func:`~splineskin.core.skin2d.joints.joint_count` joints (reference index
        convention).

    Steps: give every joint point and inner control point a variable (or a constant when
    pinned), tie zero-length handles next to tangent joints to their joint point, eliminate
    one tangent slot per tangent joint, renumber the variables that are left. Variables are
    numbered spline after spline: a spline's joints in order (one shared variable for a
    coupled joint, one per side for a free one, none when pinned), then its inner control
    points curve after curve. Every step is done for all joints at once (array operations;
    ~0.3 s for 100k curves), the few warnings aside.
    """
    rest = np.asarray(rest, dtype=np.float64)
    offsets = np.asarray(offsets, dtype=np.int64)
    closed = np.asarray(closed, dtype=bool)
    nsp = len(offsets) - 1
    if len(joints) != nsp:
        raise SolverError(f"expected joints for {nsp} splines, got {len(joints)}")
    jt = _JointTable(rest, offsets, closed, joints)
    z = (rest[..., 0] + 1j * rest[..., 1]).reshape(-1)
    pos = chain_positions(offsets, closed)
    var, const, owner = _variables(jt, z, pos)
    t = _tangent_joints(jt, rest)
    involve, tied = _tie_degenerate_handles(t, var, const, len(z))
    e = _eliminate(t, involve, tied, var, const, z, jt)
    effective = [list(row) for row in joints]
    for i in np.flatnonzero(jt.kind != jt.requested):
        row = effective[jt.spline[i]]
        row[jt.local[i]] = replace(row[jt.local[i]], kind=JOINT_KINDS[jt.kind[i]])
    return _assemble(var, const, owner, e, pos, effective)


class _JointTable:
    """Every joint of every spline, flat (J,): ``spline``, ``local`` (index in its spline),
    ``prev`` / ``nxt`` (global curve meeting there, −1 at an open end), ``requested`` and
    ``kind`` (indices into JOINT_KINDS; ``kind`` as it will take effect), ``pinned``."""

    def __init__(self, rest, offsets, closed, joints):
        counts = np.diff(offsets)
        nj = np.where(closed, counts, counts + 1)
        given = np.fromiter((len(r) for r in joints), np.int64, len(joints))
        for sp in np.flatnonzero(given != nj)[:1]:
            raise SolverError(f"spline {sp}: expected {nj[sp]} joints, got {given[sp]}")
        flat = [j for row in joints for j in row]
        index = {k: i for i, k in enumerate(JOINT_KINDS)}
        kinds = [index.get(j.kind, -1) for j in flat]
        self.spline = np.repeat(np.arange(len(joints)), nj)
        first = np.cumsum(nj) - nj
        self.local = np.arange(len(flat)) - first[self.spline]
        for i in [i for i, k in enumerate(kinds) if k < 0][:1]:
            raise SolverError(f"spline {self.spline[i]} joint {self.local[i]}: unknown kind "
                              f"{flat[i].kind!r}")
        self.requested = np.array(kinds, np.int64)
        self.pinned = np.fromiter((j.pinned for j in flat), bool, len(flat))
        n, cl, a = counts[self.spline], closed[self.spline], offsets[:-1][self.spline]
        self.prev = np.where(cl, a + (self.local - 1) % np.maximum(n, 1),
                             np.where(self.local > 0, a + self.local - 1, -1))
        self.nxt = np.where(cl | (self.local < n), a + self.local, -1)
        self.coupled = ((self.requested != JOINT_KINDS.index("free")) & (self.prev >= 0)
                        & (self.nxt >= 0))
        self.kind = np.where(self.coupled, self.requested, JOINT_KINDS.index("free"))
        self.counts = counts
        self.offsets = offsets


def _variables(jt: _JointTable, z: np.ndarray, pos: np.ndarray):
    """Slot variables (4S,) (−1: constant), constants (4S,) and each variable's owner (its
    curve's chain position), numbered as :func:`build_parameterization` says."""
    var = np.full(len(z), -1, np.int64)
    const = np.zeros(len(z), np.complex128)
    has_p, has_n = jt.prev >= 0, jt.nxt >= 0
    p_slot, n_slot = 4 * jt.prev + 3, 4 * jt.nxt
    nvar = np.where(jt.pinned, 0, np.where(jt.coupled, 1, has_p.astype(np.int64) + has_n))
    nsp = len(jt.counts)
    joint_vars = np.bincount(jt.spline, weights=nvar, minlength=nsp).astype(np.int64)
    total = joint_vars + 2 * jt.counts
    base = np.cumsum(total) - total                       # first variable of each spline
    cj = np.cumsum(nvar) - nvar
    first = base[jt.spline] + cj - (np.cumsum(joint_vars) - joint_vars)[jt.spline]
    owner = np.empty(int(total.sum()), np.int64)
    # pinned joints: their rest positions
    for has, slot in ((has_p, p_slot), (has_n, n_slot)):
        sel = jt.pinned & has
        const[slot[sel]] = z[slot[sel]]
    # coupled: one variable for both sides, owned by the next curve
    sel = jt.coupled & ~jt.pinned
    var[p_slot[sel]] = var[n_slot[sel]] = first[sel]
    owner[first[sel]] = pos[jt.nxt[sel]]
    # free: one per side, the previous curve's first
    sel = ~jt.coupled & ~jt.pinned
    side = sel & has_p
    var[p_slot[side]] = first[side]
    owner[first[side]] = pos[jt.prev[side]]
    side = sel & has_n
    nv = first[side] + has_p[side]
    var[n_slot[side]] = nv
    owner[nv] = pos[jt.nxt[side]]
    # inner control points: two per curve after the spline's joint variables
    curve_spline = np.repeat(np.arange(nsp), jt.counts)
    c = np.arange(len(curve_spline))
    v1 = base[curve_spline] + joint_vars[curve_spline] + 2 * (c - jt.offsets[:-1][curve_spline])
    var[4 * c + 1], var[4 * c + 2] = v1, v1 + 1
    owner[v1] = owner[v1 + 1] = pos[c]
    return var, const, owner


class _Tangents:
    """The tangent joints (T,), in joint order: ``joint`` (into the joint table), ``prev`` /
    ``nxt`` curves, tangent slots ``k`` (of prev) / ``m`` (of nxt), ``flex`` (G1/A)."""


def _tangent_joints(jt: _JointTable, rest: np.ndarray) -> _Tangents:
    k_all, m_all = tangent_slots(rest, degenerate_tolerance(rest))
    tangent = np.isin(jt.kind, [JOINT_KINDS.index(k) for k in TANGENT_KINDS])
    idx = np.flatnonzero(tangent)
    k, m = k_all[jt.prev[idx]], m_all[jt.nxt[idx]]
    for i in idx[(k < 0) | (m < 0)]:
        warnings.warn(f"spline {jt.spline[i]} joint {jt.local[i]}: a curve there has no tangent "
                      f"(all control points coincide); kept C0", SplineSkinWarning)
    jt.kind[idx[(k < 0) | (m < 0)]] = JOINT_KINDS.index("C0")
    ok = (k >= 0) & (m >= 0)
    t = _Tangents()
    t.joint, t.k, t.m = idx[ok], k[ok], m[ok]
    t.prev, t.nxt = jt.prev[t.joint], jt.nxt[t.joint]
    t.flex = np.isin(jt.kind[t.joint], [JOINT_KINDS.index("G1"), JOINT_KINDS.index("A")])
    return t


def _tie_degenerate_handles(t: _Tangents, var, const, n_slots: int):
    """Tie zero-length handles next to tangent joints to their joint point; count how many
    constraints touch each slot, so that eliminated slots take part in exactly one.

    Returns ``involve`` (4S,) int64 and ``tied`` (4S,) bool."""
    involve = np.zeros(n_slots, dtype=np.int64)
    np.add.at(involve, 4 * t.prev + t.k, 1)
    np.add.at(involve, 4 * t.nxt + t.m, 1)
    # the slots between a tangent slot and its joint point: prev's k+1..2, nxt's 1..m−1
    slot, joint_slot, order = [], [], []
    for i in (1, 2):
        p = np.flatnonzero(t.k < i)             # prev's slot i lies between P[k] and P3
        slot.append(4 * t.prev[p] + i)
        joint_slot.append(4 * t.prev[p] + 3)
        order.append(4 * p + i - 1)
        q = np.flatnonzero(t.m > i)             # nxt's slot i lies between P0 and P[m]
        slot.append(4 * t.nxt[q] + i)
        joint_slot.append(4 * t.nxt[q])
        order.append(4 * q + 1 + i)
    slot, joint_slot, order = (np.concatenate(a) for a in (slot, joint_slot, order))
    np.add.at(involve, slot, 1)
    tied = np.zeros(n_slots, dtype=bool)
    tied[slot] = True
    # a slot tied twice (a curve degenerate at both ends) takes the later joint's point
    srt = np.lexsort((order, slot))
    last = srt[np.r_[slot[srt][1:] != slot[srt][:-1], True]] if len(srt) else srt
    var[slot[last]] = var[joint_slot[last]]
    const[slot[last]] = const[joint_slot[last]]
    return involve, tied


def _eliminate(t: _Tangents, involve, tied, var, const, z, jt: _JointTable) -> dict:
    """Eliminate one tangent slot per tangent joint (the next curve's if it can be): → the
    columns of the eliminations; a joint where neither side's slot is free of other
    constraints is kept C0 (a warning)."""
    q_slot, p_slot, J_slot = 4 * t.nxt + t.m, 4 * t.prev + t.k, 4 * t.nxt

    def eliminable(slot):
        return (slot % 4 != 0) & (slot % 4 != 3) & (involve[slot] == 1) & ~tied[slot]

    on_q, on_p = eliminable(q_slot), eliminable(p_slot)
    for i in t.joint[~on_q & ~on_p]:
        warnings.warn(f"spline {jt.spline[i]} joint {jt.local[i]}: its tangent handles are shared "
                      f"with a neighbouring joint (degenerate handles); kept C0", SplineSkinWarning)
    jt.kind[t.joint[~on_q & ~on_p]] = JOINT_KINDS.index("C0")
    keep = on_q | on_p
    e = np.where(on_q, q_slot, p_slot)[keep]
    r = np.where(on_q, p_slot, q_slot)[keep]
    J = J_slot[keep]
    out = {"slot": e, "jvar": var[J].copy(), "jconst": const[J].copy(), "rvar": var[r].copy(),
           "rconst": const[r].copy(), "s": (z[e] - z[J]) / (z[J] - z[r]), "flex": t.flex[keep],
           "joint": np.column_stack([jt.spline[t.joint[keep]], jt.local[t.joint[keep]]])}
    var[e] = -1
    const[e] = 0.0
    return out


def _assemble(var, const, owner, e: dict, pos, effective: list[list[Joint]]) -> Parameterization:
    """Renumber the variables still in use (elimination orphans some) → Parameterization."""
    used = np.unique(np.concatenate([var[var >= 0], e["jvar"], e["rvar"]]))
    used = used[used >= 0]
    remap = np.full(len(owner), -1, dtype=np.int64)
    remap[used] = np.arange(len(used))

    def rm(a):
        return np.where(a >= 0, remap[np.maximum(a, 0)], -1)

    return Parameterization(
        n_vars=len(used),
        var=rm(var),
        const=const,
        e_slot=e["slot"].astype(np.int64),
        e_jvar=rm(e["jvar"]),
        e_jconst=e["jconst"].astype(np.complex128),
        e_rvar=rm(e["rvar"]),
        e_rconst=e["rconst"].astype(np.complex128),
        e_s=e["s"].astype(np.complex128),
        e_flex=e["flex"].astype(bool),
        e_joint=e["joint"].astype(np.int64).reshape(-1, 2),
        var_pos=owner[used],
        e_pos=pos[e["slot"] // 4] if len(e["slot"]) else np.zeros(0, dtype=np.int64),
        joints=effective,
    )
