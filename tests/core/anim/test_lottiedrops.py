"""What the Lottie export leaves out is announced (core/anim/lottiedrops.py): one line per kind,
warned by write_lottie and printed by ``splineskin animate … --format lottie``."""
from __future__ import annotations

import json

import numpy as np
import pytest

from splineskin.core.anim import lottiedrops
from splineskin.core.anim.lottie import write_lottie
from splineskin.core.errors import SplineSkinWarning
from splineskin.core.svg.document import load
from tests.conftest import SAMPLE_DIR

PAINT = SAMPLE_DIR / "paint"


@pytest.mark.parametrize("name, kind", [
    ("text", "text"), ("clip-user", "clip paths"), ("clip-bbox-group", "clip paths"),
    ("mask", "masks"), ("pattern-user", "patterns"), ("filter-blur", "filters"),
    ("linear-bbox", "reflected or repeated gradients"),
])
def test_each_kind_dropped_is_one_line(name, kind):
    lines = lottiedrops.dropped(load(PAINT / f"{name}.svg"))
    assert [ln for ln in lines if kind in ln], lines
    assert len(lines) == len(set(ln.split(" (")[0] for ln in lines))   # one line per kind


def test_an_elliptical_radial_gradient_is_announced_a_circular_one_not():
    ellipse = (b'<svg xmlns="http://www.w3.org/2000/svg"><defs><radialGradient id="g">'
               b'<stop offset="0" stop-color="#fff"/><stop offset="1" stop-color="#000"/>'
               b'</radialGradient></defs><path d="M0 0H90V30H0Z" fill="url(#g)"/></svg>')
    assert any("elliptical" in ln for ln in lottiedrops.dropped(load(ellipse)))
    circle = ellipse.replace(b"V30H0", b"V90H0")
    assert lottiedrops.dropped(load(circle)) == []


def test_pictures_are_not_a_dropped_kind():
    """Pictures are image layers (core/anim/lottieimages.py): only one that cannot be read
    is left out, warned when the animation is made (tests/core/anim/test_lottieimages.py)."""
    assert lottiedrops.dropped(load(PAINT / "image.svg")) == []
    assert lottiedrops.dropped(load(SAMPLE_DIR / "picture.svg")) == []


def test_plain_drawings_drop_nothing():
    for name in ("legs", "shell", "corners"):
        lines = lottiedrops.dropped(load(SAMPLE_DIR / f"{name}.svg"))
        assert all("text" in ln for ln in lines), (name, lines)   # the shell's caption


def test_write_lottie_warns_once_per_kind(tmp_path):
    doc = load(PAINT / "text.svg")
    X = np.repeat(doc.rest_points()[None], 2, axis=0)
    with pytest.warns(lottiedrops.LottieDropWarning) as caught:
        write_lottie(doc, X, 12, tmp_path / "t.json")
    assert issubclass(lottiedrops.LottieDropWarning, SplineSkinWarning)
    assert [str(w.message) for w in caught] == lottiedrops.dropped(doc)
    assert json.loads((tmp_path / "t.json").read_text())["op"] == 2


def test_the_command_prints_the_lines(tmp_path, capsys):
    from splineskin.core.cli.main import main

    rig = tmp_path / "rig.json"
    rig.write_text(json.dumps({"format": "splineskin-rig", "version": 1,
                               "handles": [{"position": [100, 60]}, {"position": [100, 160]}],
                               "weights": {"kind": "shepard"},
                               "animation": {"fps": 12, "frames": 4, "keys": [
                                   {"frame": 0, "transforms": [[1, 0, 0, 1, 0, 0]] * 2},
                                   {"frame": 3, "transforms": [[1, 0, 0, 1, 5, 0],
                                                               [1, 0, 0, 1, 0, 0]]}]}}))
    rc = main(["animate", str(PAINT / "text.svg"), "--rig", str(rig), "-o",
               str(tmp_path / "a.json")])   # OUT.json: Lottie
    err = capsys.readouterr().err
    assert rc == 0, err
    assert "splineskin: warning: the Lottie export leaves out text (1 element)" in err
