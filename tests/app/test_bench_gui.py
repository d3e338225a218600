"""``splineskin bench FILE --gui``: the editor benchmark drives the editor through its public API."""
from __future__ import annotations

import json
from argparse import Namespace
from pathlib import Path

from splineskin.app import bench_gui

SAMPLES = Path(__file__).resolve().parents[2] / "sample_svgs"


def test_bench_gui_json(qapp, capsys):
    args = Namespace(file=str(SAMPLES / "shell.svg"), handles=3, weights="shepard", json=True)
    assert bench_gui.run(args) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["handles"] == 3 and out["weights"] == "shepard" and out["curves"] == 53 + 4  # the art and the caption's box
    assert out["moves"] == 60 and out["drag_event_ms"] > 0 and out["solve_ms"] > 0
    # the 3rd handle was added by a press of the handle tool and dragged at once (a preview)
    assert out["click_deformed"] and out["click_preview"]
    assert out["click_to_drag_ms"] > 0 and out["bbw_final_s"] >= 0 and "preview_drag_ms" in out
