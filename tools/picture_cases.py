"""The pictures that bend, made by code: the checkerboard-and-grid case and the texture sample.

    python tools/picture_cases.py        # writes sample_svgs/picture.svg, its rig and
                                         # docs/images/picture-before.png, picture-after.png
    python tools/picture_cases.py --photo bench/cache/photo1mp.svg
                                         # the same panel with a 1254×836 (1 MP) picture:
                                         # the editor's drag benchmark (bench --gui)

The checkerboard case (bench/picture_grid.py, tests/core/svg/test_picture.py): a 256×256 PNG of
8×8 squares placed as an ``<image>``, a vector grid drawn exactly on its squares' edges (one
segment per square side, so each line is 8 cubics), three handles along it, the right one
turned and lifted. :func:`grid_share` measures how much of the grid lies on the picture's
edges, rendered by resvg (never by our own rasteriser).
"""
from __future__ import annotations

import base64
import io
import json
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
BOARD, SQUARES, ORIGIN = 256, 8, 72.0
PAGE = 400


def png_bytes(rgba: np.ndarray) -> bytes:
    from PIL import Image
    buf = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(rgba, dtype=np.uint8)).save(buf, "PNG")
    return buf.getvalue()


def checkerboard(size: int = BOARD, squares: int = SQUARES) -> np.ndarray:
    """(size, size, 4) uint8 opaque black-and-white squares."""
    i = np.arange(size) * squares // size
    on = (i[:, None] + i[None, :]) % 2 == 0
    out = np.full((size, size, 4), 255, np.uint8)
    out[on, :3] = 0
    return out


def checkerboard_svg(size: int = BOARD, squares: int = SQUARES) -> bytes:
    """The case: the board as an ``<image>`` (group ``picture``), the grid (group ``lines``)."""
    uri = "data:image/png;base64," + base64.b64encode(png_bytes(checkerboard(size, squares))).decode()
    step = size / squares
    cuts = [ORIGIN + j * step for j in range(squares + 1)]
    d = []
    for c in cuts:
        d.append(f"M{c},{ORIGIN} " + " ".join(f"L{c},{y}" for y in cuts[1:]))
        d.append(f"M{ORIGIN},{c} " + " ".join(f"L{x},{c}" for x in cuts[1:]))
    return (f'<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" '
            f'width="{PAGE}" height="{PAGE}" viewBox="0 0 {PAGE} {PAGE}">\n'
            f'<g id="picture"><image x="{ORIGIN}" y="{ORIGIN}" width="{size}" height="{size}" '
            f'xlink:href="{uri}"/></g>\n'
            f'<g id="lines"><path d="{" ".join(d)}" fill="none" stroke="#f00" '
            f'stroke-width="1.5"/></g>\n</svg>\n').encode()


def checkerboard_pose(turn: float = 30.0, lift: float = 40.0):
    """(handles (3,2), transforms (3,2,3)): left still, middle still, right turned ``turn``°
    about itself and lifted ``lift`` units."""
    from splineskin.core.geometry import affine
    y = ORIGIN + BOARD / 2
    H = np.array([[ORIGIN + 16, y], [ORIGIN + BOARD / 2, y], [ORIGIN + BOARD - 16, y]])
    T = np.stack([affine.IDENTITY, affine.IDENTITY,
                  affine.compose(affine.translate(0, -lift), affine.rotate(turn, *H[2]))])
    return H, T


def hidden(svg: bytes, group: str) -> bytes:
    """``svg`` with group ``group`` not drawn (its start tag is never rewritten)."""
    return svg.replace(f'<g id="{group}">'.encode(), f'<g id="{group}" display="none">'.encode())


def render(svg: bytes, size: int = PAGE) -> np.ndarray:
    """(size,size,4) uint8 RGBA drawn by resvg on grey (so the board's rim is an edge too)."""
    import resvg_py
    from PIL import Image
    png = resvg_py.svg_to_bytes(svg_string=svg.decode(), width=size, height=size,
                                background="#808080", dpi=96)
    return np.asarray(Image.open(io.BytesIO(bytes(png))).convert("RGBA"))


def grid_share(svg: bytes, size: int = PAGE, within: float = 2.0) -> float:
    """The share of grid pixels (red, picture hidden) within ``within`` px of an edge of the
    rendered picture (a luminance step ≥ 0.25 between neighbours, grid hidden)."""
    from scipy import ndimage
    lines = render(hidden(svg, "picture"), size).astype(np.float64)
    grid = (lines[..., 0] > 200) & (lines[..., 1] < 100)
    lum = render(hidden(svg, "lines"), size)[..., :3].astype(np.float64).mean(axis=-1) / 255.0
    edge = np.zeros(lum.shape, bool)
    dx = np.abs(np.diff(lum, axis=1)) >= 0.25
    dy = np.abs(np.diff(lum, axis=0)) >= 0.25
    edge[:, :-1] |= dx
    edge[:, 1:] |= dx
    edge[:-1] |= dy
    edge[1:] |= dy
    near = ndimage.distance_transform_edt(~edge) <= within
    return float((grid & near).sum() / max(1, grid.sum()))


# -- the texture sample ---------------------------------------------------------------------------

def texture(w: int = 240, h: int = 160, seed: int = 7) -> np.ndarray:
    """(h,w,3) uint8: a photo-like procedural texture (wood-like rings in smooth value noise)."""
    from scipy import ndimage
    rng = np.random.default_rng(seed)
    noise = sum(ndimage.zoom(rng.random((h // s + 2, w // s + 2)), s, order=3)[:h, :w] / s ** 0.5
                for s in (4, 8, 16, 32))
    y, x = np.mgrid[0:h, 0:w].astype(np.float64)
    rings = np.sin(0.08 * np.hypot(x - 0.3 * w, (y - 0.6 * h) * 2.5) + 6.0 * noise)
    t = 0.5 + 0.5 * rings
    base = np.array([150, 96, 52], float)
    dark = np.array([92, 52, 24], float)
    rgb = base[None, None] * t[..., None] + dark[None, None] * (1 - t[..., None])
    rgb += 18 * (noise[..., None] - noise.mean())
    return np.clip(rgb, 0, 255).astype(np.uint8)


def sample_svg(pixels: tuple[int, int] = (240, 160)) -> bytes:
    """sample_svgs/picture.svg: a textured panel (JPEG) with an outline and ink drawn on it;
    ``pixels``: the picture's size (its box stays 240 × 160 on the page)."""
    from PIL import Image
    buf = io.BytesIO()
    Image.fromarray(texture(*pixels)).save(buf, "JPEG", quality=88)
    uri = "data:image/jpeg;base64," + base64.b64encode(buf.getvalue()).decode()
    return (b'<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" '
            b'width="360" height="260" viewBox="0 0 360 260">\n'
            b'<image x="60" y="50" width="240" height="160" xlink:href="' + uri.encode() + b'"/>\n'
            b'<rect x="60" y="50" width="240" height="160" fill="none" stroke="#222" '
            b'stroke-width="3"/>\n'
            b'<path d="M80 130 C120 90 160 170 200 130 S260 90 280 130" fill="none" '
            b'stroke="#fff" stroke-width="4" stroke-linecap="round"/>\n'
            b'<circle cx="110" cy="85" r="14" fill="#e8c14a" stroke="#222" stroke-width="2"/>\n'
            b'</svg>\n')


def sample_rig() -> dict:
    """A rig that bends the panel like a flag: left edge held, right edge turned and lifted;
    its animation waves it (rest, bent, rest over one second)."""
    bent = [[1, 0, 0, 1, 0, 0], [1, 0, 0, 1, 0, 18], [0.906, -0.423, 0.423, 0.906, -28.0, 112.0]]
    rest = [[1, 0, 0, 1, 0, 0]] * 3
    return {"format": "splineskin-rig", "version": 1, "weights": {"kind": "bbw"},
            "handles": [{"position": p, "transform": t}
                        for p, t in zip([[70, 130], [180, 130], [290, 130]], bent)],
            "animation": {"fps": 12, "frames": 12, "keys": [
                {"frame": 0, "transforms": rest, "ease": "ease-in-out"},
                {"frame": 6, "transforms": bent, "ease": "ease-in-out"},
                {"frame": 11, "transforms": rest}]}}


def main(argv=None) -> None:
    import argparse
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--photo", metavar="OUT.svg", help="write the 1-megapixel panel there only")
    args = ap.parse_args(argv)
    if args.photo:
        Path(args.photo).parent.mkdir(parents=True, exist_ok=True)
        Path(args.photo).write_bytes(sample_svg((1254, 836)))   # 1.05 MP, 3:2 as the box
        print(f"wrote {args.photo} (a 1254×836 picture)")
        return
    from splineskin.core import pipeline, rig as rigmod
    from splineskin.core.svg import document, picture, writer
    svg = sample_svg()
    (ROOT / "sample_svgs" / "picture.svg").write_bytes(svg)
    (ROOT / "sample_svgs" / "picture.skin.json").write_text(json.dumps(sample_rig(), indent=1))
    doc = document.load(ROOT / "sample_svgs" / "picture.svg")
    rig = rigmod.load_rig(json.dumps(sample_rig()))
    d = pipeline.build_from_rig(doc, rig)
    T = rig.transforms()
    out = writer.save(doc, pipeline.deform(doc, rig, deformer=d),
                      pictures=picture.Pictures(d.field.evaluate, T))
    from PIL import Image
    import resvg_py
    for name, data in (("picture-before.png", svg), ("picture-after.png", out)):
        png = resvg_py.svg_to_bytes(svg_string=data.decode(), width=540, height=390,
                                    background="#ffffff", dpi=96)
        Image.open(io.BytesIO(bytes(png))).save(ROOT / "docs" / "images" / name, optimize=True)
    print(f"wrote sample_svgs/picture.svg ({len(svg)} bytes), its rig and docs/images/picture-*.png")


if __name__ == "__main__":
    main()
