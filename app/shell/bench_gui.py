"""``splineskin bench FILE.svg --handles K --gui [--json]``: the editor's drag latency.

Runs the real editor offscreen on FILE, places K handles (the deterministic spread of
:func:`splineskin.core.benchmark.spread_handles` that ``splineskin bench`` uses, added through
the document's public ``add_handles`` as clicks would), waits for the weights
(the document's ``operatorReady`` signal), then replays a drag of one handle as real mouse
events sent to the canvas viewport. For each mouse-move event it measures the time from sending
the event to a repainted canvas (``viewport().repaint()`` forces the paint inside the timed
region) and reports the median, as a table or as one JSON object. It then switches the document
to the flexible solve (``flexible_live="auto"``), waits for its operator and replays the same
drag: the ``flexible_*`` keys (:func:`measure_flexible`).

Goals (DESIGN/issue): ≤ 16 ms for the octopus (1,706 curves), ≤ 50 ms for 10,000 curves, in
both rotation modes (``--rotations manual``, the default here, or ``auto``: each move then
solves the puppet's pose too; the drag starts once the puppet is built).
"""
from __future__ import annotations

import json
import os
import statistics
import sys
import time
from dataclasses import replace

import numpy as np
from PySide6.QtCore import QEventLoop, QPointF, Qt, QTimer
from PySide6.QtGui import QMouseEvent
from PySide6.QtWidgets import QApplication

from splineskin.app.model.values import ExportSettings
from splineskin.app.shell.main import application, wait_until
from splineskin.app.shell.window import MainWindow
from splineskin.core.benchmark import spread_handles
from splineskin.core.errors import SplineSkinError
from splineskin.core.rig import load_drawing


def measure(win, moves: int = 60, radius_frac: float = 0.08) -> dict:
    """Replay a circular drag of handle 0 with ``moves`` mouse-move events; timings in ms."""
    canvas = win.canvas
    vp = canvas.viewport()
    doc = win.doc
    start = canvas.map_to_view(doc.handle_positions()[0])[0]
    r = radius_frac * min(vp.width(), vp.height())

    def send(kind, p, buttons):
        ev = QMouseEvent(kind, QPointF(*p), canvas.viewport().mapToGlobal(QPointF(*p)),
                         Qt.LeftButton if kind != QMouseEvent.Type.MouseMove else Qt.NoButton,
                         buttons, Qt.NoModifier)
        QApplication.sendEvent(vp, ev)

    send(QMouseEvent.Type.MouseButtonPress, start, Qt.LeftButton)
    times, solve, live = [], [], []
    for m in range(moves):
        ang = 2 * np.pi * (m + 1) / moves
        p = start + r * np.array([np.sin(ang), 1 - np.cos(ang)]) * 0.5 + \
            np.array([r * 0.5 * (m + 1) / moves, 0])
        n_live = doc.live_flexible_steps
        t0 = time.perf_counter()
        send(QMouseEvent.Type.MouseMove, p, Qt.LeftButton)
        vp.repaint()
        times.append((time.perf_counter() - t0) * 1e3)
        solve.append(doc.last_solve_ms)
        live.append(doc.live_flexible_steps > n_live)
    send(QMouseEvent.Type.MouseButtonRelease, p, Qt.NoButton)
    QApplication.processEvents()
    return {"drag_event_ms": statistics.median(times),
            "drag_event_p90_ms": float(np.percentile(times, 90)),
            "solve_ms": statistics.median(solve), "moves": moves,
            "_live": live, "_solve": solve}


def measure_flexible(win, moves: int = 60, timeout_s: float = 600.0) -> dict:
    """Switch the document to the flexible solve ("auto": live on drag steps while recent
    flexible solves fit a frame, :data:`~splineskin.app.model.values.FRAME_MS`), wait for its operator
    and the flexible refinement of the current pose (the document's signals, through
    :func:`wait_for`), then replay :func:`measure`'s drag. ``flexible_live_fraction`` is the
    share of drag steps whose shown points came from the flexible solve itself (the
    document's ``live_flexible_steps``); ``flexible_solve_ms`` the median of those solves, or,
    when none ran live, the document's recent flexible solve time (the refinement's)."""
    doc = win.doc
    doc.set_settings(replace(doc.settings, flexible=True, flexible_live="auto"))
    signals = (doc.busyChanged, doc.operatorReady)
    # the operator, then the refinement of the current pose: "auto" decides from its time
    wait_for(lambda: doc.operator_ready and not doc.busy, signals, timeout_s)
    if not doc.operator_ready:
        _wait_ready(win)    # raises with the reason
    res = measure(win, moves)
    wait_for(lambda: not doc.busy, signals, timeout_s)   # the release's refinement, if any
    live = res["_live"]
    live_ms = [t for t, is_live in zip(res["_solve"], live) if is_live]
    return {"flexible_drag_event_ms": res["drag_event_ms"],
            "flexible_drag_p90_ms": res["drag_event_p90_ms"],
            "flexible_solve_ms": statistics.median(live_ms) if live_ms else doc.flexible_ms,
            "flexible_live_fraction": sum(live) / len(live) if live else 0.0}


def measure_click(win, user_pos, timeout_s: float = 600.0) -> dict:
    """Add a handle at ``user_pos`` (2,) by a press of the handle tool, drag it one step and
    time the first repainted frame; then wait for the final weights (module docstring)."""
    canvas, doc = win.canvas, win.doc
    vp = canvas.viewport()
    start = canvas.map_to_view(np.asarray(user_pos, dtype=np.float64))[0]
    rest = doc.points.copy()
    canvas.set_tool("handle")

    def send(kind, p, button, buttons):
        ev = QMouseEvent(kind, QPointF(*p), vp.mapToGlobal(QPointF(*p)), button, buttons,
                         Qt.NoModifier)
        QApplication.sendEvent(vp, ev)

    t0 = time.perf_counter()
    send(QMouseEvent.Type.MouseButtonPress, start, Qt.LeftButton, Qt.LeftButton)
    end = start + np.array([0.04, 0.03]) * min(vp.width(), vp.height())
    send(QMouseEvent.Type.MouseMove, end, Qt.NoButton, Qt.LeftButton)
    vp.repaint()
    click_ms = (time.perf_counter() - t0) * 1e3
    moved = doc.points.shape == rest.shape and bool(np.abs(doc.points - rest).max() > 0)
    preview = bool(doc.preview_active)
    during = []                       # further frames while the worker computes the weights
    for m in range(1, 21):
        if not doc.preview_active:
            break
        p = end + np.array([m, -m]) * 0.002 * min(vp.width(), vp.height())
        t1 = time.perf_counter()
        send(QMouseEvent.Type.MouseMove, p, Qt.NoButton, Qt.LeftButton)
        vp.repaint()
        during.append((time.perf_counter() - t1) * 1e3)
        end = p
    send(QMouseEvent.Type.MouseButtonRelease, end, Qt.LeftButton, Qt.NoButton)
    wait_until(lambda: doc.operator_ready or not doc.busy, timeout_s)
    final_s = time.perf_counter() - t0
    return {"click_to_drag_ms": click_ms, "click_deformed": moved, "click_preview": preview,
            "preview_drag_ms": statistics.median(during) if during else float("nan"),
            "bbw_final_s": final_s if doc.operator_ready else float("nan")}


def run(args) -> int:
    """Entry for ``splineskin bench FILE --handles K --gui [--json]``; returns the exit code."""
    k = int(getattr(args, "handles", 3) or 3)
    weights = getattr(args, "weights", None) or "bbw"
    rotations = getattr(args, "rotations", None) or "manual"
    win, qapp, load_s = _open_editor(str(args.file), weights, rotations)
    spread = spread_handles(win.doc.source.rest_points(), k, weights)
    t1 = time.perf_counter()
    if k > 1:
        win.doc.add_handles(spread[:-1])
        _wait_ready(win)
    pre_s = time.perf_counter() - t1
    win.canvas.fit()
    qapp.processEvents()
    click = measure_click(win, spread[-1])
    _wait_ready(win)
    if rotations == "auto" and not wait_until(win.doc.puppet.ready, 600):
        raise SplineSkinError("the puppet of the handles was not built (timed out)")
    win.canvas.fit()
    qapp.processEvents()
    regular = {key: v for key, v in measure(win).items() if not key.startswith("_")}
    res = {**click, **regular, **measure_flexible(win)}
    out = {"file": os.path.basename(str(args.file)), "curves": win.doc.curve_count,
           "elements": len(win.doc.source.elements), "handles": k, "weights": weights,
           "rotations": rotations,
           "load_s": round(load_s, 3), "precompute_s": round(pre_s, 3),
           **{key: round(v, 3) if isinstance(v, float) else v for key, v in res.items()}}
    win.doc.shutdown()
    _print(out, getattr(args, "json", False))
    return 0


def wait_for(predicate, signals, timeout_s: float) -> bool:
    """Run a real event loop until ``predicate()`` holds, checked whenever one of ``signals``
    fires; False on timeout. Unlike polling (:func:`wait_until`) the loop sleeps in between, so
    the worker thread gets the CPU and the GIL as in the idle editor, and the times it reports
    (which the "auto" rule reads) are not inflated by the waiting."""
    if predicate():
        return True
    loop = QEventLoop()

    def check(*_args):
        if predicate():
            loop.quit()

    timer = QTimer()
    timer.setSingleShot(True)
    timer.timeout.connect(loop.quit)
    for sig in signals:
        sig.connect(check)
    deadline = time.monotonic() + timeout_s
    try:
        # re-checked after each wake: a state can hold only for a moment (the operator is
        # adopted, then its refinement is submitted in the same call)
        while not predicate():
            left = deadline - time.monotonic()
            if left <= 0:
                return False
            timer.start(max(1, int(left * 1000)))
            loop.exec()
    finally:
        timer.stop()
        for sig in signals:
            sig.disconnect(check)
    return True


def _wait_ready(win) -> None:
    """Run the event loop until the document's operator is ready; SplineSkinError if it fails."""
    ready = wait_until(lambda: win.doc.operator_ready or not win.doc.busy, 600)
    if not win.doc.operator_ready:
        errs = [t for lvl, t in win.messages if lvl == "error"]
        raise SplineSkinError("the precompute did not finish"
                              + (f": {errs[-1].splitlines()[0]}" if errs else
                                 " (timed out)" if not ready else ""))


def _open_editor(path: str, weights: str, rotations: str = "manual"):
    """(window, QApplication, load seconds): the editor offscreen on ``path`` (an SVG, or a
    reference rig carrying its drawing, as ``bench``), weight kind ``weights``, ``rotations``
    auto (puppet pins: the drags then solve the pose) or manual."""
    if not os.environ.get("DISPLAY"):
        os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
    qapp = application()
    win = MainWindow(quiet=True)
    win.export_prefs.use(ExportSettings())   # the defaults: a user's stored dpi would change
    win.resize(1280, 800)                    # what the exact view renders
    win.show()
    qapp.processEvents()
    t0 = time.perf_counter()
    doc, _rig = load_drawing(path)
    win.doc.set_source(doc, path if path.endswith(".svg") else None)
    win.opened()
    load_s = time.perf_counter() - t0
    win.doc.set_settings(replace(win.doc.settings, weights=weights, rotations=rotations))
    return win, qapp, load_s


def _print(out: dict, as_json: bool) -> None:
    if as_json:
        print(json.dumps(out))
    else:
        w = max(len(key) for key in out)
        print("editor drag benchmark (offscreen, mouse-move event → repainted canvas)")
        for key, v in out.items():
            print(f"  {key:<{w}}  {v}")
    sys.stdout.flush()
