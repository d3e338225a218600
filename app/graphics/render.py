"""Exact drawing of SVG bytes for the window: resvg (through ``resvg-py``) into a QImage.

resvg is a standards renderer (it draws gradient ``href`` chains, clip paths, masks, patterns
and filters as browsers do, where QtSvg drops some); the canvas shows the settled drawing with
it, so the window matches the export. The generic font families (``sans-serif`` …) resolve to
the fonts Qt (fontconfig) picks on this system: resvg's own defaults (Arial, Times New Roman)
are often absent on Linux, and text would then vanish. ``dpi=96`` is CSS's: resvg-py's default
of 0 would turn every length in pt, mm, cm or in into 0.
"""
from __future__ import annotations

from functools import lru_cache

import resvg_py
from PySide6.QtGui import QFont, QFontInfo, QImage


@lru_cache(maxsize=1)
def generic_families() -> dict[str, str]:
    """resvg's generic-family options → installed family names (cached; UI thread)."""
    hints = {"serif_family": QFont.Serif, "sans_serif_family": QFont.SansSerif,
             "monospace_family": QFont.Monospace, "cursive_family": QFont.Cursive,
             "fantasy_family": QFont.Fantasy}
    out = {}
    for option, hint in hints.items():
        font = QFont()
        font.setStyleHint(hint)
        font.setFamily(font.defaultFamily())
        family = QFontInfo(font).family()
        if family:
            out[option] = family
    return out


def render_image(data: bytes, width: int, height: int, families: dict[str, str]) -> QImage | None:
    """SVG bytes drawn at ``width`` × ``height`` device pixels; None when resvg refuses them.
    ``families``: :func:`generic_families` (read on the UI thread). Any thread: a QImage, not
    a QPixmap, so that the exact view can render off the UI thread."""
    try:
        png = bytes(resvg_py.svg_to_bytes(svg_string=data.decode("utf-8"), width=width,
                                          height=height, dpi=96, **families))
    except (ValueError, UnicodeDecodeError):
        return None
    image = QImage()
    return image if image.loadFromData(png, "PNG") else None
