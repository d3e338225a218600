"""``splineskin bench FILE.svg --handles K --gui [--json]``: the editor's drag latency.

Runs the real editor offscreen on FILE, places K handles (a deterministic spread over the
drawing's bounding box, added through the document like clicks would), waits for the weights
(the document's ``operatorReady`` signal), then replays a drag of one handle as real mouse
events sent to the canvas viewport. For each mouse-move event it measures the time from sending
the event to a repainted canvas (``viewport().repaint()`` forces the paint inside the timed
region) and reports the median, as a table or as one JSON object.

Goals (DESIGN/issue): ≤ 16 ms for the octopus (1,706 curves), ≤ 50 ms for 10,000 curves.
"""
from __future__ import annotations

import json
import os
import statistics
import sys
import time

import numpy as np


def spread_handles(box: np.ndarray, k: int) -> np.ndarray:
    """K deterministic handle positions (k,2) inside the bounding box [x0,y0,x1,y1]: a
    golden-ratio (R2) low-discrepancy sequence over the inner 80 % of the box."""
    if k < 1:
        raise ValueError(f"handles must be >= 1, got {k}")
    g = 1.32471795724474602596  # plastic number: R2 sequence
    a = np.array([1 / g, 1 / g ** 2])
    i = np.arange(1, k + 1)[:, None]
    u = (0.5 + a[None] * i) % 1.0
    lo, hi = box[:2], box[2:]
    return lo + (0.1 + 0.8 * u) * (hi - lo)


def measure(win, moves: int = 60, radius_frac: float = 0.08) -> dict:
    """Replay a circular drag of handle 0 with ``moves`` mouse-move events; timings in ms."""
    from PySide6.QtCore import QPoint, QPointF, Qt
    from PySide6.QtGui import QMouseEvent
    from PySide6.QtWidgets import QApplication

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
    times, solve = [], []
    for m in range(moves):
        ang = 2 * np.pi * (m + 1) / moves
        p = start + r * np.array([np.sin(ang), 1 - np.cos(ang)]) * 0.5 + \
            np.array([r * 0.5 * (m + 1) / moves, 0])
        t0 = time.perf_counter()
        send(QMouseEvent.Type.MouseMove, p, Qt.LeftButton)
        vp.repaint()
        times.append((time.perf_counter() - t0) * 1e3)
        solve.append(doc.last_solve_ms)
    send(QMouseEvent.Type.MouseButtonRelease, p, Qt.NoButton)
    QApplication.processEvents()
    QPoint  # keep the import used for type checkers
    return {"drag_event_ms": statistics.median(times),
            "drag_event_p90_ms": float(np.percentile(times, 90)),
            "solve_ms": statistics.median(solve), "moves": moves}


def run(args) -> int:
    """Entry for ``splineskin bench FILE --handles K --gui [--json]``; returns the exit code."""
    if not os.environ.get("DISPLAY"):
        os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
    import splineskin.app  # noqa: F401  (applies the PySide6 workaround in app/__init__)
    from splineskin.app.main import application, wait_until
    from splineskin.app.window import MainWindow
    from splineskin.core.errors import SplineSkinError

    k = int(getattr(args, "handles", 3) or 3)
    weights = getattr(args, "weights", None) or "bbw"
    qapp = application()
    win = MainWindow(quiet=True)
    win.resize(1280, 800)
    win.show()
    qapp.processEvents()
    t0 = time.perf_counter()
    # an SVG, or a reference *-deformation.json carrying its input drawing (as `bench`)
    from splineskin.core.cli.skin import load_drawing
    doc, _rig = load_drawing(str(args.file))
    win.doc.set_source(doc, args.file if str(args.file).endswith(".svg") else None)
    win._opened(None)
    load_s = time.perf_counter() - t0
    from dataclasses import replace
    win.doc.settings = replace(win.doc.settings, weights=weights)
    for p in spread_handles(doc.bbox(), k):
        win.doc.handles = np.vstack([win.doc.handles, p[None]])
        win.doc.transforms = np.concatenate([win.doc.transforms, np.eye(2, 3)[None]])
    win.doc.handlesChanged.emit()
    t1 = time.perf_counter()
    win.doc.request_precompute()
    ready = wait_until(lambda: win.doc.operator_ready or not win.doc.busy, 600)
    pre_s = time.perf_counter() - t1
    if not win.doc.operator_ready:
        errs = [t for lvl, t in win.messages if lvl == "error"]
        raise SplineSkinError("the precompute did not finish"
                              + (f": {errs[-1].splitlines()[0]}" if errs else
                                 " (timed out)" if not ready else ""))
    win.canvas.fit()
    qapp.processEvents()
    res = measure(win)
    out = {"file": os.path.basename(str(args.file)), "curves": win.doc.curve_count,
           "elements": len(doc.elements), "handles": k, "weights": weights,
           "load_s": round(load_s, 3), "precompute_s": round(pre_s, 3),
           **{key: round(v, 3) if isinstance(v, float) else v for key, v in res.items()}}
    win.doc.shutdown()
    if getattr(args, "json", False):
        print(json.dumps(out))
    else:
        w = max(len(key) for key in out)
        print("editor drag benchmark (offscreen, mouse-move event → repainted canvas)")
        for key, v in out.items():
            print(f"  {key:<{w}}  {v}")
    sys.stdout.flush()
    return 0
