"""Pictures in and out: decode PNG, JPEG, WebP and GIF (Pillow) into premultiplied float RGBA
within the limits of :mod:`splineskin.core.limits`, and encode a warped picture as PNG.

Decoding reads the header first: a picture of more than
:data:`~splineskin.core.limits.MAX_PICTURE_PIXELS` pixels (or
:data:`~splineskin.core.limits.MAX_PICTURE_BYTES` bytes) is refused before any pixel is
decoded, with one line naming the limit. A GIF gives its first frame (SVG renderers show that
one); palette, grey and CMYK pictures become RGBA. Cost: Pillow's decode plus two passes over
the pixels; encoding uses zlib level :data:`PNG_LEVEL` (fast: a warped megapixel in ~0.1 s).
Thread: any.

Example
-------
>>> rgba = decode(encode(np.ones((2, 3, 4), np.float32)), "a picture")
>>> rgba.shape, float(rgba.min())
((2, 3, 4), 1.0)
"""
from __future__ import annotations

import io
import warnings

import numpy as np

from splineskin.core import limits
from splineskin.core.errors import SvgError

#: zlib level of the PNGs written (1–9): 3 is within ~10% of 9's size at a fraction of its time.
PNG_LEVEL = 3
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
    """PNG bytes of premultiplied RGBA (h,w,4) float in 0…1 (straight alpha in the file)."""
    from PIL import Image
    P = np.asarray(premultiplied, dtype=np.float32)
    a = P[..., 3:4]
    with np.errstate(divide="ignore", invalid="ignore"):
        rgb = np.where(a > 1e-6, P[..., :3] / np.maximum(a, 1e-6), 0.0)
    out = np.empty(P.shape, np.uint8)
    out[..., :3] = np.clip(rgb * 255.0 + 0.5, 0, 255)
    out[..., 3:] = np.clip(a * 255.0 + 0.5, 0, 255)
    buf = io.BytesIO()
    Image.fromarray(out, "RGBA").save(buf, "PNG", compress_level=PNG_LEVEL)
    return buf.getvalue()
