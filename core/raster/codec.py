"""Pictures in and out: decode PNG, JPEG, WebP and GIF (Pillow) into premultiplied float RGBA
within the limits of :mod:`splineskin.core.limits`, and encode a warped picture as PNG.

Decoding reads the header first: a picture of more than
:data:`~splineskin.core.limits.MAX_PICTURE_PIXELS` pixels (or
:data:`~splineskin.core.limits.MAX_PICTURE_BYTES` bytes) is refused before any pixel is
decoded, with one line naming the limit. A GIF gives its first frame (SVG renderers show that
one); palette, grey and CMYK pictures become RGBA. Cost: Pillow's decode plus two passes over
the pixels; encoding (:func:`encode`) takes ~0.1 s a megapixel.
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
from concurrent.futures import ThreadPoolExecutor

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
    from splineskin.core.raster.triangles import premultiply
    rgba = np.empty((h, w, 4), np.float32)
    premultiply(np.asarray(im), rgba)
    return rgba


def encode(premultiplied: np.ndarray) -> bytes:
    """PNG bytes of premultiplied RGBA (h,w,4) float in 0…1 (straight alpha in the file).

    Written here rather than by Pillow, whose per-row adaptive filter takes ~0.4 s a
    megapixel even at zlib level 1: one compiled pass un-premultiplies, rounds and filters
    every row *Up* (its difference to the row above: smooth pictures and transparent margins
    compress well), then the rows are deflated at :data:`PNG_LEVEL` in two halves on two
    threads (zlib releases the GIL; the first half ends on a sync flush, so the two raw
    streams join into one) — Pillow's level-1 size in a third of its time.
    """
    P = np.ascontiguousarray(premultiplied, dtype=np.float32)
    if P.ndim != 3 or P.shape[2] != 4 or 0 in P.shape:
        raise ValueError(f"premultiplied must be (h,w,4) with h, w ≥ 1, got {P.shape}")
    h, w = P.shape[:2]
    from splineskin.core.raster.triangles import png_rows
    body = np.empty((h, 4 * w + 1), np.uint8)
    png_rows(P, body)
    half = (h // 2) * (4 * w + 1)
    data = memoryview(body.reshape(-1))
    with ThreadPoolExecutor(max_workers=2) as pool:
        first = pool.submit(_deflate, data[:half], zlib.Z_SYNC_FLUSH)
        rest = _deflate(data[half:], zlib.Z_FINISH)
        stream = b"\x78\x01" + first.result() + rest + struct.pack(">I", zlib.adler32(data))
    return (b"\x89PNG\r\n\x1a\n" + _chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0))
            + _chunk(b"IDAT", stream) + _chunk(b"IEND", b""))


def _deflate(data, flush: int) -> bytes:
    """Raw deflate of ``data`` ending with ``flush`` (sync: more follows; finish: the end)."""
    c = zlib.compressobj(PNG_LEVEL, zlib.DEFLATED, -15)
    return c.compress(data) + c.flush(flush)


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
