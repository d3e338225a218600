"""``splineskin bench FILE --gui``: the editor benchmark drives the editor through its public API."""
from __future__ import annotations

import json
import math
from argparse import Namespace
from pathlib import Path

from splineskin.app.shell import bench_gui
from splineskin.core.rig import load_drawing

SAMPLES = Path(__file__).resolve().parents[2] / "sample_svgs"


def test_bench_gui_json(qapp, capsys):
    # shapes.svg: its flexible solve converges on this drag (the replay runs it too)
    path = SAMPLES / "shapes.svg"
    args = Namespace(file=str(path), handles=3, weights="shepard", json=True)
    assert bench_gui.run(args) == 0
    out = json.loads(capsys.readouterr().out)
    curves = len(load_drawing(str(path))[0].rest_points())
    assert out["handles"] == 3 and out["weights"] == "shepard" and out["curves"] == curves
    assert out["moves"] == 60 and out["drag_event_ms"] > 0 and out["solve_ms"] > 0
    # the 3rd handle was added by a press of the handle tool and dragged at once (a preview)
    assert out["click_deformed"] and out["click_preview"]
    assert out["click_to_drag_ms"] > 0 and out["bbw_final_s"] >= 0 and "preview_drag_ms" in out
    # the same drag replayed with the flexible solve on
    for key in ("flexible_drag_event_ms", "flexible_drag_p90_ms", "flexible_solve_ms"):
        assert math.isfinite(out[key]) and out[key] > 0, key
    assert out["flexible_drag_p90_ms"] >= out["flexible_drag_event_ms"]
    assert 0.0 <= out["flexible_live_fraction"] <= 1.0


def test_bench_gui_table_lists_flexible_keys(qapp, capsys):
    args = Namespace(file=str(SAMPLES / "shapes.svg"), handles=3, weights="shepard", json=False)
    assert bench_gui.run(args) == 0
    table = capsys.readouterr().out
    for key in ("drag_event_ms", "flexible_drag_event_ms", "flexible_drag_p90_ms",
                "flexible_solve_ms", "flexible_live_fraction"):
        assert f"  {key} " in table, key
