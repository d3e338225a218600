"""Does Chromium draw an animated patterned export like resvg draws its frames? (issue 26)

    python bench/chromium_animated.py [--sample sample_svgs/paint/pattern-user.svg]

The sample is turned by 0°, 15° and 30° over three frames and written as an animated SVG
(:func:`splineskin.core.anim.svganim.animated_svg`). Chromium headless (Debian's
``chromium``) screenshots it inline in a page that pauses the animation at each frame's time
(``setCurrentTime``); resvg draws the same frame exported as a static SVG. Prints, per frame,
the fraction of pixels within 24 levels and whether Chromium painted the pattern at all.
"""
from __future__ import annotations

import argparse
import io
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SIZE = 200


def main(argv=None) -> int:
    from PIL import Image

    from splineskin.core.anim import svganim
    from splineskin.core.anim.frames import render_png
    from splineskin.core.geometry import affine
    from splineskin.core.svg import document as svgdoc, writer as svgwriter

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sample", default=str(ROOT / "sample_svgs" / "paint" / "pattern-user.svg"))
    args = ap.parse_args(argv)
    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    if browser is None:
        print("needs chromium on PATH (apt-get install chromium)")
        return 2
    doc = svgdoc.load(args.sample)
    X = doc.rest_points()
    frames = [affine.apply(affine.rotate(a, 100, 100), X) for a in (0.0, 15.0, 30.0)]
    fps = 1.0
    animated = svganim.animated_svg(doc, frames, fps).decode("utf-8")
    animated = animated[animated.index("<svg"):]
    print("| frame | pixels alike (Chromium vs resvg) | pattern painted in Chromium |")
    print("| --- | --- | --- |")
    worst = 1.0
    with tempfile.TemporaryDirectory() as tmp:
        for f, Xf in enumerate(frames):
            page = Path(tmp) / f"f{f}.html"
            page.write_text(
                "<!doctype html><html><body style='margin:0;background:#fff'>" + animated +
                f"<script>const s=document.querySelector('svg');s.pauseAnimations();"
                f"s.setCurrentTime({(f + 0.001) / fps});</script></body></html>")
            shot = Path(tmp) / f"f{f}.png"
            subprocess.run([browser, "--headless", "--no-sandbox", "--disable-gpu",
                            "--hide-scrollbars", f"--window-size={SIZE},{SIZE}",
                            f"--screenshot={shot}", page.as_uri()],
                           capture_output=True, timeout=120)
            got = np.asarray(Image.open(shot).convert("RGB")).astype(np.int16)[:SIZE, :SIZE]
            png = render_png(svgwriter.save(doc, Xf), SIZE, SIZE)
            want = np.asarray(Image.open(io.BytesIO(png)).convert("RGBA")).astype(np.float64)
            a = want[..., 3:4] / 255.0
            want = (want[..., :3] * a + 255.0 * (1 - a)).astype(np.int16)
            alike = float((np.abs(got - want).max(axis=-1) <= 24).mean())
            dots = bool((np.abs(got - np.array([0xcc, 0x33, 0x66])).max(axis=-1) < 40).any())
            worst = min(worst, alike)
            print(f"| {f} | {alike:.4f} | {'yes' if dots else 'no'} |")
    return 0 if worst >= 0.99 else 1


if __name__ == "__main__":
    sys.exit(main())
