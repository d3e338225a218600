"""Every command-line option given a nonsensical value, and argparse's own errors."""
from __future__ import annotations

from tests.hostile import base
from tests.hostile.case import Case

_FILES = {"art.svg": base.SVG, "rig.json": base.rig(), "cage.obj": base.cage(),
          "rig3d.json": base.rig3d()}


def _c(name, argv, expect="error", says=(), sub=False, files=None):
    return Case("cli", name, dict(files or _FILES), argv, expect, says, sub)


def cases():
    D, D3 = base.DEFORM, base.DEFORM3D
    bench = ["bench", "{d}/art.svg", "--weights", "shepard", "--no-flexible", "--steps", "1"]
    out = []
    for v in ("nan", "inf", "-inf", "-1", "0", "abc", "1e-300", "", "0x10"):
        out.append(_c(f"deform--max-error={v}", D + ["--max-error", v], says=("--max-error",)))
    out.append(_c("deform--max-error=1e-9-huge-budget", D + ["--max-error", "1e-9",
                  "--max-curves", "100000000"], says=("--max-", ), sub=True))
    for v in ("-1", "0", "3", "abc", "1.5", str(10**12)):
        out.append(_c(f"deform--max-curves={v}", D + ["--max-error", "0.5", "--max-curves", v],
                      says=("--max-curves",)))
    out.append(_c("deform--max-curves-alone", D + ["--max-curves", "100"], says=("--max-error",)))
    out.append(_c("deform--max-error-ok", D + ["--max-error", "0.5"], "ok"))
    for opt, v in (("--weights", "magic"), ("--solve", "fast"), ("--measure", "miles")):
        out.append(_c(f"deform{opt}={v}", D + [opt, v], says=(opt,)))
    out += [
        _c("deform-no-output", ["deform", "{d}/art.svg"], says=("-o",)),
        _c("deform-unknown-option", D + ["--frobnicate"], says=("--frobnicate",)),
        _c("deform-no-input-no-rig", ["deform", "-o", "{d}/out.svg"], says=("no input",)),
        _c("deform-input-missing", ["deform", "{d}/nope.svg", "-o", "{d}/out.svg"],
           says=("nope.svg",)),
        _c("deform-input-folder", ["deform", "{d}", "-o", "{d}/out.svg"], says=("folder",)),
        _c("deform-rig-folder", ["deform", "{d}/art.svg", "--rig", "{d}", "-o", "{d}/out.svg"],
           says=("folder",)),
        _c("deform-rig-missing", ["deform", "{d}/art.svg", "--rig", "{d}/no.json", "-o",
                                  "{d}/out.svg"], says=("no such",)),
        _c("deform-output-folder", ["deform", "{d}/art.svg", "-o", "{d}"], says=("folder",)),
        _c("deform-output-missing-folder", ["deform", "{d}/art.svg", "-o", "{d}/no/out.svg"],
           says=("no/out.svg",)),
    ]
    for v in ("0", "-1", "abc"):
        out.append(_c(f"bench--steps={v}", bench[:-1] + [v], says=("--steps",)))
    for v in ("0", "-3", "abc", "100000"):
        out.append(_c(f"bench--handles={v}", bench + ["--handles", v], says=("--handles",)))
    for v in ("10", "-5", "abc", "1000000", "1000000000"):
        out.append(_c(f"bench--vertex-budget={v}", bench + ["--weights", "bbw",
                                                             "--vertex-budget", v],
                      says=("--vertex-budget",)))
    out.append(_c("bench-ok", bench + ["--handles", "3"], "ok"))
    out.append(_c("bench-steps-huge", bench[:-1] + ["1000000000"], says=("--steps",)))
    for v in ("-1", "5", "abc", "1e3"):
        out.append(_c(f"deform3d--levels={v}", D3 + ["--levels", v], says=("--levels",)))
    out += [
        _c("deform3d-rig-folder", ["deform3d", "{d}/cage.obj", "--rig", "{d}", "-o",
                                   "{d}/out.obj"], says=("folder",)),
        _c("deform3d-cage-folder", ["deform3d", "{d}", "--rig", "{d}/rig3d.json", "-o",
                                    "{d}/out.obj"], says=("folder",)),
        _c("deform3d-weights-bad", D3 + ["--weights", "harmonic"], says=("--weights",)),
        _c("deform3d-no-rig", ["deform3d", "{d}/cage.obj", "-o", "{d}/out.obj"],
           says=("--rig",)),
    ]
    b3 = ["bench3d", "{d}/cage.obj", "--weights", "shepard", "--updates", "3"]
    for opt, v in (("--handles", "0"), ("--handles", "-2"), ("--handles", "100000"),
                   ("--updates", "0"), ("--updates", "-1"), ("--updates", str(10**12)),
                   ("--levels", "9"), ("--seed", "-1"), ("--seed", "abc")):
        argv = b3 + [opt, v] + (["--handles", "2"] if opt != "--handles" else [])
        out.append(_c(f"bench3d{opt}={v}", argv, says=(opt,)))
    out.append(_c("bench3d-ok", b3 + ["--handles", "2"], "ok"))
    out += [
        _c("info-missing", ["info", "{d}/nope.svg"], says=("nope.svg",)),
        _c("info-folder", ["info", "{d}"], says=("folder",)),
        _c("info-no-file", ["info"], says=("FILE",)),
        _c("info-bogus-flag", ["info", "{d}/art.svg", "--bogus"], says=("--bogus",)),
        _c("editor-size-garbage", ["--size", "abc", "--screenshot", "{d}/s.png",
                                   "{d}/art.svg"], says=("--size",)),
        _c("editor-unknown-flag", ["--frob"], says=("--frob",)),
        _c("bench-unknown-weights", ["bench", "{d}/art.svg", "--weights", "magic"],
           says=("--weights",)),
    ]
    return out + animate_cases()


#: Two keys: rest, then the first handle moved and turned.
_ANIM = {"fps": 12, "frames": 4, "keys": [
    {"frame": 0, "transforms": [[1, 0, 0, 1, 0, 0]] * 3},
    {"frame": 3, "transforms": [[0, 1, -1, 0, 60, 0], [1, 0, 0, 1, 0, 0], [1, 0, 0, 1, 0, 0]]}]}


def animate_cases():
    files = {**_FILES, "anim.json": base.rig(animation=_ANIM)}
    A = ["animate", "{d}/art.svg", "--rig", "{d}/anim.json"]
    out = [_c("animate-ok-svg", A + ["-o", "{d}/out.svg"], "ok", files=files),
           _c("animate-ok-frames", A + ["-o", "{d}/frames/", "--jobs", "1"], "ok", files=files),
           _c("animate-no-animation", ["animate", "{d}/art.svg", "--rig", "{d}/rig.json", "-o",
                                       "{d}/out.svg"], says=("animation",), files=files),
           _c("animate-no-rig", ["animate", "{d}/art.svg", "-o", "{d}/out.svg"], says=("--rig",),
              files=files),
           _c("animate-output-is-input", A + ["-o", "{d}/art.svg"], says=("input",), files=files),
           _c("animate-output-is-rig", A + ["-o", "{d}/anim.json"], says=("rig",), files=files),
           _c("animate-unknown-format", A + ["-o", "{d}/out.mov"], says=("format",), files=files),
           _c("animate-output-missing-folder", A + ["-o", "{d}/no/out.svg"], says=("no/out.svg",),
              files=files),
           _c("animate-frames-onto-a-file", A + ["-o", "{d}/art.svg/"], says=("art.svg",),
              files=files),
           _c("animate-png-not-a-folder", A + ["-o", "{d}/out.svg", "--png"], says=("--png",),
              files=files)]
    for opt, v in (("--fps", "0"), ("--fps", "nan"), ("--fps", "1e9"), ("--frames", "0"),
                   ("--frames", "1e3"), ("--frames", str(10**9)), ("--jobs", "0"), ("--jobs", "-2"),
                   ("--size", "0"), ("--size", "99999"), ("--max-error", "nan")):
        extra = ["-o", "{d}/out.gif" if opt == "--size" else "{d}/out.svg"]
        out.append(_c(f"animate{opt}={v}", A + extra + [opt, v], says=(opt,), files=files))
    for name, block, says in (
            ("fps-string", {**_ANIM, "fps": "24"}, "animation.fps"),
            ("keys-not-list", {**_ANIM, "keys": {}}, "animation.keys"),
            ("key-wrong-count", {**_ANIM, "keys": [{"frame": 0, "transforms": [[1, 0, 0, 1, 0, 0]]}]},
             "per handle"),
            ("key-nan", {**_ANIM, "keys": [{"frame": 0, "transforms": [[float("nan")] * 6] * 3}]},
             "NaN"),
            ("key-singular", {**_ANIM, "keys": [{"frame": 0, "transforms": [[0, 0, 0, 0, 1, 1]] * 3}]},
             "singular"),
            ("key-frame-outside", {**_ANIM, "keys": [{"frame": 99, "transforms": [[1, 0, 0, 1, 0, 0]] * 3}]},
             "outside"),
            ("ease-bad", {**_ANIM, "keys": [{"frame": 0, "transforms": [[1, 0, 0, 1, 0, 0]] * 3,
                                             "ease": [0, 0, 5, 1]}]}, "x1 and x2"),
            ("frames-huge", {**_ANIM, "frames": 10**9}, "animation.frames")):
        bad = {**_FILES, "anim.json": base.rig(animation=block)}
        out.append(_c(f"animate-rig-{name}", A + ["-o", "{d}/out.svg"], says=(says,), files=bad))
    return out
