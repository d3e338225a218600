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
    one tangent slot per tangent joint, renumber the variables that are left.
    Cost: one Python pass over the joints (precompute only).
    """
    rest = np.asarray(rest, dtype=np.float64)
    offsets = np.asarray(offsets, dtype=np.int64)
    closed = np.asarray(closed, dtype=bool)
    if len(joints) != len(offsets) - 1:
        raise SolverError(f"expected joints for {len(offsets) - 1} splines, got {len(joints)}")
    slots = _Slots.empty(rest, chain_positions(offsets, closed))
    tol = degenerate_tolerance(rest)
    effective: list[list[Joint]] = []
    tangent: list[_TangentJoint] = []
    for sp in range(len(offsets) - 1):
        row, tj = _spline_slots(slots, rest, sp, int(offsets[sp]), int(offsets[sp + 1]),
                                bool(closed[sp]), joints[sp], tol)
        effective.append(row)
        tangent += tj
    involve, tied = _tie_degenerate_handles(slots, tangent)
    eliminated = [e for e in (_eliminate(slots, t, involve, tied, effective) for t in tangent)
                  if e is not None]
    return _assemble(slots, eliminated, effective)


@dataclass
class _Slots:
    """Working state of :func:`build_parameterization`: the variable or constant of each slot."""

    z: np.ndarray            # (4S,) complex rest value of each slot
    pos: np.ndarray          # (S,) chain position of each curve
    var: np.ndarray          # (4S,) int64 variable of each slot, -1: constant
    const: np.ndarray        # (4S,) complex constant of constant slots
    owner: list              # chain position of the curve owning each variable

    @classmethod
    def empty(cls, rest: np.ndarray, pos: np.ndarray) -> "_Slots":
        n = 4 * rest.shape[0]
        return cls(z=(rest[..., 0] + 1j * rest[..., 1]).reshape(-1), pos=pos,
                   var=np.full(n, -1, dtype=np.int64), const=np.zeros(n, dtype=np.complex128),
                   owner=[])

    def new_var(self, curve: int) -> int:
        self.owner.append(int(self.pos[curve]))
        return len(self.owner) - 1

    def pin_or_share(self, sides: list[int], pinned: bool, shared: bool) -> None:
        """Slots ``sides`` of one joint: pinned to rest, one shared variable, or one each."""
        if pinned:
            self.const[sides] = self.z[sides]
        elif shared:
            self.var[sides] = self.new_var(sides[-1] // 4)
        else:
            for slot in sides:
                self.var[slot] = self.new_var(slot // 4)


@dataclass(frozen=True)
class _TangentJoint:
    """A joint whose tangents are coupled: curves ``prev``/``nxt`` (global), tangent slots
    ``k`` (of prev) and ``m`` (of nxt), ``flex`` for G1/A."""

    spline: int
    joint: int
    prev: int
    nxt: int
    k: int
    m: int
    flex: bool


@dataclass(frozen=True)
class _Elimination:
    """One eliminated slot ``x_e = J + s (J - x_ref)`` (variables -1 where constant)."""

    slot: int
    jvar: int
    jconst: complex
    rvar: int
    rconst: complex
    s: complex
    flex: bool
    spline: int
    joint: int


def _spline_slots(slots: _Slots, rest: np.ndarray, sp: int, a: int, b: int, closed: bool,
                  row: list[Joint], tol: float) -> tuple[list[Joint], list[_TangentJoint]]:
    """Variables of spline ``sp`` (curves ``a:b``): its joint points, then its inner control
    points. Returns its effective joints and its tangent joints."""
    n = b - a
    nj = joint_count(n, closed)
    if len(row) != nj:
        raise SolverError(f"spline {sp}: expected {nj} joints, got {len(row)}")
    effective, tangent = [], []
    for j, jt in enumerate(row):
        if jt.kind not in JOINT_KINDS:
            raise SolverError(f"spline {sp} joint {j}: unknown kind {jt.kind!r}")
        prev, nxt = joint_curves(j, n, closed)
        prev = None if prev is None else a + prev
        nxt = None if nxt is None else a + nxt
        sides = ([4 * prev + 3] if prev is not None else []) + ([4 * nxt] if nxt is not None else [])
        coupled = jt.kind != "free" and prev is not None and nxt is not None
        slots.pin_or_share(sides, jt.pinned, shared=coupled)
        kind = jt.kind if coupled else "free"
        if coupled and kind in TANGENT_KINDS:
            k = end_tangent_slot(rest[prev], tol)
            m = start_tangent_slot(rest[nxt], tol)
            if k is None or m is None:
                warnings.warn(f"spline {sp} joint {j}: a curve there has no tangent "
                              f"(all control points coincide); kept C0", SplineSkinWarning)
                kind = "C0"
            else:
                tangent.append(_TangentJoint(sp, j, prev, nxt, k, m, kind in ("G1", "A")))
        effective.append(jt if kind == jt.kind else replace(jt, kind=kind))
    for c in range(a, b):  # inner control points start as free variables
        for i in (1, 2):
            slots.var[4 * c + i] = slots.new_var(c)
    return effective, tangent


def _tie_degenerate_handles(slots: _Slots, tangent: list[_TangentJoint]):
    """Tie zero-length handles next to tangent joints to their joint point; count how many
    constraints touch each slot, so that eliminated slots take part in exactly one.

    Returns ``involve`` (4S,) int64 and ``tied`` (4S,) bool."""
    involve = np.zeros(len(slots.var), dtype=np.int64)
    tied = np.zeros(len(slots.var), dtype=bool)
    for t in tangent:
        involve[4 * t.prev + t.k] += 1
        involve[4 * t.nxt + t.m] += 1
        for slot, joint_slot in ([(4 * t.prev + i, 4 * t.prev + 3) for i in range(t.k + 1, 3)]
                                 + [(4 * t.nxt + i, 4 * t.nxt) for i in range(1, t.m)]):
            tied[slot] = True
            involve[slot] += 1
            slots.var[slot] = slots.var[joint_slot]
            slots.const[slot] = slots.const[joint_slot]
    return involve, tied


def _eliminate(slots: _Slots, t: _TangentJoint, involve: np.ndarray, tied: np.ndarray,
               effective: list[list[Joint]]) -> _Elimination | None:
    """Eliminate one tangent slot of joint ``t`` (the next curve's if it can be); None (and
    the joint kept C0, with a warning) when neither side's slot is free of other constraints."""
    q_slot, p_slot, J_slot = 4 * t.nxt + t.m, 4 * t.prev + t.k, 4 * t.nxt

    def eliminable(slot):
        return slot % 4 in (1, 2) and involve[slot] == 1 and not tied[slot]

    if eliminable(q_slot):
        e, r = q_slot, p_slot
    elif eliminable(p_slot):
        e, r = p_slot, q_slot
    else:
        warnings.warn(f"spline {t.spline} joint {t.joint}: its tangent handles are shared with a "
                      f"neighbouring joint (degenerate handles); kept C0", SplineSkinWarning)
        row = effective[t.spline]
        row[t.joint] = replace(row[t.joint], kind="C0")
        return None
    z, var, const = slots.z, slots.var, slots.const
    out = _Elimination(e, int(var[J_slot]), const[J_slot], int(var[r]), const[r],
                       (z[e] - z[J_slot]) / (z[J_slot] - z[r]), t.flex, t.spline, t.joint)
    var[e] = -1
    const[e] = 0.0
    return out


def _assemble(slots: _Slots, eliminated: list[_Elimination],
              effective: list[list[Joint]]) -> Parameterization:
    """Renumber the variables still in use (elimination orphans some) → Parameterization."""
    E = len(eliminated)

    def column(name, dtype):
        return np.array([getattr(e, name) for e in eliminated], dtype=dtype)

    e_slot, e_jvar, e_rvar = (column(n, np.int64) for n in ("slot", "jvar", "rvar"))
    var = slots.var
    used = np.unique(np.concatenate([var[var >= 0], e_jvar, e_rvar]))
    used = used[used >= 0]
    remap = np.full(len(slots.owner), -1, dtype=np.int64)
    remap[used] = np.arange(len(used))

    def rm(a):
        return np.where(a >= 0, remap[np.maximum(a, 0)], -1)

    return Parameterization(
        n_vars=len(used),
        var=rm(var),
        const=slots.const,
        e_slot=e_slot,
        e_jvar=rm(e_jvar),
        e_jconst=column("jconst", np.complex128),
        e_rvar=rm(e_rvar),
        e_rconst=column("rconst", np.complex128),
        e_s=column("s", np.complex128),
        e_flex=column("flex", bool),
        e_joint=np.array([column("spline", np.int64), column("joint", np.int64)]).T.reshape(-1, 2),
        var_pos=np.asarray(slots.owner, dtype=np.int64)[used],
        e_pos=slots.pos[e_slot // 4] if E else np.zeros(0, dtype=np.int64),
        joints=effective,
    )
