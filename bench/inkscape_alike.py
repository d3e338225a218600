"""Do Inkscape and librsvg draw our exports alike? (issue 26, "Exports every real client draws alike")

    python bench/inkscape_alike.py [--jobs 2] [--icons 40] [--keep DIR] [FILE ...]

Files: every paint sample (``sample_svgs/*.svg``, ``sample_svgs/paint/*.svg``), the first
``--icons`` gartoon icons that use a gradient (``apt-get install gnome-icon-theme-gartoon``)
and the Inkscape tutorials without a language suffix (``apt-get install inkscape-tutorials``).
Each is bent with the 3-handle rig of :mod:`bench.debian_corpus` (one handle moved by 5% of
the diagonal) and exported with the splice writer; input and output are drawn by Inkscape
(``inkscape --export-type=png``, all files in one run) and by librsvg (``rsvg-convert``), on
white. A pair is *alike* when ≥ 99% of pixels are within 24 levels on every channel.
Prints the table: files, inputs alike, outputs alike (of those inputs), and every output that
is not alike with the reasons found in it (what in the export is known to make Inkscape
differ). Needs ``inkscape`` and ``rsvg-convert`` on PATH.
"""
from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import re
import shutil
import subprocess
import sys
import tempfile
from collections import Counter
from pathlib import Path

import numpy as np

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parent))

ROOT = Path(__file__).resolve().parents[1]
ICONS = Path("/usr/share/icons/gartoon")
TUTORIALS = Path("/usr/share/inkscape/tutorials")
TOLERANCE, ALIKE = 24, 0.99


def corpus(icons: int) -> list[Path]:
    files = sorted((ROOT / "sample_svgs").glob("*.svg")) + \
        sorted((ROOT / "sample_svgs" / "paint").glob("*.svg"))
    if ICONS.is_dir():
        grads = [p for p in sorted(ICONS.rglob("*.svg"))
                 if b"Gradient" in p.read_bytes() and not p.is_symlink()]
        seen, picked = set(), []
        for p in grads:   # one size of each icon
            if p.name not in seen:
                seen.add(p.name)
                picked.append(p)
        files += picked[:icons]
    if TUTORIALS.is_dir():
        files += [p for p in sorted(TUTORIALS.glob("tutorial-*.svg"))
                  if not re.search(r"\.[a-z]{2}(_[A-Z]{2})?\.svg$", p.name)]
    return files


def deform_one(job: tuple[str, str]) -> tuple[str, str]:
    """Export ``src`` bent by the 3-handle rig to ``dst`` → (src, "" or the error)."""
    src, dst = job
    import warnings

    from debian_corpus import rig_for
    from splineskin.core import pipeline, rig as rigmod
    from splineskin.core.errors import SplineSkinError
    from splineskin.core.svg import document as svgdoc, writer as svgwriter
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            doc = svgdoc.load(src)
            rig = rigmod.load_rig(json.dumps(rig_for(doc)))
            Path(dst).write_bytes(svgwriter.save(doc, pipeline.deform(doc, rig)))
    except SplineSkinError as err:
        return src, str(err)
    return src, ""


def inkscape_pngs(svgs: list[Path]) -> None:
    """Every ``x.svg`` of ``svgs`` drawn by Inkscape into ``x.ink.png`` (one Inkscape run)."""
    actions = "".join(f"file-open:{p};export-filename:{p.with_suffix('.ink.png')};"
                      f"export-background:white;export-background-opacity:1;export-do;file-close;"
                      for p in svgs)
    subprocess.run(["inkscape", f"--actions={actions}"], capture_output=True, timeout=1800)


def rsvg_png(p: Path) -> None:
    subprocess.run(["rsvg-convert", "-b", "white", "-o", str(p.with_suffix(".rsvg.png")), str(p)],
                   capture_output=True, timeout=120)


def agreement(a: Path, b: Path) -> float | None:
    from PIL import Image
    if not a.exists() or not b.exists():
        return None
    x = np.asarray(Image.open(a).convert("RGBA")).astype(np.int16)
    y = np.asarray(Image.open(b).convert("RGBA")).astype(np.int16)
    if abs(x.shape[0] - y.shape[0]) > 2 or abs(x.shape[1] - y.shape[1]) > 2:
        return 0.0
    h, w = min(x.shape[0], y.shape[0]), min(x.shape[1], y.shape[1])
    x, y = _on_white(x[:h, :w]), _on_white(y[:h, :w])
    return float((np.abs(x - y).max(axis=-1) <= TOLERANCE).mean())


def _on_white(img: np.ndarray) -> np.ndarray:
    a = img[..., 3:4] / 255.0
    return img[..., :3] * a + 255.0 * (1 - a)


def reasons(out: bytes) -> list[str]:
    """What in an export is known to make Inkscape draw it otherwise than librsvg."""
    text = out.decode("utf-8", "replace")
    found = []
    for m in re.finditer(r"<(linearGradient|radialGradient|pattern)\b([^>]*?)(/?)>", text):
        if re.search(r'id="[^"]*-ss\d+"', m.group(2)) and "href=" in m.group(2):
            found.append("paint copy leans on href")
            break
    for m in re.finditer(r'<pattern\b[^>]*?patternTransform="matrix\(([^)]*)\)"', text):
        a, b, c, d = (float(v) for v in m.group(1).split()[:4])
        if abs(abs(a * d - b * c) - 1) > 1e-3:
            found.append("pattern tile scaled (Inkscape draws tiles at whole pixels)")
            break
    if re.search(r'sodipodi:type="(arc|star|spiral)"', text):
        found.append("sodipodi:type kept")
    if re.search(r"<clipPath\b[^>]*\stransform=", text):
        found.append("transform on clipPath")
    if re.search(r'style="[^"]*(clip-path|mask):url', text):
        found.append("clip-path/mask in style")
    for m in re.finditer(r'<text\b[^>]*?transform="matrix\(([^)]*)\)"', text):
        sv = np.linalg.svd(np.array([float(v) for v in m.group(1).split()[:4]]).reshape(2, 2),
                           compute_uv=False)
        if sv[1] < (1 - 1e-3) * sv[0]:
            # librsvg 2.54 draws text under a non-uniform scale otherwise than Inkscape and
            # resvg (which agree): an input file with the same text transform differs as much
            found.append("text under a non-uniform scale (librsvg's own)")
            break
    return found or ["other"]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("files", nargs="*")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--icons", type=int, default=40)
    ap.add_argument("--keep", help="folder to keep the exports and PNGs in")
    args = ap.parse_args(argv)
    if not shutil.which("inkscape") or not shutil.which("rsvg-convert"):
        print("needs inkscape and rsvg-convert on PATH")
        return 2
    files = [Path(f) for f in args.files] or corpus(args.icons)
    work = Path(args.keep or tempfile.mkdtemp(prefix="inkscape-alike-"))
    work.mkdir(parents=True, exist_ok=True)
    pairs = []
    for n, f in enumerate(files):
        stem = f"{n:03d}-{f.stem}"
        shutil.copyfile(f, work / f"{stem}.in.svg")
        pairs.append((work / f"{stem}.in.svg", work / f"{stem}.out.svg"))
    with multiprocessing.get_context("spawn").Pool(args.jobs) as pool:
        errors = dict(pool.map(deform_one, [(str(a), str(b)) for a, b in pairs]))
    svgs = [p for pair in pairs for p in pair if p.exists()]
    inkscape_pngs(svgs)
    with multiprocessing.get_context("spawn").Pool(args.jobs) as pool:
        pool.map(rsvg_png, svgs)
    return report(files, pairs, errors)


def report(files, pairs, errors) -> int:
    counts: Counter = Counter()
    lines = []
    inputs_alike = outputs_alike = 0
    for f, (a, b) in zip(files, pairs):
        if errors.get(str(a)):
            counts["not deformed"] += 1
            continue
        ai = agreement(a.with_suffix(".ink.png"), a.with_suffix(".rsvg.png"))
        bo = agreement(b.with_suffix(".ink.png"), b.with_suffix(".rsvg.png"))
        if ai is None or ai < ALIKE:
            continue
        inputs_alike += 1
        if bo is not None and bo >= ALIKE:
            outputs_alike += 1
            continue
        why = reasons(b.read_bytes()) if b.exists() else ["no output"]
        counts.update(why)
        lines.append(f"  {f}: input {ai:.4f}, output {bo if bo is None else round(bo, 4)}: "
                     + ", ".join(why))
    print(f"| files | inputs alike | outputs alike | not deformed |\n| --- | --- | --- | --- |\n"
          f"| {len(files)} | {inputs_alike} | {outputs_alike} | {counts.pop('not deformed', 0)} |")
    print("outputs not alike, by reason: " + (", ".join(f"{k} {v}" for k, v in counts.most_common())
                                               or "none"))
    print("\n".join(lines))
    return 0 if inputs_alike == outputs_alike else 1


if __name__ == "__main__":
    sys.exit(main())
