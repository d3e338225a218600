"""Hostile rigs: encodings, JSON that is not a rig, every field wrong in turn (ours and the
reference's), coincident handles, limits on handles and numbers."""
from __future__ import annotations

import copy
import json

from tests.hostile import base
from tests.hostile.case import Case


def _deform(cls, name, rig: bytes, expect="error", says=(), sub=False):
    return Case(cls, name, {"art.svg": base.SVG, "rig.json": rig}, list(base.DEFORM), expect,
                says, sub)


def encoding_cases():
    d = base.rig_dict(source={"name": "café.svg"})
    text = json.dumps(d, ensure_ascii=False)
    return [
        _deform("rig-encoding", "latin1", text.encode("latin-1"), "error", ("UTF-8",)),
        _deform("rig-encoding", "utf16-bom", text.encode("utf-16"), "ok"),
        _deform("rig-encoding", "utf16-le-no-bom", text.encode("utf-16-le"), "error", ("UTF-8",)),
        _deform("rig-encoding", "utf8-bom", b"\xef\xbb\xbf" + text.encode(), "ok"),
        _deform("rig-encoding", "invalid-bytes", b'{"format": "\xff\xfe\xfd"}', "error"),
    ]


def json_cases():
    good = base.rig_dict()
    deep = "[" * 5000 + "]" * 5000
    cases = {
        "empty": b"",
        "not-json": b"handles: 3",
        "truncated": base.rig()[:40],
        "array": b"[1, 2, 3]",
        "string": b'"rig"',
        "null": b"null",
        "nested-5000-value": json.dumps(good)[:-1].encode() + b', "x": ' + deep.encode() + b"}",
        "nested-100000-top": b"[" * 100000 + b"]" * 100000,
        "5000-digit-integer": json.dumps(good).replace("[30, 30]", "[" + "9" * 5000 + ", 30]")
        .encode(),
        "NaN-literal": json.dumps(good).replace("[30, 30]", "[NaN, 30]").encode(),
        "Infinity-literal": json.dumps(good).replace("[30, 30]", "[Infinity, 30]").encode(),
        "1e400": json.dumps(good).replace("[30, 30]", "[1e400, 30]").encode(),
        "int-beyond-float": json.dumps(good).replace("[30, 30]", "[" + "9" * 400 + ", 30]")
        .encode(),
    }
    out = [_deform("rig-json", k, v) for k, v in cases.items()]
    out.append(_deform("rig-json", "duplicate-keys",
                       json.dumps(good)[:-1].encode() + b', "solve": "regular"}', "ok"))
    return out


def _with(path, value):
    """Our rig with the field at ``path`` (keys/indices) set to ``value`` (``...``: removed)."""
    d = base.rig_dict()
    node = d
    for key in path[:-1]:
        node = node[key]
    if value is ...:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return json.dumps(d).encode()


FIELD_ERRORS = {
    ("format",): [..., "splineskin-rig-3d", 1, None],
    ("version",): [..., True, 2, "1", 1.5, None, 0],
    ("handles",): [..., {}, "h", None, [1, 2]],
    ("handles", 0): [[], "x", None],
    ("handles", 0, "position"): [..., [1], [1, 2, 3], "12", [True, 1], [None, 1], [1e300, 1],
                                 [-1e300, 1]],
    ("handles", 0, "transform"): [[1, 0, 0, 1, 0], [0, 0, 0, 0, 0, 0], [1, 2, 2, 4, 0, 0],
                                  [1, 0, 0, 1, 1e300, 0], [1e300, 0, 0, 1e300, 0, 0],
                                  [1e-300, 0, 0, 1e-300, 0, 0], ["1", 0, 0, 1, 0, 0], {}],
    ("weights",): ["bbw", [], 3],
    ("weights", "kind"): ["nope", 1, None],
    ("weights", "vertex_budget"): [10, -5, 0, True, "3000", 1.5, 10**9, 10**6],
    ("solve",): ["fast", 1, None],
    ("measure",): ["miles", None],
    ("joints",): [{}, "x", [1], [{"spline": -1, "joint": 0}], [{"spline": 0, "joint": 99}],
                  [{"spline": 99, "joint": 0}], [{"spline": 0, "joint": 0, "kind": "C9"}],
                  [{"spline": 0, "joint": 0, "pinned": "yes"}], [{"spline": True, "joint": 0}],
                  [{"spline": 0.5, "joint": 0}], [{"spline": 10**30, "joint": 0}]],
    ("source",): ["art.svg", 3],
    ("adaptive",): ["yes", 1, {"max_error": 0}, {"max_error": -1}, {"max_error": "x"},
                    {"max_error": 1e-300}, {"max_error": 1e-9, "max_curves": 10**9},
                    {"max_error": 1, "max_curves": 0}, {"max_error": 1, "max_curves": True},
                    {"max_error": 1, "max_curves": 2}, {"max_error": 1e300}],
}


def field_cases():
    out = []
    for path, values in FIELD_ERRORS.items():
        key = ".".join(str(p) for p in path)
        for v in values:
            name = f"{key}={'<removed>' if v is ... else json.dumps(v)[:60]}"
            expect = "error"
            sub = path in (("weights", "vertex_budget"), ("adaptive",))
            out.append(_deform("rig-fields", name, _with(path, v), expect, (), sub))
    return out


def handle_cases():
    d = base.rig_dict()
    same = copy.deepcopy(d)
    same["handles"][1]["position"] = list(same["handles"][0]["position"])
    bbw = copy.deepcopy(same)
    bbw["weights"] = {"kind": "bbw"}
    many = base.rig_dict(handles=[{"position": [20 + (i % 100) * 1.6, 20 + (i // 100) * 6]}
                                  for i in range(1000)])
    outside = base.rig_dict("bbw", handles=[{"position": [-500, -500]}, {"position": [150, 50]}])
    empty = base.rig_dict(handles=[])
    gh = base.rig_dict(source={"name": "gHandles.svg", "note": '"gHandles": []'})
    return [
        _deform("rig-handles", "coincident-shepard", json.dumps(same).encode(), "error",
                ("apart",)),
        _deform("rig-handles", "coincident-bbw", json.dumps(bbw).encode(), "error",
                ("apart",)),
        _deform("rig-handles", "1000-handles", json.dumps(many).encode(), "error", ("handles",)),
        _deform("rig-handles", "outside-bbox-bbw", json.dumps(outside).encode(), "ok"),
        _deform("rig-handles", "no-handles", json.dumps(empty).encode(), "error", ("handle",)),
        _deform("rig-handles", "text-contains-gHandles", json.dumps(gh).encode(), "ok"),
    ] + close_handle_cases()


def close_handle_cases():
    """Issue 27: handles closer than the weights' minimum (a thousandth of the drawing's
    diagonal, about 0.22 on base.SVG) are refused on load in one line naming both, for every
    weight kind, in our rigs and the reference's, by deform and animate alike."""
    out = []
    for gap in (1e-3, 1e-9, 0.1):
        for kind in ("shepard", "bbw", "harmonic"):
            d = base.rig_dict(kind)
            x, y = d["handles"][0]["position"]
            d["handles"].insert(2, {"position": [x + gap, y]})     # handles 0 and 2
            out.append(_deform("rig-close-handles", f"ours-{gap:g}-{kind}",
                               json.dumps(d).encode(), "error", ("0 and 2", "apart", "minimum")))
        ref = json.loads(base.reference_rig())
        ref["gHandles"].append({"pos": [ref["gHandles"][1]["pos"][0], 50 + gap]})
        out.append(Case("rig-close-handles", f"reference-{gap:g}",
                        {"ref.json": json.dumps(ref).encode()},
                        ["deform", "--rig", "{d}/ref.json", "-o", "{d}/out.svg"], "error",
                        ("1 and 3", "apart", "minimum")))
    keyed = base.rig_dict(animation={"fps": 24, "frames": 3, "keys": [
        {"frame": 0, "transforms": [[1, 0, 0, 1, 0, 0]] * 4},
        {"frame": 2, "transforms": [[1, 0, 0, 1, 9, 0]] * 4}]})
    keyed["handles"].append({"position": [150, 50.0005]})
    out.append(Case("rig-close-handles", "animate", {"art.svg": base.SVG,
                                                     "rig.json": json.dumps(keyed).encode()},
                    ["animate", "{d}/art.svg", "--rig", "{d}/rig.json", "-o", "{d}/out.svg",
                     "--jobs", "1"], "error", ("1 and 3", "apart")))
    far = base.rig_dict()
    far["handles"].append({"position": [150.5, 50]})          # 0.5 apart: more than the minimum
    out.append(_deform("rig-close-handles", "half-unit-apart-ok", json.dumps(far).encode(), "ok"))
    return out


REFERENCE_ERRORS = {
    "gHandles": ["x", None, {}, [1], [{"pos": "x"}], [{"pos": [1, 2], "transform": 3}],
                 [{"pos": [1, 2], "transform": {"a": "x"}}], [{"no": 1}],
                 [{"pos": [1, 2], "transform": {"a": 0, "d": 0}}]],
    "weightFunction": ["magic", 3],
    "engineType": ["warp", 3],
    "gPathsControlPointConstraints": ["x", [1], [[1]], [[{"continuity": "C7"}]], {"a": 1},
                                      [[{"continuity": "C0"}]] * 50],
    "gInputSVGText": [3, "", "<svg", "not svg at all"],
}


def reference_cases():
    out = []
    for key, values in REFERENCE_ERRORS.items():
        for v in values:
            files = {"ref.json": base.reference_rig(**{key: v})}
            out.append(Case("rig-reference", f"{key}={json.dumps(v)[:60]}", files,
                            ["deform", "--rig", "{d}/ref.json", "-o", "{d}/out.svg"]))
    out.append(Case("rig-reference", "good", {"ref.json": base.reference_rig()},
                    ["deform", "--rig", "{d}/ref.json", "-o", "{d}/out.svg"], "ok"))
    out.append(Case("rig-reference", "no-svg-no-input",
                    {"ref.json": base.reference_rig(gInputSVGText=None)},
                    ["deform", "--rig", "{d}/ref.json", "-o", "{d}/out.svg"], "error",
                    ("no input svg",)))
    return out


def cases():
    return encoding_cases() + json_cases() + field_cases() + handle_cases() + reference_cases()
