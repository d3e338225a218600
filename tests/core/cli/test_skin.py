"""`splineskin deform` and `splineskin bench` through the real entry point."""
from __future__ import annotations

import json

import numpy as np
import pytest

from splineskin.app.shell import launch
from splineskin.core import rig as rigmod
from splineskin.core.cli.main import main
from splineskin.core.geometry import affine, compare
from splineskin.core.svg import document as svgdoc


def run(argv, capsys):
    rc = main(argv)
    out = capsys.readouterr()
    return rc, out.out, out.err


def write_rig(path, handles, **extra):
    d = {"format": "splineskin-rig", "version": 1, "handles": handles}
    d.update(extra)
    path.write_text(json.dumps(d))
    return path


def test_deform_without_rig_is_the_identity_round_trip(tmp_path, sample_dir, capsys):
    src = sample_dir / "shell.svg"
    out = tmp_path / "out.svg"
    rc, text, err = run(["deform", str(src), "-o", str(out)], capsys)
    assert rc == 0, err
    np.testing.assert_array_equal(svgdoc.load(out).rest_points(), svgdoc.load(src).rest_points())


def test_deform_with_a_rig_moves_the_art_affinely(tmp_path, sample_dir, capsys):
    src = sample_dir / "shell.svg"
    doc = svgdoc.load(src)
    lo, hi = doc.bbox()[:2], doc.bbox()[2:]
    A = [0.8, 0.6, -0.6, 0.8, 10.0, -5.0]                   # a rotation, SVG order a..f
    rig = write_rig(tmp_path / "r.skin.json",
                    [{"position": list(lo + (hi - lo) * f), "transform": A} for f in (0.3, 0.7)],
                    weights={"kind": "shepard"})
    out = tmp_path / "bent.svg"
    rc, text, err = run(["deform", str(src), "--rig", str(rig), "-o", str(out)], capsys)
    assert rc == 0, err and "wrote" in text
    T = np.array([[A[0], A[2], A[4]], [A[1], A[3], A[5]]])
    got = svgdoc.load(out).rest_points()
    np.testing.assert_allclose(got, affine.apply(T, doc.rest_points()), atol=1e-6)
    # flexible and adaptive variants run too
    for extra in (["--solve", "flexible"], ["--max-error", "0.5", "--weights", "bbw"]):
        rc, _, err = run(["deform", str(src), "--rig", str(rig), "-o", str(out)] + extra, capsys)
        assert rc == 0, err


def test_deform_refuses_to_overwrite_its_input(tmp_path, sample_dir, capsys):
    src = tmp_path / "in.svg"
    src.write_bytes((sample_dir / "shell.svg").read_bytes())
    before = src.read_bytes()
    rc, _, err = run(["deform", str(src), "-o", str(src)], capsys)
    assert rc == 2 and "refusing to overwrite" in err and err.count("\n") == 1
    assert src.read_bytes() == before


@pytest.mark.parametrize("rig_text, message", [
    ('{"format": "splineskin-rig", "version": 1, "handles": [{"position": [0, "a"]}]}', "must be a number"),
    ('{"format": "splineskin-rig", "version": 1, "handles": []}', "no handles"),
    ('{"format": "splineskin-rig", "version": 1, "handles": [{"position": [0, 0]}],'
     ' "joints": [{"spline": 99, "joint": 0, "kind": "C1"}]}', "spline 99"),
    ('{"format": "splineskin-rig", "version": 1, "handles": [{"position": [0, 0]}],'
     ' "weights": {"kind": "cubic"}}', "weights.kind"),
    ("{oops", "not JSON"),
])
def test_bad_rigs_exit_2_with_one_line(tmp_path, sample_dir, capsys, rig_text, message):
    rig = tmp_path / "bad.skin.json"
    rig.write_text(rig_text)
    out = tmp_path / "o.svg"
    rc, _, err = run(["deform", str(sample_dir / "shell.svg"), "--rig", str(rig), "-o", str(out)], capsys)
    assert rc == 2 and message in err and "Traceback" not in err and err.count("\n") == 1
    assert not out.exists()


def test_reference_rig_runs_unchanged(tmp_path, paper_dir, capsys):
    rig = paper_dir / "clam-songrun" / "clam-Our-shepard" / "clam-songrun-deformation.json"
    out = tmp_path / "clam.svg"
    rc, text, err = run(["deform", "--rig", str(rig), "-o", str(out)], capsys)
    assert rc == 0, err
    ours, ref = svgdoc.load(out), svgdoc.load(rig.parent / "clam-songrun.svg")
    for a, b in zip(rigmod.reference_path_splines(ours), rigmod.reference_path_splines(ref)):
        assert compare.hausdorff(ours.splines[a].points, ref.splines[b].points) <= 1.0


def test_bench_json(sample_dir, capsys):
    rc, text, err = run(["bench", str(sample_dir / "shell.svg"), "--handles", "3",
                         "--weights", "shepard", "--steps", "4", "--json"], capsys)
    assert rc == 0, err
    rec = json.loads(text)
    for key in ("curves", "handles", "weights", "precompute_s", "regular_update_ms",
                "flexible_update_ms"):
        assert key in rec
    assert rec["handles"] == 3 and rec["weights"] == "shepard" and rec["curves"] > 40
    assert rec["regular_update_ms"] > 0 and rec["precompute_s"] > 0


@pytest.fixture()
def shell_rig(tmp_path, sample_dir):
    """(input SVG copy, a two-handle Shepard rig for it) in ``tmp_path``."""
    svg = tmp_path / "in.svg"
    svg.write_bytes((sample_dir / "shell.svg").read_bytes())
    box = svgdoc.load(svg).bbox()
    rig = tmp_path / "r.skin.json"
    rig.write_text(json.dumps({"format": "splineskin-rig", "version": 1, "weights": {"kind": "shepard"},
                               "handles": [{"position": box[:2].tolist()},
                                           {"position": box[2:].tolist(),
                                            "transform": [1, 0, 0.2, 1, 5, 0]}]}))
    return svg, rig


@pytest.mark.parametrize("entry", [main, launch.main], ids=["core.cli.main", "app.shell.launch"])
@pytest.mark.parametrize("flags, message", [
    (["--max-error", "0.5", "--max-curves", "3"], "--max-curves (3) is below the drawing's"),
    (["--max-error", "-1"], "--max-error must be a positive number"),
    (["--max-curves", "100"], "--max-curves needs --max-error"),
])
def test_bad_adaptive_flags_are_one_error_line_before_any_precompute(
        entry, flags, message, shell_rig, tmp_path, capsys, monkeypatch):
    from splineskin.core import pipeline

    def no_precompute(*args, **kwargs):
        raise AssertionError("the precompute ran before the arguments were checked")

    monkeypatch.setattr(pipeline, "build_from_rig", no_precompute)
    svg, rig = shell_rig
    out = tmp_path / "out.svg"
    rc = entry(["deform", str(svg), "--rig", str(rig), "-o", str(out), *flags])
    err = capsys.readouterr().err
    assert rc == 2 and err.startswith("splineskin: error: ") and err.count("\n") == 1, err
    assert message in err and "Traceback" not in err
    assert not out.exists()


def test_adaptive_deform_within_budget(shell_rig, tmp_path, capsys):
    svg, rig = shell_rig
    out = tmp_path / "out.svg"
    n = svgdoc.load(svg).curve_count()
    rc, text, err = run(["deform", str(svg), "--rig", str(rig), "-o", str(out),
                         "--max-error", "0.05", "--max-curves", str(n + 5)], capsys)
    assert rc == 0, err
    assert "adaptive:" in text and n <= svgdoc.load(out).curve_count() <= n + 5


def test_deform_turns_the_shells_gradient_with_the_art(tmp_path, sample_dir, capsys):
    """One handle rotated 90°: the art, its gradient, strokes and caption turn as one."""
    import re

    from tests.conftest import pixel_agreement, render_independent

    src = sample_dir / "shell.svg"
    T = affine.rotate(90, 200, 190)
    rig = write_rig(tmp_path / "turn.skin.json",
                    [{"position": [200, 190], "transform": affine.to_abcdef(T)}],
                    weights={"kind": "shepard"})
    out = tmp_path / "turned.svg"
    rc, text, err = run(["deform", str(src), "--rig", str(rig), "-o", str(out), "--fit-page"],
                        capsys)
    assert rc == 0, err
    data = out.read_bytes()
    # a self-contained copy of the gradient (no href), turned by its transform
    assert re.search(rb'<linearGradient[^>]* id="shellFill-ss\d+"[^>]*gradientTransform=', data)
    assert not re.search(rb'<linearGradient[^>]* id="shellFill-ss\d+"[^>]*href=', data)
    # the reference: the input's content wrapped in the same map, on the same grown page
    source = src.read_text()
    m = re.search(r"<svg\b[^>]*>", source)
    grown = re.search(r"<svg\b[^>]*>", data.decode()).group()
    a, b, c, d, e, f = affine.to_abcdef(T)
    want = (grown + f'<g transform="matrix({a} {b} {c} {d} {e} {f})">'
            + source[m.end():source.rindex("</svg>")] + "</g></svg>").encode()
    agree = pixel_agreement(render_independent(data, 300), render_independent(want, 300))
    assert agree >= 0.995
    plain = tmp_path / "plain.svg"
    rc, _, err = run(["deform", str(src), "--rig", str(rig), "-o", str(plain),
                      "--no-scale-strokes", "--keep-clones"], capsys)
    assert rc == 0, err
    assert b'viewBox="0 0 400 380"' in plain.read_bytes()     # the page stays without --fit-page


def test_region_flag_chooses_bbw_domain_and_old_rigs_keep_the_rectangle(tmp_path, sample_dir, capsys):
    src = sample_dir / "legs.svg"
    handles = [{"position": [192, 130]}, {"position": [142, 480], "transform": [1, 0, 0, 1, -30, 0]},
               {"position": [242, 480]}]
    old = write_rig(tmp_path / "old.skin.json", handles, weights={"kind": "bbw"})
    out = tmp_path / "out.svg"
    rc, text, err = run(["deform", str(src), "--rig", str(old), "-o", str(out)], capsys)
    assert rc == 0, err
    assert "on the rectangle region" in text            # saved before regions: as it was
    rc, text, err = run(["deform", str(src), "--rig", str(old), "--region", "shape",
                         "--expand", "1.5", "-o", str(out)], capsys)
    assert rc == 0, err
    assert "on the shape region" in text
    rc, text, err = run(["deform", str(src), "--rig", str(old), "--expand", "-1", "-o", str(out)],
                        capsys)
    assert rc == 2 and "--expand" in err


def test_bench_region_flag(sample_dir, capsys):
    rc, text, err = run(["bench", str(sample_dir / "legs.svg"), "--handles", "3", "--steps", "2",
                         "--no-flexible", "--region", "rectangle", "--json"], capsys)
    assert rc == 0, err
    assert json.loads(text)["region"] == "rectangle"


def test_deform_text_to_paths_writes_the_words_as_bent_outlines(tmp_path, sample_dir, capsys):
    src = sample_dir / "paint" / "text.svg"
    rig = write_rig(tmp_path / "r.skin.json", [
        {"position": [45, 100], "transform": [1, 0, 0, 1, 0, 0]},
        {"position": [155, 100], "transform": affine.to_abcdef(affine.rotate(20, 155, 100))}],
        weights={"kind": "shepard"})
    out, kept = tmp_path / "out.svg", tmp_path / "kept.svg"
    rc, _, err = run(["deform", str(src), "--rig", str(rig), "--text-to-paths", "-o", str(out)],
                     capsys)
    assert rc == 0, err
    assert b"<text" not in out.read_bytes() and b'aria-label="Skin"' in out.read_bytes()
    rc, _, err = run(["deform", str(src), "--rig", str(rig), "-o", str(kept)], capsys)
    assert rc == 0 and b"<text" in kept.read_bytes()          # off by default: text stays


def test_deform_text_to_paths_keeps_a_rigs_joint_overrides_on_their_splines(tmp_path, capsys):
    # the rig names the path's corner by its spline index in the drawing with text as text
    # (text boxes are splines of their own, before it); as outlines the glyphs take more
    # splines, and the override must follow the path, not stay at its old index
    src = tmp_path / "in.svg"
    src.write_text('<svg xmlns="http://www.w3.org/2000/svg" width="200" height="120">'
                   '<text x="10" y="30" font-family="DejaVu Sans" font-size="20">Hi</text>'
                   '<path id="p" d="M20 100 L100 50 L180 100" fill="none" stroke="#000"/></svg>')
    plain = svgdoc.load(src)
    path_spline = next(s for s, sp in enumerate(plain.splines)
                       if plain.elements[sp.element].tag == "path")
    handles = [{"position": [20, 100], "transform": [1, 0, 0, 1, 0, 0]},
               {"position": [180, 100], "transform": affine.to_abcdef(affine.rotate(35, 180, 100))}]
    joints = [{"spline": path_spline, "joint": 1, "kind": "C1", "pinned": False}]
    outs = {}
    for name, extra, flags in (("text", {"joints": joints}, []),
                               ("outlines", {"joints": joints}, ["--text-to-paths"]),
                               ("no-override", {}, ["--text-to-paths"])):
        rig = write_rig(tmp_path / f"{name}.skin.json", handles, weights={"kind": "shepard"},
                        **extra)
        out = tmp_path / f"{name}.svg"
        rc, _, err = run(["deform", str(src), "--rig", str(rig), "--plain", "-o", str(out)]
                         + flags, capsys)
        assert rc == 0, err
        doc = svgdoc.load(out)
        outs[name] = next(sp.points for sp in doc.splines if doc.elements[sp.element].id == "p")
    # Shepard weights depend on the handles only: the path bends the same with or without
    # outlines once its override is where it belongs
    np.testing.assert_allclose(outs["outlines"], outs["text"], atol=1e-6)
    assert np.abs(outs["no-override"] - outs["text"]).max() > 0.5   # the override matters


def test_deform_text_to_paths_says_once_which_text_stays_text(tmp_path, capsys):
    src, out = tmp_path / "in.svg", tmp_path / "out.svg"
    src.write_bytes(b'<svg xmlns="http://www.w3.org/2000/svg" width="100" height="50"><rect '
                    b'width="100" height="50"/><text id="t1" x="5" y="30" '
                    b'font-family="No Such Family">x</text></svg>')
    rc, _, err = run(["deform", str(src), "--text-to-paths", "-o", str(out)], capsys)
    assert rc == 0 and err.count("left as text") == 1 and "<text id='t1'>" in err
    assert out.read_bytes() == src.read_bytes()
