"""Lottie image layers: each ``<image>`` of the drawing as an image layer (``ty: 2``) that moves
with its best-fit affine map, frame by frame (issue 28).

A Lottie image layer draws its asset at its pixel size through the layer's transform, so the
whole placement is folded into one matrix per frame,

    W_f = V · C · L_f · P                                   (2,3), asset pixels → page

``P`` the picture's placement in its box (``preserveAspectRatio``: meet, slice, none —
:func:`splineskin.core.svg.picture.placement`), ``C`` the element's CTM, ``L_f`` the frame's
best-fit local map of its proxy box (:class:`~splineskin.core.anim.lottiepaint.FrameMaps`,
the map the animated SVG export gives the picture's ``transform``), ``V`` the page's viewport
map. A picture does not bend in Lottie: it is the affine image of the rest picture, as in the
animated SVG export (frames and movies warp it, :mod:`splineskin.core.svg.picture`).

**Transform.** Lottie's layer transform is ``translate(p)·rotate(r)·skew(sk, sa)·scale(s)·
translate(−a)``, but rlottie leaves skew out: its parser reads ``a p r s o`` and skips ``sk``
and ``sa`` (Samsung/rlottie ``src/lottie/lottieparser.cpp``, ``parseTransformObject``; its
``Transform::Data::matrix`` is translate·rotate·scale·translate(−a)). So no skew is written;
each frame's linear part is split exactly as ``R(θ)·skewX(κ)·S(sx, sy)``
(:func:`splineskin.core.geometry.affine.decompose`; ``sy < 0`` a mirror) and, when some frame
shears, the shear ``skewX(κ) = R(φ)·D(d₁, d₂)·R(ψ)`` (its singular value decomposition with
``φ = ½·atan2(2, κ)``, continuous in κ) goes to a parent null layer (``ty: 3``): the null is
``translate(t)·rotate(θ+φ)·scale(d₁, d₂)``, the image layer ``rotate(ψ)·scale(sx, sy)``, and
parent · child = ``W_f`` exactly — in every player that has parenting. Rotations are
unwrapped across frames, so the linear keyframes between frames never spin back; a property
is animated only where it changes (:func:`~splineskin.core.anim.lottievalues.animated`).

**Crop.** ``slice`` shows part of the picture: a Lottie mask (``masksProperties``, mode add)
on the image layer, the crop rectangle in asset pixels (fractional edges exact), so the asset
stays the source's own bytes. rlottie draws masks on image layers (the tests check).

**Asset.** The picture's bytes as a data URI (``e: 1``): PNG and JPEG (grey or RGB) as they
are; other pictures (WebP, GIF, CMYK JPEG: rlottie's decoder, stb_image, reads none of them)
re-encoded as PNG. One asset per distinct picture. Sources as the SVG exports read them
(:func:`~splineskin.core.svg.picture.picture_bytes`: data URIs, files beside the SVG, never
the network; :mod:`splineskin.core.limits`); a picture that cannot be read is left out, with
one :class:`~splineskin.core.anim.lottiedrops.LottieDropWarning` line.

Opacity: the element's ``opacity`` × its ancestors' on the layer (``ks.o``); a frame whose
map collapses the picture (singular) shows it at opacity 0. Not drawn: the image's own clip
path, mask or filter (announced by :mod:`~splineskin.core.anim.lottiedrops`).

Cost: one decode of each picture (to check it can be read) and one small affine fit per frame;
the JSON holds each picture once, base64 (4/3 of its bytes). Pure but for the warning.
"""
from __future__ import annotations

import base64
import hashlib
import io
import warnings

import numpy as np

from splineskin.core.errors import SvgError
from splineskin.core.geometry import affine
from splineskin.core.raster import codec
from splineskin.core.svg import picture
from splineskin.core.svg.document import Document, ElementRef
from splineskin.core.anim.lottiedrops import LottieDropWarning
from splineskin.core.anim.lottiepaint import FrameMaps
from splineskin.core.anim.lottievalues import animated, static

#: Below this |κ| (tan of the skew angle) in every frame a picture does not shear: its layer
#: has no parent null (a fit's rounding leaves ~1e-16).
SHEAR_EPS = 1e-9
#: A frame whose map has |det| below this (page px² per asset px²) collapses the picture.
SINGULAR = 1e-12


def is_image(doc: Document, ref: ElementRef) -> bool:
    """Whether ``ref`` is the proxy box of an ``<image>`` (drawn as an image layer)."""
    if ref.role != "proxy" or not 0 <= ref.owner < len(doc.owners):
        return False
    return doc.owners[ref.owner].node.tag.rsplit("}", 1)[-1] == "image"


class Assets:
    """The animation's ``assets``: one per distinct picture, in order of first use."""

    def __init__(self):
        self.items: list[dict] = []
        self._ids: dict[str, str] = {}

    def add(self, data: bytes, mime: str, width: int, height: int) -> str:
        """The id of the asset holding ``data`` (added when new)."""
        digest = hashlib.sha256(data).hexdigest()
        if digest not in self._ids:
            self._ids[digest] = f"image_{len(self.items)}"
            uri = f"data:{mime};base64," + base64.b64encode(data).decode("ascii")
            self.items.append({"id": self._ids[digest], "w": width, "h": height, "u": "",
                               "p": uri, "e": 1})
        return self._ids[digest]


def read_picture(href: str, base, label: str) -> tuple[bytes, str, int, int]:
    """(bytes, MIME type, width, height) of the asset for picture ``href``: its own bytes for
    PNG and grey / RGB JPEG, else a PNG of it. Raises SvgError (one line) when it cannot be
    read (:func:`~splineskin.core.svg.picture.picture_bytes`, :func:`~.codec.decode`)."""
    data = picture.picture_bytes(href, base, label)
    rgba = codec.decode(data, f"{label}'s picture")
    h, w = rgba.shape[:2]
    if data[:8] == b"\x89PNG\r\n\x1a\n":
        return data, "image/png", w, h
    if data[:3] == b"\xff\xd8\xff" and _jpeg_mode(data) in ("L", "RGB"):
        return data, "image/jpeg", w, h
    return codec.encode(rgba), "image/png", w, h


def _jpeg_mode(data: bytes) -> str:
    from PIL import Image
    with Image.open(io.BytesIO(data)) as im:
        return im.mode


def image_layers(doc: Document, ref: ElementRef, per: list[np.ndarray], alpha: float,
                 assets: Assets, ind: int) -> list[dict]:
    """The layers drawing image proxy ``ref`` — the image layer, then its parent null when it
    shears (``ind``, ``ind + 1``) — or [] when it draws nothing (with a warning when its
    picture cannot be read). ``per``: its proxy splines' frames, (F,s,4,2) each."""
    owner = doc.owners[ref.owner]
    href = picture.href_of(owner.node)
    if not href or owner.box is None or affine.is_singular(ref.ctm) or alpha <= 0:
        return []
    base = doc.path.parent if doc.path is not None else None
    try:
        data, mime, iw, ih = read_picture(href, base, ref.label)
    except SvgError as err:
        warnings.warn(LottieDropWarning(f"the Lottie export leaves out a picture it cannot "
                                        f"read: {err}"), stacklevel=3)
        return []
    P, crop = picture.placement(owner.box, iw, ih, owner.node.get("preserveAspectRatio"))
    if not (crop[2] > crop[0] and crop[3] > crop[1]):
        return []                                   # its box shows none of it
    maps = FrameMaps(doc, ref, per)
    Ls = maps.local() if maps.moving() else np.repeat(affine.IDENTITY[None], len(per[0]), 0)
    W = np.array([affine.compose(doc.viewbox_transform,
                                 affine.compose(ref.ctm, affine.compose(L, P))) for L in Ls])
    ks, parent = layer_transforms(W, alpha)
    F = len(W)
    layer = {"ddd": 0, "ind": ind, "ty": 2, "nm": ref.label, "refId": assets.add(data, mime, iw, ih),
             "sr": 1, "ks": ks, "ao": 0, "ip": 0, "op": F, "st": 0, "bm": 0}
    if not (crop[0] <= 0 and crop[1] <= 0 and crop[2] >= iw and crop[3] >= ih):
        layer["hasMask"] = True
        layer["masksProperties"] = [crop_mask(crop)]
    if parent is None:
        return [layer]
    layer["parent"] = ind + 1
    null = {"ddd": 0, "ind": ind + 1, "ty": 3, "nm": f"{ref.label} shear", "sr": 1, "ks": parent,
            "ao": 0, "ip": 0, "op": F, "st": 0, "bm": 0}
    return [layer, null]


def crop_mask(crop: np.ndarray) -> dict:
    """An additive mask of the rectangle ``crop`` (u0 v0 u1 v1, asset pixels)."""
    u0, v0, u1, v1 = (float(c) for c in crop)
    rect = {"c": True, "v": [[u0, v0], [u1, v0], [u1, v1], [u0, v1]],
            "i": [[0.0, 0.0]] * 4, "o": [[0.0, 0.0]] * 4}
    return {"nm": "preserveAspectRatio slice", "mode": "a", "inv": False,
            "pt": {"a": 0, "k": rect}, "o": static(100.0), "x": static(0.0)}


def layer_transforms(W: np.ndarray, alpha: float = 1.0) -> tuple[dict, dict | None]:
    """(the image layer's ``ks``, its parent null's ``ks`` or None) whose product is ``W``
    (F,2,3) in every frame (module docstring, "Transform"); opacity ``alpha`` (0 in frames
    where ``W`` is singular, whose transform holds the nearest regular frame's)."""
    W = np.array(W, dtype=np.float64)
    singular = np.abs(W[:, 0, 0] * W[:, 1, 1] - W[:, 0, 1] * W[:, 1, 0]) < SINGULAR
    if singular.all():
        W[:] = affine.IDENTITY
    elif singular.any():
        good = np.flatnonzero(~singular)
        near = good[np.abs(np.arange(len(W))[:, None] - good[None]).argmin(axis=1)]
        W[:, :, :2] = W[near, :, :2]
    theta, sx, sy, kappa = affine.decompose(W)
    opacity = animated(np.where(singular, 0.0, 100.0 * alpha))
    zero = static([0.0, 0.0])
    if np.all(np.abs(kappa) <= SHEAR_EPS):
        return ({"a": zero, "p": animated(W[:, :, 2]), "r": animated(np.degrees(np.unwrap(theta))),
                 "s": animated(100.0 * np.stack([sx, sy], 1)), "o": opacity}, None)
    phi, d, psi = shear_parts(kappa)
    child = {"a": zero, "p": zero, "r": animated(np.degrees(np.unwrap(psi))),
             "s": animated(100.0 * np.stack([sx, sy], 1)), "o": opacity}
    null = {"a": zero, "p": animated(W[:, :, 2]), "r": animated(np.degrees(np.unwrap(theta + phi))),
            "s": animated(100.0 * d), "o": static(100.0)}
    return child, null


def shear_parts(kappa: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(φ (F,), d (F,2), ψ (F,)) with ``[[1, κ], [0, 1]] = R(φ)·diag(d)·R(ψ)`` (radians).

    φ = ½·atan2(2, κ) points along an eigenvector of ``H·Hᵀ``, continuous in κ (45° at κ = 0,
    where H = R(45°)·I·R(−45°)); d are the lengths of ``Hᵀ`` applied to the two eigenvectors,
    and ``R(ψ) = diag(d)⁻¹·R(−φ)·H`` is a rotation (det H = 1 > 0)."""
    k = np.asarray(kappa, dtype=np.float64)
    phi = 0.5 * np.arctan2(2.0, k)
    c, s = np.cos(phi), np.sin(phi)
    row1 = np.stack([c, k * c + s], 1)                  # Hᵀ·(c, s)
    row2 = np.stack([-s, c - k * s], 1)                 # Hᵀ·(−s, c)
    d = np.stack([np.linalg.norm(row1, axis=1), np.linalg.norm(row2, axis=1)], 1)
    psi = np.arctan2(row2[:, 0] / d[:, 1], row1[:, 0] / d[:, 0])
    return phi, d, psi
