"""Pictures follow a drag live (app/drag/pictures.py): a textured mesh through the same LBS field
the export warps them with, in paint order, never drawn from a rigid drag cluster; judged
against resvg's render of the export (an independent renderer)."""
from __future__ import annotations

import base64
import io
from pathlib import Path

import numpy as np
import pytest
from scipy import ndimage

from splineskin.core.errors import SplineSkinWarning

SAMPLES = Path(__file__).resolve().parents[2] / "sample_svgs"


def smooth_png(w: int = 160, h: int = 120, seed: int = 4) -> bytes:
    from PIL import Image
    rng = np.random.default_rng(seed)
    rgb = np.stack([ndimage.zoom(rng.random((h // 16 + 2, w // 16 + 2)), 16, order=3)[:h, :w]
                    for _ in range(3)], axis=-1)
    buf = io.BytesIO()
    Image.fromarray(np.clip(rgb * 255, 0, 255).astype(np.uint8)).save(buf, "PNG")
    return buf.getvalue()


def picture_only(tmp_path, extra: str = "") -> Path:
    """A page with one smooth picture alone (and ``extra`` markup after it): a picture is a
    drawing to deform by itself, as a photo in Puppet Warp."""
    uri = "data:image/png;base64," + base64.b64encode(smooth_png()).decode()
    path = tmp_path / "photo.svg"
    path.write_text('<svg xmlns="http://www.w3.org/2000/svg" '
                    'xmlns:xlink="http://www.w3.org/1999/xlink" width="300" height="220" '
                    f'viewBox="0 0 300 220"><image id="photo" x="40" y="30" width="220" '
                    f'height="160" xlink:href="{uri}"/>{extra}</svg>')
    return path


def grab(canvas) -> np.ndarray:
    """(H,W,3) uint8 of the canvas viewport as painted now (the live view, handles hidden)."""
    from PySide6.QtGui import QImage
    for h in canvas._handles:
        h.setVisible(False)
    canvas.ring.setVisible(False)
    img = canvas.viewport().grab().toImage().convertToFormat(QImage.Format_RGB888)
    w, h = img.width(), img.height()
    return np.frombuffer(img.constBits(), np.uint8).reshape(h, img.bytesPerLine())[:, :3 * w] \
        .reshape(h, w, 3).copy()


def resvg_in_view(canvas, svg: bytes) -> np.ndarray:
    """(H,W,4) resvg's render of ``svg`` placed as the canvas shows its page (scale + shift)."""
    import resvg_py
    from PIL import Image
    t = canvas.user_to_view()
    assert abs(t.m12()) < 1e-9 and abs(t.m21()) < 1e-9
    s, dx, dy = t.m11(), t.dx(), t.dy()
    vw, vh = canvas.viewport().width(), canvas.viewport().height()
    inner = svg.decode()
    inner = inner[inner.index("<svg"):]
    outer = (f'<svg xmlns="http://www.w3.org/2000/svg" width="{vw}" height="{vh}" '
             f'viewBox="{-dx / s} {-dy / s} {vw / s} {vh / s}">{inner}</svg>')
    png = resvg_py.svg_to_bytes(svg_string=outer, width=vw, height=vh, dpi=96)
    return np.asarray(Image.open(io.BytesIO(bytes(png))).convert("RGBA"))


def pin_three(win, mouse_for, where=((0.15, 0.5), (0.5, 0.5), (0.85, 0.5))):
    """Three pins clicked at ``where`` (fractions of the drawing's box) → (mouse, the last)."""
    P = win.doc.source.rest_points().reshape(-1, 2)
    lo, hi = P.min(axis=0), P.max(axis=0)
    mouse = mouse_for(win.canvas)
    for f in where:
        mouse.click(lo + (hi - lo) * np.array(f))
    assert win.doc.operator_ready, win.messages
    return mouse, lo + (hi - lo) * np.array(where[-1])


def held_drag(mouse, at, delta_px, steps=4):
    """Press at ``at`` and move by ``delta_px``; the button stays down (the live view shows)."""
    start = mouse.press(at)
    for k in range(1, steps + 1):
        mouse.move_px(start + np.asarray(delta_px, float) * k / steps)
    return start + np.asarray(delta_px, float)


def agreement(live: np.ndarray, ref: np.ndarray) -> float:
    """Share of the reference picture's inner pixels (2 px from its edge) the live view draws
    within 10 levels (of 255)."""
    inside = ndimage.binary_erosion(ref[..., 3] == 255, iterations=2)
    assert inside.sum() > 2000
    close = np.abs(live[inside].astype(int) - ref[inside, :3].astype(int)).max(axis=1) <= 10
    return float(close.mean())


def test_at_rest_the_live_picture_is_what_resvg_draws(make_window, tmp_path):
    path = picture_only(tmp_path)
    win = make_window(path)
    c = win.canvas
    assert len(c.drag.pictures.items) == 1 and c.backdrop.item is None   # live, not static
    c.show_art(True)
    assert agreement(grab(c), resvg_in_view(c, path.read_bytes())) >= 0.98


def test_a_dragged_picture_bends_as_the_export_does(make_window, mouse_for, tmp_path):
    win = make_window(picture_only(tmp_path))
    c = win.canvas
    mouse, right = pin_three(win, mouse_for)
    before = grab(c)
    end = held_drag(mouse, right, (0, -70))
    assert c.gestures.dragging
    live = grab(c)
    cl = c.drag.clusters
    assert cl.pinned.any() and not cl.whole[cl.pinned].any()   # never drawn rigidly
    mouse.release_px(end)
    out = tmp_path / "bent.svg"
    assert win.export_svg(out), win.messages
    ref = resvg_in_view(c, out.read_bytes())
    assert agreement(live, ref) >= 0.95
    # and the bend is real: the rest view misses the bent picture by much more
    assert agreement(before, ref) < 0.8


def test_the_ink_drawn_over_a_picture_stays_over_it(make_window, mouse_for):
    win = make_window(SAMPLES / "picture.svg")
    c = win.canvas
    mouse, right = pin_three(win, mouse_for)
    end = held_drag(mouse, right, (0, -50))
    live = grab(c)
    src = win.doc.source
    circle = [i for i, ref in enumerate(src.elements) if ref.tag == "circle"][0]
    spl = [k for k, s in enumerate(src.splines) if s.element == circle]
    pts = win.doc.points[src.spline_offsets()[spl[0]]:src.spline_offsets()[spl[-1] + 1]]
    x, y = np.round(c.map_to_view(pts.reshape(-1, 2).mean(axis=0))[0]).astype(int)
    assert np.abs(live[y, x].astype(int) - (0xe8, 0xc1, 0x4a)).max() <= 12   # the yellow disc
    mouse.release_px(end)


def test_the_exact_view_hides_the_live_pictures(make_window, mouse_for, qtbot):
    win = make_window(SAMPLES / "picture.svg")
    c = win.canvas
    mouse, right = pin_three(win, mouse_for)
    with qtbot.waitSignal(c.exactShown, timeout=60_000):
        mouse.drag(right, (0, -40), steps=3)
    assert not any(it.isVisible() for it in c.drag.pictures.items)
    assert b"data:image/png;base64," in c.exact.data    # the exact view draws the warp


def test_a_picture_drawn_by_a_use_stays_static(make_window, tmp_path):
    win = make_window(picture_only(tmp_path, '<use href="#photo" x="10" y="10"/>'))
    assert win.canvas.drag.pictures.items == []
    assert win.canvas.backdrop.item is not None


def test_a_picture_that_cannot_be_read_says_so_once_and_stays_static(make_window, tmp_path):
    path = tmp_path / "linked.svg"
    path.write_text('<svg xmlns="http://www.w3.org/2000/svg" width="100" height="80">'
                    '<rect width="50" height="40" fill="#369"/>'
                    '<image x="10" y="10" width="60" height="40" href="missing.png"/></svg>')
    with pytest.warns(SplineSkinWarning, match="missing.png.*not found") as caught:
        win = make_window(path)
    assert len([w for w in caught if "missing.png" in str(w.message)]) == 1
    assert win.canvas.drag.pictures.items == [] and win.canvas.backdrop.item is not None


def test_a_huge_picture_is_kept_live_from_a_smaller_level(tmp_path, monkeypatch):
    from splineskin.app.drag import pictures
    from splineskin.core.svg import document
    monkeypatch.setattr(pictures, "LIVE_MAX_SIDE", 64)
    path = picture_only(tmp_path)                   # a 160 × 120 picture
    (live,), problems = pictures.read_pictures(document.load(path), path)
    assert problems == [] and max(live.levels[0].shape) <= 64
    h, w = live.levels[0].shape
    assert live.uv[:, 0].max() == pytest.approx(w, abs=1) and live.uv[:, 1].max() == \
        pytest.approx(h, abs=1)                     # the grid in that level's pixels
    monkeypatch.setattr(pictures, "LIVE_MAX_SIDE", 4096)
    (full,), _ = pictures.read_pictures(document.load(path), path)
    assert max(full.levels[0].shape) == 160
    np.testing.assert_allclose(live.rest, full.rest)         # placed where it was
    np.testing.assert_allclose(live.uv * 160 / w, full.uv, rtol=0.02)


def test_grid_positions_follow_the_lbs_field_and_fall_back_to_rest(tmp_path):
    from splineskin.app.drag import pictures
    from splineskin.core.geometry import affine
    from splineskin.core.svg import document
    path = picture_only(tmp_path)
    (live,), _ = pictures.read_pictures(document.load(path), path)

    class Field:      # two handles, weights by x: 1 → 0 across the picture
        def __init__(self, bad=False):
            self.bad = bad

        def evaluate(self, P):
            t = np.clip((P[:, 0] - 40) / 220, 0, 1)
            W = np.column_stack([1 - t, t])
            return W * np.nan if self.bad else W

    T = np.stack([affine.IDENTITY, affine.translate(0, 30)])
    X = live.positions(Field(), T)
    t = np.clip((live.rest[:, 0] - 40) / 220, 0, 1)
    np.testing.assert_allclose(X, live.rest + np.column_stack([0 * t, 30 * t]))
    np.testing.assert_array_equal(live.positions(Field(bad=True), T), live.rest)
    np.testing.assert_array_equal(live.positions(None, None), live.rest)
