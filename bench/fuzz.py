"""Hostile-input fuzzing of every command: inputs mutated from the samples.

    python bench/fuzz.py [--cases 3000] [--seed 0] [--jobs 2] [--timeout 30] [--show 5]
                         [--only 524,600] [--slowest 10]

Seeds: the SVGs of ``sample_svgs/`` (and ``sample_svgs/paint/``), a 3-handle rig and a
reference rig for each, the small cages of ``resources/cages/`` with a 2-handle 3D rig.
Mutations: truncation, byte flips, number replacement (hostile values: 1e300, -1e300, 1e-300,
0, nan, a 400-digit integer, ...), duplication of an element or a line. Each case mutates one
input of one command (``info``, ``deform`` with a rig or a reference rig, ``bench``,
``deform3d``, ``bench3d``, ``animate`` with a keyed rig) and runs it in-process in a worker of
its own under a memory cap (3 GiB) and a time limit. Outcomes: ok, clear error (exit 2, one
``splineskin: error:`` line), traceback, hang (over the time limit), memory (MemoryError),
unreadable (exit 0, but libxml2 — lxml with its default limits — cannot read the SVG
written), other (any other exit). Prints the counts per command, the first few of each bad
outcome and the slowest cases (wall time of each in its worker, with its command and
mutation). ``--only`` runs just the listed cases of the seed's plan (the same inputs as in a
full run: the plan is made whole, then filtered). Not part of the test suite.
"""
from __future__ import annotations

import argparse
import contextlib
import io
import json
import multiprocessing
import os
import random
import re
import resource
import signal
import sys
import tempfile
import time
import traceback
from collections import Counter, defaultdict
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
ROOT = Path(__file__).resolve().parents[1]
MEMORY = 3 * 2**30
HOSTILE_NUMBERS = ["1e300", "-1e300", "1e-300", "0", "-0", "nan", "inf", "1e", "9" * 400,
                   "1e308", "-1", "3.4e38", "1e-9", "123456789012", "0.000001", "--1", "."]
_NUM = re.compile(rb"-?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?")


class Hang(Exception):
    pass


def _alarm(signum, frame):
    raise Hang()


def seeds() -> dict:
    svgs = sorted((ROOT / "sample_svgs").glob("*.svg")) + \
        sorted((ROOT / "sample_svgs" / "paint").glob("*.svg"))
    cages = [ROOT / "resources" / "cages" / n for n in ("cube.obj", "pyramid.obj", "prism6.obj")]
    # (name, bytes): a case names the sample it mutated (rnd.choice draws the same either way)
    return {"svg": [(p.name, p.read_bytes()) for p in svgs],
            "obj": [(p.name, p.read_bytes()) for p in cages]}


def rig_for(svg: bytes, kind: str) -> bytes:
    from splineskin.core.svg import document as svgdoc
    x0, y0, x1, y1 = (float(v) for v in svgdoc.load(svg).bbox())
    w, h = x1 - x0, y1 - y0
    pts = [(x0 + .25 * w, y0 + .25 * h), (x0 + .75 * w, y0 + .5 * h), (x0 + .4 * w, y0 + .75 * h)]
    hs = [{"position": [round(x, 3), round(y, 3)]} for x, y in pts]
    hs[0]["transform"] = [1, 0, 0, 1, round(0.05 * (w + h), 3), 0]
    return json.dumps({"format": "splineskin-rig", "version": 1, "handles": hs,
                       "weights": {"kind": kind}}, indent=1).encode()


def animated_rig_for(svg: bytes, kind: str) -> bytes:
    """:func:`rig_for` with a 5-frame animation: rest at frame 0, the rig's pose at frame 4."""
    rig = json.loads(rig_for(svg, kind))
    pose = [h.get("transform", [1, 0, 0, 1, 0, 0]) for h in rig["handles"]]
    rig["animation"] = {"fps": 24, "frames": 5, "keys": [
        {"frame": 0, "transforms": [[1, 0, 0, 1, 0, 0]] * len(pose)},
        {"frame": 4, "transforms": pose}]}
    return json.dumps(rig, indent=1).encode()


def reference_for(svg: bytes) -> bytes:
    rig = json.loads(rig_for(svg, "shepard"))
    return json.dumps({"gInputSVGText": svg.decode("utf-8", "replace"), "weightFunction": "shepard",
                       "gHandles": [{"pos": h["position"], "transform": dict(zip(
                           "abcdef", h.get("transform", [1, 0, 0, 1, 0, 0])))}
                           for h in rig["handles"]]}, indent=1).encode()


RIG3D = json.dumps({"format": "splineskin-rig-3d", "version": 1, "weights": {"kind": "shepard"},
                    "handles": [{"position": [-1, -1, -1], "transform": [1, 0, 0, .1, 0, 1, 0, 0,
                                                                         0, 0, 1, 0]},
                                {"position": [1, 1, 1], "transform": [1, 0, 0, 0, 0, 1, 0, 0,
                                                                      0, 0, 1, 0]}]},
                   indent=1).encode()


def mutate(data: bytes, rnd: random.Random) -> tuple[bytes, str]:
    """One random mutation of ``data`` and its name."""
    kind = rnd.choice(["truncate", "flip", "number", "number", "duplicate"])
    if not data:
        return data, "empty"
    if kind == "truncate":
        return data[:rnd.randrange(len(data))], kind
    if kind == "flip":
        b = bytearray(data)
        for _ in range(rnd.randint(1, 8)):
            b[rnd.randrange(len(b))] = rnd.randrange(256)
        return bytes(b), kind
    if kind == "number":
        nums = list(_NUM.finditer(data))
        if nums:
            for m in rnd.sample(nums, min(len(nums), rnd.randint(1, 3))):
                data = data[:m.start()] + rnd.choice(HOSTILE_NUMBERS).encode() + data[m.end():]
            return data, kind
    # duplicate an element (<...>) or a line, possibly many times
    tags = [m.span() for m in re.finditer(rb"<[a-zA-Z][^<>]*/>", data)] or \
        [m.span() for m in re.finditer(rb"[^\n]*\n", data)]
    if not tags:
        return data + data, "duplicate"
    s, e = rnd.choice(tags)
    times = rnd.choice([1, 2, 50, 1000])
    return data[:e] + data[s:e] * times + data[e:], f"duplicate x{times}"


def make_cases(n: int, seed: int) -> list[dict]:
    rnd = random.Random(seed)
    sd = seeds()
    plans = []
    for i in range(n):
        cmd = rnd.choice(["info", "deform", "deform-rig", "deform-ref", "bench", "deform3d",
                          "deform3d-rig", "bench3d", "animate"])
        svg_name, svg = rnd.choice(sd["svg"])
        cage_name, cage = rnd.choice(sd["obj"])
        files, argv = {}, []
        if cmd in ("info", "deform", "deform-rig", "bench", "deform-ref", "animate"):
            kind = rnd.choice(["shepard", "shepard", "bbw"])
            rig = animated_rig_for(svg, kind) if cmd == "animate" else rig_for(svg, kind)
            if cmd == "deform-rig":
                rig, how = mutate(rig, rnd)
                source = f"rig of {svg_name}"
            elif cmd == "deform-ref":
                rig, how = mutate(reference_for(svg), rnd)
                source = f"reference rig of {svg_name}"
            else:
                svg, how = mutate(svg, rnd)
                source = svg_name
            files = {"art.svg": svg, "rig.json": rig}
            argv = {"info": ["info", "{d}/art.svg"],
                    "deform": ["deform", "{d}/art.svg", "--rig", "{d}/rig.json", "-o", "{d}/o.svg"],
                    "deform-rig": ["deform", "{d}/art.svg", "--rig", "{d}/rig.json", "-o",
                                   "{d}/o.svg"],
                    "deform-ref": ["deform", "--rig", "{d}/rig.json", "-o", "{d}/o.svg"],
                    "animate": ["animate", "{d}/art.svg", "--rig", "{d}/rig.json", "-o",
                                "{d}/o.svg", "--jobs", "1"],
                    "bench": ["bench", "{d}/art.svg", "--handles", "3", "--weights", kind,
                              "--steps", "1", "--no-flexible", "--vertex-budget", "500"]}[cmd]
        else:
            rig = RIG3D
            if cmd == "deform3d-rig":
                rig, how = mutate(rig, rnd)
                source = f"3D rig on {cage_name}"
            else:
                cage, how = mutate(cage, rnd)
                source = cage_name
            files = {"cage.obj": cage, "rig3d.json": rig}
            argv = (["bench3d", "{d}/cage.obj", "--handles", "2", "--weights", "shepard",
                     "--updates", "3", "--levels", "1"] if cmd == "bench3d" else
                    ["deform3d", "{d}/cage.obj", "--rig", "{d}/rig3d.json", "-o", "{d}/o.obj",
                     "--levels", "1"])
        plans.append({"i": i, "cmd": cmd, "how": f"{how} of {source}", "files": files,
                      "argv": argv})
    return plans


def _init(timeout: float) -> None:
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY, MEMORY))
    signal.signal(signal.SIGALRM, _alarm)
    global TIMEOUT
    TIMEOUT = timeout
    import splineskin.app.shell.launch  # noqa: F401 - import once per worker


TIMEOUT = 30.0


def run(plan: dict) -> tuple[int, str, str, str, float]:
    """(index, command, outcome, detail, seconds) of one planned case."""
    t0 = time.perf_counter()
    outcome = _run(plan)
    return (*outcome, time.perf_counter() - t0)


def _run(plan: dict) -> tuple[int, str, str, str]:
    from splineskin.app.shell.launch import main
    with tempfile.TemporaryDirectory() as d:
        for name, data in plan["files"].items():
            Path(d, name).write_bytes(data)
        argv = [a.format(d=d) for a in plan["argv"]]
        err = io.StringIO()
        signal.setitimer(signal.ITIMER_REAL, TIMEOUT)
        try:
            with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
                try:
                    rc = main(argv)
                except SystemExit as exc:
                    rc = exc.code
        except Hang:
            return plan["i"], plan["cmd"], "hang", plan["how"]
        except MemoryError:
            return plan["i"], plan["cmd"], "memory", plan["how"]
        except BaseException:  # noqa: BLE001 - counted as the failure it is
            return plan["i"], plan["cmd"], "traceback", traceback.format_exc(limit=-3)
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
        unreadable = _unreadable(Path(d, "o.svg")) if rc == 0 else ""
    text = err.getvalue()
    lines = [ln for ln in text.splitlines() if ln.startswith("splineskin: error:")]
    if "Traceback (most recent" in text:
        return plan["i"], plan["cmd"], "traceback", text[-1500:]
    if rc == 0 and unreadable:
        return plan["i"], plan["cmd"], "unreadable", f"{plan['how']}: {unreadable}"
    if rc == 0:
        return plan["i"], plan["cmd"], "ok", ""
    if rc == 2 and len(lines) == 1:
        return plan["i"], plan["cmd"], "clear error", lines[0][:200]
    return plan["i"], plan["cmd"], "other", f"exit {rc}: {text[-600:]}"


def _unreadable(path: Path) -> str:
    """Why libxml2 cannot read the SVG at ``path`` (the hostile suite's reader,
    :func:`tests.hostile.case.unreadable_svg`), or "" (also when there is none)."""
    if not path.exists():
        return ""
    if str(ROOT) not in sys.path:
        sys.path.insert(0, str(ROOT))
    from tests.hostile.case import unreadable_svg
    return unreadable_svg(path)


def _indices(text: str) -> set[int]:
    try:
        return {int(t) for t in text.split(",") if t.strip()}
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a list of case numbers: {text!r}") from None


def _print_slowest(times: list, n: int) -> None:
    """The ``n`` slowest cases: wall time in the worker (a hang counts as its time limit)."""
    if n <= 0 or not times:
        return
    print(f"\nslowest {min(n, len(times))} of {len(times)} cases (s, in the worker):")
    print("| case | s | command | mutation | outcome |\n|---|---|---|---|---|")
    for seconds, i, cmd, how, outcome in sorted(times, reverse=True)[:n]:
        print(f"| #{i} | {seconds:.1f} | {cmd} | {how} | {outcome} |")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cases", type=int, default=3000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--timeout", type=float, default=30.0)
    ap.add_argument("--show", type=int, default=5)
    ap.add_argument("--only", type=_indices, default=None,
                    help="comma-separated case numbers of the plan to run (e.g. 524,600)")
    ap.add_argument("--slowest", type=int, default=10, help="how many slowest cases to list")
    args = ap.parse_args(argv)
    plans = make_cases(args.cases, args.seed)
    if args.only is not None:
        missing = sorted(set(args.only) - {p["i"] for p in plans})
        if missing:
            ap.error(f"--only: no case {missing} among --cases {args.cases}")
        plans = [p for p in plans if p["i"] in args.only]
    per_cmd: dict = defaultdict(Counter)
    bad = defaultdict(list)
    times: list = []
    by_index = {p["i"]: p for p in plans}
    ctx = multiprocessing.get_context("fork")
    # one fresh worker per case, forked from this process with the package imported (so it
    # starts at once): a case's memory cap is its own, not what earlier cases left mapped in
    # a long-lived worker (address space that a worker's allocators keep grows by hundreds of
    # MB per big drawing while its resident memory stays flat)
    import splineskin.app.shell.launch  # noqa: F401
    with ctx.Pool(args.jobs, initializer=_init, initargs=(args.timeout,),
                  maxtasksperchild=1) as pool:
        for i, cmd, outcome, detail, seconds in pool.imap_unordered(run, plans, chunksize=1):
            per_cmd[cmd][outcome] += 1
            times.append((seconds, i, cmd, by_index[i]["how"], outcome))
            if outcome in ("traceback", "hang", "memory", "unreadable", "other"):
                bad[outcome].append((i, cmd, detail))
    kinds = ("ok", "clear error", "traceback", "hang", "memory", "unreadable", "other")
    print("| command | cases | " + " | ".join(kinds) + " |")
    print("|---" * (len(kinds) + 2) + "|")
    total = Counter()
    for cmd in sorted(per_cmd):
        c = per_cmd[cmd]
        total.update(c)
        print(f"| {cmd} | {sum(c.values())} | " + " | ".join(str(c[k]) for k in kinds) + " |")
    print(f"| all | {sum(total.values())} | " + " | ".join(str(total[k]) for k in kinds) + " |")
    for outcome, items in bad.items():
        for i, cmd, detail in sorted(items)[:args.show]:
            print(f"\n{outcome} #{i} ({cmd}):\n{detail}")
    _print_slowest(times, args.slowest)
    return 1 if any(total[k] for k in ("traceback", "hang", "memory", "unreadable")) else 0


if __name__ == "__main__":
    sys.exit(main())
