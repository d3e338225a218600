"""Pictures in the Lottie export (core/anim/lottieimages.py): every ``<image>`` an image layer
moved by its best-fit affine map. Judged by rlottie (an independent Lottie renderer) against
resvg's render of the SVG and against Pillow's affine resampling of the rest picture; the
layer transforms against an independent composition of Lottie's transform chain."""
from __future__ import annotations

import base64
import io
import json
import warnings

import numpy as np
import pytest

from splineskin.core import pipeline
from splineskin.core.anim import lottiedrops, lottieimages
from splineskin.core.anim.lottie import to_lottie, write_lottie
from splineskin.core.geometry import affine
from splineskin.core.rig import Joint
from splineskin.core.svg import writer
from splineskin.core.svg.document import load
from tests.conftest import SAMPLE_DIR, render_independent
from tests.core.anim.test_lottie import agreement, posed_frames, render_lottie

#: Per-pixel tolerance inside a picture (max RGB difference of 255): rlottie samples the
#: asset nearest-neighbour, resvg and Pillow bilinearly; on the smooth test picture (at most
#: ~10 levels between neighbours) that is a few levels, a misplaced picture far more.
TOLERANCE = 24
#: Fraction of a picture's pixels that must agree.
AGREEMENT = 0.98
#: Pixels this far (px) inside a picture's mapped edge are judged (edges antialias apart).
INSET = 1.5
PIC_W, PIC_H = 96, 64


def smooth_picture(fmt: str = "PNG", w: int = PIC_W, h: int = PIC_H) -> bytes:
    """A smooth, asymmetric RGB picture (nothing repeats, so a misplacement shows)."""
    from PIL import Image
    y, x = np.mgrid[0:h, 0:w].astype(np.float64)
    rgb = np.stack([128 + 100 * np.sin(x / 11.0), 128 + 100 * np.cos(y / 9.0),
                    128 + 90 * np.sin((x + 2 * y) / 15.0)], -1)
    buf = io.BytesIO()
    Image.fromarray(rgb.clip(0, 255).astype(np.uint8)).save(buf, fmt)
    return buf.getvalue()


def data_uri(data: bytes, mime: str = "image/png") -> str:
    return f"data:{mime};base64," + base64.b64encode(data).decode("ascii")


URI = data_uri(smooth_picture())


def page(body: str, w: int = 240, h: int = 180) -> bytes:
    """An SVG page with ``body`` and one small path (a drawing needs something to deform)."""
    return (f'<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink"'
            f' width="{w}" height="{h}"><path d="M1 1h4v4z" fill="#000"/>{body}</svg>').encode()


def at(prop: dict, f: int) -> np.ndarray:
    """A Lottie property's value at frame ``f`` (static, or the keyframe at ``t == f``)."""
    if prop["a"] == 0:
        return np.atleast_1d(np.asarray(prop["k"], dtype=np.float64))
    return np.asarray(next(k["s"] for k in prop["k"] if k["t"] == f), dtype=np.float64)


def lottie_matrix(ks: dict, f: int) -> np.ndarray:
    """translate(p)·rotate(r)·scale(s)·translate(−a) of a layer's ``ks`` at frame ``f``
    (written here from the Lottie schema, independently of the export)."""
    r = np.radians(at(ks["r"], f)[0])
    sx, sy = at(ks["s"], f)[:2] / 100.0
    (px, py), (ax, ay) = at(ks["p"], f)[:2], at(ks["a"], f)[:2]
    lin = np.array([[np.cos(r), -np.sin(r)], [np.sin(r), np.cos(r)]]) @ np.diag([sx, sy])
    return np.concatenate([lin, (np.array([px, py]) - lin @ [ax, ay])[:, None]], axis=1)


def world(anim: dict, layer: dict, f: int) -> np.ndarray:
    """A layer's matrix at frame ``f`` through its parent chain."""
    by_ind = {la["ind"]: la for la in anim["layers"]}
    M = lottie_matrix(layer["ks"], f)
    while "parent" in layer:
        layer = by_ind[layer["parent"]]
        M = affine.compose(lottie_matrix(layer["ks"], f), M)
    return M


def image_layers(anim: dict) -> list[dict]:
    return [la for la in anim["layers"] if la["ty"] == 2]


def inside(M: np.ndarray, w: int, h: int, size: tuple[int, int], inset: float = INSET):
    """(h,w) bool: output pixels whose centres map (by M⁻¹) into the ``w`` × ``h`` asset, at
    least ``inset`` output px from its edge (M: asset px → output px)."""
    yy, xx = np.mgrid[0:size[1], 0:size[0]] + 0.5
    q = affine.apply(affine.invert(M), np.stack([xx, yy], -1).reshape(-1, 2)).reshape(yy.shape + (2,))
    margin = inset / np.linalg.svd(M[:, :2], compute_uv=False).min()
    return ((q[..., 0] > margin) & (q[..., 0] < w - margin) & (q[..., 1] > margin)
            & (q[..., 1] < h - margin))


def pillow_affine(png: bytes, M: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """Pillow's bilinear resampling of the picture by M (asset px → output px), on white."""
    from PIL import Image
    inv = affine.invert(M)
    im = Image.open(io.BytesIO(png)).convert("RGB")
    out = im.transform(size, Image.AFFINE, tuple(inv.ravel()), Image.BILINEAR,
                       fillcolor=(255, 255, 255))
    return np.asarray(out).astype(np.int16)


def resvg(data: bytes, w: int, h: int) -> np.ndarray:
    return render_independent(data, w, h)[..., :3].astype(np.int16)


# --- the transform ----------------------------------------------------------------------

def test_layer_transforms_compose_to_every_frame_exactly():
    """Any 2×3 map — rotation, non-uniform scale, shear, mirror — is the layer's matrix
    (through its parent null when it shears) in every frame."""
    rng = np.random.default_rng(28)
    W = np.concatenate([rng.normal(size=(40, 2, 2)) * 3, rng.normal(size=(40, 2, 1)) * 50], 2)
    W[:5] = [affine.compose(affine.translate(4 * f, 2), affine.rotate(70 * f)) for f in range(5)]
    W[5] = affine.compose(affine.scale(-2, 1), affine.skew_x(35))
    ks, null = lottieimages.layer_transforms(W)
    assert null is not None                                      # some frames shear
    anim = {"layers": [{"ind": 1, "ks": ks, "parent": 2}, {"ind": 2, "ks": null}]}
    for f in range(len(W)):
        np.testing.assert_allclose(world(anim, anim["layers"][0], f), W[f], atol=1e-9)


def test_a_map_without_shear_is_one_layer_whose_rotation_never_spins_back():
    W = np.array([affine.compose(affine.rotate(50 * f), affine.scale(2, 1 - 2 * (f == 3)))
                  for f in range(9)])                            # 0° → 400°, frame 3 mirrored
    ks, null = lottieimages.layer_transforms(W, 0.5)
    assert null is None and ks["o"] == {"a": 0, "k": 50.0}
    r = [k["s"][0] for k in ks["r"]["k"]]
    assert np.all(np.abs(np.diff(r)) < 180), r                   # unwrapped: no jump of 360°
    for f in range(len(W)):
        np.testing.assert_allclose(lottie_matrix(ks, f), W[f], atol=1e-9)


def test_a_collapsed_frame_hides_the_picture():
    W = np.array([affine.IDENTITY, affine.scale(0, 1), affine.scale(2, 2)])
    ks, _ = lottieimages.layer_transforms(W)
    assert [k["s"][0] for k in ks["o"]["k"]] == [100.0, 0.0, 100.0]
    assert np.isfinite(np.concatenate([k["s"] for k in ks["s"]["k"]])).all()


# --- rendered ---------------------------------------------------------------------------

def test_at_rest_the_picture_renders_as_resvg_renders_the_svg():
    """Identity pose, a rotated and scaled CTM, opacity in the element and its group."""
    svg = page(f'<g opacity="0.8" transform="translate(120 20) rotate(30) scale(1.2 0.9)">'
               f'<image x="4" y="6" width="96" height="64" opacity="0.75" xlink:href="{URI}"/></g>')
    doc = load(svg)
    anim = to_lottie(doc, doc.rest_points()[None], 24)
    (layer,) = image_layers(anim)
    assert layer["ks"]["o"] == {"a": 0, "k": pytest.approx(60.0)}
    assert anim["assets"][0]["p"] == URI and anim["assets"][0]["e"] == 1   # the bytes as they are
    area = inside(world(anim, layer, 0), PIC_W, PIC_H, (240, 180))
    assert area.sum() > 4000
    got, want = render_lottie(anim, 0, 240, 180), resvg(svg, 240, 180)
    assert agreement(got[area], want[area], TOLERANCE) >= AGREEMENT
    assert agreement(got, want, TOLERANCE) >= 0.99                # and the whole page


@pytest.mark.parametrize("A", [
    affine.compose(affine.translate(30, -10), affine.compose(affine.rotate(25, 100, 80),
                                                               affine.scale(1.3, 0.8))),
    affine.compose(affine.translate(-20, 5), affine.compose(affine.skew_x(25), affine.rotate(-10))),
    affine.compose(affine.translate(230, 0), affine.scale(-1, 1.1)),         # a mirror
], ids=["rotate-scale", "shear", "mirror"])
def test_one_affine_on_every_handle_moves_the_picture_by_it(A):
    svg = page(f'<image x="40" y="50" width="96" height="64" xlink:href="{URI}"/>'
               f'<rect x="60" y="20" width="30" height="20" fill="#236"/>')
    doc = load(svg)
    H = np.array([[40.0, 50.0], [140.0, 60.0], [90.0, 110.0]])
    # joints that keep no angle (C0, free), so that every curve can follow a shear exactly
    # (tests/core/test_pipeline.py: only similarities keep C1 / G1 joints)
    joints = {(i, j): Joint("C0" if jt.kind != "free" else "free")
              for i, js in enumerate(pipeline.build(doc, H, weights="shepard").joints)
              for j, jt in enumerate(js)}
    deformer = pipeline.build(doc, H, weights="shepard", joint_overrides=joints)
    X = np.array([deformer.solve(np.repeat(T[None], 3, axis=0)) for T in (affine.IDENTITY, A)])
    anim = to_lottie(doc, X, 24)
    (layer,) = image_layers(anim)
    P = affine.matrix(1.0, 0.0, 0.0, 1.0, 40.0, 50.0)       # asset px → page (96×64 at 40,50)
    M = world(anim, layer, 1)
    np.testing.assert_allclose(M, affine.compose(A, P), atol=1e-6)
    got = render_lottie(anim, 1, 240, 180)
    want = pillow_affine(smooth_picture(), M, (240, 180))
    area = inside(M, PIC_W, PIC_H, (240, 180))
    assert area.sum() > 3000
    assert agreement(got[area], want[area], TOLERANCE) >= AGREEMENT
    np.testing.assert_allclose(world(anim, layer, 0), P, atol=1e-9)


def test_paint_order_holds_among_the_shapes():
    """A shape under the picture stays under it, one over it stays over it, at rest and posed."""
    svg = page(f'<rect x="10" y="10" width="150" height="120" fill="#00f"/>'
               f'<image x="30" y="30" width="96" height="64" xlink:href="{URI}"/>'
               f'<rect x="60" y="50" width="30" height="30" fill="#f00"/>')
    doc = load(svg)
    X = posed_frames(doc, 3)
    anim = to_lottie(doc, X, 24)
    drawn = [la for la in anim["layers"] if la["ty"] != 3]          # (3: a shear's null)
    assert [la["ty"] for la in drawn] == [4, 2, 4]                    # first on top
    top, picture, bottom = ([g["nm"] for g in la.get("shapes", [la])] for la in drawn)
    assert top == ["<rect> (drawable element #3)"] and picture == ["<image> (drawable element #4)"]
    assert bottom == ["<rect> (drawable element #2)", "<path> (drawable element #1)"]
    rest = render_lottie(anim, 0, 240, 180)
    assert tuple(rest[65, 75]) == (255, 0, 0)                       # the red square on top
    from PIL import Image
    asset = np.asarray(Image.open(io.BytesIO(smooth_picture())).convert("RGB")).astype(np.int16)
    assert np.abs(rest[40, 110] - asset[10, 80]).max() <= TOLERANCE  # the picture over blue
    assert tuple(rest[120, 20]) == (0, 0, 255)                      # blue around it
    for f in range(3):
        got = render_lottie(anim, f, 240, 180)
        want = resvg(writer.save(doc, X[f]), 240, 180)              # the picture's affine map
        assert agreement(got, want, TOLERANCE) >= 0.98, f


@pytest.mark.parametrize("par", ["xMidYMid slice", "xMinYMax slice", "xMaxYMin meet", "none"])
def test_preserve_aspect_ratio(par):
    """slice crops (a mask on the layer), meet and none show all of it; at rest and posed the
    render is resvg's of the SVG whose picture has the same affine map."""
    svg = page(f'<image x="30" y="20" width="70" height="130" preserveAspectRatio="{par}" '
               f'xlink:href="{URI}"/><image x="120" y="40" width="110" height="50" '
               f'preserveAspectRatio="{par}" xlink:href="{URI}"/>')
    doc = load(svg)
    X = posed_frames(doc, 3)
    anim = to_lottie(doc, X, 24)
    layers = image_layers(anim)
    assert len(layers) == 2 and len(anim["assets"]) == 1              # one asset, used twice
    assert all(("masksProperties" in la) == ("slice" in par) for la in layers)
    for f in range(3):
        got = render_lottie(anim, f, 240, 180)
        want = resvg(writer.save(doc, X[f]) if f else svg, 240, 180)
        assert agreement(got, want, TOLERANCE) >= 0.98, (par, f)


def test_a_webp_picture_is_embedded_as_png_and_renders():
    webp = data_uri(smooth_picture("WEBP"), "image/webp")
    svg = page(f'<image x="20" y="30" width="96" height="64" xlink:href="{webp}"/>')
    doc = load(svg)
    anim = to_lottie(doc, doc.rest_points()[None], 24)
    assert anim["assets"][0]["p"].startswith("data:image/png;base64,")
    assert agreement(render_lottie(anim, 0, 240, 180), resvg(svg, 240, 180), TOLERANCE) >= 0.99


def test_a_linked_picture_beside_the_svg_is_embedded(tmp_path):
    png = smooth_picture()
    (tmp_path / "pic.png").write_bytes(png)
    (tmp_path / "d.svg").write_bytes(page('<image x="20" y="30" width="96" height="64" '
                                          'xlink:href="pic.png"/>'))
    doc = load(tmp_path / "d.svg")
    anim = to_lottie(doc, doc.rest_points()[None], 24)
    assert anim["assets"][0]["p"] == data_uri(png)


@pytest.mark.parametrize("href, why", [
    ("missing.png", "not found"), ("https://example.com/p.png", "not fetched"),
    ("/etc/p.png", "outside the SVG's folder"), ("../p.png", "outside the SVG's folder"),
    ("data:image/png;base64,iVBORw0KGgoAAAANSUhEUgAA", "not a picture that can be read"),
])
def test_a_picture_that_cannot_be_read_is_left_out_with_one_line(tmp_path, href, why):
    (tmp_path / "d.svg").write_bytes(page(
        f'<image id="pic" x="20" y="30" width="96" height="64" xlink:href="{href}"/>'
        f'<image x="120" y="30" width="96" height="64" xlink:href="{URI}"/>'))
    doc = load(tmp_path / "d.svg")
    X = np.repeat(doc.rest_points()[None], 2, axis=0)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        write_lottie(doc, X, 12, tmp_path / "d.json")
    lines = [str(w.message) for w in caught if issubclass(w.category, lottiedrops.LottieDropWarning)]
    assert len(lines) == 1 and "\n" not in lines[0], lines
    assert lines[0].startswith("the Lottie export leaves out a picture it cannot read: "
                               "<image id='pic'>") and why in lines[0], lines
    anim = json.loads((tmp_path / "d.json").read_text())
    assert [la["nm"] for la in image_layers(anim)] == ["<image> (drawable element #3)"]
    assert [la["ty"] for la in anim["layers"]] == [2, 4]              # the rest is drawn


def test_the_picture_sample_animates_with_its_affine_map(tmp_path, capsys):
    """``splineskin animate picture.svg --rig picture.skin.json -o x.json``: no picture is
    left out, and rlottie's frames draw what resvg draws for the SVG export of each frame
    (its picture placed by the same affine map)."""
    from splineskin.core.cli.main import main

    out = tmp_path / "x.json"
    rc = main(["animate", str(SAMPLE_DIR / "picture.svg"), "--rig",
               str(SAMPLE_DIR / "picture.skin.json"), "-o", str(out)])
    err = capsys.readouterr().err
    assert rc == 0 and "leaves out" not in err, err
    anim = json.loads(out.read_text())
    (layer,) = image_layers(anim)
    assert layer["ks"]["r"]["a"] == 1                                  # it moves
    doc = load(SAMPLE_DIR / "picture.svg")
    X = posed_frames(doc)
    anim = to_lottie(doc, X, 24)
    w, h = anim["w"], anim["h"]
    for f in range(len(X)):
        got = render_lottie(anim, f, w, h)
        assert agreement(got, resvg(writer.save(doc, X[f]), w, h), TOLERANCE) >= 0.97, f


def test_a_cloned_picture_is_drawn_where_its_use_is():
    """``<use>`` of a picture in ``<defs>``: drawn at each ``<use>`` (offset, opacity), in the
    ``<use>``'s place in paint order; the picture in ``<defs>`` itself is not drawn."""
    svg = page(f'<defs><image id="p" x="0" y="0" width="96" height="64" xlink:href="{URI}"/>'
               f'</defs><use href="#p" x="10" y="10"/><rect x="50" y="40" width="40" '
               f'height="40" fill="#f00"/><use href="#p" x="100" y="80" opacity="0.5"/>')
    doc = load(svg)
    anim = to_lottie(doc, doc.rest_points()[None], 24)
    assert [la["ty"] for la in anim["layers"]] == [2, 4, 2, 4]
    assert [la["ks"]["o"]["k"] for la in image_layers(anim)] == [50.0, 100.0]
    assert agreement(render_lottie(anim, 0, 240, 180), resvg(svg, 240, 180), TOLERANCE) >= 0.99
