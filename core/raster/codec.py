"""Pictures in and out: decode PNG, JPEG, WebP and GIF (Pillow) into premultiplied float RGBA
within the limits of :mod:`splineskin.core.limits`, and encode a warped picture as PNG.

Decoding reads the header first: a picture of more than
:data:`~splineskin.core.limits.MAX_PICTURE_PIXELS` pixels (or
:data:`~splineskin.core.limits.MAX_PICTURE_BYTES` bytes) is refused before any pixel is
decoded, with one line naming the limit. A GIF gives its first frame (SVG renderers show that
one); palette, grey and CMYK pictures become RGBA. Cost: Pillow's decode plus two passes over
the pixels; encoding (:func:`encode`) takes ~0.15 s a megapixel.
Thread: any.

Example
-------
>>> rgba = decode(encode(np.ones((2, 3, 4), np.float32)), "a picture")
>>> rgba.shape, float(rgba.min())
((2, 3, 4), 1.0)
"""
from __future__ import annotations

import io
import struct
import warnings
import zlib

import numpy as np

from splineskin.core import limits
from splineskin.core.errors import SvgError

#: zlib level of the PNGs written (1–9): level 6 makes noisy pictures ~10% smaller in 2–3×
#: the time, and the warp of a megapixel has 0.5 s in all.
PNG_LEVEL = 1
#: What Pillow reads (SVG 2 asks for PNG, JPEG and SVG; browsers and resvg add WebP and GIF).
FORMATS = ("PNG", "JPEG", "WEBP", "GIF")


def decode(data: bytes, what: str) -> np.ndarray:
    """The picture in ``data`` as premultiplied RGBA (h,w,4) float32 in 0…1.

    ``what`` names it in errors. Raises SvgError: over a limit, not a picture Pillow reads in
    :data:`FORMATS`, or broken (truncated, bad checksum).
    """
    from PIL import Image
    if len(data) > limits.MAX_PICTURE_BYTES:
        raise SvgError(f"{what} is {len(data)} bytes, over the {limits.MAX_PICTURE_BYTES} byte "
                       "limit of a picture to warp")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            im = Image.open(io.BytesIO(data), formats=FORMATS)
            w, h = im.size
            if w * h > limits.MAX_PICTURE_PIXELS or w < 1 or h < 1:
                raise SvgError(f"{what} is {w} × {h} pixels, beyond the "
                               f"{limits.MAX_PICTURE_PIXELS} pixel limit of a picture to warp")
            im.seek(0)
            im.load()
            im = im.convert("RGBA")
    except SvgError:
        raise
    except (OSError, ValueError, SyntaxError, Image.DecompressionBombError) as err:
        raise SvgError(f"{what} is not a picture that can be read ({err})") from None
    rgba = np.asarray(im, dtype=np.float32) / np.float32(255.0)
    rgba[..., :3] *= rgba[..., 3:4]
    return rgba


def encode(premultiplied: np.ndarray) -> bytes:
    """PNG bytes of premultiplied RGBA (h,w,4) float in 0…1 (straight alpha in the file).

    Written here rather than by Pillow, whose per-row adaptive filter takes ~0.4 s a
    megapixel even at zlib level 1: every row is filtered *Up* (its difference to the row
    above: smooth pictures and transparent margins compress well) and deflated at
    :data:`PNG_LEVEL` — the same size as Pillow's level 1 in half the time.
    """
    P = np.asarray(premultiplied, dtype=np.float32)
    if P.ndim != 3 or P.shape[2] != 4 or 0 in P.shape:
        raise ValueError(f"premultiplied must be (h,w,4) with h, w ≥ 1, got {P.shape}")
    h, w = P.shape[:2]
    a = P[..., 3:4]
    rgb = P[..., :3] / np.maximum(a, np.float32(1e-6))
    out = np.empty((h, w, 4), np.uint8)
    out[..., :3] = np.clip(rgb * 255.0 + 0.5, 0, 255)
    out[..., 3:] = np.clip(a * 255.0 + 0.5, 0, 255)
    out[out[..., 3] == 0] = 0
    rows = out.reshape(h, 4 * w)
    body = np.empty((h, 4 * w + 1), np.uint8)
    body[:, 0] = 2                                        # filter type Up
    body[0, 1:] = rows[0]
    np.subtract(rows[1:], rows[:-1], out=body[1:, 1:])    # uint8: modulo 256, as PNG wants
    return (b"\x89PNG\r\n\x1a\n" + _chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0))
            + _chunk(b"IDAT", zlib.compress(body.tobytes(), PNG_LEVEL)) + _chunk(b"IEND", b""))


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
