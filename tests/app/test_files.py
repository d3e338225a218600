"""The editor's file flows (:mod:`splineskin.app.shell.files`) on a document, without a window."""
from __future__ import annotations

from dataclasses import replace

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from splineskin.app.shell import files
from splineskin.app.model.document import EditorDocument
from splineskin.core import rig as crig
from splineskin.core.errors import RigError, SvgError
from splineskin.core.skin2d.joints import Joint

SAMPLES = Path(__file__).resolve().parents[2] / "sample_svgs"


@pytest.fixture
def doc(qapp, tmp_path):
    d = EditorDocument(synchronous=True)
    d.set_settings(replace(d.settings, rotations="manual"))   # the bakes these tests assert
    svg = tmp_path / "shell.svg"
    shutil.copy(SAMPLES / "shell.svg", svg)
    assert files.open_path(d, svg, ask_svg=lambda *a: "").svg_path == svg
    yield d
    d.shutdown()


def test_default_names():
    assert files.rig_path_for(Path("a/b.svg")) == Path("a/b.skin.json")
    assert files.with_rig_suffix(Path("x")) == Path("x.skin.json")
    assert files.with_rig_suffix(Path("x.json")) == Path("x.json")


def test_rig_round_trip_through_the_flows(doc, tmp_path):
    box = doc.source.bbox()
    doc.add_handles([box[:2], box[2:]])
    doc.set_joint(0, 0, "C0", True)
    rig_file = files.default_rig_path(doc)
    assert rig_file == tmp_path / "shell.skin.json"
    files.write_rig(doc, rig_file)
    assert json.loads(rig_file.read_text())["source"]["name"] == "shell.svg"
    other = EditorDocument(synchronous=True)
    opened = files.open_path(other, rig_file, ask_svg=lambda *a: pytest.fail("asked"))
    assert opened.rig_path == rig_file and opened.recent == [doc.path, rig_file]
    assert not opened.warnings and other.overrides == {(0, 0): Joint("C0", True)}
    np.testing.assert_array_equal(other.handles, doc.handles)
    other.shutdown()


def test_a_rig_for_another_drawing_warns_and_a_missing_drawing_is_asked_for(doc, tmp_path):
    doc.add_handles([doc.source.bbox()[:2]])
    rig_file = tmp_path / "elsewhere" / "r.skin.json"
    rig_file.parent.mkdir()
    r = doc.to_rig({"name": "gone.svg", "sha256": "00"})
    crig.save_rig(r, rig_file)
    asked = []
    opened = files.open_path(doc, rig_file,
                             ask_svg=lambda caption, start: asked.append(start) or str(doc.path))
    assert asked == [rig_file.parent] and opened.svg_path == doc.path
    assert len(opened.warnings) == 1 and "different SHA-256" in opened.warnings[0]
    assert files.open_path(doc, rig_file, ask_svg=lambda *a: "") is None   # user gave up


def test_after_a_bake_the_rest_drawing_is_written_beside_the_rig(doc, tmp_path):
    box = doc.source.bbox()
    doc.add_handles([box[:2], box[2:]])
    T = doc.transforms.copy()
    T[1, :, 2] = [5.0, 3.0]
    doc.set_transforms(T)
    doc.add_handle((box[:2] + box[2:]) / 2)       # bakes
    assert doc.baked
    files.write_rig(doc, tmp_path / "baked.skin.json")
    rest = tmp_path / "baked-rest.svg"
    assert rest.exists()
    assert json.loads((tmp_path / "baked.skin.json").read_text())["source"]["name"] == rest.name


def test_export_refuses_the_input_unless_allowed(doc, tmp_path):
    assert files.is_input(doc, doc.path) and not files.is_input(doc, tmp_path / "o.svg")
    with pytest.raises(SvgError, match="refusing to overwrite"):
        files.export_svg(doc, doc.path)
    files.export_svg(doc, tmp_path / "o.svg")
    assert (tmp_path / "o.svg").exists()


def test_import_reference_needs_a_reference_rig(doc, tmp_path):
    ours = tmp_path / "ours.skin.json"
    crig.save_rig(doc.to_rig(), ours)
    with pytest.raises(RigError, match="not a reference"):
        files.import_reference(doc, ours)
