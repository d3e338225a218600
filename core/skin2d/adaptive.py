"""Error-bounded adaptive re-fit: split a curve only where the fit misses its LBS target.

Beyond the paper (its § 7 lists adaptivity as future work). Under large deformations one cubic
cannot follow the LBS target; instead of adding nodes everywhere (what warp tools elsewhere do),
keep the input's nodes wherever the fit is good and split only the curves whose fit misses the
target by more than a tolerance:

1. error of each fitted curve = max over densely sampled t of |X(t) − g(t)| (the parametric
   distance, an upper bound of the geometric one);
2. split each offending curve (worst first, within the curve budget) with de Casteljau at the
   parameter where its error peaks — the rest shape does not change at all, so undoing a split is
   exact — and join the halves with a C1 joint (exactly smooth at rest);
3. reuse the integrals of every curve that was not split, integrate only the new halves, rebuild
   the (cheap) constrained system and solve again; repeat until within tolerance or the budget
   is spent.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field as dc_field, replace

import numpy as np

from splineskin.core import limits
from splineskin.core.errors import SolverError
from splineskin.core.geometry import bezier
from splineskin.core.progress import checkpoint
from splineskin.core.skin2d.integrals import concat, curve_integrals, drawing_scale, take
from splineskin.core.skin2d.joints import Joint
from splineskin.core.skin2d.operator import precompute

#: Splits never happen closer than this to a curve's ends (no sliver curves).
T_MARGIN = 0.25
#: Each round splits the offending curves whose error is within this factor of the worst.
RELATIVE = 0.95
#: Curves shorter than this fraction of the drawing's size are never split.
MIN_LENGTH = 1e-4


@dataclass
class AdaptiveResult:
    """Outcome of :func:`refine`.

    deformer : the refined Deformer (its ``rest`` traces exactly the original rest curves)
    points : (S',4,2) fitted control points; errors : (S',) their max distance to the target
    origin : (S',) index of the original curve each refined curve came from
    interval : (S',2) the parameter interval of that original curve each refined curve traces
    curves_before, curves_after, rounds : counts; converged : all errors within tolerance
    """

    deformer: object
    points: np.ndarray
    errors: np.ndarray
    origin: np.ndarray
    interval: np.ndarray
    curves_before: int
    curves_after: int
    rounds: int
    converged: bool
    timings: dict = dc_field(default_factory=dict)


def errors_and_peaks(op, X: np.ndarray, T: np.ndarray, samples: int = 129):
    """(S,) max distance of each curve of ``X`` to its LBS target and (S,) t where it peaks."""
    t, _pts, _w = op._samples(samples)
    fit = bezier.evaluate(X, t)
    d = np.linalg.norm(fit - op.lbs_target(T, samples), axis=-1)   # (S,samples)
    i = np.argmax(d, axis=1)
    return d[np.arange(len(d)), i], t[i]


def _fit(op, T: np.ndarray, mode: str, samples: int):
    """Control points of pose ``T`` (k,2,3) — or of every frame's, ``T`` (F,k,2,3) → (F,S,4,2)
    — with each curve's (S,) worst error over the frames and the t where it peaks."""
    if T.ndim == 3:
        X = op.solve(T) if mode == "regular" else op.solve_flexible(T).points
        return (X, *errors_and_peaks(op, X, T, samples))
    X = op.solve_frames(T) if mode == "regular" else \
        np.stack([op.solve_flexible(Tf).points for Tf in T])
    per = [errors_and_peaks(op, Xf, Tf, samples) for Xf, Tf in zip(X, T)]
    err = np.stack([e for e, _ in per])                  # (F,S)
    worst = np.argmax(err, axis=0)
    cols = np.arange(err.shape[1])
    return X, err[worst, cols], np.stack([p for _, p in per])[worst, cols]


def _split_parameter(t_peak: float) -> float:
    """Where to split: at the error peak when it is inside the curve; at the middle when the
    curve misses most at an end — that error sits at the joint, and a split next to the joint
    would only cut off a sliver with the same error."""
    if T_MARGIN <= t_peak <= 1.0 - T_MARGIN:
        return float(t_peak)
    return 0.5


def refine(deformer, T: np.ndarray, *, max_error: float, max_curves: int | None = None,
           mode: str = "regular", samples: int = 129, progress=None, cancelled=None) -> AdaptiveResult:
    """Split curves of ``deformer`` until every fit is within ``max_error`` of its LBS target.

    Parameters
    ----------
    deformer : splineskin.core.pipeline.Deformer
        Any dataclass with its fields (``rest``, ``offsets``, ``closed``, ``joints``, ``field``,
        ``measure``, ``operator``, ``timings``) and ``solve``; the result is a copy of it.
    T : (k,2,3) transforms, or (F,k,2,3) every frame of an animation: a curve is split where
        any frame misses, so all frames share one topology (``points`` is then (F,S',4,2)).
    max_error : float
        Tolerance in document units (> 0).
    max_curves : int, optional
        Curve budget (default: four times the input's curves).
    mode : "regular" | "flexible"

    Returns a new deformer and its fit; ``deformer`` itself is unchanged, so "undo" is
    dropping the result. Raises SolverError for a bad ``max_error`` or ``max_curves``
    (:func:`check_budget`). Thread: any (slow-ish: run it in a worker).
    """
    t_start = time.perf_counter()
    d = deformer
    T = np.asarray(T, dtype=np.float64)
    S0 = d.n_curves
    budget = check_budget(max_error, max_curves, S0)
    state = _State(rest=d.rest, offsets=d.offsets, joints=[list(js) for js in d.joints],
                   integrals=d.operator.integrals, origin=np.arange(S0),
                   interval=np.tile([0.0, 1.0], (S0, 1)), operator=d.operator)
    diag = drawing_scale(d.rest)
    X, err, peak = _fit(state.operator, T, mode, samples)
    rounds = 0
    while err.max() > max_error and len(state.rest) < budget:
        checkpoint(None, cancelled, 0.0, f"round {rounds + 1}", "refinement")
        splittable = bezier.arc_lengths(state.rest) > MIN_LENGTH * diag
        offenders = _offenders(err, max_error, splittable, budget - len(state.rest))
        if len(offenders) == 0:
            break  # what still misses is too short to split any further
        split = np.zeros(len(state.rest), dtype=bool)
        split[offenders] = True
        state = _split(state, split, peak, d, diag)
        X, err, peak = _fit(state.operator, T, mode, samples)
        rounds += 1
        if progress is not None:
            progress(min(1.0, len(state.rest) / budget), f"refined to {len(state.rest)} curves")
    op = state.operator
    # a copy of the caller's deformer type: this module does not know (or import) the pipeline
    new = replace(d, rest=state.rest, offsets=state.offsets, joints=op.param.joints, operator=op,
                  timings=dict(d.timings))
    return AdaptiveResult(deformer=new, points=X, errors=err, origin=state.origin,
                          interval=state.interval, curves_before=S0,
                          curves_after=len(state.rest), rounds=rounds,
                          converged=bool(err.max() <= max_error),
                          timings={"refine_s": time.perf_counter() - t_start})


def check_budget(max_error, max_curves, n_curves: int, *,
                 names: tuple[str, str] = ("max_error", "max_curves")) -> int:
    """The curve budget of :func:`refine` for a drawing of ``n_curves`` curves (default four
    times as many). SolverError when ``max_error`` is not a positive number or ``max_curves``
    not an integer at least ``n_curves``; the message calls them ``names`` (the CLI passes its
    flags, and calls this before any precompute)."""
    err_name, curves_name = names
    if isinstance(max_error, bool) or not isinstance(max_error, (int, float, np.floating)) \
            or not 0 < max_error < math.inf:
        raise SolverError(f"{err_name} must be a positive number (finite), got {max_error!r}")
    if max_curves is None:
        return max(int(n_curves), min(4 * int(n_curves), limits.MAX_ADAPTIVE_CURVES))
    if isinstance(max_curves, bool) or not isinstance(max_curves, (int, np.integer)):
        raise SolverError(f"{curves_name} must be an integer, got {max_curves!r}")
    if max_curves > limits.MAX_ADAPTIVE_CURVES:
        raise SolverError(f"{curves_name} ({max_curves}) is over the limit of "
                          f"{limits.MAX_ADAPTIVE_CURVES} curves")
    if max_curves < n_curves:
        raise SolverError(f"{curves_name} ({max_curves}) is below the drawing's {n_curves} "
                          "curves (the budget counts all curves after refinement)")
    return int(max_curves)


@dataclass
class _State:
    """The refined drawing between two rounds: curves, their origin, integrals and operator."""

    rest: np.ndarray        # (S',4,2)
    offsets: np.ndarray     # (nsplines+1,)
    joints: list            # per spline, list of Joint
    integrals: object       # CurveIntegrals of ``rest``
    origin: np.ndarray      # (S',) original curve index
    interval: np.ndarray    # (S',2) parameter interval of the original curve
    operator: object        # SkinningOperator of ``rest``


def _offenders(err: np.ndarray, max_error: float, splittable: np.ndarray, room: int) -> np.ndarray:
    """Indices of the curves to split this round, worst first, at most ``room`` of them.

    Worst first, and only those close to the worst: a split also frees the joints of its
    neighbours, so curves that miss the target now often come within tolerance once their
    worst neighbour is split — splitting every offender at once wastes nodes (on the paper's
    clam at 0.5 units: 107 curves vs 80).
    """
    offenders = np.flatnonzero((err > max_error) & splittable)
    if len(offenders) == 0:
        return offenders
    offenders = offenders[np.argsort(-err[offenders], kind="stable")]
    n_split = max(1, int(np.sum(err[offenders] >= RELATIVE * err[offenders[0]])))
    return offenders[:min(n_split, room)]


def _split(state: _State, split: np.ndarray, peak: np.ndarray, d, diag: float) -> _State:
    """Split the curves flagged in ``split`` (S',) at their error peaks; a new state."""
    new_rest, new_origin, new_interval, sources, halves = [], [], [], [], []
    for c in range(len(state.rest)):
        if split[c]:
            ts = _split_parameter(peak[c])
            left, right = bezier.split(state.rest[c], ts)
            new_rest += [left, right]
            new_origin += [state.origin[c], state.origin[c]]
            a, b = state.interval[c]
            m = a + ts * (b - a)
            new_interval += [(a, m), (m, b)]
            sources += [("new", len(halves)), ("new", len(halves) + 1)]
            halves += [left, right]
        else:
            new_rest.append(state.rest[c])
            new_origin.append(state.origin[c])
            new_interval.append(tuple(state.interval[c]))
            sources.append(("old", c))
    joints, offsets = _joints_after_split(state.joints, state.offsets, split)
    # integrate only the new halves; every other curve keeps its integrals
    fresh = curve_integrals(np.array(halves), d.field, measure=d.measure, diag=diag)
    n_old = state.integrals.n_curves
    order = np.array([i if kind == "old" else n_old + i for kind, i in sources])
    integ = take(concat([state.integrals, fresh]), order)
    rest = np.array(new_rest)
    op = precompute(rest, offsets, d.closed, joints, d.field, measure=d.measure, integrals=integ)
    return _State(rest=rest, offsets=offsets, joints=joints, integrals=integ,
                  origin=np.array(new_origin), interval=np.array(new_interval), operator=op)


def _joints_after_split(joints: list, offsets: np.ndarray, split: np.ndarray):
    """Per-spline joints and offsets after the splits: a C1 joint (exactly smooth at rest) at
    the start of every second half."""
    new_joints, new_offsets = [], [0]
    for i in range(len(offsets) - 1):
        a, b = int(offsets[i]), int(offsets[i + 1])
        js = list(joints[i])
        for local in range(b - a - 1, -1, -1):       # from the back: indices stay valid
            if split[a + local]:
                js.insert(local + 1, Joint("C1"))
        new_joints.append(js)
        new_offsets.append(new_offsets[-1] + (b - a) + int(split[a:b].sum()))
    return new_joints, np.array(new_offsets, dtype=np.int64)
