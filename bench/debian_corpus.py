"""``splineskin deform`` on every SVG of two Debian packages with a 3-handle BBW rig.

    python bench/debian_corpus.py [--jobs 2] [--limit N] [ROOT ...]

ROOT defaults to the gartoon icons (``apt-get install gnome-icon-theme-gartoon``:
/usr/share/icons/gartoon) and the Inkscape tutorials (/usr/share/inkscape/tutorials). Each
drawing gets three handles inside its bounding box (one moved by 5% of the box's diagonal) and
goes through the console entry in-process; the outcome is ok (exit 0), clear refusal (exit 2
with one ``splineskin: error:`` line) or failure (anything else, with the traceback). Prints
the counts and every refusal and failure.
"""
from __future__ import annotations

import argparse
import contextlib
import io
import json
import multiprocessing
import os
import signal
import sys
import tempfile
import time
import traceback
from collections import Counter
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

ROOTS = ("/usr/share/icons/gartoon", "/usr/share/inkscape/tutorials")
#: BBW's domain for the rigs (``--region``): the shape region, what new rigs get
REGION = "shape"


def rig_for(doc) -> dict:
    """Three handles inside the bounding box of ``doc``'s art, the first moved."""
    x0, y0, x1, y1 = (float(v) for v in doc.bbox())
    w, h = x1 - x0, y1 - y0
    diag = (w * w + h * h) ** 0.5
    pts = [(x0 + 0.25 * w, y0 + 0.25 * h), (x0 + 0.75 * w, y0 + 0.5 * h),
           (x0 + 0.4 * w, y0 + 0.75 * h)]
    handles = [{"position": list(p)} for p in pts]
    handles[0]["transform"] = [1, 0, 0, 1, 0.05 * diag, 0]
    return {"format": "splineskin-rig", "version": 1, "handles": handles,
            "weights": {"kind": "bbw", "region": REGION}}


class _Timeout(Exception):
    pass


def _alarm(signum, frame):
    raise _Timeout()


def run_one(path: str) -> tuple[str, str, str]:
    """(path, outcome, detail) of one drawing (a failure past ``TIMEOUT`` seconds)."""
    signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, TIMEOUT)
    t0 = time.perf_counter()
    try:
        out = _run_one(path)
    except _Timeout:
        out = path, "failure", f"no result within {TIMEOUT:g} s"
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
    print(f"{time.perf_counter() - t0:7.2f}s {out[1]:14s} {path}", file=sys.__stderr__, flush=True)
    return out


TIMEOUT = 120.0


def _run_one(path: str) -> tuple[str, str, str]:
    from splineskin.app.shell.launch import main
    from splineskin.core.errors import SplineSkinError
    from splineskin.core.svg import document as svgdoc

    err = io.StringIO()
    with tempfile.TemporaryDirectory() as tmp:
        try:
            with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
                try:
                    doc = svgdoc.load(path)
                    argv = ["deform", path, "-o", f"{tmp}/out.svg"]
                    rig = Path(tmp) / "rig.json"
                    rig.write_text(json.dumps(rig_for(doc)))
                    argv += ["--rig", str(rig)]
                except SplineSkinError:
                    argv = ["deform", path, "-o", f"{tmp}/out.svg"]   # deform refuses it too
                rc = main(argv)
        except _Timeout:
            raise
        except BaseException:  # noqa: BLE001 - a failure is what this counts
            return path, "failure", traceback.format_exc(limit=-4)
    lines = [ln for ln in err.getvalue().splitlines() if ln.startswith("splineskin: error:")]
    if rc == 0:
        return path, "ok", ""
    if rc == 2 and len(lines) == 1:
        return path, "clear refusal", lines[0]
    return path, "failure", f"exit {rc}: {err.getvalue()[-2000:]}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("roots", nargs="*", default=list(ROOTS))
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--limit", type=int, default=0)
    args = ap.parse_args(argv)
    files = sorted(str(p) for r in args.roots for p in Path(r).rglob("*.svg"))
    if args.limit:
        files = files[:args.limit]
    counts: Counter = Counter()
    notes = []
    with multiprocessing.get_context("spawn").Pool(args.jobs, maxtasksperchild=50) as pool:
        for path, outcome, detail in pool.imap_unordered(run_one, files, chunksize=4):
            counts[outcome] += 1
            if outcome != "ok":
                notes.append((outcome, path, detail))
    print(f"{len(files)} SVGs: " + ", ".join(f"{k} {counts[k]}"
                                            for k in ("ok", "clear refusal", "failure")))
    for outcome, path, detail in sorted(notes):
        print(f"\n{outcome}: {path}\n  {detail.strip()}")
    return 1 if counts["failure"] else 0


if __name__ == "__main__":
    sys.exit(main())
