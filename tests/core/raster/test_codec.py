"""Pictures in and out (core/raster/codec.py): formats, limits, broken files."""
from __future__ import annotations

import io

import numpy as np
import pytest

from splineskin.core import limits
from splineskin.core.errors import SvgError
from splineskin.core.raster import codec


def encoded(fmt: str, mode: str = "RGB") -> bytes:
    from PIL import Image
    im = Image.new(mode, (6, 4), (255, 0, 0) if mode == "RGB" else 1)
    buf = io.BytesIO()
    im.save(buf, fmt)
    return buf.getvalue()


@pytest.mark.parametrize("fmt", ["PNG", "JPEG", "WEBP", "GIF"])
def test_each_format_decodes_to_premultiplied_rgba(fmt):
    rgba = codec.decode(encoded(fmt), fmt)
    assert rgba.shape == (4, 6, 4) and rgba.dtype == np.float32
    assert rgba[..., 3].min() == 1.0 and rgba[..., 0].mean() > 0.9


def test_encode_writes_straight_alpha():
    P = np.zeros((1, 2, 4), np.float32)
    P[0, 0] = [0.25, 0.0, 0.0, 0.5]                 # premultiplied: straight red 0.5
    rgba = codec.decode(codec.encode(P), "x")
    assert rgba[0, 0, 3] == pytest.approx(128 / 255) and rgba[0, 1, 3] == 0.0
    assert rgba[0, 0, 0] / rgba[0, 0, 3] == pytest.approx(0.5, abs=0.01)


def test_a_broken_picture_is_one_clear_line():
    good = encoded("PNG")
    with pytest.raises(SvgError, match="not a picture that can be read") as err:
        codec.decode(good[:40], "<image id='a'>'s picture")
    assert "\n" not in str(err.value)
    with pytest.raises(SvgError, match="not a picture"):
        codec.decode(b"<svg/>", "x")


def test_a_huge_picture_is_refused_from_its_header(monkeypatch):
    monkeypatch.setattr(limits, "MAX_PICTURE_PIXELS", 20)
    with pytest.raises(SvgError, match=r"6 × 4 pixels, beyond the 20 pixel limit"):
        codec.decode(encoded("PNG"), "x")
    monkeypatch.setattr(limits, "MAX_PICTURE_BYTES", 10)
    with pytest.raises(SvgError, match="byte limit"):
        codec.decode(encoded("PNG"), "x")
