"""`splineskin deform` with pictures: --image-dpi, and --rest brings the original back."""
from __future__ import annotations

import re

from tests.core.cli.test_skin import run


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


def test_animate_warps_pictures_in_frames_and_movies(tmp_path, sample_dir, capsys):
    src, rig = str(sample_dir / "picture.svg"), str(sample_dir / "picture.skin.json")
    rc, _, err = run(["animate", src, "--rig", rig, "-o", str(tmp_path / "f") + "/",
                      "--frames", "4", "--jobs", "2"], capsys)
    assert rc == 0, err
    frames = sorted((tmp_path / "f").glob("frame_*.svg"))
    warped = [bool(re.search(rb'<image[^>]*href="data:image/png', f.read_bytes())) for f in frames]
    assert warped == [False, True, True, True]      # frame 0 is the rest pose
    rc, _, err = run(["animate", src, "--rig", rig, "-o", str(tmp_path / "a.gif"), "--frames",
                      "3", "--size", "90", "--jobs", "1", "--image-dpi", "48"], capsys)
    assert rc == 0 and (tmp_path / "a.gif").stat().st_size > 0, err
