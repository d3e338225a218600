"""Benchmark harness (Qt-free): deterministic handles, drag replays, timing records, tables.

``splineskin bench`` / ``bench3d`` (:mod:`splineskin.core.cli`) and the scripts in ``bench/``
print what these functions measure; the editor's ``bench --gui`` places its handles with
:func:`spread_handles` too. Timings are wall-clock medians; nothing here asserts on them.
"""
from __future__ import annotations

import time
import warnings

import numpy as np

from splineskin.core import pipeline
from splineskin.core.geometry.affine import complex_coefficients
from splineskin.core.errors import ObjError, RigError, SplineSkinWarning
from splineskin.core.geometry import bezier
from splineskin.core.skin2d import preview as previews
from splineskin.core.surface.skinning import farthest_point_handles, precompute
from splineskin.core.surface.subdiv import PolyMesh


# -- 2D: ``splineskin bench`` ----------------------------------------------------------------
def spread_handles(rest: np.ndarray, k: int, kind: str) -> np.ndarray:
    """``k`` deterministic handle positions (k,2) for rest curves ``rest`` (S,4,2).

    Farthest-point sampling on points of the curves (five per curve), starting from the one
    nearest the centre of the bounding box. For harmonic coordinates the handles must form a
    simple cage around the art, so they go on an ellipse around the bounding box instead, in
    angular order. Used by ``splineskin bench`` and the editor's ``bench --gui``.
    """
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 1:
        raise RigError(f"the number of handles must be an integer >= 1, got {k!r}")
    pts = bezier.evaluate(rest, np.linspace(0, 1, 5)).reshape(-1, 2)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    if kind == "harmonic":
        c, r = (lo + hi) / 2, (hi - lo) / 2 * 1.25 + 1e-3
        a = np.linspace(0, 2 * np.pi, k, endpoint=False) + np.pi / 4
        return c + np.c_[r[0] * np.cos(a), r[1] * np.sin(a)]
    first = np.argmin(np.linalg.norm(pts - (lo + hi) / 2, axis=1))
    chosen = [first]
    d = np.linalg.norm(pts - pts[first], axis=1)
    for _ in range(1, k):
        nxt = int(np.argmax(d))
        chosen.append(nxt)
        d = np.minimum(d, np.linalg.norm(pts - pts[nxt], axis=1))
    return pts[chosen]


def drag_transforms(handles: np.ndarray, diag: float, steps: int) -> list[np.ndarray]:
    """One handle translated by 10% of the diagonal in ``steps`` steps, then rotated up to 30°."""
    k = len(handles)
    out = []
    base = np.tile(np.eye(2, 3), (k, 1, 1))
    j = k - 1
    for i in range(1, steps + 1):
        T = base.copy()
        T[j, :, 2] = [0.1 * diag * i / steps * 0.8, 0.1 * diag * i / steps * 0.6]
        out.append(T)
    move = out[-1][j, :, 2].copy()
    h = handles[j]
    for i in range(1, steps + 1):
        a = np.radians(30.0) * i / steps
        R = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
        T = base.copy()
        T[j, :, :2] = R
        T[j, :, 2] = h - R @ h + move
        out.append(T)
    return out


def pin_drag_targets(handles: np.ndarray, diag: float, steps: int) -> list[np.ndarray]:
    """Pin targets (k,2) of a puppet drag: the last pin translated by 10% of the diagonal in
    ``steps`` steps, then swung 30° about the first handle in ``steps`` more; the others stay."""
    k = len(handles)
    j = k - 1
    out = []
    for i in range(1, steps + 1):
        q = handles.copy()
        q[j] += [0.1 * diag * i / steps * 0.8, 0.1 * diag * i / steps * 0.6]
        out.append(q)
    moved, pivot = out[-1][j].copy(), handles[0]
    for i in range(1, steps + 1):
        a = np.radians(30.0) * i / steps
        R = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
        q = handles.copy()
        q[j] = pivot + R @ (moved - pivot) if k > 1 else moved
        out.append(q)
    return out


def auto_bench(d: pipeline.Deformer, diag: float, steps: int) -> dict:
    """``auto_precompute_s`` (the puppet precompute on top of the weights, every handle a pin)
    and ``auto_update_ms`` (the median drag step along :func:`pin_drag_targets`: the puppet
    iterations warm-started from the step before, plus the regular solve), with
    ``auto_iterations`` (median rounds per step)."""
    t0 = time.perf_counter()
    pp = d.puppet()
    pre = time.perf_counter() - t0
    drag = pin_drag_targets(d.handles, diag, steps)
    op = d.operator
    times, its = [], []
    for _rep in range(3):
        T = pp.solve(drag[0])
        for q in drag:
            t1 = time.perf_counter()
            info = pp.solve_info(q, previous=T)
            op.solve(info.transforms)
            times.append((time.perf_counter() - t1) * 1e3)
            its.append(info.iterations)
            T = info.transforms
    return {"auto_precompute_s": pre, "auto_update_ms": float(np.median(times)),
            "auto_iterations": float(np.median(its)), "auto_clusters": pp.energy.clusters}


def _median_ms(fn, items, repeat: int) -> float:
    times = []
    for T in items:
        t0 = time.perf_counter()
        for _ in range(repeat):
            fn(T)
        times.append((time.perf_counter() - t0) / repeat * 1e3)
    return float(np.median(times))


def _matvec_floor_ms(op, drag, repeat: int) -> float | None:
    """The floor of a regular update: one bare dense product of the same operator with the
    transforms' complex coefficients (``G @ c``, what :meth:`SkinningOperator.solve` does
    before shaping its result); None when the operator back-substitutes instead."""
    if op.G is None:
        return None
    coeffs = [complex_coefficients(T) for T in drag]
    G = op.G
    return _median_ms(lambda c: G @ c, coeffs, repeat)


def run_bench(doc, k: int, kind: str, *, vertex_budget: int = 3000, steps: int = 20,
              flexible: bool = True, region: str = "shape", expand: float | None = None,
              click: bool = True, rotations: str = "manual") -> dict:
    """Benchmark record for ``doc`` with ``k`` spread handles (see ``splineskin bench``);
    ``click`` adds :func:`click_to_drag`'s figures (None when off); ``rotations="auto"`` adds
    :func:`auto_bench`'s (None otherwise)."""
    rest = doc.rest_points()
    handles = spread_handles(rest, k, kind)
    t0 = time.perf_counter()
    d = pipeline.build(doc, handles, weights=kind, vertex_budget=vertex_budget, flexible=True,
                       region=region, expand=expand)
    precompute_s = time.perf_counter() - t0
    diag = float(np.hypot(*(doc.bbox()[2:] - doc.bbox()[:2])))
    drag = drag_transforms(handles, diag, steps)
    op = d.operator
    op.solve(drag[0])
    reg = _median_ms(op.solve, drag, repeat=50 if d.n_curves < 5000 else 10)
    floor = _matvec_floor_ms(op, drag, repeat=50 if d.n_curves < 5000 else 10)
    rec = {
        "file": doc.name,
        "curves": int(d.n_curves),
        "splines": int(len(d.offsets) - 1),
        "handles": int(k),
        "weights": kind,
        "region": getattr(d.field, "region", None),
        "messages": list(getattr(d.field, "messages", [])),
        "precompute_s": precompute_s,
        "regular_update_ms": reg,
        "regular_floor_ms": floor,
        "flexible_update_ms": None,
        "flexible_iterations": None,
        "g1_joints": int(op.param.e_flex.sum()),
        "parts_s": {key: float(v) for key, v in d.timings.items()},
        "rotations": rotations,
        "auto_precompute_s": None, "auto_update_ms": None, "auto_iterations": None,
    }
    if rotations == "auto":
        rec.update(auto_bench(d, diag, steps))
    if flexible:
        t1 = time.perf_counter()
        op.solve_flexible(drag[0])  # builds the symbolic structure once
        rec["parts_s"]["flexible_setup"] = time.perf_counter() - t1
        its = []
        times = []
        sample = drag[:: max(1, len(drag) // 10)]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", SplineSkinWarning)
            for T in sample:
                t1 = time.perf_counter()
                r = op.solve_flexible(T)
                times.append((time.perf_counter() - t1) * 1e3)
                its.append(r.iterations)
        rec["flexible_update_ms"] = float(np.median(times))
        rec["flexible_iterations"] = float(np.median(its))
    rec.update(click_to_drag(doc, k, kind, vertex_budget=vertex_budget, region=region,
                             expand=expand, diag=diag) if click else
               {"click_to_drag_ms": None, "bbw_final_s": None})
    return rec


def click_to_drag(doc, k: int, kind: str, *, vertex_budget: int = 3000, region: str = "shape",
                  expand: float | None = None, diag: float | None = None) -> dict:
    """What a click that adds the ``k``-th handle costs, Qt-free (see ``splineskin bench``).

    The first k−1 spread handles get their operator (not timed); then ``click_to_drag_ms``
    times the preview operator of the k-th (:mod:`splineskin.core.skin2d.preview`) plus its
    first regular solve with the new handle moved (what the editor does before the first
    frame of the drag; painting not included, ``bench --gui`` includes it), and ``bbw_final_s``
    the final operator of the k handles with the drawing's shape region and the k−1 handles'
    deformer reused (``previous``), as the editor does (named for BBW; it is the final weights
    of ``kind``). None where no preview applies (harmonic weights).
    """
    rest = doc.rest_points()
    handles = spread_handles(rest, k, kind)
    out = {"click_to_drag_ms": None, "bbw_final_s": None}
    if kind == "harmonic":
        return out
    base = None
    if k > 1:
        base = pipeline.build(doc, handles[:-1], weights=kind, vertex_budget=vertex_budget,
                              flexible=True, region=region, expand=expand)
    if diag is None:
        diag = float(np.hypot(*(doc.bbox()[2:] - doc.bbox()[:2])))
    T = drag_transforms(handles, diag, 1)[0]            # moves the last, new handle
    t0 = time.perf_counter()
    p = previews.preview(base, handles, rest, doc.spline_offsets())
    X = p.solve(T)
    out["click_to_drag_ms"] = (time.perf_counter() - t0) * 1e3
    assert np.isfinite(X).all()
    shape = getattr(getattr(base, "field", None), "shape", None)
    t0 = time.perf_counter()
    pipeline.build(doc, handles, weights=kind, vertex_budget=vertex_budget, flexible=True,
                   region=region, expand=expand, shape=None if shape is None else shape.region,
                   previous=base)
    out["bbw_final_s"] = time.perf_counter() - t0
    return out


def format_table(rows: list[dict]) -> str:
    head = ["file", "curves", "handles", "weights", "precompute s", "regular ms",
            "regular / matvec", "flexible ms", "GN rounds", "click-to-drag ms", "final weights s"]
    auto = any(r.get("auto_update_ms") is not None for r in rows)
    if auto:
        head += ["auto update ms", "auto precompute s"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        fl = "—" if r["flexible_update_ms"] is None else f"{r['flexible_update_ms']:.1f}"
        it = "—" if r["flexible_iterations"] is None else f"{r['flexible_iterations']:.0f}"
        c = r.get("click_to_drag_ms")
        f = r.get("bbw_final_s")
        fm = r.get("regular_floor_ms")
        ratio = "—" if not fm else f"{r['regular_update_ms'] / fm:.2f}"
        lines.append(f"| {r['file']} | {r['curves']} | {r['handles']} | {r['weights']} | "
                     f"{r['precompute_s']:.3f} | {r['regular_update_ms']:.4f} | {ratio} | {fl} | {it} | "
                     f"{'—' if c is None else f'{c:.1f}'} | {'—' if f is None else f'{f:.3f}'} |"
                     + (_auto_cells(r) if auto else ""))
    return "\n".join(lines)


def _auto_cells(r: dict) -> str:
    u, p = r.get("auto_update_ms"), r.get("auto_precompute_s")
    return f" {'—' if u is None else f'{u:.3f}'} | {'—' if p is None else f'{p:.3f}'} |"


# -- 3D: ``splineskin bench3d`` --------------------------------------------------------------
def random_transforms(rng: np.random.Generator, k: int, scale: float) -> np.ndarray:
    """(k,3,4) rotations up to ~0.3 rad about random axes plus translations up to ``scale``/10."""
    axes = rng.normal(size=(k, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    angles = rng.uniform(-0.3, 0.3, size=k)
    Kx = np.zeros((k, 3, 3))
    Kx[:, 0, 1], Kx[:, 0, 2], Kx[:, 1, 2] = -axes[:, 2], axes[:, 1], -axes[:, 0]
    Kx -= Kx.transpose(0, 2, 1)
    s, c = np.sin(angles)[:, None, None], np.cos(angles)[:, None, None]
    R = np.eye(3) + s * Kx + (1 - c) * (Kx @ Kx)                    # Rodrigues
    t = rng.uniform(-0.1, 0.1, size=(k, 3, 1)) * scale
    return np.concatenate([R, t], axis=2)


def bench3d(cage: PolyMesh, k: int, *, levels: int = 2, weights: str = "bbw",
            updates: int = 500, seed: int = 0) -> dict:
    """Time one precompute and ``updates`` solves → dict of the bench3d keys (seconds, ms)."""
    if k < 1 or k > cage.n_vertices:
        raise ObjError(f"--handles must be in [1, {cage.n_vertices}], got {k}")
    if updates < 1:
        raise ObjError(f"--updates must be >= 1, got {updates}")
    handles = farthest_point_handles(cage.vertices, k)
    op = precompute(cage, handles, levels=levels, weights=weights)
    rng = np.random.default_rng(seed)
    scale = float(np.ptp(cage.vertices, axis=0).max())
    Ts = [random_transforms(rng, k, scale) for _ in range(min(updates, 64))]
    times = []
    for i in range(updates):
        T = Ts[i % len(Ts)]
        t0 = time.perf_counter()
        op.solve(T)
        times.append(time.perf_counter() - t0)
    tm = op.timings
    return {
        "control_vertices": cage.n_vertices, "faces": cage.n_faces, "handles": k,
        "levels": levels, "samples": op.surface.n_samples, "weights": weights,
        "weights_s": tm["weights"], "precompute_s": tm["precompute"],
        "refine_s": tm["refine"], "limit_masks_s": tm["limit_masks"], "areas_s": tm["areas"],
        "assemble_K_s": tm["assemble_K"], "factorise_s": tm["factorise"], "X_j_s": tm["X_j"],
        "update_ms": 1e3 * float(np.median(times)), "updates": updates,
    }
