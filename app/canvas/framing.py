"""Fit and zoom of the canvas: what its fit and zoom keys frame, and how the view gets there.

Plain functions, no state of their own: the extent of the drawn art (which splines paint
something, the rectangle of the art and handles, from the document) and the view changes of
Inkscape's zoom keys, applied to the canvas ``view`` (a QGraphicsView with ``doc``, ``root``,
``selection`` and ``view_changed()``) through its public Qt methods; its transform is the
view's own. ``Canvas.fit`` and ``Canvas.zoom_*`` call them. Thread: UI thread.
"""
from __future__ import annotations

import numpy as np
from PySide6.QtCore import QRectF, Qt
from PySide6.QtGui import QTransform

from splineskin.core.svg.paint import resolve_paint


def drawn_splines(doc) -> np.ndarray:
    """(S,) bool: splines whose element paints something (a fill or a stroke, not hidden,
    not a clip/mask/proxy companion) — what the initial fit frames."""
    src = doc.source
    drawn = []
    for i, ref in enumerate(src.elements):
        try:
            p = resolve_paint(src.element_style(i))
            visible = (p.fill is not None or p.stroke is not None) and p.opacity > 0
        except (ValueError, TypeError):
            visible = True
        drawn.append(visible and not getattr(ref, "hidden", False)
                     and ref.role not in ("clip", "mask", "proxy"))
    drawn = np.asarray(drawn, dtype=bool)
    e = doc.element_of_spline
    return drawn[e] if len(e) and len(drawn) else np.zeros(len(e), dtype=bool)


def art_rect(doc, drawn_only: bool = False) -> QRectF:
    """The user-coordinate rectangle of the deformed art (only what is drawn, with
    ``drawn_only``) and the handles; empty without points."""
    pts = doc.points
    if drawn_only and len(pts):
        per_curve = np.repeat(drawn_splines(doc), np.diff(doc.offsets))
        if per_curve.shape[0] == len(pts) and per_curve.any():
            pts = pts[per_curve]
    pts = pts.reshape(-1, 2)
    if len(pts) == 0:
        return QRectF()
    pts = np.vstack([pts, doc.handle_positions()])
    return rect_of(pts)


def rect_of(pts: np.ndarray) -> QRectF:
    """The bounding rectangle of ``pts`` (q,2), at least 1e-9 wide and high."""
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    return QRectF(lo[0], lo[1], max(hi[0] - lo[0], 1e-9), max(hi[1] - lo[1], 1e-9))


def update_scene_rect(view) -> None:
    """The scene rectangle: the art and page with room around them to pan."""
    src = view.doc.source
    if src is None:
        return
    box = view.root.mapRectToScene(art_rect(view.doc))
    box = box.united(QRectF(0, 0, src.width, src.height))
    m = max(box.width(), box.height(), 1.0) * 4
    view.setSceneRect(box.adjusted(-m, -m, m, m))


def fit(view) -> None:
    """Fit what is drawn (painted art and handles) in the window with a small margin
    (Inkscape's 4)."""
    if view.doc.source is None:
        return
    update_scene_rect(view)
    fit_user_rect(view, art_rect(view.doc, drawn_only=True))


def fit_user_rect(view, rect: QRectF, margin: float = 0.06) -> None:
    """Fit ``rect`` (user coordinates) in the window, ``margin`` of its size around it."""
    rect = view.root.mapRectToScene(rect)
    m = margin * max(rect.width(), rect.height())
    view.fitInView(rect.adjusted(-m, -m, m, m), Qt.KeepAspectRatio)
    view.view_changed()


def zoom_page(view) -> None:
    """Inkscape's 5: the page (width × height) in the window."""
    src = view.doc.source
    if src is not None:
        update_scene_rect(view)
        view.fitInView(QRectF(0, 0, src.width, src.height).adjusted(-4, -4, 4, 4),
                       Qt.KeepAspectRatio)
        view.view_changed()


def zoom_selection(view) -> None:
    """Inkscape's 3: the selected handles (all handles when none is selected)."""
    P = view.doc.handle_positions()
    if len(view.selection):
        P = P[view.selection]
    if len(P) == 0:
        return
    rect = rect_of(P)
    d = max(rect.width(), rect.height())
    if d < 1e-6:   # one handle: a neighbourhood a tenth of the drawing wide
        box = view.doc.source.bbox()
        d = 0.1 * max(box[2] - box[0], box[3] - box[1], 1e-9)
        rect = rect.adjusted(-d, -d, d, d)
    update_scene_rect(view)
    fit_user_rect(view, rect, margin=0.15)


def zoom_1to1(view) -> None:
    """Inkscape's 1: one CSS pixel of the page on one screen pixel, about the centre."""
    centre = view.mapToScene(view.viewport().rect().center())
    view.setTransform(QTransform())
    view.centerOn(centre)
    view.viewport().update()
    view.view_changed()


def zoom(view, factor: float) -> None:
    """Zoom by ``factor`` about the mouse, the zoom kept within 1e-3 … 1e4."""
    s = view.transform().m11()
    factor = min(max(factor, 1e-3 / s), 1e4 / s)  # keep the zoom in a sane range
    view.scale(factor, factor)
    view.viewport().update()
    view.view_changed()
