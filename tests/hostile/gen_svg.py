"""Hostile SVG drawings: malformed XML, entities, namespaces, encodings, broken numbers, float
limits, arcs, document depth, degenerate geometry. Each goes through ``info`` and ``deform``."""
from __future__ import annotations

from tests.hostile import base
from tests.hostile.case import Case

_S = base.svg


def _both(cls, name, data: bytes, expect="error", says=(), rig_kind="shepard", sub=False):
    """The drawing through ``info`` and through ``deform`` with a 3-handle rig."""
    files = {"art.svg": data, "rig.json": base.rig(rig_kind)}
    return [Case(cls, f"{name}/info", files, ["info", "{d}/art.svg"], expect, says, sub),
            Case(cls, f"{name}/deform", files, list(base.DEFORM), expect, says, sub)]


def xml_cases():
    good = base.SVG
    bad = {
        "empty": (b"", ("well-formed",)),
        "whitespace": (b"  \n\t ", ()),
        "truncated": (good[: len(good) // 2], ()),
        "unclosed-tag": (_S('<path d="M0 0 L1 1"'), ()),
        "mismatched": (_S('<g><path d="M0 0 L1 1"/></h>'), ()),
        "binary": (bytes(range(256)) * 4, ()),
        "not-svg-root": (b'<html><path d="M0 0 L1 1"/></html>', ("not an svg",)),
        "svg-in-other-ns": (b'<svg xmlns="http://example.com/x"><path d="M0 0 L1 1"/></svg>',
                            ("not an svg",)),
        "nothing-drawable": (_S("<defs><path d='M0 0 L1 1'/></defs>"), ("no paths",)),
        "billion-laughs": (b'<?xml version="1.0"?><!DOCTYPE svg [<!ENTITY a "aaaaaaaaaa">'
                           + b"".join(b'<!ENTITY %c "&%c;&%c;&%c;&%c;&%c;&%c;&%c;&%c;&%c;&%c;">'
                                      % ((98 + i,) + (97 + i,) * 10) for i in range(8))
                           + b']><svg xmlns="http://www.w3.org/2000/svg"><text>&i;</text>'
                           b'<path d="M0 0 L1 1"/></svg>', ("entit",)),
        "external-entity": (b'<?xml version="1.0"?><!DOCTYPE svg [<!ENTITY x SYSTEM '
                            b'"file:///etc/passwd">]><svg xmlns="http://www.w3.org/2000/svg">'
                            b'<text>&x;</text><path d="M0 0 L1 1"/></svg>', ("entit",)),
        "parameter-entity": (b'<?xml version="1.0"?><!DOCTYPE svg [<!ENTITY % p SYSTEM '
                             b'"http://example.com/p.dtd"> %p;]><svg xmlns="http://www.w3.org/'
                             b'2000/svg"><path d="M0 0 L1 1"/></svg>', ()),
        # expat reads it, libxml2 does not, and an export would keep it (found by bench/fuzz.py)
        "xml-version-0.000001": (b'<?xml version="0.000001"?>' + _S('<path d="M0 0 L9 9"/>'),
                                 ("version",)),
        "latin1-undeclared": (_S('<path style="fill:#000;font-family:Caf\xe9" d="M0 0 L9 9"/>')
                              .replace("\xe9".encode(), b"\xe9"), ()),
    }
    ok = {
        "utf8-bom": b"\xef\xbb\xbf" + good,
        "utf16-undeclared-no-bom": (base.SVG.decode().replace(' encoding="UTF-8"', "")
                                    .encode("utf-16-le")),
        "utf16-bom": good.decode().replace("UTF-8", "UTF-16").encode("utf-16"),
        "latin1-declared": good.replace(b"UTF-8", b"ISO-8859-1").replace(
            b'id="a"', b'id="caf\xe9"'),
        "unknown-namespace-child": _S('<x:blob xmlns:x="urn:x"><x:path d="M0 0"/></x:blob>'
                                      '<path d="M0 0 L9 9"/>'),
        "unknown-attributes": _S('<path foo:bar="1" xmlns:foo="urn:f" d="M0 0 L9 9" '
                                 'style="unknown-prop: 3; fill: nonsense"/>'),
        "comments-pi-cdata": _S('<!-- c --><?pi x?><style><![CDATA[ path {fill:red} ]]></style>'
                                '<path d="M0 0 L9 9"/>'),
        "short-internal-entity": (b'<?xml version="1.0"?><!DOCTYPE svg [<!ENTITY ns "http://www.w3.org/2000/svg">]>'
                                  b'<svg xmlns="&ns;"><path d="M0 0 L9 9"/></svg>'),
    }
    out = []
    for name, (data, says) in bad.items():
        out += _both("svg-xml", name, data, "error", says)
    for name, data in ok.items():
        out += _both("svg-xml", name, data, "ok")
    return out


def number_cases():
    path = lambda d: _S(f'<path d="{d}"/><path d="M10 10 L90 90"/>')  # noqa: E731
    bad = {
        "d-dangling-exponent": path("M0 0 L1e 5"),
        "d-double-dot-command": path("M0 0 L1.2.3"),   # valid: 1.2 .3
        "d-nan": path("M0 0 L nan 1"),
        "d-inf": path("M0 0 L inf 1"),
        "d-overflow": path("M0 0 L1e400 0"),
        "d-letters": path("M0 0 Lx y"),
        "d-no-moveto": path("L10 10 20 20"),
        "d-odd-args": path("M0 0 L10"),
        "d-unknown-command": path("M0 0 K10 10"),
        "transform-nan": _S('<path transform="scale(nan)" d="M0 0 L9 9"/>'),
        "transform-matrix-short": _S('<path transform="matrix(1 2)" d="M0 0 L9 9"/>'),
        "transform-unknown": _S('<path transform="warp(2)" d="M0 0 L9 9"/>'),
        "transform-unclosed": _S('<path transform="scale(2" d="M0 0 L9 9"/>'),
        "length-garbage": _S('<rect x="abc" y="0" width="9" height="9"/>'),
        "length-unit-garbage": _S('<circle cx="5" cy="5" r="3parsecs"/>'),
        "points-garbage": _S('<polygon points="0,0 10,x 20,20"/>'),
        # an invalid viewBox is ignored, as browsers do
        "viewbox-garbage": base.svg('<path d="M0 0 L9 9"/>', 'viewBox="0 0 a b"'),
    }
    out = []
    for name, data in bad.items():
        expect = "ok" if name in ("d-double-dot-command", "viewbox-garbage") else "error"
        out += _both("svg-numbers", name, data, expect)
    return out


def float_limit_cases():
    nest = lambda n, t: "".join(f'<g transform="{t}">' for _ in range(n))  # noqa: E731
    close = lambda n: "</g>" * n  # noqa: E731
    err = {
        "coords-1e300": _S('<path d="M0 0 L1e300 1e300 L0 1e300 Z"/>'),
        "coords-1e308-sum": _S('<path d="m1e308 0 l1e308 0"/>'),
        "nested-scale10-x1000": _S(nest(1000, "scale(10)") + '<path d="M0 0 L1 1 L0 1 Z"/>'
                                   + close(1000)),
        "nested-scale1e-160-x2": _S(nest(2, "scale(1e-160)") + '<path d="M0 0 L1 1 L0 1 Z"/>'
                                    + close(2)),
        "matrix-1e300": _S('<path transform="matrix(1e300 0 0 1e300 0 0)" d="M0 0 L1 1 L0 1Z"/>'),
        "coords-1e-300-only": _S('<path d="M0 0 L1e-300 1e-300 L0 1e-300 Z"/>'),
    }
    ok = {
        "coords-1e6": _S('<path d="M0 0 L1e6 0 L1e6 1e6 Z"/><path d="M0 0 L2e6 2e6"/>'),
        "translate-1e7": _S('<path transform="translate(1e7 1e7)" d="M0 0 L100 0 L100 100 Z"/>'),
    }
    out = []
    for name, data in err.items():
        out += _both("svg-float", name, data, "error", rig_kind="bbw")
    # too small to deform, but info describes them
    for name in ("coords-1e-300-only",):
        out = [c for c in out if c.name != f"{name}/info"]
        out.append(Case("svg-float", f"{name}/info", {"art.svg": err[name]},
                        ["info", "{d}/art.svg"], "ok"))
    # a CTM of 1e-320 draws nothing: the element is skipped (issue 27), as scale(0) is, and
    # then the drawing has nothing left
    out = [c for c in out if c.name != "nested-scale1e-160-x2/info"]
    out.append(Case("svg-float", "nested-scale1e-160-x2/info", {"art.svg": err[
        "nested-scale1e-160-x2"]}, ["info", "{d}/art.svg"], "error", ("no paths",)))
    for name, data in ok.items():
        files = {"art.svg": data}
        out.append(Case("svg-float", f"{name}/info", files, ["info", "{d}/art.svg"], "ok"))
        out.append(Case("svg-float", f"{name}/identity", files,
                        ["deform", "{d}/art.svg", "-o", "{d}/out.svg"], "ok"))
    return out


def arc_cases():
    arc = lambda r: _S(f'<path d="M10 10 A{r} {r} 0 0 1 90 90 L10 90 Z"/>')  # noqa: E731
    out = []
    for name, r in {"tiny-1e-300": "1e-300", "tiny-5e-324": "5e-324", "zero": "0",
                    "huge-1e20": "1e20", "huge-1e300": "1e300", "negative": "-40"}.items():
        out += _both("svg-arcs", f"radius-{name}", arc(r), "ok")
    out += _both("svg-arcs", "radius-1e308-far", _S('<path d="M0 0 A1e308 1e308 0 1 1 1e308 0"/>'),
                 "error")
    many = "M0 0 " + " ".join(f"A1e20 1e20 0 0 1 {i + 1} {(i % 2)}" for i in range(20000))
    out.append(Case("svg-arcs", "20k-arcs-radius-1e20/info", {"art.svg": _S(f'<path d="{many}"/>')},
                    ["info", "{d}/art.svg"], "ok", subprocess=True))
    return out


def depth_cases():
    def nested(tag, n, extra=""):
        return _S(f"<{tag}{extra}>" * n + '<path d="M0 0 L9 9 L0 9 Z"/>' + f"</{tag}>" * n)
    out = []
    out += _both("svg-depth", "g-x5000", nested("g", 5000), "error", ("nest",))
    out += _both("svg-depth", "svg-x3000", nested("svg", 3000), "error", ("nest",))
    out += _both("svg-depth", "g-x200", nested("g", 200), "ok")
    out += _both("svg-depth", "a-x5000", nested("a", 5000), "error", ("nest",))
    out.append(Case("svg-depth", "g-x100000/info", {"art.svg": nested("g", 100000)},
                    ["info", "{d}/art.svg"], "error", ("nest",), subprocess=True))
    return out


def degenerate_cases():
    bad = {
        "single-point": _S('<path d="M5 5"/>'),
        "moveto-close": _S('<path d="M5 5 Z"/>'),
        "empty-d": _S('<path d=""/>'),
        "zero-rect": _S('<rect x="5" y="5" width="0" height="0"/>'),
        "singular-ctm": _S('<path transform="scale(0)" d="M0 0 L9 9"/>'),
    }
    ok = {
        "collinear": _S('<path d="M0 0 L10 0 L20 0 L30 0"/>'),
        "zero-length-and-square": _S('<path d="M5 5 L5 5 L5 5"/><path d="M9 9 H90 V90 Z"/>'),
        "all-points-one-line-closed": _S('<path d="M0 0 L10 10 L20 20 Z"/>'),
        "duplicate-paths": _S('<path d="M0 0 L90 0 L90 90 Z"/>' * 3),
        "zero-size-document": base.svg('<path d="M0 0 L90 0 L90 90 Z"/>', 'width="0" height="0"'),
    }
    out = []
    for name, data in bad.items():
        out.append(Case("svg-degenerate", f"{name}/info", {"art.svg": data},
                        ["info", "{d}/art.svg"], "error"))
    # a drawing with a degenerate part next to a normal one deforms
    for name, data in ok.items():
        out += _both("svg-degenerate", name, data, "ok")
    out += _both("svg-degenerate", "point-and-square",
                 _S('<path d="M5 5"/><path d="M10 10 L90 10 L90 90 Z"/>'), "ok")
    return out


def size_cases():
    seg = "M0 0 " + " ".join(f"l0.001 {0.001 if i % 2 else -0.001}" for i in range(200000))
    return [
        Case("svg-size", "1MB-200k-segments/deform", {"art.svg": _S(f'<path d="{seg}"/>'),
                                                      "rig.json": base.rig("shepard")},
             list(base.DEFORM), "ok", subprocess=True),
        Case("svg-size", "200k-elements/info",
             {"art.svg": _S('<path d="M0 0 L1 1"/>' * 200000)}, ["info", "{d}/art.svg"],
             "error", ("elements",), subprocess=True),
        Case("svg-size", "over-50MiB/info", {}, ["info", "{d}/art.svg"], "error", ("MiB",),
             setup=lambda d: _sparse(d / "art.svg", 51 * 2**20)),
    ]


def _sparse(path, size):
    with open(path, "wb") as fh:
        fh.write(b"<svg")
        fh.truncate(size)


def cases():
    return (xml_cases() + number_cases() + float_limit_cases() + arc_cases() + depth_cases()
            + degenerate_cases() + size_cases())
