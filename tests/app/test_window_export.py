"""Window = export: once the points settle, the canvas shows what the exported file renders.

The settled view is the export's bytes drawn by resvg, so this checks the editor's side —
that the view shown is the export of the current pose, placed and scaled onto the page, with
nothing of the fast view left over — against resvg's render of ``writer.save`` made here; that
the export itself is right is judged by tests/core/test_follow.py (resvg on the export against
resvg on the input wrapped in the map: two different documents). At rest and after a non-rigid
pose of three handles, on every paint-feature sample.
"""
from __future__ import annotations

import numpy as np
import pytest

from splineskin.core.geometry import affine
from splineskin.core.svg import writer as svgwriter
from tests.conftest import SAMPLE_DIR, pixel_agreement, render_independent

PAINT = sorted((SAMPLE_DIR / "paint").glob("*.svg"))


def page_grab(win) -> tuple[np.ndarray, tuple[float, float, float, float]]:
    """The page area of the canvas viewport as (h,w,4) RGBA uint8, and the user-space
    rectangle (x, y, width, height) those pixels show."""
    from PySide6.QtGui import QImage

    canvas = win.canvas
    # inside the page's edge (its 1-px border is drawn by the window, not the export)
    rect = canvas.mapFromScene(canvas.page.sceneBoundingRect()).boundingRect().adjusted(3, 3, -3, -3)
    image = canvas.viewport().grab(rect).toImage().convertToFormat(QImage.Format.Format_RGBA8888)
    h, w = image.height(), image.width()
    buf = np.frombuffer(image.constBits(), dtype=np.uint8).reshape(h, image.bytesPerLine())
    scene = canvas.mapToScene(rect).boundingRect()
    scene.setWidth(scene.width() + 1 / abs(canvas.transform().m11()))   # pixel edges, not centres
    scene.setHeight(scene.height() + 1 / abs(canvas.transform().m22()))
    inv = affine.invert(win.doc.source.viewbox_transform)
    (x0, y0), (x1, y1) = affine.apply(inv, [[scene.left(), scene.top()],
                                            [scene.right(), scene.bottom()]])
    return buf[:, : 4 * w].reshape(h, w, 4).copy(), (x0, y0, x1 - x0, y1 - y0)


def settled(win, qtbot) -> None:
    with qtbot.waitSignal(win.canvas.exactShown, timeout=10_000):
        win.canvas.update_paths()


def agreement_with_export(win) -> float:
    got, region = page_grab(win)
    h, w = got.shape[:2]
    data = svgwriter.with_viewport(svgwriter.save(win.doc.source, win.doc.per_spline()),
                                   region, w, h)
    from splineskin.app.graphics.render import generic_families

    want = render_independent(data, width=w, height=h, **generic_families())
    return pixel_agreement(got, want, tolerance=40)


@pytest.mark.parametrize("path", PAINT, ids=lambda p: p.stem)
def test_window_matches_the_export_at_rest_and_posed(make_window, qtbot, path):
    win = make_window(path)
    settled(win, qtbot)
    rest = agreement_with_export(win)
    assert rest >= 0.98, f"{path.name} at rest: {rest:.4f}"
    box = win.doc.source.bbox()
    lo, hi = box[:2], box[2:]
    H = lo + (hi - lo) * np.array([[0.2, 0.3], [0.8, 0.35], [0.5, 0.8]])
    win.doc.add_handles(H)
    qtbot.waitUntil(lambda: win.doc.operator_ready, timeout=60_000)
    T = np.repeat(np.eye(2, 3)[None], 3, axis=0)
    T[0] = affine.translate(8, -6)
    T[1] = affine.rotate(12, *H[1])
    win.doc.set_transforms(T)
    settled(win, qtbot)
    posed = agreement_with_export(win)
    assert posed >= 0.98, f"{path.name} posed: {posed:.4f}"


def test_export_can_grow_the_page_to_hold_the_art(make_window, qtbot, tmp_path):
    win = make_window(SAMPLE_DIR / "paint" / "linear-user.svg")
    box = win.doc.source.bbox()
    win.doc.add_handles([[box[0], box[1]]])
    qtbot.waitUntil(lambda: win.doc.operator_ready, timeout=60_000)
    win.doc.set_transforms(affine.translate(150, 0)[None])
    out = tmp_path / "cut.svg"
    assert win.export_svg(out), win.messages
    assert b'viewBox="0 0 200 200"' in out.read_bytes()        # off by default: cut at the page
    win.act_fit_page.setChecked(True)
    grown = tmp_path / "grown.svg"
    assert win.export_svg(grown), win.messages
    assert b'viewBox="0 0 ' in grown.read_bytes() and b'viewBox="0 0 200 200"' not in grown.read_bytes()


def test_export_can_write_text_as_outlines(make_window, qtbot, tmp_path):
    win = make_window(SAMPLE_DIR / "paint" / "text.svg")
    win.doc.add_handles([[60.0, 100.0], [140.0, 100.0]])
    qtbot.waitUntil(lambda: win.doc.operator_ready, timeout=60_000)
    win.doc.set_transforms(np.stack([np.eye(2, 3), affine.rotate(20, 140.0, 100.0)]))
    kept = tmp_path / "text.svg"
    assert win.export_svg(kept), win.messages
    assert b"<text" in kept.read_bytes()                        # off by default: text stays
    win.acts.act_text_outlines.setChecked(True)
    outlined = tmp_path / "outlined.svg"
    assert win.export_svg(outlined), win.messages
    data = outlined.read_bytes()
    assert b"<text" not in data and b'aria-label="Skin"' in data


def test_the_exact_view_is_rendered_off_the_ui_thread_and_never_shows_a_stale_pose(
        make_window, qtbot, monkeypatch):
    import threading

    win = make_window(SAMPLE_DIR / "paint" / "linear-user.svg")
    canvas, doc = win.canvas, win.doc
    box = doc.source.bbox()
    doc.add_handles([[box[0], box[1]], [box[2], box[3]]])
    qtbot.waitUntil(lambda: doc.operator_ready, timeout=60_000)
    writers = []
    real_save = svgwriter.save
    monkeypatch.setattr(svgwriter, "save", lambda *a, **k: writers.append(
        threading.current_thread()) or real_save(*a, **k))
    shown = []
    canvas.exactShown.connect(lambda: shown.append(doc.points.copy()))
    T = np.repeat(np.eye(2, 3)[None], 2, axis=0)
    T[0] = affine.translate(12, -5)
    doc.set_transforms(T)
    canvas.exact.settle.stop()
    assert canvas.show_exact()            # pose 1's render starts on the export thread …
    T[1] = affine.rotate(15, box[2], box[3])
    doc.set_transforms(T)                 # … and the pose changes before it is shown
    with qtbot.waitSignal(canvas.exactShown, timeout=20_000):
        pass                              # (the settle timer renders pose 2)
    assert writers and all(t is not threading.main_thread() for t in writers)
    assert len(shown) == 1 and np.array_equal(shown[0], doc.points)
    assert canvas.exact.data == real_save(doc.source, doc.per_spline(),
                                           **canvas.export_options)   # pose 2's bytes
    assert agreement_with_export(win) >= 0.98
    assert not any(item.isVisible() for item in canvas.art)   # the exact view replaced them


def test_a_press_stops_an_exact_render_in_flight_and_it_renders_again(make_window, qtbot,
                                                                       mouse_for):
    win = make_window(SAMPLE_DIR / "paint" / "linear-user.svg")
    canvas = win.canvas
    settled(win, qtbot)
    canvas.update_paths()            # (the same pose again: a new render once it settles)
    canvas.exact.settle.stop()
    assert canvas.show_exact()
    token = canvas.exact.latest[0]
    canvas.set_tool("select")
    mouse_for(canvas).click(win.doc.source.bbox()[2:] + 50.0)   # a click on empty page
    assert canvas.exact.latest[0] > token and canvas.exact.pending is None
    with qtbot.waitSignal(canvas.exactShown, timeout=20_000):
        pass                         # rendered again once things settle
    assert agreement_with_export(win) >= 0.98
