"""Generate the project's own sample drawings in sample_svgs/ (deterministic).

Run: ``.venv/bin/python tools/make_samples.py`` — rewrites every sample next to this
script. Nothing random: the same bytes come out every time.

=================  ===========================================================================
shell.svg          the editor's default: a scallop shell, one closed outline of 44 C1-smooth
                   cubics with a linear-gradient fill and a stroke, 9 open rib strokes, a caption
calligraphy.svg    an open calligraphic swash (stroke only) and its thick–thin filled ribbon
corners.svg        sharp 90° corners: a cross (absolute L), a staircase (relative h/v), a frame
                   with a hole (H/V, evenodd), a quadratic/smooth-quadratic wave
groups.svg         nested groups with translate/rotate/scale/matrix/skewX and a non-zero viewBox
shapes.svg         arcs (all flag combinations, rotated ellipse), rect with rx/ry, circle, ellipse,
                   polygon, polyline, line, a <style> sheet, a gradient, text and metadata
legs.svg           two legs joined at the hips and separated by a thin slit (6 units, 4 visible
                   inside the strokes): the shape region must keep the slit open, so moving one
                   foot leaves the other leg alone; knee creases as open strokes
=================  ===========================================================================
"""
from __future__ import annotations

import math
from pathlib import Path

OUT = Path(__file__).resolve().parents[1] / "sample_svgs"


def fmt(v: float) -> str:
    s = f"{v:.3f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def pt(p) -> str:
    return f"{fmt(p[0])},{fmt(p[1])}"


def catmull_rom(points, closed: bool, tension: float = 1.0) -> str:
    """Path data of the C1 cubic spline through ``points`` (uniform Catmull–Rom)."""
    n = len(points)
    segs = n if closed else n - 1
    out = [f"M{pt(points[0])}"]
    for i in range(segs):
        p0 = points[(i - 1) % n] if closed or i > 0 else points[0]
        p1 = points[i % n]
        p2 = points[(i + 1) % n]
        p3 = points[(i + 2) % n] if closed or i + 2 < n else points[-1]
        c1 = (p1[0] + tension * (p2[0] - p0[0]) / 6, p1[1] + tension * (p2[1] - p0[1]) / 6)
        c2 = (p2[0] - tension * (p3[0] - p1[0]) / 6, p2[1] - tension * (p3[1] - p1[1]) / 6)
        out.append(f"C{pt(c1)} {pt(c2)} {pt(p2)}")
    if closed:
        out.append("Z")
    return " ".join(out)


HEADER = '<?xml version="1.0" encoding="UTF-8"?>\n'


def shell() -> str:
    cx, cy, R = 200.0, 285.0, 178.0
    ribs, per_rib = 9, 4
    th0, th1 = math.radians(-158), math.radians(-22)
    rim = []
    for i in range(ribs * per_rib + 1):
        u = i / (ribs * per_rib)
        th = th0 + (th1 - th0) * u
        r = R * (1.0 + 0.045 * math.cos(2 * math.pi * ribs * u))
        rim.append((cx + r * math.cos(th), cy + r * math.sin(th)))
    # The hinge with its two "ears", right side then left, to close the outline.
    hinge = [(cx + 50, cy - 30), (cx + 66, cy - 4), (cx + 32, cy + 12), (cx, cy + 16),
             (cx - 32, cy + 12), (cx - 66, cy - 4), (cx - 50, cy - 30)]
    outline = catmull_rom(rim + hinge, closed=True)
    rib_paths = []
    for k in range(ribs):
        u = (k + 0.5) / ribs
        th = th0 + (th1 - th0) * u
        r = R * 0.93
        end = (cx + r * math.cos(th), cy + r * math.sin(th))
        start = (cx + 22 * math.cos(th), cy - 8 + 22 * math.sin(th))
        bow = 0.08 * (u - 0.5) * R
        c1 = (start[0] + (end[0] - start[0]) / 3 + bow, start[1] + (end[1] - start[1]) / 3)
        c2 = (start[0] + 2 * (end[0] - start[0]) / 3 + bow / 2,
              start[1] + 2 * (end[1] - start[1]) / 3)
        rib_paths.append(f'    <path class="rib" d="M{pt(start)} C{pt(c1)} {pt(c2)} {pt(end)}"/>')
    ribs_xml = "\n".join(rib_paths)
    return HEADER + f"""<svg xmlns="http://www.w3.org/2000/svg" width="400" height="380" viewBox="0 0 400 380">
  <title>Scallop shell</title>
  <defs>
    <linearGradient id="shellFill" x1="0" y1="0" x2="0" y2="1">
      <stop offset="0" stop-color="#ffd9b3"/>
      <stop offset="0.55" stop-color="#f4a47c"/>
      <stop offset="1" stop-color="#d96a52"/>
    </linearGradient>
  </defs>
  <style>
    .rib {{ fill: none; stroke: #9a3d2c; stroke-width: 2.2; stroke-linecap: round; }}
  </style>
  <g id="shell">
    <path id="outline" fill="url(#shellFill)" stroke="#7a2e22" stroke-width="3.5" stroke-linejoin="round" d="{outline}"/>
{ribs_xml}
  </g>
  <text id="caption" x="200" y="366" text-anchor="middle" font-family="sans-serif" font-size="14" fill="#5a4a42">Pecten</text>
</svg>
"""


def calligraphy() -> str:
    def centre(t: float):
        x = 50 + 300 * t + 38 * math.sin(5 * math.pi * t)
        y = 150 - 60 * math.cos(5 * math.pi * t) * (0.35 + 0.65 * t) - 30 * t
        return x, y

    n = 26
    pts = [centre(i / (n - 1)) for i in range(n)]
    stroke = catmull_rom(pts, closed=False)
    # Ribbon: offset the centre line by a nib-like width that depends on the direction.
    left, right = [], []
    for i in range(n):
        t = i / (n - 1)
        a, b = centre(max(0.0, t - 1e-3)), centre(min(1.0, t + 1e-3))
        dx, dy = b[0] - a[0], b[1] - a[1]
        L = math.hypot(dx, dy)
        nx, ny = -dy / L, dx / L
        w = 1.5 + 9 * abs(math.sin(math.atan2(dy, dx) - math.radians(35))) * math.sin(math.pi * t)
        x, y = pts[i]
        left.append((x + nx * w, y + 90 + ny * w))
        right.append((x - nx * w, y + 90 - ny * w))
    ribbon = catmull_rom(left + right[::-1], closed=True, tension=0.9)
    return HEADER + f"""<svg xmlns="http://www.w3.org/2000/svg" width="400" height="300" viewBox="0 0 400 300">
  <path id="swash" fill="none" stroke="#1d3557" stroke-width="6" stroke-linecap="round" stroke-linejoin="round" d="{stroke}"/>
  <path id="ribbon" fill="#457b9d" stroke="#1d3557" stroke-width="0.8" d="{ribbon}"/>
</svg>
"""


def corners() -> str:
    return HEADER + """<svg xmlns="http://www.w3.org/2000/svg" width="400" height="300" viewBox="0 0 400 300">
  <path id="cross" fill="#e63946" stroke="#1d1d1d" stroke-width="3" stroke-linejoin="miter"
        d="M60 20 L100 20 L100 60 L140 60 L140 100 L100 100 L100 140 L60 140 L60 100 L20 100 L20 60 L60 60 Z"/>
  <path id="stairs" fill="none" stroke="#2a9d8f" stroke-width="4" stroke-linecap="square"
        d="m180 140 v-30 h30 v-30 h30 v-30 h30 v-30 h30"/>
  <path id="frame" fill="#264653" fill-rule="evenodd"
        d="M20 170 H180 V290 H20 Z M50 200 V260 H150 V200 Z"/>
  <path id="wave" fill="none" stroke="#f4a261" stroke-width="3"
        d="M200 230 Q225 180 250 230 T300 230 T350 230 T390 230"/>
  <polyline id="zigzag" fill="none" stroke="#6d597a" stroke-width="2" points="200,290 220,260 240,290 260,260 280,290"/>
</svg>
"""


def groups() -> str:
    leaf = "M0 -40 C22 -30 26 10 0 40 C-26 10 -22 -30 0 -40 Z"
    return HEADER + f"""<svg xmlns="http://www.w3.org/2000/svg" width="500" height="400" viewBox="-50 -50 500 400">
  <g id="world" transform="translate(200 150)" fill="#8ab17d" stroke="#2b4c2a" stroke-width="2">
    <path id="centre-leaf" d="{leaf}"/>
    <g id="rotated" transform="rotate(30)">
      <g id="scaled" transform="scale(1.5 0.8)">
        <path id="leaf-a" transform="translate(60 0)" d="{leaf}"/>
      </g>
      <g id="matrixed" transform="matrix(0.8 0.3 -0.2 0.9 -120 10)">
        <path id="leaf-b" d="{leaf}" fill="#e9c46a"/>
        <g transform="rotate(-45 0 60) skewX(15)">
          <rect id="tag" x="-15" y="50" width="30" height="20" rx="4" fill="#e76f51"/>
        </g>
      </g>
    </g>
    <g id="flip" transform="scale(-1 1) translate(-150 90)">
      <circle id="dot" cx="40" cy="40" r="18" fill="#264653"/>
      <path id="hook" fill="none" d="m0 0 c20 -30 60 -30 80 0 s20 40 -10 50"/>
    </g>
  </g>
</svg>
"""


def shapes() -> str:
    return HEADER + """<svg xmlns="http://www.w3.org/2000/svg" xmlns:dc="http://purl.org/dc/elements/1.1/"
     xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#"
     xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape"
     width="480" height="360" viewBox="0 0 480 360">
  <metadata>
    <rdf:RDF><rdf:Description dc:title="SplineSkin shapes sample"/></rdf:RDF>
  </metadata>
  <defs>
    <linearGradient id="sky" x1="0" y1="0" x2="1" y2="1">
      <stop offset="0" stop-color="#a8dadc"/>
      <stop offset="1" stop-color="#457b9d"/>
    </linearGradient>
  </defs>
  <style type="text/css"><![CDATA[
    rect { stroke: #1d3557; stroke-width: 3; }
    .warm { fill: #e76f51; }
    #sun { stroke: #f4a261; stroke-width: 4; }
  ]]></style>
  <g inkscape:label="arcs" fill="none" stroke="#222" stroke-width="2">
    <path id="arc-flags" d="M20 60 A50 30 0 0 0 100 60 M20 60 A50 30 0 1 1 100 60 M120 60 a50 30 0 0 1 80 0 m-80 0 a50 30 0 1 0 80 0"/>
    <path id="arc-rotated" d="M230 40 A60 30 30 0 1 330 90 A10 10 0 0 1 350 100 L370 120"/>
    <path id="arc-small-radii" d="M380 40 A5 5 0 0 1 460 40"/>
  </g>
  <rect id="card" class="warm" x="20" y="140" width="120" height="80" rx="16" ry="10"/>
  <rect id="pill" x="160" y="140" width="120" height="40" rx="30" fill="url(#sky)"/>
  <rect id="plain" x="300" y="140" width="60" height="60" fill="#2a9d8f"/>
  <circle id="sun" cx="420" cy="190" r="30" fill="#ffd166"/>
  <ellipse id="egg" cx="80" cy="290" rx="55" ry="35" fill="url(#sky)" stroke="#1d3557"/>
  <polygon id="star" class="warm" stroke="#6d2e46" stroke-width="2"
           points="230,240 242,275 280,275 249,297 261,333 230,311 199,333 211,297 180,275 218,275"/>
  <polyline id="spark" fill="none" stroke="#6d597a" stroke-width="3" points="300,320 320,260 340,320 360,260"/>
  <line id="rule" x1="380" y1="330" x2="460" y2="250" stroke="#000" stroke-width="2"/>
  <text id="label" x="240" y="120" font-family="sans-serif" font-size="16" text-anchor="middle" fill="#333">Arcs, rects, circles &amp; polygons</text>
</svg>
"""


def legs() -> str:
    # Outline clockwise on screen: hips, right leg, up the slit, round the crotch, left leg.
    outline = ("M100,100 C140,92 244,92 284,100 L290,490 C290,500 284,506 274,506 L205,506 "
               "C198,506 195,500 195,490 L195,215 C195,205 189,205 189,215 L189,490 "
               "C189,500 186,506 179,506 L110,506 C100,506 94,500 94,490 Z")
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<svg xmlns="http://www.w3.org/2000/svg" width="384" height="600" viewBox="0 0 384 600">
  <title>Two legs with a slit between them</title>
  <path id="legs" d="{outline}" fill="#8fb8de" stroke="#1d3557" stroke-width="2"/>
  <path id="knee-left" d="M118,330 C135,338 155,338 170,330" fill="none" stroke="#1d3557" stroke-width="2"/>
  <path id="knee-right" d="M214,330 C229,338 249,338 266,330" fill="none" stroke="#1d3557" stroke-width="2"/>
</svg>
"""


SAMPLES = {
    "shell.svg": shell,
    "calligraphy.svg": calligraphy,
    "corners.svg": corners,
    "groups.svg": groups,
    "shapes.svg": shapes,
    "legs.svg": legs,
}


def main() -> None:
    for name, make in SAMPLES.items():
        (OUT / name).write_text(make(), encoding="utf-8")
        print(f"wrote {OUT / name}")


if __name__ == "__main__":
    main()
