"""Files: an output path that names an input (directly, through a link, with ./..), a
read-only output, stale temporary files of our own naming."""
from __future__ import annotations

import os
import time

from tests.hostile import base
from tests.hostile.case import Case

_F = {"art.svg": base.SVG, "rig.json": base.rig(), "ref.json": base.reference_rig(),
      "cage.obj": base.cage(), "rig3d.json": base.rig3d()}


def _c(name, argv, expect="error", says=("overwrite",), setup=None, keep=()):
    return Case("files", name, dict(_F), argv, expect, says, setup=setup, keep=keep)


def _symlink(target, link):
    return lambda d: os.symlink(d / target, d / link)


def _readonly(name):
    def setup(d):
        (d / name).write_bytes(b"precious\n")
        os.chmod(d / name, 0o444)
    return setup


def _stale(name):
    def setup(d):
        p = d / f".{name}.k1ll3d__.tmp"
        p.write_bytes(b"half a file")
        old = time.time() - 7200
        os.utime(p, (old, old))
    return setup


def cases():
    svg_rig = ["deform", "{d}/art.svg", "--rig", "{d}/rig.json", "-o"]
    d3 = ["deform3d", "{d}/cage.obj", "--rig", "{d}/rig3d.json", "-o"]
    out = [
        _c("deform-o=svg", svg_rig + ["{d}/art.svg"]),
        _c("deform-o=svg-dotted", svg_rig + ["{d}/./x/../art.svg"]),
        _c("deform-o=rig", svg_rig + ["{d}/rig.json"]),
        _c("deform-o=ref-rig", ["deform", "--rig", "{d}/ref.json", "-o", "{d}/ref.json"]),
        _c("deform-o=ref-as-input", ["deform", "{d}/ref.json", "-o", "{d}/ref.json"]),
        _c("deform-identity-o=svg", ["deform", "{d}/art.svg", "-o", "{d}/art.svg"]),
        _c("deform-o=symlink-to-svg", svg_rig + ["{d}/link.svg"], setup=_symlink("art.svg",
                                                                                 "link.svg")),
        _c("deform3d-o=cage", d3 + ["{d}/cage.obj"]),
        _c("deform3d-o=rig", d3 + ["{d}/rig3d.json"]),
        _c("deform3d-limit=cage", d3 + ["{d}/out.obj", "--limit-mesh", "{d}/cage.obj"]),
        _c("deform3d-limit=rig", d3 + ["{d}/out.obj", "--limit-mesh", "{d}/rig3d.json"]),
        _c("deform3d-limit=output", d3 + ["{d}/out.obj", "--limit-mesh", "{d}/out.obj"],
           says=("same",)),
        _c("deform-readonly-output", svg_rig + ["{d}/out.svg"], says=("read-only",),
           setup=_readonly("out.svg")),
        _c("deform3d-readonly-output", d3 + ["{d}/out.obj"], says=("read-only",),
           setup=_readonly("out.obj")),
    ]
    # with --force the SVG may be replaced; the rig never needs to be an output
    ok = Case("files", "deform-o=svg-with-force", dict(_F), svg_rig + ["{d}/art.svg", "--force"],
              "ok", keep=("art.svg",))
    stale = Case("files", "stale-temp-removed", dict(_F), svg_rig + ["{d}/out.svg"], "ok",
                 setup=_stale("out.svg"), keep=(".out.svg.k1ll3d__.tmp",))
    stale3 = Case("files", "stale-temp-removed-3d", dict(_F), d3 + ["{d}/out.obj"], "ok",
                  setup=_stale("out.obj"), keep=(".out.obj.k1ll3d__.tmp",))
    rig_force = Case("files", "deform-o=rig-with-force", dict(_F),
                     svg_rig + ["{d}/rig.json", "--force"], "ok", keep=("rig.json",))
    return out + [ok, rig_force, stale, stale3]
