"""Shared test fixtures: offscreen Qt, the paper's test cases, sample drawings, rasterising."""
from __future__ import annotations

import os

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
# as core/__init__.py: threaded OpenBLAS makes the solver's many tiny LAPACK calls crawl
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import pytest  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]          # /work/main
PAPER_DIR = ROOT.parent / "shared" / "paper"        # ../shared/paper (absent in a user's clone)
SAMPLE_DIR = ROOT / "sample_svgs"


@pytest.fixture(scope="session")
def paper_dir() -> Path:
    """The paper's test cases; tests using this skip when ../shared/paper is absent."""
    if not PAPER_DIR.is_dir():
        pytest.skip(f"the paper's test cases are not available ({PAPER_DIR} is absent)")
    return PAPER_DIR


@pytest.fixture(scope="session")
def sample_dir() -> Path:
    return SAMPLE_DIR


def render_svg(data: bytes, size: int = 256) -> np.ndarray:
    """Rasterise SVG bytes with QtSvg into a size×size ARGB image → (size,size,4) uint8.

    The drawing is fitted keeping its aspect ratio on a white background. Needs a
    QGuiApplication (the ``qapp`` fixture of pytest-qt).
    """
    from PySide6.QtCore import QByteArray, Qt
    from PySide6.QtGui import QColor, QImage, QPainter
    from PySide6.QtSvg import QSvgRenderer

    renderer = QSvgRenderer(QByteArray(data))
    assert renderer.isValid(), "QtSvg could not parse the document"
    renderer.setAspectRatioMode(Qt.AspectRatioMode.KeepAspectRatio)
    image = QImage(size, size, QImage.Format.Format_ARGB32)
    image.fill(QColor("white"))
    painter = QPainter(image)
    renderer.render(painter)
    painter.end()
    buf = np.frombuffer(image.constBits(), dtype=np.uint8)
    return buf.reshape(size, image.bytesPerLine() // 4, 4)[:, :size].copy()


@pytest.fixture
def render(qapp):
    """``render(svg_bytes, size=256) -> (size,size,4) uint8`` with QtSvg (offscreen)."""
    return render_svg


def render_independent(data: bytes, width: int = 200, height: int | None = None,
                       **options) -> np.ndarray:
    """Rasterise SVG bytes with resvg (an independent renderer: never the code under test) on
    white → (h,w,4) uint8 RGBA; ``width`` (and ``height``) in pixels; ``options`` go to
    ``resvg_py.svg_to_bytes`` (font families). ``dpi=96``: resvg-py's default of 0 turns every
    length in pt, mm, cm or in into 0 (a stroke of "2pt" vanishes, a root size "72pt" fails)."""
    import io

    import resvg_py
    from PIL import Image

    png = resvg_py.svg_to_bytes(svg_string=data.decode("utf-8"), width=width, height=height,
                                background="#ffffff", dpi=96, **options)
    return np.asarray(Image.open(io.BytesIO(bytes(png))).convert("RGBA"))


def pixel_agreement(a: np.ndarray, b: np.ndarray, tolerance: int = 24) -> float:
    """Fraction of pixels whose RGB channels all differ by at most ``tolerance`` (of 255)."""
    assert a.shape == b.shape, (a.shape, b.shape)
    diff = np.abs(a[..., :3].astype(np.int16) - b[..., :3].astype(np.int16)).max(axis=-1)
    return float((diff <= tolerance).mean())
