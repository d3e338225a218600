"""The flexible solve of an earlier commit against the current one, on the same operators.

    python bench/flexible_before_after.py [COMMIT]   (default 00218f2: before the per-spline,
                                                    compiled solve)

The earlier ``core/skin2d/flexible.py`` (and its compiled kernels, ``banded.py``, where that
commit has them) is taken from git (``git show COMMIT:...``) and imported beside the current
one; both solve the drag of :func:`splineskin.core.benchmark.drag_transforms` (20 steps, every
second one), interleaved, min of 3 per step, median over the steps. Prints a Markdown table
with the summed energies. Needs the octopus from ../shared/paper.
"""
import importlib.util
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np
from splineskin.core import pipeline
from splineskin.core.benchmark import drag_transforms, spread_handles
from splineskin.core.rig import load_drawing
ROOT = Path(__file__).resolve().parents[1]
COMMIT = sys.argv[1] if len(sys.argv) > 1 else "00218f2"
_old_src = subprocess.run(["git", "-C", str(ROOT), "show", f"{COMMIT}:core/skin2d/flexible.py"],
                          check=True, capture_output=True, text=True).stdout
_tmp = Path(tempfile.mkdtemp()) / "old_flexible.py"
_tmp.write_text(_old_src)
spec = importlib.util.spec_from_file_location("old_flexible", _tmp)
old = importlib.util.module_from_spec(spec)
spec.loader.exec_module(old)
# the compiled kernels the earlier solve called, where it had them (compiled afresh: ~5 s)
_kernels = subprocess.run(["git", "-C", str(ROOT), "show", f"{COMMIT}:core/skin2d/banded.py"],
                          capture_output=True, text=True)
old_kernels = None
if _kernels.returncode == 0:
    (_tmp.parent / "old_banded.py").write_text(_kernels.stdout)
    spec = importlib.util.spec_from_file_location("old_banded", _tmp.parent / "old_banded.py")
    old_kernels = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(old_kernels)
warnings.simplefilter("ignore")
PAPER = ROOT.parent / "shared" / "paper"
GLYPHS = ROOT / "bench" / "cache" / "glyphs10k.svg"

def book(doc):
    rest, off, cl = doc.rest_points(), doc.spline_offsets(), doc.closed_flags()
    w = float(np.ptp(rest[..., 0])) * 1.05
    S = len(rest)
    return (np.concatenate([rest, rest + [w, 0.0]]), np.concatenate([off, off[1:] + S]), np.concatenate([cl, cl]))

cases = [("octopus", str(PAPER / "octopus" / "bbw" / "alec-octopus-deformation.json"), "shepard", 3, False),
         ("octopus", str(PAPER / "octopus" / "bbw" / "alec-octopus-deformation.json"), "bbw", 4, False),
         ("glyphs 10k", str(GLYPHS), "shepard", 4, False),
         ("glyphs 10k", str(GLYPHS), "bbw", 4, False),
         ("book 20k", str(GLYPHS), "shepard", 4, True)]
if not GLYPHS.exists():
    subprocess.run([sys.executable, str(ROOT / "tools" / "make_glyph_page.py"), str(GLYPHS)], check=True)
print("| drawing | curves | weights | handles | old ms | new ms | speed-up | old energy | new energy | new rounds | full steps |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for label, path, kind, k, is_book in cases:
    doc, _ = load_drawing(path)
    art = book(doc) if is_book else doc
    rest = art[0] if is_book else doc.rest_points()
    H = spread_handles(rest, k, kind)
    op = pipeline.build(art, H, weights=kind, flexible=True).operator
    diag = float(np.hypot(*np.ptp(rest.reshape(-1, 2), axis=0)))
    drag = drag_transforms(H, diag, 20)
    sample = drag[::max(1, len(drag) // 10)]
    new, o = op.flexible_solver(), old.FlexibleSolver(op)
    if old_kernels is not None:
        o._kernels = old_kernels
    new.solve(sample[0])
    o.solve(sample[0])
    tn, to, en, eo, rn, fsn = [], [], [], [], [], []
    for T in sample:
        bo = bn = 1e9
        for _ in range(3):
            t = time.perf_counter(); ro = o.solve(T); bo = min(bo, time.perf_counter() - t)
            t = time.perf_counter(); r = new.solve(T); bn = min(bn, time.perf_counter() - t)
        to.append(bo * 1e3); tn.append(bn * 1e3); eo.append(ro.energy); en.append(r.energy)
        rn.append(r.iterations); fsn.append(r.full_steps)
    print(f"| {label} | {op.n_curves} | {kind} | {k} | {np.median(to):.1f} | {np.median(tn):.1f} | "
          f"{np.median(to) / np.median(tn):.1f}× | {np.sum(eo):.6g} | {np.sum(en):.6g} | {np.median(rn):.0f} | {np.median(fsn):.2f} |", flush=True)
