"""Write a large test drawing: a page of glyph outlines from an installed font.

    python tools/make_glyph_page.py [OUT.svg] [--curves N]

Text is laid out with Qt (QPainterPath.addText) in DejaVu Sans (or the default font) and every
glyph outline is written as one SVG <path> of M/L/C commands, line after line, until the page
holds at least N curves (default 10,000). Deterministic for a given font. Used by the
benchmarks only (the 10k-curve goals); not part of the library.
"""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")

TEXT = ("Skinning cubic Bezier splines and Catmull-Clark subdivision surfaces. "
        "Splines stay splines, smooth junctions stay smooth, corners keep their angle. "
        "The quick brown fox jumps over the lazy dog 0123456789 & @ % ? ! ")


def glyph_page(min_curves: int) -> tuple[str, int]:
    from PySide6.QtGui import QFont, QGuiApplication, QPainterPath

    app = QGuiApplication.instance() or QGuiApplication(sys.argv[:1])  # noqa: F841 (fonts need it)
    font = QFont("DejaVu Sans")
    font.setPixelSize(24)
    paths = []
    curves = 0
    x, y, line_w = 10.0, 40.0, 1400.0
    i = 0
    while curves < min_curves:
        ch = TEXT[i % len(TEXT)]
        i += 1
        p = QPainterPath()
        p.addText(x, y, font, ch)
        x += 15.0 if ch != " " else 8.0
        if x > line_w:
            x, y = 10.0, y + 32.0
        d = []
        n = p.elementCount()
        k = 0
        while k < n:
            e = p.elementAt(k)
            if e.isMoveTo():
                d.append(f"M{e.x:.3f} {e.y:.3f}")
                k += 1
            elif e.isLineTo():
                d.append(f"L{e.x:.3f} {e.y:.3f}")
                curves += 1
                k += 1
            else:  # CurveTo followed by two CurveToData elements
                c1, c2, c3 = p.elementAt(k), p.elementAt(k + 1), p.elementAt(k + 2)
                d.append(f"C{c1.x:.3f} {c1.y:.3f} {c2.x:.3f} {c2.y:.3f} {c3.x:.3f} {c3.y:.3f}")
                curves += 1
                k += 3
        if d:
            paths.append(f'<path d="{" ".join(d)}Z"/>')
    h = y + 40
    svg = (f'<svg xmlns="http://www.w3.org/2000/svg" width="{line_w + 40:.0f}" height="{h:.0f}" '
           f'viewBox="0 0 {line_w + 40:.0f} {h:.0f}">\n<g fill="#222" stroke="none">\n'
           + "\n".join(paths) + "\n</g>\n</svg>\n")
    return svg, curves


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", nargs="?", default=str(Path(__file__).resolve().parents[1] / "bench" / "cache" / "glyphs10k.svg"))
    ap.add_argument("--curves", type=int, default=10000)
    args = ap.parse_args()
    svg, n = glyph_page(args.curves)
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(svg)
    print(f"wrote {args.out}: about {n} curves", flush=True)
    # PySide6 6.12 aborts in interpreter finalisation after many QPainterPath.elementAt calls
    # ("none_dealloc"); the work is done and written, so skip finalisation.
    os._exit(0)


if __name__ == "__main__":
    sys.exit(main())
