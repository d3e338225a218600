"""Hostile drawings that get as far as the writer (issue 27): non-UTF-8 encodings in styles the
writer rewrites, transforms that underflow beside normal art, arcs that amplify, and exports
whose path data would pass the 10 MB an XML attribute may hold in libxml2. Every SVG written is
read back by lxml (:func:`~tests.hostile.case.unreadable_svg`, in :func:`~tests.hostile.case.
run_case`); ``check`` functions look at the text and geometry that came out."""
from __future__ import annotations

import random
from pathlib import Path

from tests.hostile import base
from tests.hostile.case import Case

_S = base.svg

#: Encodings the reader accepts, each with text it can hold that ASCII cannot.
ENCODINGS = {"ISO-8859-1": "Café crème brûlée", "windows-1252": "Café “€” œuvre",
             "ISO-8859-15": "Œuvre à 5 €", "KOI8-R": "Привет, мир", "Shift_JIS": "日本語のテキスト",
             "ISO-8859-7": "Καλημέρα", "US-ASCII": None}


def _encoded(enc: str, text: str | None) -> tuple[bytes, str]:
    """A drawing declared in ``enc`` whose rewritten rect takes ``text`` from a CSS rule and
    its own style, and a ``<text>`` holding it; (bytes, the text as a reader sees it)."""
    shown = text if text is not None else "Café"
    written = text if text is not None else "Caf&#233;"      # ASCII: a character reference
    body = (f'<style>rect {{ fill: #c00; font-family: "{written}" }}</style>'
            f'<rect id="r" x="10" y="10" width="60" height="60" style="stroke:#000;'
            f'font-family:{written}"/><text x="5" y="95">{written}</text>'
            '<path id="p" d="M100 50 L150 50 L150 90 Z"/>')
    doc = f'<?xml version="1.0" encoding="{enc}"?>\n' + _S(body).decode()
    return doc.encode(enc), shown


def _text_intact(shown: str, name: str = "out.svg"):
    def check(folder: Path) -> list[str]:
        from lxml import etree
        root = etree.parse(str(folder / name)).getroot()
        rect = root.find(".//{*}path[@id='r']")
        text = root.find(".//{*}text")
        bad = []
        if rect is None or shown not in (rect.get("style") or ""):
            bad.append(f"the rewritten rect lost {shown!r}: "
                       f"{None if rect is None else rect.get('style')!r}")
        if text is None or text.text != shown:
            bad.append(f"the text is {None if text is None else text.text!r}, not {shown!r}")
        return bad
    return check


def _identical(folder: Path) -> list[str]:
    same = (folder / "out.svg").read_bytes() == (folder / "art.svg").read_bytes()
    return [] if same else ["the identity export is not the input's bytes"]


def encoding_cases():
    out = []
    for enc, text in ENCODINGS.items():
        data, shown = _encoded(enc, text)
        files = {"art.svg": data, "rig.json": base.rig()}
        out.append(Case("svg-encoding-rewrite", f"{enc}/deform", files, list(base.DEFORM), "ok",
                        check=_text_intact(shown)))
        out.append(Case("svg-encoding-rewrite", f"{enc}/identity", {"art.svg": data},
                        ["deform", "{d}/art.svg", "-o", "{d}/out.svg"], "ok", check=_identical))
    bad = '<?xml version="1.0" encoding="windows-1252"?>'.encode() + _S(
        '<rect x="1" y="1" width="9" height="9" style="font-family:A\x81B"/>').replace(
            b"\xc2\x81", b"\x81")                            # 0x81: no character in cp1252
    out.append(Case("svg-encoding-rewrite", "undefined-byte/info", {"art.svg": bad},
                    ["info", "{d}/art.svg"], "error", ("windows-1252",)))
    return out


def _beside(inner: str) -> bytes:
    return _S('<path id="a" fill="#e63946" d="M20 20 L80 20 L80 80 L20 80 Z"/>' + inner
              + '<path id="b" fill="none" stroke="#000" d="M100 50 C120 10 160 10 180 50"/>')


def _untouched(marker: str):
    def check(folder: Path) -> list[str]:
        out = (folder / "out.svg").read_text("utf-8")
        return [] if marker in out else [f"the skipped element {marker!r} was not kept as written"]
    return check


def underflow_cases():
    """Degenerate CTMs beside normal art: the element is skipped with a warning, the rest
    deforms (BBW and Shepard, regular and flexible)."""
    tiny = '<path id="t" d="M0 0 L1 1 L0 1 Z"/>'
    nests = {
        "scale1e-310": f'<g transform="scale(1e-310)">{tiny}</g>',
        "nested-scale1e-160-x2": f'<g transform="scale(1e-160)"><g transform="scale(1e-160)">'
                                 f'{tiny}</g></g>',
        "matrix-subnormal": '<path id="t" transform="matrix(4e-320 0 0 4e-320 10 10)" '
                            'd="M0 0 L1 1 L0 1 Z"/>',
        "nested-svg-viewport": '<svg x="0" y="0" width="1e-200" height="1e-200" viewBox="0 0 1e200'
                               f' 1e200">{tiny}</svg>',
        "clip-scale1e-310": '<clipPath id="c"><rect id="t" transform="scale(1e-310)" width="9" '
                            'height="9"/></clipPath><path id="cl" clip-path="url(#c)" '
                            'd="M30 30 L60 30 L60 60 Z"/>',
        "rotate-scale1e-200": f'<g transform="rotate(30) scale(1e-101)">{tiny}</g>',
    }
    out = []
    for name, inner in nests.items():
        files = lambda kind: {"art.svg": _beside(inner), "rig.json": base.rig(kind)}  # noqa: E731
        for kind in ("shepard", "bbw"):
            for solve in ("regular", "flexible"):
                out.append(Case("svg-ctm-underflow", f"{name}/{kind}-{solve}", files(kind),
                                list(base.DEFORM) + ["--solve", solve], "ok",
                                check=_untouched('id="t"')))
        out.append(Case("svg-ctm-underflow", f"{name}/info", files("shepard"),
                        ["info", "{d}/art.svg"], "ok"))
    return out


def arc_cases():
    """Arcs whose radius makes each one thousands of cubics: refused at once by the arc budget,
    or read within seconds and 1.5 GiB."""
    def arcs(n, r, large):
        d = "M0 0 " + " ".join(f"A{r} {r} 0 {large} 1 {(i + 1) % 2} 0" for i in range(n))
        return _S(f'<path d="{d}"/>')
    heavy = {
        "20k-large-arcs-1e20": (arcs(20000, "1e20", 1), "error"),
        "20k-large-arcs-1e11": (arcs(20000, "1e11", 1), "error"),
        "2k-large-arcs-1e11": (arcs(2000, "1e11", 1), "ok"),
        "20k-small-arcs-1e20": (arcs(20000, "1e20", 0), "ok"),
        "20k-circles-1e11": (_S("".join(f'<circle cx="{i}" cy="0" r="1e11"/>'
                                        for i in range(20000))), "error"),
        "20k-rounded-rects-1e11": (_S("".join(f'<rect x="{i}" width="3e11" height="3e11" '
                                              'rx="1e11"/>' for i in range(20000))), "error"),
        "scaled-down-arcs": (_S('<g transform="scale(1e-9)">' + arcs(20000, "1e20", 1)
                                .decode()[len(_S("")) - 6:-6] + "</g>"), "error"),
    }
    out = []
    for name, (data, expect) in heavy.items():
        says = ("arcs", "1000000") if expect == "error" else ()
        out.append(Case("svg-arc-budget", f"{name}/info", {"art.svg": data},
                        ["info", "{d}/art.svg"], expect, says, subprocess=True,
                        memory=3 * 2**29))
    return out


def _zigzag(n: int, seed: int, subpaths: int = 1) -> bytes:
    """``n`` random relative cubics (6 random digits each), in ``subpaths`` sub-paths."""
    rnd = random.Random(seed)
    per = n // subpaths
    d = " ".join("M%d 10 " % (10 + k) + " ".join(
        "c%.6f %.6f %.6f %.6f %.6f %.6f" % tuple(rnd.uniform(-1e-3, 1e-3) for _ in range(6))
        for _ in range(per)) for k in range(subpaths))
    return _S(f'<path id="z" fill="none" stroke="#000" d="{d}"/>'
              '<rect id="r" x="20" y="20" width="9" height="9"/>')


def _spiral(n: int) -> bytes:
    """A spiral of ``n`` lines (``L``, absolute, 9 significant digits): art-like data."""
    import math
    pts = ["%.9g %.9g" % (100 + (5 + 40 * i / n) * math.cos(i * 0.01),
                          50 + (5 + 40 * i / n) * math.sin(i * 0.01)) for i in range(n + 1)]
    return _S(f'<path id="z" fill="none" stroke="#000" d="M{pts[0]} L{" ".join(pts[1:])}"/>'
              '<rect id="r" x="20" y="20" width="9" height="9"/>')


def _same_curves(n: int):
    def check(folder: Path) -> list[str]:
        from splineskin.core.svg import document
        got = document.load(folder / "out.svg").curve_count()
        return [] if got == n else [f"the export reads back as {got} curves, not {n}"]
    return check


def long_attribute_cases():
    """Exports whose path data, as usually written, would pass 10 MB."""
    out = []
    # just below the 200,000 curves deform accepts (the rect adds 4): art-like data is written
    # short enough; 199,000 random cubics are not, and are refused in one line
    for kind in ("shepard", "bbw"):
        out.append(Case("export-attribute-size", f"199k-line-spiral/{kind}",
                        {"art.svg": _spiral(199000), "rig.json": base.rig(kind)},
                        list(base.DEFORM), "ok", subprocess=True, check=_same_curves(199004)))
    for name, data in {"199k-random-cubics": _zigzag(199000, 1),
                       "199k-random-cubics-in-1990-subpaths": _zigzag(199000, 2, 1990)}.items():
        out.append(Case("export-attribute-size", f"{name}/shepard",
                        {"art.svg": data, "rig.json": base.rig()}, list(base.DEFORM), "error",
                        ("id='z'", "10000000 bytes"), subprocess=True))
    keyed = base.rig(animation={"fps": 24, "frames": 40, "keys": [
        {"frame": 0, "transforms": [[1, 0, 0, 1, 0, 0]] * 3},
        {"frame": 39, "transforms": [[1, 0, 0, 1, 5, 0], [1, 0, 0, 1, 0, 0],
                                     [1, 0, 0, 1, 0, 0]]}]})
    out.append(Case("export-attribute-size", "animate-40-frames-of-50k-cubics",
                    {"art.svg": _zigzag(50000, 3), "rig.json": keyed},
                    ["animate", "{d}/art.svg", "--rig", "{d}/rig.json", "-o", "{d}/out.svg",
                     "--jobs", "1"], "error", ("bytes", "10000000"), subprocess=True))
    return out


def cases():
    return encoding_cases() + underflow_cases() + arc_cases() + long_attribute_cases()
