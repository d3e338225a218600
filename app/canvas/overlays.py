"""The canvas's overlays: control polygons, the LBS target, weights and mesh, curve errors and
the joint tool's badges.

:class:`Overlays` is an object the canvas owns. It owns the overlay items (children of the
canvas's root item, in SVG user coordinates), which of them are switched on, and the
``(spline, joint)`` id of each joint badge. It reads the canvas (``view``: ``doc``, ``root``,
``tool``, ``selected``, ``map_to_view``) and is told when to refresh; it reports a refused
overlay through ``errorRaised``. Thread: UI thread.
"""
from __future__ import annotations

import numpy as np
from PySide6.QtCore import QObject, QPointF, Qt, Signal
from PySide6.QtGui import QBrush, QColor
from PySide6.QtWidgets import QGraphicsPathItem

from splineskin.app.canvas.items import ControlPolygonItem, CurveErrorItem, JointBadgesItem, \
    MeshFieldItem
from splineskin.app.graphics.paths import cosmetic_pen, polyline_path
from splineskin.core.errors import SplineSkinError

#: The overlays that can be switched on (View menu).
OVERLAYS = ("control", "lbs", "weights", "mesh", "errors")


class Overlays(QObject):
    """The overlays of one canvas (module docstring). ``on`` maps each name of
    :data:`OVERLAYS` to whether it is shown; the items are ``control``, ``lbs``,
    ``field_item`` (weights), ``mesh_item``, ``errors_item`` and ``badges`` (joints)."""

    errorRaised = Signal(str)

    def __init__(self, view):
        super().__init__(view)
        self.view = view
        root = view.root
        self.on = {name: False for name in OVERLAYS}
        self._joint_ids: list[tuple[int, int]] = []   # (spline, joint) of each badge
        self.badges = JointBadgesItem(root)
        self.badges.setVisible(False)
        self.control = ControlPolygonItem(root)
        self.control.setVisible(False)
        self.lbs = QGraphicsPathItem(root)
        self.lbs.setPen(cosmetic_pen(QColor(200, 30, 30), 1.2, Qt.DashLine))
        self.lbs.setBrush(QBrush(Qt.NoBrush))
        self.lbs.setZValue(75)
        self.lbs.setVisible(False)
        self.field_item = MeshFieldItem(root)
        self.field_item.setVisible(False)
        self.mesh_item = MeshFieldItem(root, wireframe=True)
        self.mesh_item.setVisible(False)
        self.errors_item = CurveErrorItem(root)
        self.errors_item.setVisible(False)

    def set(self, name: str, on: bool) -> None:
        """Switch overlay ``name`` (one of :data:`OVERLAYS`) on or off."""
        if name not in self.on:
            raise ValueError(f"overlay must be one of {OVERLAYS}, got {name!r}")
        self.on[name] = bool(on)
        self.refresh()

    def tool_changed(self, tool: str) -> None:
        """The badges show with the joint tool only."""
        self.badges.setVisible(tool == "joint")
        self.update_badges()

    # ------------------------------------------------------------------ joints
    def joint_positions(self) -> tuple[np.ndarray, list[str], np.ndarray, list[tuple[int, int]]]:
        """Joint badge data: positions (J,2), kinds, pinned (J,), (spline, joint) ids."""
        doc = self.view.doc
        joints = doc.current_joints()
        X, o = doc.points, doc.offsets
        pos, kinds, pins, ids = [], [], [], []
        for s, row in enumerate(joints):
            a, b = int(o[s]), int(o[s + 1])
            n = b - a
            for j, jt in enumerate(row):
                if j < n:
                    pos.append(X[a + j, 0])
                elif n > 0:
                    pos.append(X[b - 1, 3])
                else:
                    continue
                kinds.append(jt.kind)
                pins.append(jt.pinned)
                ids.append((s, j))
        P = np.array(pos).reshape(-1, 2)
        return P, kinds, np.array(pins, dtype=bool), ids

    def update_badges(self) -> None:
        if self.view.tool != "joint" or self.view.doc.source is None:
            return
        try:
            P, kinds, pins, ids = self.joint_positions()
        except (IndexError, ValueError):  # joints not matching the points during a rebuild
            return
        self._joint_ids = ids
        self.badges.set_joints(P, kinds, pins)

    def joint_at(self, view_pos: QPointF) -> tuple[int, int] | None:
        """(spline, joint) of the badge under ``view_pos`` (viewport px), or None."""
        if self.view.tool != "joint" or len(self.badges.positions) == 0:
            return None
        P = self.view.map_to_view(self.badges.positions)
        d = np.hypot(P[:, 0] - view_pos.x(), P[:, 1] - view_pos.y())
        i = int(np.argmin(d))
        return self._joint_ids[i] if d[i] <= JointBadgesItem.SIZE + 3 else None

    # ------------------------------------------------------------------ refreshing
    def refresh_cheap(self) -> None:
        """The overlays cheap enough for every drag step: control polygons, joint badges."""
        if self.on["control"]:
            self.control.set_points(self.view.doc.points)
        if self.view.tool == "joint":
            self.update_badges()

    def refresh(self) -> None:
        """Recompute the visible overlays from the document (not run per drag step except for
        the cheap ones: :meth:`refresh_cheap`)."""
        doc = self.view.doc
        self.control.setVisible(self.on["control"])
        self.refresh_cheap()
        d = doc.deformer if doc.operator_ready else None
        T = doc.transforms
        show_lbs = self.on["lbs"] and d is not None
        self.lbs.setVisible(show_lbs)
        if show_lbs:
            try:
                self.lbs.setPath(polyline_path(np.asarray(d.operator.lbs_target(T))))
            except SplineSkinError as err:
                self.errorRaised.emit(str(err))
        show_err = self.on["errors"] and d is not None and \
            d.n_curves == doc.curve_count
        self.errors_item.setVisible(show_err)
        if show_err:
            errors = np.asarray(d.curve_errors(doc.points, T))
            box = doc.source.bbox()
            scale = 0.01 * float(max(box[2] - box[0], box[3] - box[1]))  # 1% of the drawing
            self.errors_item.set_errors(doc.points, errors, scale)
        self._refresh_field(d)

    def _lbs_vertices(self, V: np.ndarray, W: np.ndarray) -> np.ndarray:
        """Mesh vertices moved by LBS with the current transforms (so overlays follow the art)."""
        T = self.view.doc.transforms
        Vh = np.column_stack([V, np.ones(len(V))])
        return np.einsum("nk,kij,nj->ni", W, T, Vh)

    def _refresh_field(self, d) -> None:
        selected = self.view.selected
        show_w = self.on["weights"] and d is not None and 0 <= selected < d.handles.shape[0]
        show_m = self.on["mesh"] and d is not None
        self.field_item.setVisible(show_w)
        self.mesh_item.setVisible(show_m and d.field.mesh is not None if d is not None else False)
        if not (show_w or show_m):
            return
        field = d.field
        mesh = field.mesh
        if mesh is not None:
            V, F = np.asarray(mesh.V, dtype=np.float64), np.asarray(mesh.F, dtype=np.int64)
            W = np.asarray(field.vertex_weights, dtype=np.float64)
        else:  # Shepard has no mesh: evaluate on a grid over the drawing
            V, F = _grid(self.view.doc.source.bbox())
            W = np.asarray(field.evaluate(V), dtype=np.float64)
        Vd = self._lbs_vertices(V, W)
        if show_w:
            self.field_item.set_mesh(Vd, F, W[:, selected])
        if show_m and mesh is not None:
            self.mesh_item.set_mesh(Vd, F)


def _grid(box, g: int = 48) -> tuple[np.ndarray, np.ndarray]:
    """(V (g²,2), F (2(g−1)²,3)): a triangulated g×g grid over ``box`` (x0, y0, x1, y1) and a
    tenth of its size around it."""
    pad = 0.1 * max(box[2] - box[0], box[3] - box[1], 1e-9)
    xs = np.linspace(box[0] - pad, box[2] + pad, g)
    ys = np.linspace(box[1] - pad, box[3] + pad, g)
    gx, gy = np.meshgrid(xs, ys)
    V = np.column_stack([gx.ravel(), gy.ravel()])
    a = (np.arange(g - 1)[:, None] * g + np.arange(g - 1)[None]).ravel()
    F = np.concatenate([np.column_stack([a, a + 1, a + g + 1]),
                        np.column_stack([a, a + g + 1, a + g])])
    return V, F
