"""Rig files: ours round-trip and validate; the reference's load; one loader for both; the
drawing a rig belongs to."""
from __future__ import annotations

import json

import numpy as np
import pytest

from splineskin.core import rig as rigmod
from splineskin.core.errors import RigError
from splineskin.core.skin2d.joints import Joint
from splineskin.core.rig import Handle, Rig
from splineskin.core.svg import document as svgdoc


def minimal(**extra):
    d = {"format": "splineskin-rig", "version": 1,
         "handles": [{"position": [1, 2], "transform": [1, 0, 0, 1, 5, 6]}]}
    d.update(extra)
    return json.dumps(d)


def test_minimal_rig_defaults():
    r = rigmod.load_rig(minimal())
    assert r.weight_kind == "bbw" and r.solve == "regular" and r.measure == "length"
    np.testing.assert_array_equal(r.rest_handles(), [[1, 2]])
    np.testing.assert_array_equal(r.transforms()[0], [[1, 0, 5], [0, 1, 6]])  # SVG matrix order


def test_round_trip_through_a_file(tmp_path):
    r = Rig(handles=[Handle(np.array([3.0, 4.0]), np.array([[0.0, -1, 2], [1, 0, 3]]))],
            weights={"kind": "harmonic"}, solve="flexible",
            joints={(0, 2): Joint("A", True)}, measure="arclength",
            source={"name": "a.svg", "sha256": "00"}, adaptive={"max_error": 0.5})
    path = tmp_path / "a.skin.json"
    rigmod.save_rig(r, path)
    back = rigmod.load_rig(path)
    assert back.joints == r.joints and back.solve == "flexible"
    assert back.weights == {**r.weights, "region": "shape"}   # saved rigs state their region
    assert back.measure == "arclength" and back.source == r.source and back.adaptive == r.adaptive
    np.testing.assert_array_equal(back.transforms(), r.transforms())
    assert [p.name for p in tmp_path.iterdir()] == ["a.skin.json"]   # no temp files left


@pytest.mark.parametrize("text, message", [
    (b"not json", "not JSON"),
    (b"[1, 2]", "JSON object"),
    (json.dumps({"format": "x", "version": 1, "handles": []}), "'format' must be"),
    (json.dumps({"format": "splineskin-rig", "version": 7, "handles": []}), "version 7"),
    (json.dumps({"format": "splineskin-rig", "version": 1}), "'handles' is required"),
    (minimal(handles=[{"position": [1]}]), r"position must be a list of 2"),
    (minimal(handles=[{"position": [1, "x"]}]), r"position\[1\] must be a number"),
    (minimal(handles=[{"position": [1, 2], "transform": [1, 0, 0, 1, 0]}]), "list of 6"),
    (minimal(handles=[{"position": [1, 2], "transform": [1, 2, 2, 4, 0, 0]}]), "singular"),
    (minimal(weights={"kind": "magic"}), "weights.kind"),
    (minimal(solve="fast"), "'solve' must be"),
    (minimal(measure="area"), "'measure' must be"),
    (minimal(joints=[{"spline": 0, "joint": -1, "kind": "C1"}]), "non-negative integer"),
    (minimal(joints=[{"spline": 0, "joint": 1, "kind": "C2"}]), "kind must be one of"),
    (minimal(adaptive={"max_error": -1}), "max_error must be positive"),
    (minimal(rotations="puppet"), "'rotations' must be one of auto, manual"),
    (minimal(handles=[{"position": [1, 2], "kind": "bone"}]),
     r"handles\[0\].kind must be one of pin, posed, starch"),
])
def test_bad_rigs_say_what_is_wrong(text, message):
    with pytest.raises(RigError, match=message):
        rigmod.load_rig(text)


def test_nan_is_rejected():
    with pytest.raises(RigError, match="finite"):
        rigmod.load_rig(minimal().replace("[1, 2]", "[NaN, 2]"))


def test_missing_file(tmp_path):
    with pytest.raises(RigError, match="no such rig file"):
        rigmod.load_rig(tmp_path / "nope.skin.json")


def test_reference_rig_fields():
    data = {
        "gInputSVGText": "<svg xmlns='http://www.w3.org/2000/svg'><path d='M0 0 L1 1'/></svg>",
        "weightFunction": "shepard", "engineType": "fourcontrols",
        "usingArcLengthParameterization": True,
        "gHandles": [{"pos": [1, 2], "transform": {"a": 1, "b": 0, "c": 0, "d": 1, "e": 3, "f": 4}}],
        "gPathsControlPointConstraints": [[{"continuity": "None", "fixed": False},
                                           {"continuity": "G1", "fixed": True}]],
    }
    r = rigmod.load_rig(json.dumps(data))
    assert r.svg_text.startswith("<svg") and r.reference_paths and r.engine == "fourcontrols"
    assert r.weight_kind == "shepard" and r.measure == "arclength" and r.solve == "flexible"
    assert r.joints == {(0, 0): Joint("free", False), (0, 1): Joint("G1", True)}
    np.testing.assert_array_equal(r.transforms()[0], [[1, 0, 3], [0, 1, 4]])
    data["gPathsControlPointConstraints"][0][0]["continuity"] = "C7"
    with pytest.raises(RigError, match="C7"):
        rigmod.load_rig(json.dumps(data))


def test_paper_rigs_load(paper_dir):
    files = sorted(paper_dir.rglob("*-deformation.json"))
    assert len(files) > 10
    for f in files:
        r = rigmod.load_rig(f)
        assert r.reference_paths
        assert r.transforms().shape == (len(r.handles), 2, 3)
        assert r.engine in rigmod.ENGINES


def test_apply_joint_overrides_range():
    base = [[Joint("free"), Joint("C1"), Joint("free")]]
    out = rigmod.apply_joint_overrides(base, {(0, 1): Joint("A", True)})
    assert out[0][1] == Joint("A", True) and base[0][1] == Joint("C1")
    with pytest.raises(RigError, match="spline 3"):
        rigmod.apply_joint_overrides(base, {(3, 0): Joint("C0")})
    with pytest.raises(RigError, match="joint 5 of spline 0"):
        rigmod.apply_joint_overrides(base, {(0, 5): Joint("C0")})
    assert rigmod.joint_map(out) == {(0, 0): Joint("free"), (0, 1): Joint("A", True),
                                     (0, 2): Joint("free")}


def test_joint_settings_keep_one_form_from_file_to_solver(sample_dir, tmp_path):
    """The rig's JointMap goes through save/load unchanged and reaches the operator as Joints."""
    from splineskin.core import pipeline

    doc = svgdoc.load(sample_dir / "corners.svg")
    box = doc.bbox()
    joints = {(0, 1): Joint("C0", True)}
    r = Rig(handles=[Handle(box[:2].copy()), Handle(box[2:].copy())], weights={"kind": "shepard"},
            joints=joints)
    rigmod.save_rig(r, tmp_path / "c.skin.json")
    back = rigmod.load_rig(tmp_path / "c.skin.json")
    assert back.joints == joints
    d = pipeline.build_from_rig(doc, back)
    assert d.joints[0][1] == Joint("C0", True)
    assert d.joints is d.operator.param.joints


def _minimal_svg(tmp_path, name="a.svg"):
    f = tmp_path / name
    f.write_text("<svg xmlns='http://www.w3.org/2000/svg'><path d='M0 0 C1 1 2 1 3 0'/></svg>")
    return f


def test_load_drawing_reads_either_rig_format(tmp_path):
    svg = _minimal_svg(tmp_path)
    ours = tmp_path / "a.skin.json"
    ours.write_text(minimal())
    doc, rig = rigmod.load_drawing(str(svg), str(ours))
    assert doc.curve_count() == 1 and not rig.reference_paths
    ref = tmp_path / "a-deformation.json"
    ref.write_text(json.dumps({"gInputSVGText": svg.read_text(),
                               "gHandles": [{"pos": [0, 0]}]}))
    for args in ((None, str(ref)), (str(ref), None)):
        doc, rig = rigmod.load_drawing(*args)
        assert doc.curve_count() == 1 and rig.reference_paths
    with pytest.raises(RigError, match="does not carry its input SVG"):
        rigmod.load_drawing(str(ours))


def test_source_mismatch_is_one_warning(tmp_path):
    doc = svgdoc.load(_minimal_svg(tmp_path))
    r = rigmod.load_rig(minimal(source={"name": "b.svg", "sha256": "00"}))
    assert "'b.svg'" in rigmod.source_mismatch(doc, r)
    with pytest.warns(rigmod.SplineSkinWarning, match="different SHA-256"):
        rigmod.check_source(doc, r)
    r.source["sha256"] = doc.sha256
    assert rigmod.source_mismatch(doc, r) is None


def test_rotations_and_kinds_round_trip(tmp_path):
    r = Rig(handles=[Handle(np.array([0.0, 0.0]), kind="pin"),
                     Handle(np.array([5.0, 0.0]), np.array([[0.0, -1, 2], [1, 0, 3]]), "posed"),
                     Handle(np.array([9.0, 1.0]), kind="starch")], rotations="auto")
    path = tmp_path / "p.skin.json"
    rigmod.save_rig(r, path)
    data = json.loads(path.read_text())
    assert data["rotations"] == "auto"
    assert [h["kind"] for h in data["handles"]] == ["pin", "posed", "starch"]
    back = rigmod.load_rig(path)
    assert back.rotations == "auto" and back.kinds() == ("pin", "posed", "starch")
    np.testing.assert_array_equal(back.transforms(), r.transforms())
    assert rigmod.rig_to_json(back) == path.read_text()


def test_kinds_default_to_pin_and_rotations_to_manual():
    r = rigmod.load_rig(minimal())
    assert r.rotations == "manual" and r.kinds() == ("pin",)
    assert rigmod.load_rig(minimal(rotations="auto")).kinds() == ("pin",)


@pytest.mark.parametrize("extra", [{}, {"weights": {"kind": "shepard"}, "solve": "flexible"},
                                   {"joints": [{"spline": 0, "joint": 1, "kind": "C1"}]}])
def test_a_rig_without_rotations_writes_what_manual_writes(extra):
    """Byte for byte: "manual" is the default, and a manual rig is written as before."""
    plain = rigmod.rig_to_json(rigmod.load_rig(minimal(**extra)))
    manual = rigmod.rig_to_json(rigmod.load_rig(minimal(rotations="manual", **extra)))
    assert plain == manual
    data = json.loads(plain)
    assert "rotations" not in data and "kind" not in data["handles"][0]


def test_close_handles_are_refused_on_load_in_one_line(tmp_path):
    """Issue 27: two handles closer than the weights allow — ours or the reference's."""
    art = tmp_path / "art.svg"
    art.write_bytes(b'<svg xmlns="http://www.w3.org/2000/svg"><path d="M0 0 L200 0 L200 100 Z"/>'
                    b'</svg>')
    rig = {"format": "splineskin-rig", "version": 1, "handles": [
        {"position": [30, 30]}, {"position": [150, 50]}, {"position": [30.001, 30]}]}
    (tmp_path / "rig.json").write_text(json.dumps(rig))
    with pytest.raises(RigError, match=r"^rig.json: handles 0 and 2 are 0.001 apart "
                                       r"\(minimum 0.224\); move one away or remove it$"):
        rigmod.load_drawing(str(art), str(tmp_path / "rig.json"))
    rig["handles"][2]["position"] = [31, 30]
    (tmp_path / "rig.json").write_text(json.dumps(rig))
    doc, loaded = rigmod.load_drawing(str(art), str(tmp_path / "rig.json"))
    assert len(loaded.handles) == 3
