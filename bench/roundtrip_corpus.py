"""Round-trip real-world SVGs (Inkscape, Illustrator, icon themes ...) through core.svgdoc and
compare renders with an independent renderer (``rsvg-convert``).

For every file: ``svgdoc.load``; ``save`` with the loaded control points (identity, must be
byte-identical) and with every coordinate moved by 1e-7 (every drawable element rewritten as a
path); rasterise input and both outputs with ``rsvg-convert -b white`` at 256 px and compare
pixels (the same bound as tests/core/test_roundtrip.py: max channel difference ≤ 64 and at
most 0.2% of pixels off by more than 32). Documents with nothing to deform are reported, not
failures; files that rsvg itself cannot render are skipped.

Usage::

    .venv/bin/python bench/roundtrip_corpus.py [--limit 300] [--jobs 2] [FOLDER_OR_FILE ...]

Without arguments it searches /usr/share (icons, inkscape) and python/rust docs for
``*.svg`` over 2 kB and takes an evenly spaced, sorted (deterministic) subset.
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")

from splineskin.core.svg import document as svgdoc  # noqa: E402
from splineskin.core.svg import writer as svgwriter  # noqa: E402
from splineskin.core.errors import SvgError  # noqa: E402

DEFAULT_ROOTS = ["/usr/share", "/usr/lib/python3", "/root/.rustup", "/usr/local/share",
                 "/opt"]
SIZE = 256


def find_svgs(roots: list[str], min_size: int = 2048) -> list[Path]:
    out = []
    for root in roots:
        p = Path(root)
        if p.is_file():
            out.append(p)
            continue
        for dirpath, _, files in os.walk(p):
            for f in files:
                if f.endswith(".svg"):
                    fp = Path(dirpath) / f
                    try:
                        if fp.stat().st_size >= min_size and not fp.is_symlink():
                            out.append(fp)
                    except OSError:
                        pass
    return sorted(set(out))


def rasterise(svg_path: Path, png_path: Path) -> np.ndarray | None:
    res = subprocess.run(["rsvg-convert", "-b", "white", "-w", str(SIZE), "-h", str(SIZE),
                          "--keep-aspect-ratio", "-o", str(png_path), str(svg_path)],
                         capture_output=True, timeout=120)
    if res.returncode != 0 or not png_path.exists():
        return None
    from PySide6.QtGui import QImage

    img = QImage(str(png_path)).convertToFormat(QImage.Format.Format_ARGB32)
    buf = np.frombuffer(img.constBits(), dtype=np.uint8)
    return buf.reshape(img.height(), img.bytesPerLine() // 4, 4)[:, :img.width()].copy()


def same_render(a: np.ndarray, b: np.ndarray) -> tuple[bool, str]:
    if a.shape != b.shape:
        return False, f"size {a.shape} vs {b.shape}"
    diff = np.abs(a.astype(int) - b.astype(int)).max(axis=-1)
    bad = float((diff > 32).mean())
    return bool(diff.max() <= 64 and bad <= 0.002), f"max {diff.max()}, {bad:.2%} > 32"


def check(path: Path, tmp: Path) -> dict:
    row = {"file": str(path), "status": "", "detail": "", "curves": 0}
    try:
        data = path.read_bytes()
        doc = svgdoc.load(data, name=path.name)
    except SvgError as err:
        row["status"] = "no-paths" if "no paths to deform" in str(err) else "rejected"
        row["detail"] = str(err)
        return row
    except Exception as err:  # noqa: BLE001 - a crash is what this benchmark looks for
        row["status"], row["detail"] = "crash", f"load: {type(err).__name__}: {err}"
        return row
    row["curves"] = doc.curve_count()
    try:
        ident = svgwriter.save(doc, doc.rest_points())
        moved = svgwriter.save(doc, doc.rest_points() + 1e-7)
    except SvgError as err:
        row["status"], row["detail"] = "rejected", f"save: {err}"
        return row
    except Exception as err:  # noqa: BLE001
        row["status"], row["detail"] = "crash", f"save: {type(err).__name__}: {err}"
        return row
    stem = tmp / f"{abs(hash(str(path)))}"
    src_svg, id_svg, mv_svg = (Path(f"{stem}-{k}.svg") for k in ("in", "id", "mv"))
    src_svg.write_bytes(data)
    id_svg.write_bytes(ident)
    mv_svg.write_bytes(moved)
    ref = rasterise(src_svg, Path(f"{stem}-in.png"))
    if ref is None:
        row["status"], row["detail"] = "rsvg-fails-on-input", ""
        return row
    row["identity_bytes"] = ident == data
    out_id = rasterise(id_svg, Path(f"{stem}-id.png"))
    out_mv = rasterise(mv_svg, Path(f"{stem}-mv.png"))
    ok_id, det_id = (False, "rsvg failed") if out_id is None else same_render(ref, out_id)
    ok_mv, det_mv = (False, "rsvg failed") if out_mv is None else same_render(ref, out_mv)
    row["identity_ok"], row["moved_ok"] = ok_id, ok_mv
    row["status"] = "ok" if (ok_id and ok_mv) else "mismatch"
    row["detail"] = f"identity: {det_id}; perturbed: {det_mv}"
    for p in tmp.glob(f"{stem.name}-*"):
        p.unlink()
    return row


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("paths", nargs="*", help="folders or files (default: system folders)")
    ap.add_argument("--limit", type=int, default=300, help="files to take (evenly spaced)")
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args(argv)
    files = find_svgs(args.paths or DEFAULT_ROOTS)
    if args.limit and len(files) > args.limit:
        idx = np.linspace(0, len(files) - 1, args.limit).round().astype(int)
        files = [files[i] for i in sorted(set(idx))]
    from PySide6.QtGui import QGuiApplication

    app = QGuiApplication.instance() or QGuiApplication([])  # noqa: F841 (QImage needs it)
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp, ThreadPoolExecutor(args.jobs) as pool:
        rows = list(pool.map(lambda f: check(f, Path(tmp)), files))
    elapsed = time.perf_counter() - t0
    count = {k: sum(r["status"] == k for r in rows) for k in
             ("ok", "mismatch", "no-paths", "rejected", "crash", "rsvg-fails-on-input")}
    compared = count["ok"] + count["mismatch"]
    loaded = compared + count["rsvg-fails-on-input"]
    id_ok = sum(bool(r.get("identity_ok")) for r in rows)
    mv_ok = sum(bool(r.get("moved_ok")) for r in rows)
    id_bytes = sum(bool(r.get("identity_bytes")) for r in rows)
    print(f"\nround trip of {len(files)} real-world SVGs with rsvg-convert "
          f"({elapsed:.0f} s, {args.jobs} jobs)\n")
    print("| files | loaded | no-paths | rejected | crashes | rendered | identity bytes equal "
          "| identity render equal | perturbed render equal | mismatches |")
    print("| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    pct = (lambda n: f"{n} ({100.0 * n / compared:.1f}%)") if compared else (lambda n: str(n))
    print(f"| {len(files)} | {loaded} | {count['no-paths']} | {count['rejected']} | "
          f"{count['crash']} | {compared} | {id_bytes} | {pct(id_ok)} | {pct(mv_ok)} | "
          f"{count['mismatch']} |")
    for kind in ("mismatch", "crash", "rejected"):
        bad = [r for r in rows if r["status"] == kind]
        if bad:
            print(f"\n{kind}:")
            for r in bad:
                print(f"  {r['file']}: {r['detail']}")
    return 1 if count["crash"] else 0


if __name__ == "__main__":
    sys.exit(main())
