"""The Inkscape extension (core/inkscape): install, arguments as inkex parses them, round trips,
and end to end with the real Inkscape when it is installed."""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path
from xml.etree import ElementTree as ET

import numpy as np
import pytest

from splineskin.core.inkscape import extension, install
from splineskin.core import resume
from splineskin.core.svg import document
from tests.conftest import pixel_agreement, render_independent

SVG = (b'<svg xmlns="http://www.w3.org/2000/svg" width="120" height="80" viewBox="0 0 120 80">'
       b'<rect id="keep" x="5" y="5" width="20" height="20" fill="blue"/>'
       b'<path id="sel" d="M40 40 C50 20 70 60 100 40" stroke="black" stroke-width="3" '
       b'fill="none"/></svg>')
RIG = ('{"format": "splineskin-rig", "version": 1, "weights": {"kind": "shepard"}, '
       '"handles": [{"position": [40, 40], "transform": [1, 0, 0, 1, 0, 0]}, '
       '{"position": [100, 40], "transform": [1, 0, 0, 1, 0, 15]}]}')
INKSCAPE = shutil.which("inkscape")


def _inkex():
    """inkex, imported without its side effect on this process: importing it sets numpy's
    ``invalid`` errors to raise, which would turn every later test's NaN into a traceback."""
    saved = np.geterr()
    try:
        return pytest.importorskip("inkex")
    finally:
        np.seterr(**saved)


def test_install_writes_valid_inx_and_uninstall_removes_exactly_those(tmp_path):
    (tmp_path / "other.inx").write_text("<x/>")
    paths = install.install(tmp_path, python="/opt/py/bin/python")
    assert sorted(p.name for p in paths) == sorted(install.FILES)
    for inx in install.INX:
        root = ET.parse(tmp_path / inx).getroot()
        ns = "{http://www.inkscape.org/namespace/inkscape/extension}"
        cmd = root.find(f"{ns}script/{ns}command")
        assert (tmp_path / cmd.text).is_file()            # the script it names exists
        assert root.find(f"{ns}effect/{ns}effects-menu/{ns}submenu").get("name") == "SplineSkin"
    assert "'/opt/py/bin/python'" in (tmp_path / install.LAUNCHER).read_text()
    assert sorted(p.name for p in install.uninstall(tmp_path)) == sorted(install.FILES)
    assert [p.name for p in tmp_path.iterdir()] == ["other.inx"]


def test_arguments_as_inkex_parses_them(tmp_path):
    inkex = _inkex()
    doc = tmp_path / "d.svg"
    doc.write_bytes(SVG)
    argv = ["--action=reapply", "--id=sel", "--id=keep", "--selected-nodes=sel:0:1", str(doc)]
    ours = extension.parse(argv)

    class Probe(inkex.EffectExtension):
        def add_arguments(self, pars):
            pars.add_argument("--action")

        def effect(self):
            pass

    probe = Probe()
    theirs = probe.arg_parser.parse_args(argv)
    assert ours.ids == theirs.ids and ours.action == theirs.action
    assert Path(ours.document) == Path(theirs.input_file)


def test_selection_round_trip_keeps_the_rest_of_the_page(tmp_path):
    inkex = _inkex()
    part = extension.selection_document(SVG, ["sel"])
    assert b'id="keep"' not in part and b'id="sel"' in part
    rig = tmp_path / "r.skin.json"
    rig.write_text(RIG)
    out = extension.merge(SVG, extension.reposed(part, rig), ["sel"])
    assert out.startswith(SVG[:SVG.index(b"<path")].split(b">", 1)[0][:20])
    assert b'<rect id="keep" x="5" y="5" width="20" height="20" fill="blue"/>' in out
    svg = inkex.load_svg(out).getroot()                      # inkex reads it
    assert svg.getElementById("sel") is not None
    r = resume.load(out)
    assert r.rig is not None and np.allclose(r.doc.rest_points(), document.load(SVG).rest_points())


def _launch(folder: Path, args: list[str], env: dict) -> bytes:
    """The launcher run as Inkscape runs it: its Python, the options, the document last."""
    return subprocess.run([sys.executable, str(folder / install.LAUNCHER), *args],
                          capture_output=True, env={**os.environ, **env}, check=True,
                          timeout=300).stdout


def _inkscape_png(svg: Path, png: Path, width: int) -> np.ndarray:
    from PIL import Image
    subprocess.run([INKSCAPE, str(svg), "--export-type=png", f"--export-filename={png}",
                    f"--export-width={width}", "--export-background=#ffffff",
                    "--export-background-opacity=1"], capture_output=True, check=True, timeout=120)
    return np.asarray(Image.open(png).convert("RGBA"))


def test_reapply_bends_pictures_as_the_export_does():
    samples = Path(__file__).resolve().parents[3] / "sample_svgs"
    out = extension.reposed((samples / "picture.svg").read_bytes(),
                            samples / "picture.skin.json")
    # the sample's picture is a JPEG: a PNG data URI in its place is the warped copy
    assert b"data:image/png;base64," in out
    assert resume.load(out).rig is not None


@pytest.mark.skipif(INKSCAPE is None, reason="Inkscape is not installed (Debian's inkscape)")
def test_end_to_end_with_inkscape(tmp_path, paper_dir):
    folder = tmp_path / "ext"
    install.install(folder)
    clam = tmp_path / "clam.svg"
    clam.write_bytes((paper_dir / "clam-songrun" / "clam-songrun.svg").read_bytes())
    rig = tmp_path / "clam.skin.json"
    rig.write_text('{"format": "splineskin-rig", "version": 1, "handles": ['
                   '{"position": [200, 200]}, {"position": [600, 180], "transform": '
                   '[0.9659, 0.2588, -0.2588, 0.9659, 60, -120]}, {"position": [250, 450]}, '
                   '{"position": [650, 450], "transform": [1, 0, 0, 1, 30, 10]}]}')
    out = _launch(folder, ["--action=deform", str(clam)], {"SPLINESKIN_HEADLESS_APPLY": str(rig)})
    result = tmp_path / "OUT.svg"
    result.write_bytes(out)
    ours = render_independent(out, width=396)
    theirs = _inkscape_png(result, tmp_path / "out.png", 396)                # Inkscape run 1
    assert pixel_agreement(ours, theirs[:ours.shape[0]]) >= 0.99
    saved = tmp_path / "SAVED.svg"
    subprocess.run([INKSCAPE, str(result), f"--export-filename={saved}"], capture_output=True,
                   check=True, timeout=120)                                  # Inkscape run 2
    before, after = resume.load(out), resume.load(saved)
    assert len(after.rig.handles) == 4 and after.notes == []
    assert np.allclose(after.rig.transforms(), before.rig.transforms())
    assert np.abs(after.doc.rest_points() - document.load(clam).rest_points()).max() <= 1e-6
    again = _launch(folder, ["--action=reapply", str(saved)], {})           # same pose
    assert np.allclose(document.load(again).rest_points(), document.load(out).rest_points(),
                       atol=1e-6)


def test_a_linked_picture_keeps_its_map_with_one_warning_line(tmp_path, capsys):
    from splineskin.core.errors import SplineSkinWarning
    svg = tmp_path / "doc.svg"
    svg.write_bytes(SVG.replace(b"</svg>", b'<image x="40" y="20" width="60" height="40" '
                                b'href="p.png"/></svg>'))
    rig = tmp_path / "rig.json"
    rig.write_text(RIG)
    with pytest.warns(SplineSkinWarning, match="linked file"):
        posed = extension.reposed(svg.read_bytes(), rig)     # the document with its rig
    inkscapes_copy = tmp_path / "copy.svg"
    inkscapes_copy.write_bytes(posed)
    out = tmp_path / "out.svg"
    assert extension.main(["--action=reapply", f"--output={out}", str(inkscapes_copy)]) == 0
    lines = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("SplineSkin: warning: <image>") and \
        "p.png" in lines[0]
    assert b'href="p.png"' in out.read_bytes()            # kept, moved by its affine map
