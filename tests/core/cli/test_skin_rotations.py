"""`splineskin deform --rotations` and `splineskin bench --rotations auto` (puppet pins)."""
from __future__ import annotations

import json

import pytest

from splineskin.core.cli.main import main
from splineskin.core.geometry.compare import region_distortion
from splineskin.core.svg import document as svgdoc

PINS = [[142.0, 140.0], [237.0, 140.0], [237.0, 470.0], [142.0, 470.0]]
LEFT_SHIN = (90, 300, 192, 430)


def run(argv, capsys):
    rc = main(argv)
    out = capsys.readouterr()
    return rc, out.out, out.err


def swing_rig(path, **extra):
    """The legs with the left foot's pin translated to where a 30° swing puts it."""
    handles = [{"position": p, "transform": [1, 0, 0, 1, 0, 0]} for p in PINS]
    handles[3]["transform"] = [1, 0, 0, 1, 307.0 - 142.0, 425.8 - 470.0]
    d = {"format": "splineskin-rig", "version": 1, "handles": handles,
         "weights": {"kind": "bbw", "region": "shape", "vertex_budget": 1200}}
    d.update(extra)
    path.write_text(json.dumps(d))
    return path


@pytest.fixture()
def legs(tmp_path, sample_dir):
    svg = tmp_path / "legs.svg"
    svg.write_bytes((sample_dir / "legs.svg").read_bytes())
    return svg


def deform(svg, rig, out, capsys, *flags):
    rc, text, err = run(["deform", str(svg), "--rig", str(rig), "-o", str(out), *flags], capsys)
    assert rc == 0, err
    return out.read_bytes(), text


def shin(svg, out) -> float:
    rest, bent = svgdoc.load(svg).rest_points(), svgdoc.load(out).rest_points()
    return region_distortion(rest, bent, LEFT_SHIN)[0]


def test_rotations_auto_bends_the_leg(legs, tmp_path, capsys):
    rig = swing_rig(tmp_path / "swing.skin.json")
    manual, text = deform(legs, rig, tmp_path / "manual.svg", capsys)
    assert "manual rotations" in text
    auto, text = deform(legs, rig, tmp_path / "auto.svg", capsys, "--rotations", "auto")
    assert "auto rotations" in text and auto != manual
    assert shin(legs, tmp_path / "auto.svg") < 0.5 * shin(legs, tmp_path / "manual.svg")


def test_rotations_flag_overrides_the_rig(legs, tmp_path, capsys):
    auto_rig = swing_rig(tmp_path / "auto.skin.json", rotations="auto")
    plain_rig = swing_rig(tmp_path / "plain.skin.json")
    by_rig, _ = deform(legs, auto_rig, tmp_path / "a.svg", capsys)
    by_flag, _ = deform(legs, plain_rig, tmp_path / "b.svg", capsys, "--rotations", "auto")
    assert by_rig == by_flag
    manual, _ = deform(legs, auto_rig, tmp_path / "c.svg", capsys, "--rotations", "manual")
    plain, _ = deform(legs, plain_rig, tmp_path / "d.svg", capsys)
    assert manual == plain


def test_a_rig_without_rotations_replays_as_manual(legs, tmp_path, capsys):
    plain, _ = deform(legs, swing_rig(tmp_path / "p.skin.json"), tmp_path / "p.svg", capsys)
    manual, _ = deform(legs, swing_rig(tmp_path / "m.skin.json", rotations="manual"),
                       tmp_path / "m.svg", capsys)
    assert plain == manual


def test_bench_reports_the_puppet_step(sample_dir, capsys):
    rc, text, err = run(["bench", str(sample_dir / "shell.svg"), "--handles", "3", "--weights",
                         "shepard", "--steps", "3", "--no-flexible", "--rotations", "auto",
                         "--json"], capsys)
    assert rc == 0, err
    rec = json.loads(text)
    assert rec["rotations"] == "auto"
    assert rec["auto_update_ms"] > 0 and rec["auto_precompute_s"] > 0
    rc, text, err = run(["bench", str(sample_dir / "shell.svg"), "--handles", "3", "--weights",
                         "shepard", "--steps", "3", "--no-flexible", "--rotations", "auto"],
                        capsys)
    assert rc == 0, err
    assert "auto update ms" in text and "auto precompute s" in text


def test_bench_without_rotations_has_no_puppet_figures(sample_dir, capsys):
    rc, text, err = run(["bench", str(sample_dir / "shell.svg"), "--handles", "2", "--weights",
                         "shepard", "--steps", "2", "--no-flexible", "--json"], capsys)
    assert rc == 0, err
    rec = json.loads(text)
    assert rec["auto_update_ms"] is None and rec["rotations"] == "manual"
