"""Hostile OBJ cages (every rule broken in turn) and 3D rigs (every field wrong in turn)."""
from __future__ import annotations

import json

from tests.hostile import base
from tests.hostile.case import Case

_V = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"


def _d3(cls, name, cage: bytes, rig: bytes | None = None, expect="error", says=(), sub=False):
    files = {"cage.obj": cage, "rig3d.json": rig if rig is not None else base.rig3d()}
    return Case(cls, name, files, list(base.DEFORM3D), expect, says, sub)


def obj_cases():
    cube = base.cage().decode()
    bad = {
        "empty": "",
        "comments-only": "# nothing\n",
        "bad-number": _V.replace("v 1 0 0", "v 1 zero 0") + "f 1 2 3 4\n",
        "nan-coordinate": _V.replace("v 1 0 0", "v nan 0 0") + "f 1 2 3 4\n",
        "inf-coordinate": _V.replace("v 1 0 0", "v inf 0 0") + "f 1 2 3 4\n",
        "huge-coordinate": _V.replace("v 1 0 0", "v 1e308 0 0") + "f 1 2 3 4\n",
        "two-coordinates": _V.replace("v 1 0 0", "v 1 0") + "f 1 2 3 4\n",
        "index-zero": _V + "f 0 1 2\n",
        "index-out-of-range": _V + "f 1 2 9\n",
        "negative-out-of-range": _V + "f -1 -2 -9\n",
        "index-not-int": _V + "f 1 2 3.5\n",
        "index-huge": _V + "f 1 2 " + "9" * 5000 + "\n",
        "face-two-vertices": _V + "f 1 2\n",
        "face-repeated-vertex": _V + "f 1 2 2 3\n",
        "unused-vertex": _V + "v 5 5 5\nf 1 2 3 4\n",
        "nonmanifold-edge": _V + "v 0 0 1\nv 0 0 -1\nf 1 2 5\nf 2 1 6\nf 1 2 3\n",
        "inconsistent-orientation": _V + "v 2 0 0\nv 2 1 0\nf 1 2 3 4\nf 2 3 6 5\n",
        "no-faces": _V,
        "continuation-at-end": _V + "f 1 2 3 4 \\",
        "binary": bytes(range(256)).decode("latin-1") * 3,
        "bad-corner": _V + "f 1/2/3/4 2 3\n",
        "nonmanifold-vertex": ("v 0 0 0\nv 1 0 0\nv 0 1 0\nv -1 0 0\nv 0 -1 0\n"
                               "f 1 2 3\nf 1 4 5\n"),
    }
    out = [_d3("obj", k, v.encode("latin-1")) for k, v in bad.items()]
    out.append(_d3("obj", "continuation-mid", (_V + "f 1 2 \\\n 3 4\n").encode(), None, "ok"))
    out.append(_d3("obj", "latin1-comment", ("# caf\xe9\n" + cube).encode("latin-1"), None, "ok"))
    out.append(_d3("obj", "crlf", cube.replace("\n", "\r\n").encode(), None, "ok"))
    gon = 2000
    import math
    ring = "".join(f"v {math.cos(2 * math.pi * i / gon):.9f} {math.sin(2 * math.pi * i / gon):.9f}"
                   f" 0\n" for i in range(gon))
    big = ring + "f " + " ".join(str(i + 1) for i in range(gon)) + "\n"
    rig = json.dumps({"format": "splineskin-rig-3d", "version": 1, "weights": {"kind": "bbw"},
                      "handles": [{"position": [0.5, 0, 0], "transform": [1, 0, 0, .1, 0, 1, 0,
                                                                          0, 0, 0, 1, 0]},
                                  {"position": [-0.5, 0, 0], "transform": [1, 0, 0, 0, 0, 1, 0,
                                                                           0, 0, 0, 1, 0]}]})
    out.append(_d3("obj", "2000-gon-face-bbw", big.encode(), rig.encode(), "error", ("face",),
                   sub=True))
    return out


def _rig3d_with(key, value, index=None):
    d = base.rig3d_dict()
    node = d if index is None else d["handles"][index]
    if value is ...:
        del node[key]
    else:
        node[key] = value
    return json.dumps(d).encode()


RIG3D_ERRORS = {
    (None, "format"): [..., "splineskin-rig", 3],
    (None, "version"): [..., True, 2, "1"],
    (None, "handles"): [..., [], "x", [1]],
    (None, "weights"): ["bbw", {}, {"kind": "harmonic"}],
    (0, "position"): [..., [1, 2], [1e400, 0, 0], [10**400, 0, 0], ["x", 0, 0]],
    (0, "transform"): [..., [1] * 11, [0] * 12, [1e300, 0, 0, 0, 0, 1e300, 0, 0, 0, 0, 1e300, 0],
                       [1, 0, 0, 10**400, 0, 1, 0, 0, 0, 0, 1, 0]],
}


def rig3d_cases():
    out = []
    for (index, key), values in RIG3D_ERRORS.items():
        for v in values:
            name = f"{'handles[0].' if index is not None else ''}{key}=" \
                   f"{'<removed>' if v is ... else json.dumps(v)[:60]}"
            out.append(_d3("rig3d", name, base.cage(), _rig3d_with(key, v, index)))
    d = base.rig3d_dict()
    d["handles"][1]["position"] = d["handles"][0]["position"]
    out.append(_d3("rig3d", "coincident", base.cage(), json.dumps(d).encode(), "error",
                   ("same position",)))
    out.append(_d3("rig3d", "5000-digit", base.cage(),
                   json.dumps(base.rig3d_dict()).replace("0.1", "1" + "0" * 5000).encode()))
    out.append(_d3("rig3d", "latin1", base.cage(),
                   json.dumps(base.rig3d_dict()).replace("shepard", "sh\xe9pard")
                   .encode("latin-1")))
    out.append(_d3("rig3d", "utf8-bom", base.cage(), b"\xef\xbb\xbf" + base.rig3d(), None, "ok"))
    out.append(_d3("rig3d", "good", base.cage(), None, "ok"))
    return out


def cases():
    return obj_cases() + rig3d_cases()
