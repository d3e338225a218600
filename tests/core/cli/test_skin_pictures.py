"""`splineskin deform` with pictures: --image-dpi, and --rest brings the original back."""
from __future__ import annotations

import re

from splineskin.core.cli.main import main


def run(argv, capsys):
    rc = main(argv)
    out = capsys.readouterr()
    return rc, out.out, out.err


def test_deform_warps_the_sample_picture_and_rest_brings_it_back(tmp_path, sample_dir, capsys):
    src = sample_dir / "picture.svg"
    out, back = tmp_path / "bent.svg", tmp_path / "rest.svg"
    rc, _, err = run(["deform", str(src), "--rig", str(sample_dir / "picture.skin.json"),
                      "-o", str(out), "--image-dpi", "96"], capsys)
    assert rc == 0, err
    bent = out.read_bytes()
    assert re.search(rb'<image[^>]*href="data:image/png;base64,', bent)
    rc, _, err = run(["deform", str(out), "--rest", "-o", str(back)], capsys)
    assert rc == 0, err
    original = re.search(rb'href="([^"]*)"', src.read_bytes()).group(1)
    assert re.search(rb'<image[^>]*href="([^"]*)"', back.read_bytes()).group(1) == original


def test_a_bad_image_dpi_is_one_line(tmp_path, sample_dir, capsys):
    rc, _, err = run(["deform", str(sample_dir / "picture.svg"), "--rig",
                      str(sample_dir / "picture.skin.json"), "-o", str(tmp_path / "o.svg"),
                      "--image-dpi", "0"], capsys)
    assert rc == 2 and err.count("\n") == 1 and "--image-dpi must be" in err
