"""Lottie export (core/anim/lottie.py): schema properties, exact vertices, and every bundled
sample rendered by rlottie (an independent Lottie renderer) against resvg's rendering of the
same frame's SVG export — a renderer never judges its own output, and neither does the code
under test."""
from __future__ import annotations

import json

import numpy as np
import pytest

from splineskin.core import pipeline
from splineskin.core.anim.lottie import to_lottie, write_lottie
from splineskin.core.errors import SvgError
from splineskin.core.geometry import affine
from splineskin.core.svg import writer
from splineskin.core.svg.document import load
from tests.conftest import SAMPLE_DIR, render_independent

SAMPLES = ("shell", "shapes", "corners", "groups", "legs", "calligraphy")
#: paint samples whose features Lottie can draw (the others exercise what is dropped)
#: (radial-user-transform is left out: its elliptical, repeating gradient is drawn circular and
#: padded — both documented approximations; the clip, mask, pattern, filter, text and image
#: samples exercise what is dropped)
PAINT_SAMPLES = ("linear-bbox", "linear-user", "radial-href", "shared-gradient",
                 "stroke-gradient", "group-inherited", "use-clone", "symbol-clone",
                 pytest.param("stroke-dash", marks=pytest.mark.xfail(strict=True, reason=(
                     "rlottie measures dash lengths with VLine::length, an alpha-max-plus-"
                     "beta-min estimate up to 7 % long off the axes, so dashes drift along "
                     "curves (exact on horizontal lines: test_dash_fields)"))))
FRAMES = 5
#: Per-pixel tolerance (max RGB channel difference, of 255): rlottie and resvg compute edge
#: coverage with different rasterisers (FreeType-style cells vs tiny-skia), so antialiased
#: edge pixels differ by up to about a sixth of full scale; a wrong colour, a missing or extra
#: shape, a wrong fill rule, join or cap changes whole runs of pixels by far more.
TOLERANCE = 40
#: Fraction of pixels that must agree: the rest are edge pixels of the two rasterisers and
#: what the export drops (the shell's text caption: ~0.1 % of its page).
AGREEMENT = 0.97


# --- helpers ----------------------------------------------------------------------------

def render_lottie(anim: dict, frame: int, width: int, height: int) -> np.ndarray:
    """rlottie's frame ``frame`` of ``anim`` on white → (h,w,3) int16.

    rlottie-python hands back *premultiplied* RGBA (its ARGB32 buffer), so white shows
    through as ``rgb + (255 − alpha)``, not ``alpha``-weighted.
    """
    rlottie = pytest.importorskip("rlottie_python", reason="rlottie-python (test extra) is "
                                  "needed to render Lottie independently")
    player = rlottie.LottieAnimation.from_data(json.dumps(anim))
    im = np.asarray(player.render_pillow_frame(frame_num=frame, width=width, height=height)
                    .convert("RGBA")).astype(np.int16)
    return im[..., :3] + (255 - im[..., 3:])


def agreement(a: np.ndarray, b: np.ndarray, tolerance: int = TOLERANCE) -> float:
    """Fraction of pixels whose RGB channels all differ by at most ``tolerance``."""
    assert a.shape == b.shape, (a.shape, b.shape)
    diff = np.abs(a[..., :3].astype(np.int16) - b[..., :3].astype(np.int16)).max(axis=-1)
    return float((diff <= tolerance).mean())


def posed_frames(doc, frames: int = FRAMES) -> np.ndarray:
    """(F,S,4,2) frames of a non-rigid pose of three Shepard handles, frame 0 the identity."""
    x0, y0, x1, y1 = doc.bbox()
    H = np.array([[x0 + 0.2 * (x1 - x0), y0 + 0.3 * (y1 - y0)],
                  [x0 + 0.8 * (x1 - x0), y0 + 0.3 * (y1 - y0)],
                  [x0 + 0.5 * (x1 - x0), y0 + 0.8 * (y1 - y0)]])
    deformer = pipeline.build(doc, H, weights="shepard")
    out = []
    for f in range(frames):
        a = f / (frames - 1)
        T = np.stack([affine.IDENTITY,
                      affine.rotate(15 * a, *H[1]),
                      affine.compose(affine.translate(0, 0.05 * (y1 - y0) * a),
                                     affine.rotate(-10 * a, *H[2]))])
        out.append(deformer.solve(T))
    return np.array(out)


def groups_by_label(anim: dict) -> dict[str, dict]:
    return {g["nm"]: g for g in anim["layers"][0]["shapes"]}


def paths_of(group: dict) -> dict[str, dict]:
    """The ``sh`` items inside ``group`` (nested groups too), by name (a sub-path drawn in
    two nested groups — rlottie's stroke work-around — is the same path twice)."""
    out = {}
    for it in group["it"]:
        if it["ty"] == "sh":
            out[it["nm"]] = it
        elif it["ty"] == "gr":
            out.update(paths_of(it))
    return out


def curves(shape: dict) -> np.ndarray:
    """Lottie bezier data → (s,4,2) cubic control points."""
    v, i, o = (np.array(shape[k], dtype=np.float64).reshape(-1, 2) for k in ("v", "i", "o"))
    n = len(v)
    pairs = [(k, k + 1) for k in range(n - 1)] + ([(n - 1, 0)] if shape["c"] else [])
    return np.array([[v[a], v[a] + o[a], v[b] + i[b], v[b]] for a, b in pairs])


def layer_map(anim: dict) -> np.ndarray:
    ks = anim["layers"][0]["ks"]
    assert ks["a"]["k"] == [0.0, 0.0] and ks["r"]["k"] == 0.0
    (sx, sy), (px, py) = ks["s"]["k"], ks["p"]["k"]
    return affine.matrix(sx / 100, 0.0, 0.0, sy / 100, px, py)


def expected_curves(doc, P: np.ndarray, closepath: bool) -> np.ndarray:
    """What the export must draw for one sub-path's control points ``P`` (s,4,2): the
    writer's convention (each curve starts where the previous one ends)."""
    Q = P.copy()
    Q[1:, 0] = P[:-1, 3]
    if closepath:
        Q[-1, 3] = P[0, 0]
    return Q


def check_vertices(doc, anim: dict, X: np.ndarray) -> None:
    """Every frame's Lottie curves, through the layer map, equal the frame's control points
    through the document's viewport map (to 1e-6)."""
    V, W = doc.viewbox_transform, layer_map(anim)
    groups = groups_by_label(anim)
    off = doc.spline_offsets()
    checked = 0
    for ref in doc.elements:
        if ref.label not in groups:
            continue
        paths = paths_of(groups[ref.label])
        assert len(paths) == len(ref.subpaths), ref.label        # one sh per sub-path
        for j in range(len(ref.subpaths)):
            i = ref.first_spline + j
            ks = paths[f"{ref.label} sub-path {j + 1}"]["ks"]
            keys = ks["k"] if ks["a"] == 1 else [{"s": [ks["k"]]}] * len(X)
            assert len(keys) == len(X)                           # one keyframe per frame
            for f, key in enumerate(keys):
                if ks["a"] == 1:
                    assert key["t"] == f
                got = affine.apply(W, curves(key["s"][0]))
                want = affine.apply(V, expected_curves(doc, X[f, off[i]:off[i + 1]],
                                                       doc.splines[i].closepath))
                np.testing.assert_allclose(got, want, atol=1e-6, rtol=0)
                checked += 1
    assert checked > 0


# --- schema -----------------------------------------------------------------------------

@pytest.mark.parametrize("sample", ["corners", "groups", "shapes"])
def test_schema_and_vertices(sample):
    doc = load(SAMPLE_DIR / f"{sample}.svg")
    X = posed_frames(doc)
    anim = to_lottie(doc, X, 12.5, name="clip")
    assert (anim["ip"], anim["op"], anim["fr"], anim["nm"]) == (0, FRAMES, 12.5, "clip")
    assert (anim["w"], anim["h"]) == (round(doc.width), round(doc.height))
    layer = anim["layers"][0]
    assert layer["ty"] == 4 and (layer["ip"], layer["op"]) == (0, FRAMES)
    check_vertices(doc, anim, X)
    # paint order reversed: the last drawn element comes first
    drawn = [r.label for r in doc.elements if r.role == "art" and r.label in groups_by_label(anim)]
    assert [g["nm"] for g in layer["shapes"]] == drawn[::-1]


def test_every_keyframe_but_the_last_is_eased_linearly():
    doc = load(SAMPLE_DIR / "legs.svg")
    anim = to_lottie(doc, posed_frames(doc), 24)
    sh = next(iter(paths_of(anim["layers"][0]["shapes"][0]).values()))
    keys = sh["ks"]["k"]
    assert sh["ks"]["a"] == 1
    for key in keys[:-1]:
        assert key["o"] == {"x": 0.0, "y": 0.0} and key["i"] == {"x": 1.0, "y": 1.0}
    # rlottie discards the value of a last keyframe that has an easing
    assert set(keys[-1]) == {"t", "s"}


def test_unmoved_elements_are_static():
    doc = load(SAMPLE_DIR / "legs.svg")
    X = np.repeat(doc.rest_points()[None], 3, axis=0)
    first = doc.elements[0]
    s0, s1 = doc.spline_offsets()[first.first_spline], doc.spline_offsets()[first.first_spline + 1]
    X[1:, s0:s1] += 5.0                                          # only the first element moves
    anim = to_lottie(doc, X, 24)
    for g in anim["layers"][0]["shapes"]:
        moved = g["nm"] == first.label
        assert all(p["ks"]["a"] == int(moved) for p in paths_of(g).values()), g["nm"]
        st = next(it for it in g["it"] if it["ty"] == "st")
        assert st["w"]["a"] == 0                                  # a translation keeps widths
    check_vertices(doc, anim, X)


def test_an_affine_on_all_frames_gives_its_image():
    doc = load(SAMPLE_DIR / "corners.svg")
    X = posed_frames(doc, 3)
    A = affine.compose(affine.translate(7, -3), affine.compose(affine.rotate(20),
                                                                 affine.scale(1.5, 0.9)))
    Y = affine.apply(A, X)
    check_vertices(doc, to_lottie(doc, Y, 24), Y)
    # a whole drawing under one affine: strokes scale by √|det A| (scale_strokes)
    rest = np.repeat(doc.rest_points()[None], 2, axis=0)
    rest[1] = affine.apply(A, rest[1])
    anim = to_lottie(doc, rest, 24)
    st = next(it for it in groups_by_label(anim)["<path id='cross'>"]["it"] if it["ty"] == "st")
    w0, w1 = st["w"]["k"][0]["s"][0], st["w"]["k"][1]["s"][0]
    assert w0 == pytest.approx(3.0) and w1 == pytest.approx(3.0 * np.sqrt(1.5 * 0.9))
    fixed = to_lottie(doc, rest, 24, scale_strokes=False)
    st = next(it for it in groups_by_label(fixed)["<path id='cross'>"]["it"] if it["ty"] == "st")
    assert st["w"] == {"a": 0, "k": 3.0}


def test_paint_fields():
    doc = load(SAMPLE_DIR / "corners.svg")
    anim = to_lottie(doc, doc.rest_points()[None], 24)
    g = groups_by_label(anim)
    frame = {it["ty"]: it for it in g["<path id='frame'>"]["it"]}
    assert frame["fl"]["r"] == 2 and "st" not in frame                  # evenodd, no stroke
    np.testing.assert_allclose(frame["fl"]["c"]["k"], [0x26 / 255, 0x46 / 255, 0x53 / 255, 1])
    stairs = {it["ty"]: it for it in g["<path id='stairs'>"]["it"]}
    assert "fl" not in stairs and (stairs["st"]["lc"], stairs["st"]["lj"]) == (3, 1)
    cross = [it["ty"] for it in g["<path id='cross'>"]["it"]]
    assert cross == ["sh", "st", "fl", "tr"]                            # stroke over fill


def test_dash_fields():
    """Dashes, gaps and the offset (last: rlottie reads dash, gap, …, offset) in document
    units; a horizontal dashed line, where rlottie measures lengths exactly, renders as resvg
    renders it."""
    svg = (b'<svg xmlns="http://www.w3.org/2000/svg" width="300" height="100" viewBox="0 0 150 50">'
           b'<path d="M10 25 L140 25" stroke="#000" stroke-width="3" fill="none" '
           b'stroke-dasharray="9 4 2" stroke-dashoffset="3"/></svg>')
    doc = load(svg)
    anim = to_lottie(doc, doc.rest_points()[None], 24)
    st = next(it for it in anim["layers"][0]["shapes"][0]["it"] if it["ty"] == "st")
    assert [(d["n"], d["v"]["k"]) for d in st["d"]] == [
        ("d", 9.0), ("g", 4.0), ("d", 2.0), ("g", 9.0), ("d", 4.0), ("g", 2.0), ("o", 3.0)]
    assert agreement(render_lottie(anim, 0, 300, 100),
                     render_independent(svg, 300, 100)[..., :3]) > 0.995


# --- input errors -----------------------------------------------------------------------

@pytest.mark.parametrize("frames, fps, match", [
    (np.zeros((2, 3, 4, 2)), 24, r"frames must be \(F,\d+,4,2\)"),
    (np.zeros((0, 1, 4, 2)), 24, "F >= 1"),
    ("nan", 24, "NaN or infinity"),
    (None, 0, "fps must be a positive number"),
    (None, -5, "fps must be a positive number"),
    (None, float("nan"), "fps must be a positive number"),
    (None, "fast", "fps must be a positive number"),
])
def test_bad_input_is_one_clear_error(frames, fps, match):
    doc = load(SAMPLE_DIR / "legs.svg")
    if frames is None:
        frames = doc.rest_points()[None]
    elif isinstance(frames, str):
        frames = np.repeat(doc.rest_points()[None], 2, axis=0)
        frames[1, 0, 0, 0] = np.nan
    with pytest.raises(SvgError, match=match) as err:
        to_lottie(doc, frames, fps)
    assert "\n" not in str(err.value)


def test_write_lottie_is_compact_rounded_json(tmp_path):
    doc = load(SAMPLE_DIR / "legs.svg")
    X = posed_frames(doc, 3)
    out = tmp_path / "legs.json"
    write_lottie(doc, X, 30, out)
    text = out.read_text("utf-8")
    assert ": " not in text and ", " not in text and "NaN" not in text
    data = json.loads(text)
    assert data["op"] == 3 and data["fr"] == 30

    def floats(obj):
        if isinstance(obj, float):
            yield obj
        elif isinstance(obj, dict):
            for v in obj.values():
                yield from floats(v)
        elif isinstance(obj, list):
            for v in obj:
                yield from floats(v)
    assert all(round(v, 4) == v for v in floats(data))
    # the rounded file still draws what the unrounded animation draws
    w, h = data["w"], data["h"]
    assert agreement(render_lottie(data, 2, w, h),
                     render_lottie(to_lottie(doc, X, 30), 2, w, h), 8) > 0.999


# --- rendered by an independent renderer ------------------------------------------------

def _compare(doc, sample: str) -> list[float]:
    X = posed_frames(doc)
    anim = to_lottie(doc, X, 24)
    w, h = anim["w"], anim["h"]
    scores = []
    # frame 0 is the identity pose: it must draw what the rest file draws
    assert agreement(render_lottie(anim, 0, w, h),
                     render_independent(doc.source, w, h)[..., :3]) >= AGREEMENT, sample
    for f in (0, FRAMES // 2, FRAMES - 1):
        got = render_lottie(anim, f, w, h)
        want = render_independent(writer.save(doc, X[f]), w, h)[..., :3]
        scores.append(agreement(got, want))
    return scores


@pytest.mark.parametrize("sample", SAMPLES)
def test_samples_render_like_the_svg_export(sample):
    doc = load(SAMPLE_DIR / f"{sample}.svg")
    scores = _compare(doc, sample)
    assert min(scores) >= AGREEMENT, (sample, scores)


@pytest.mark.parametrize("sample", PAINT_SAMPLES)
def test_paint_samples_render_like_the_svg_export(sample):
    doc = load(SAMPLE_DIR / "paint" / f"{sample}.svg")
    scores = _compare(doc, sample)
    assert min(scores) >= AGREEMENT, (sample, scores)


def test_rlottie_stroke_quirk_is_avoided():
    """Two stroked sub-paths starting at one point (shapes.svg's arc flags) vanish in rlottie
    when they share one path: the export strokes them in groups of their own."""
    svg = (b'<svg xmlns="http://www.w3.org/2000/svg" width="120" height="100">'
           b'<path d="M20 60 A50 30 0 0 0 100 60 M20 60 A50 30 0 1 1 100 60" fill="none" '
           b'stroke="#222" stroke-width="2"/></svg>')
    doc = load(svg)
    anim = to_lottie(doc, doc.rest_points()[None], 24)
    arcs = anim["layers"][0]["shapes"][0]
    assert [it["ty"] for it in arcs["it"]] == ["gr", "gr", "tr"]
    got = render_lottie(anim, 0, 120, 100)
    want = render_independent(svg, 120, 100)[..., :3]
    assert (got.max(axis=-1) < 128).sum() > 300                       # both arcs are drawn
    # the arcs cover ~5 % of this small page, a third of it antialiased edges
    assert agreement(got, want) > 0.98
