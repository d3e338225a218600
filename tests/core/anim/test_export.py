"""Animation exports by extension: frame folders (SVG, PNG), GIF and WebP from worker
processes, and ``splineskin animate`` end to end with its one-line errors."""
from __future__ import annotations

import io
import json

import numpy as np
import pytest
from PIL import Image

from splineskin.core import pipeline
from splineskin.core import rig as rigmod
from splineskin.core.anim import export, frames, solve
from splineskin.core.cli.main import main
from splineskin.core.errors import SvgError
from splineskin.core.svg import document as svgdoc
from splineskin.core.svg import writer as svgwriter
from tests.conftest import pixel_agreement, render_independent


@pytest.fixture(scope="module")
def shell(sample_dir):
    doc = svgdoc.load(str(sample_dir / "shell.svg"))
    rig = rigmod.load_rig(sample_dir / "shell.anim.skin.json")
    rig.weights = {**rig.weights, "kind": "shepard"}      # fast; the weights are not under test
    d = pipeline.build_from_rig(doc, rig)
    poses = solve.frame_poses(rig)[::6]                   # 8 frames of the 48
    return doc, d, poses, solve.solve_frames(d, poses)


def test_the_bundled_animation_is_48_frames_at_24_fps(sample_dir):
    rig = rigmod.load_rig(sample_dir / "shell.anim.skin.json")
    assert (rig.animation.frames, rig.animation.fps) == (48, 24)
    poses = solve.frame_poses(rig)
    assert poses.shape == (48, len(rig.handles), 2, 3)
    np.testing.assert_array_equal(poses[0], np.tile(np.eye(2, 3), (len(rig.handles), 1, 1)))


def test_frame_folder_with_pngs(shell, tmp_path):
    doc, d, poses, X = shell
    out = tmp_path / "frames"
    text = export.export_animation(doc, d, poses, str(out) + "/", fps=24, png=True, size=160, jobs=1)
    assert "16 files" in text
    for f in range(len(poses)):
        svg = (out / frames.frame_name(f, "svg")).read_bytes()
        assert svg == svgwriter.save(doc, X[f])
        png = Image.open(out / frames.frame_name(f, "png"))
        assert png.size == (160, 152)
    # a second export into the same folder would overwrite frames: refused, nothing touched
    before = (out / "frame_0000.svg").stat().st_mtime_ns
    with pytest.raises(SvgError, match="already holds frame_0000.svg"):
        export.export_animation(doc, d, poses, str(out) + "/", fps=24, jobs=1)
    assert (out / "frame_0000.svg").stat().st_mtime_ns == before


def test_worker_processes_write_what_one_process_writes(shell, tmp_path):
    doc, d, poses, X = shell
    one = frames.write_sequence(doc, X, tmp_path / "a", png=True, pixels=(120, 114), jobs=1)
    two = frames.write_sequence(doc, X, tmp_path / "b", png=True, pixels=(120, 114), jobs=2)
    assert [p.name for p in one] == [p.name for p in two]
    for p, q in zip(one, two):
        assert p.read_bytes() == q.read_bytes(), p.name


@pytest.mark.parametrize("ext", ["gif", "webp"])
def test_movies_loop_with_the_frames_timing(shell, tmp_path, ext):
    doc, d, poses, X = shell
    path = tmp_path / f"shell.{ext}"
    export.export_animation(doc, d, poses, str(path), fps=12, size=200, jobs=1)
    im = Image.open(path)
    assert im.n_frames == len(poses) and im.size == (200, 190)
    total = sum(_durations(path)) if ext == "webp" else 0
    for f in range(im.n_frames if ext == "gif" else 0):
        im.seek(f)
        total += im.info["duration"]
    assert total == pytest.approx(len(poses) * 1000 / 12, abs=10)
    assert im.info.get("loop", 0) == 0
    # the movie's frame 3 is the frame-3 export as resvg draws it (GIF: on white, 256 colours;
    # WebP keeps transparency, laid on white here)
    im.seek(3)
    rgba = im.convert("RGBA")
    got = np.asarray(Image.alpha_composite(Image.new("RGBA", rgba.size, "white"), rgba))
    want = render_independent(svgwriter.save(doc, X[3]), 200)
    assert pixel_agreement(got, want, tolerance=40) >= 0.98


def _durations(path) -> list[int]:
    """Frame durations (ms) of an animated WebP, from its ANMF chunks (Pillow does not report
    them): RIFF chunks of fourcc, little-endian size, payload; ANMF's bytes 12–14 are the
    duration (WebP container spec, "ANMF chunk")."""
    data = path.read_bytes()
    assert data[:4] == b"RIFF" and data[8:12] == b"WEBP"
    out, pos = [], 12
    while pos + 8 <= len(data):
        fourcc, size = data[pos:pos + 4], int.from_bytes(data[pos + 4:pos + 8], "little")
        if fourcc == b"ANMF":
            out.append(int.from_bytes(data[pos + 8 + 12:pos + 8 + 15], "little"))
        pos += 8 + size + (size & 1)
    return out


def test_format_comes_from_the_name(tmp_path):
    assert export.format_of("a.svg") == "svg" and export.format_of("a.JSON") == "lottie"
    assert export.format_of(str(tmp_path)) == "frames" and export.format_of("x/") == "frames"
    with pytest.raises(SvgError, match="cannot tell the format"):
        export.format_of("a.mp4")


# -- the command line ---------------------------------------------------------------------------
def run(argv, capsys):
    rc = main(argv)
    out = capsys.readouterr()
    return rc, out.out, out.err


def test_animate_writes_an_animated_svg(sample_dir, tmp_path, capsys):
    out = tmp_path / "shell-anim.svg"
    rc, text, err = run(["animate", str(sample_dir / "shell.svg"), "--rig",
                         str(sample_dir / "shell.anim.skin.json"), "--weights", "shepard",
                         "--frames", "12", "-o", str(out)], capsys)
    assert rc == 0, err
    assert "animated SVG, 12 frames at 24 fps" in text
    data = out.read_bytes()
    assert data.count(b'<animate attributeName="d"') == 10
    # frame 0 is the rest pose: the file draws like the input
    a = render_independent(data, 200)
    b = render_independent((sample_dir / "shell.svg").read_bytes(), 200)
    assert pixel_agreement(a, b) >= 0.995


def test_animate_text_to_paths_bends_the_words_in_every_frame(sample_dir, tmp_path, capsys):
    out = tmp_path / "shell-anim.svg"
    rc, text, err = run(["animate", str(sample_dir / "shell.svg"), "--rig",
                         str(sample_dir / "shell.anim.skin.json"), "--weights", "shepard",
                         "--frames", "6", "--text-to-paths", "-o", str(out)], capsys)
    assert rc == 0, err
    data = out.read_bytes()
    assert b"<text" not in data and b'aria-label="Pecten"' in data     # the word as outlines
    assert data.count(b'<animate attributeName="d"') > 10               # its glyphs move too
    a = render_independent(data, 200)                 # frame 0, the rest: as the input draws
    b = render_independent((sample_dir / "shell.svg").read_bytes(), 200)
    assert pixel_agreement(a, b) >= 0.98


@pytest.mark.parametrize("extra, message", [
    (["-o", "{tmp}/a.mp4"], "cannot tell the format"),
    (["-o", "{tmp}/a.svg", "--png"], "--png adds PNGs to a folder"),
    (["-o", "{tmp}/a.svg", "--fps", "0"], "--fps must be in"),
    (["-o", "{tmp}/a.svg", "--frames", "0"], "--frames must be in"),
    (["-o", "{tmp}/f/", "--jobs", "0"], "--jobs must be"),
    (["-o", "{tmp}/a.gif", "--size", "0"], "--size must be"),
    (["-o", "{sample}/shell.svg"], "input file"),
])
def test_animate_bad_arguments_are_one_line(sample_dir, tmp_path, capsys, extra, message):
    argv = ["animate", str(sample_dir / "shell.svg"), "--rig", str(sample_dir / "shell.anim.skin.json"),
            "--weights", "shepard"] + [a.format(tmp=tmp_path, sample=sample_dir) for a in extra]
    before = (sample_dir / "shell.svg").read_bytes()
    rc, text, err = run(argv, capsys)
    assert rc == 2 and message in err and err.count("\n") == 1, err
    assert (sample_dir / "shell.svg").read_bytes() == before


def test_animate_needs_an_animation_block(sample_dir, tmp_path, capsys):
    rig = tmp_path / "still.skin.json"
    rig.write_text(json.dumps({"format": "splineskin-rig", "version": 1,
                               "handles": [{"position": [200, 200]}]}))
    rc, _text, err = run(["animate", str(sample_dir / "shell.svg"), "--rig", str(rig), "-o",
                          str(tmp_path / "a.svg")], capsys)
    assert rc == 2 and "no 'animation' block" in err


def test_animate_writes_lottie_that_rlottie_plays(sample_dir, tmp_path, capsys):
    rlottie = pytest.importorskip("rlottie_python", reason="rlottie-python judges Lottie files")
    out = tmp_path / "shell.json"
    rc, text, err = run(["animate", str(sample_dir / "shell.svg"), "--rig",
                         str(sample_dir / "shell.anim.skin.json"), "--weights", "shepard",
                         "-o", str(out)], capsys)
    assert rc == 0, err
    data = json.loads(out.read_text())
    assert (data["fr"], data["op"], data["w"], data["h"]) == (24, 48, 400, 380)
    anim = rlottie.LottieAnimation.from_data(out.read_text())
    # rlottie counts the out point itself (totalFrame = op − ip + 1; lottie-web: op − ip)
    assert anim.lottie_animation_get_totalframe() == 49
    last = np.asarray(anim.render_pillow_frame(frame_num=47, width=200, height=190))
    assert last[..., 3].max() == 255, "the last frame draws the shell"


def test_lottie_refuses_adaptive_refinement(sample_dir, tmp_path, capsys):
    rc, _text, err = run(["animate", str(sample_dir / "shell.svg"), "--rig",
                          str(sample_dir / "shell.anim.skin.json"), "--weights", "shepard",
                          "--max-error", "0.5", "-o", str(tmp_path / "a.json")], capsys)
    assert rc == 2 and "not available for Lottie" in err
