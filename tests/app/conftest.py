"""Fixtures for the editor tests: offscreen Qt, temporary QSettings, an editor window, and
helpers that send real mouse events to the canvas viewport."""
from __future__ import annotations

import os

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")

from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import pytest  # noqa: E402

import splineskin.app  # noqa: E402,F401  (PySide6 refcount workaround, see app/__init__.py)

SAMPLES = Path(__file__).resolve().parents[2] / "sample_svgs"


@pytest.fixture(autouse=True)
def temp_settings(tmp_path, monkeypatch):
    """QSettings go to tmp_path (never the user's real preferences)."""
    from PySide6.QtCore import QSettings
    folder = tmp_path / "settings"
    folder.mkdir()
    QSettings.setDefaultFormat(QSettings.IniFormat)
    QSettings.setPath(QSettings.IniFormat, QSettings.UserScope, str(folder))
    return folder


@pytest.fixture(autouse=True)
def temp_state(tmp_path, monkeypatch):
    """Recovery copies go to tmp_path/state (XDG_STATE_HOME), never the user's own."""
    folder = tmp_path / "state"
    monkeypatch.setenv("XDG_STATE_HOME", str(folder))
    return folder / "splineskin"


@pytest.fixture
def make_window(qtbot):
    """``make_window(path=shell.svg, synchronous=True, rotations="manual")`` → an open, shown,
    fitted MainWindow. ``rotations``: the mode a new drawing starts in (a rig opens in its
    own); the tests written before puppet pins assert what manual rotations do, so that is
    their default; None keeps the editor's own default (automatic)."""
    from splineskin.app.shell.window import MainWindow
    made = []

    def make(path=SAMPLES / "shell.svg", synchronous=True, rotations="manual"):
        win = MainWindow(synchronous=synchronous, quiet=True)
        if rotations is not None:
            from dataclasses import replace
            win.doc.set_settings(replace(win.doc.settings, rotations=rotations))
        made.append(win)
        from PySide6.QtWidgets import QMessageBox
        # pytest-qt closes the window before fixture teardown: never block on a question
        win.ask = lambda *a: QMessageBox.Discard
        qtbot.addWidget(win)
        win.resize(1000, 760)
        win.show()
        qtbot.waitExposed(win)
        if path is not None:
            assert win.open_path(path, confirm=False), win.messages
        win.canvas.fit()
        win.undo.setClean()
        return win

    yield make
    for win in made:  # closing must not ask about unsaved changes
        win.undo.setClean()
        win.doc.shutdown()


class Mouse:
    """Sends real QMouseEvents to a canvas viewport, in user (drawing) coordinates."""

    def __init__(self, canvas):
        self.canvas = canvas

    def view_pos(self, user):
        return self.canvas.map_to_view(np.asarray(user, float))[0]

    def send(self, kind, user=None, view=None, button=None, buttons=None, mods=None):
        from PySide6.QtCore import QPointF, Qt
        from PySide6.QtGui import QMouseEvent
        from PySide6.QtWidgets import QApplication
        p = self.view_pos(user) if view is None else np.asarray(view, float)
        vp = self.canvas.viewport()
        ev = QMouseEvent(kind, QPointF(*p), vp.mapToGlobal(QPointF(*p)),
                         button if button is not None else Qt.NoButton,
                         buttons if buttons is not None else Qt.NoButton,
                         mods if mods is not None else Qt.NoModifier)
        QApplication.sendEvent(vp, ev)
        return p

    def click(self, user, mods=None):
        from PySide6.QtCore import Qt
        from PySide6.QtGui import QMouseEvent
        self.send(QMouseEvent.Type.MouseButtonPress, user, button=Qt.LeftButton,
                  buttons=Qt.LeftButton, mods=mods)
        self.send(QMouseEvent.Type.MouseButtonRelease, user, button=Qt.LeftButton, mods=mods)

    def press(self, user, mods=None):
        from PySide6.QtCore import Qt
        from PySide6.QtGui import QMouseEvent
        return self.send(QMouseEvent.Type.MouseButtonPress, user, button=Qt.LeftButton,
                         buttons=Qt.LeftButton, mods=mods)

    def move_px(self, view, mods=None):
        from PySide6.QtCore import Qt
        from PySide6.QtGui import QMouseEvent
        self.send(QMouseEvent.Type.MouseMove, view=view, buttons=Qt.LeftButton, mods=mods)

    def release_px(self, view, mods=None):
        from PySide6.QtCore import Qt
        from PySide6.QtGui import QMouseEvent
        self.send(QMouseEvent.Type.MouseButtonRelease, view=view, button=Qt.LeftButton,
                  mods=mods)

    def drag(self, user, delta_px, steps=5, mods=None):
        """Press at ``user``, move by ``delta_px`` (viewport pixels) in ``steps``, release."""
        start = self.press(user, mods)
        d = np.asarray(delta_px, float)
        for k in range(1, steps + 1):
            self.move_px(start + d * k / steps, mods)
        self.release_px(start + d, mods)
        return start


@pytest.fixture
def mouse_for():
    return Mouse
