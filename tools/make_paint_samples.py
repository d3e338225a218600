"""Write the paint-feature samples ``sample_svgs/paint/*.svg``: one small file per feature that
must follow a deformation (gradients, patterns, strokes, ...), so a failing test names it.

Run: ``.venv/bin/python tools/make_paint_samples.py`` — rewrites every file it owns.
"""
from __future__ import annotations

from pathlib import Path

OUT = Path(__file__).resolve().parents[1] / "sample_svgs" / "paint"

HEAD = ('<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" '
        'width="200" height="200" viewBox="0 0 200 200">\n')
BLOB = "M40 60 C60 20 140 20 160 60 C190 120 150 170 100 170 C50 170 10 120 40 60 Z"

SAMPLES = {
    "linear-user.svg": f"""<defs>
  <linearGradient id="g" gradientUnits="userSpaceOnUse" x1="40" y1="40" x2="160" y2="160">
    <stop offset="0" stop-color="#d33"/><stop offset="0.5" stop-color="#fd3"/>
    <stop offset="1" stop-color="#33d"/></linearGradient></defs>
<path d="{BLOB}" fill="url(#g)"/>
""",
    "linear-bbox.svg": f"""<defs>
  <linearGradient id="g" x1="0" y1="0" x2="100%" y2="30%" spreadMethod="reflect">
    <stop offset="0" stop-color="#0a5"/><stop offset="0.4" stop-color="#fff"/>
    <stop offset="1" stop-color="#a05"/></linearGradient></defs>
<path d="{BLOB}" style="fill:url(#g)"/>
""",
    "radial-href.svg": f"""<defs>
  <linearGradient id="stops"><stop offset="0" stop-color="#fff"/>
    <stop offset="0.6" stop-color="#39f"/><stop offset="1" stop-color="#013"/></linearGradient>
  <radialGradient id="base" xlink:href="#stops" cx="0.4" cy="0.35" r="0.6" fx="0.3" fy="0.3"/>
  <radialGradient id="g" xlink:href="#base" gradientTransform="rotate(20 0.5 0.5)"/></defs>
<path d="{BLOB}" fill="url(#g)"/>
""",
    "radial-user-transform.svg": f"""<defs>
  <radialGradient id="g" gradientUnits="userSpaceOnUse" cx="100" cy="100" r="60"
      gradientTransform="translate(100 100) scale(1.5 0.7) translate(-100 -100)" spreadMethod="repeat">
    <stop offset="0" stop-color="#fc0"/><stop offset="1" stop-color="#c30"/></radialGradient></defs>
<path d="{BLOB}" fill="url(#g)"/>
""",
    "pattern-user.svg": f"""<defs>
  <pattern id="p" patternUnits="userSpaceOnUse" width="20" height="20" patternTransform="rotate(30)">
    <rect width="20" height="20" fill="#ffd"/><circle cx="10" cy="10" r="6" fill="#c36"/></pattern></defs>
<path d="{BLOB}" fill="url(#p)"/>
""",
    "pattern-bbox.svg": f"""<defs>
  <pattern id="p" width="0.25" height="0.25">
    <rect width="15" height="15" fill="#36c"/><rect x="15" y="15" width="15" height="15" fill="#6cf"/></pattern></defs>
<path d="{BLOB}" fill="url(#p)"/>
""",
    "stroke-dash.svg": f"""<path d="{BLOB}" fill="none" stroke="#222" stroke-width="6"
  stroke-dasharray="18 8" stroke-dashoffset="5" stroke-linejoin="round"/>
<path d="M30 185 C80 150 120 200 170 185" fill="none" style="stroke:#c00;stroke-width:4px"/>
""",
    "stroke-gradient.svg": f"""<defs>
  <linearGradient id="g" x1="0" x2="1"><stop offset="0" stop-color="#f0f"/>
    <stop offset="1" stop-color="#0cc"/></linearGradient></defs>
<path d="{BLOB}" fill="#eee" stroke="url(#g)" stroke-width="10"/>
""",
    "shared-gradient.svg": """<defs>
  <linearGradient id="g" x1="0" y1="0" x2="1" y2="1"><stop offset="0" stop-color="#f80"/>
    <stop offset="1" stop-color="#08f"/></linearGradient></defs>
<path id="left" d="M20 40 C40 20 80 20 90 40 L90 160 C70 180 30 180 20 160 Z" fill="url(#g)"/>
<path id="right" d="M110 40 C130 20 170 20 180 40 L180 120 C160 140 120 140 110 120 Z" fill="url(#g)"/>
<rect id="still" x="115" y="150" width="60" height="40" fill="url(#g)"/>
""",
    "clip-user.svg": f"""<defs>
  <clipPath id="c"><circle cx="100" cy="100" r="62"/><rect x="20" y="150" width="160" height="30"/></clipPath></defs>
<path d="{BLOB}" fill="#2a7" clip-path="url(#c)"/>
<path d="M10 100 L190 100" stroke="#000" stroke-width="4" clip-path="url(#c)"/>
""",
    "clip-bbox-group.svg": f"""<defs>
  <clipPath id="c" clipPathUnits="objectBoundingBox" transform="rotate(10 0.5 0.5)">
    <ellipse cx="0.5" cy="0.5" rx="0.45" ry="0.3"/></clipPath></defs>
<g clip-path="url(#c)"><path d="{BLOB}" fill="#e52"/>
  <rect x="60" y="40" width="80" height="120" fill="#fd5"/></g>
""",
    "mask.svg": f"""<defs>
  <linearGradient id="fade" x1="0" x2="1"><stop offset="0" stop-color="#fff"/>
    <stop offset="1" stop-color="#000"/></linearGradient>
  <mask id="m"><path d="{BLOB}" fill="url(#fade)"/></mask></defs>
<rect x="10" y="10" width="180" height="180" fill="#139" mask="url(#m)"/>
""",
    "use-clone.svg": """<defs>
  <path id="leaf" d="M0 0 C20 -30 50 -30 60 0 C50 30 20 30 0 0 Z" stroke="#040" stroke-width="2"/></defs>
<use xlink:href="#leaf" x="30" y="60" fill="#4b4"/>
<use xlink:href="#leaf" x="110" y="60" fill="#bb4" transform="rotate(20 140 60)"/>
<g id="pair"><circle cx="60" cy="150" r="20" fill="#c44"/><circle cx="100" cy="150" r="14" fill="#c84"/></g>
<use href="#pair" x="50" y="0" opacity="0.7"/>
""",
    "symbol-clone.svg": """<defs>
  <symbol id="star" viewBox="0 0 10 10"><path d="M5 0 L6.5 3.5 L10 4 L7.3 6.5 L8 10 L5 8.2 L2 10 L2.7 6.5 L0 4 L3.5 3.5 Z" fill="#fb0" stroke="#a60" stroke-width="0.4"/></symbol></defs>
<use href="#star" x="20" y="20" width="70" height="70"/>
<use href="#star" x="100" y="90" width="90" height="90"/>
<path d="M20 150 C60 120 120 190 180 150" fill="none" stroke="#333" stroke-width="3"/>
""",
    "text.svg": f"""<path d="{BLOB}" fill="#9cf"/>
<text x="100" y="110" font-family="DejaVu Sans" font-size="28" text-anchor="middle" fill="#024">Skin</text>
""",
    "image.svg": f"""<path d="{BLOB}" fill="#fc9"/>
<image x="60" y="60" width="80" height="80" preserveAspectRatio="none" xlink:href="data:image/png;base64,{{png}}"/>
""",
    "filter-blur.svg": f"""<defs>
  <filter id="soft" x="-30%" y="-30%" width="160%" height="160%">
    <feGaussianBlur in="SourceAlpha" stdDeviation="4"/><feOffset dx="6" dy="4" result="s"/>
    <feMerge><feMergeNode in="s"/><feMergeNode in="SourceGraphic"/></feMerge></filter></defs>
<path d="{BLOB}" fill="#7c4" filter="url(#soft)"/>
""",
    "group-inherited.svg": f"""<defs>
  <linearGradient id="g" gradientUnits="userSpaceOnUse" x1="0" y1="0" x2="0" y2="200">
    <stop offset="0" stop-color="#060"/><stop offset="1" stop-color="#cf6"/></linearGradient></defs>
<g fill="url(#g)" stroke="#030" stroke-width="3" transform="translate(10 0) scale(0.9)">
  <path d="{BLOB}"/></g>
""",
}


def checker_png() -> str:
    """A 4×4 checker PNG (base64), written with zlib alone: a deterministic embedded image."""
    import base64
    import struct
    import zlib

    rows = b"".join(b"\0" + b"".join((b"\x20\x60\xc0" if (x + y) % 2 else b"\xf0\xf0\xf0")
                                     for x in range(4)) for y in range(4))

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    png = (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 4, 4, 8, 2, 0, 0, 0))
           + chunk(b"IDAT", zlib.compress(rows, 9)) + chunk(b"IEND", b""))
    return base64.b64encode(png).decode("ascii")


def main() -> int:
    OUT.mkdir(parents=True, exist_ok=True)
    for name, body in SAMPLES.items():
        body = body.replace("{png}", checker_png())
        (OUT / name).write_text(HEAD + body + "</svg>\n", encoding="utf-8")
        print(f"wrote {OUT / name}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
