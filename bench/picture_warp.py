"""How long an export takes to warp a 1024×1024 picture.

    python bench/picture_warp.py [--size PX] [--repeats N] [--weights bbw|shepard]

A photo-like procedural picture of ``size``² pixels (tools/picture_cases.py's texture, PNG) as
the ``<image>`` of a drawing with a frame around it, three handles, the right one turned and
lifted. Times ``writer.save`` with and without ``pictures=`` (median of ``repeats`` after one
warm-up that loads the compiled kernel) and the warp's parts: the grid (weights and LBS), the
raster pass, the PNG encode. Goal (DESIGN.md): ≤ 0.5 s per megapixel. Prints a Markdown table.
"""
from __future__ import annotations

import argparse
import base64
import io
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))

import picture_cases as cases  # noqa: E402

from splineskin.core import pipeline  # noqa: E402
from splineskin.core.geometry import affine  # noqa: E402
from splineskin.core.raster import codec, triangles  # noqa: E402
from splineskin.core.svg import document, picture, writer  # noqa: E402


def drawing(size: int) -> bytes:
    from PIL import Image
    rgb = np.asarray(Image.fromarray(cases.texture(256, 256)).resize((size, size), Image.BICUBIC))
    rng = np.random.default_rng(1)
    rgb = np.clip(rgb + rng.normal(0, 6, rgb.shape), 0, 255).astype(np.uint8)   # grain
    buf = io.BytesIO()
    Image.fromarray(rgb).save(buf, "PNG")
    uri = "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode()
    return (b'<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" '
            b'width="400" height="400" viewBox="0 0 400 400"><image x="72" y="72" width="256" '
            b'height="256" xlink:href="' + uri.encode() + b'"/><rect x="72" y="72" width="256" '
            b'height="256" fill="none" stroke="#000"/></svg>')


def median_time(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--size", type=int, default=1024)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--weights", default="bbw", choices=("bbw", "shepard"))
    args = ap.parse_args()
    doc = document.load(drawing(args.size))
    H, T = cases.checkerboard_pose()
    d = pipeline.build(doc, H, weights=args.weights)
    X = d.per_spline(d.solve(T))
    fresh = lambda: picture.Pictures(d.field.evaluate, T)   # noqa: E731 - no cache between runs
    out = writer.save(doc, X, pictures=fresh())             # warm-up (loads the kernel)
    plain = median_time(lambda: writer.save(doc, X), args.repeats)
    warped = median_time(lambda: writer.save(doc, X, pictures=fresh()), args.repeats)
    owner = next(o for o in doc.owners if o.kind == "proxy")
    src = codec.decode(picture.picture_bytes(owner.node.get("{http://www.w3.org/1999/xlink}href"),
                                             None, "bench"), "bench")
    grid_s = median_time(lambda: picture._fitted_grid(fresh(), owner, picture.Placed(
        src, *picture.placement(owner.box, args.size, args.size, None),
        np.array([args.size / 256.0] * 2)), owner.ctm), args.repeats)
    uv = picture.grid(np.array([0, 0, args.size, args.size], float), 32, 32).reshape(-1, 2)
    xy = affine.apply(affine.rotate(10, args.size / 2, args.size / 2), uv) + 40
    tris = picture.grid_triangles(32, 32)
    raster_s = median_time(lambda: triangles.draw(src, uv, xy, tris, (args.size + 100,) * 2),
                           args.repeats)
    img = triangles.draw(src, uv, xy, tris, (args.size + 100,) * 2)
    encode_s = median_time(lambda: codec.encode(img), args.repeats)
    data = codec.encode(src)
    decode_s = median_time(lambda: codec.decode(data, "bench"), args.repeats)
    print(f"{args.size}×{args.size} picture, 3 handles ({args.weights}), median of "
          f"{args.repeats}; export {len(out) / 1e6:.1f} MB\n")
    print("| what | seconds |")
    print("| --- | --- |")
    for name, v in (("export without pictures=", plain), ("export with the warp", warped),
                    ("the warp (difference)", warped - plain), ("  decode the source", decode_s),
                    ("  grid: weights + LBS + bound", grid_s),
                    (f"  raster pass ({(args.size + 100) ** 2 / 1e6:.2f} Mpx out)", raster_s),
                    ("  PNG encode", encode_s)):
        print(f"| {name} | {v:.3f} |")


if __name__ == "__main__":
    main()
