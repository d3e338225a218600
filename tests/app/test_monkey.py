"""A monkey test (issue 27, point 7): the editor, offscreen and with its real worker thread,
driven by thousands of random but valid UI events from a fixed seed — clicks and drags on and
off the art (with every modifier), every shortcut, undo and redo, tool switches, rubber bands,
timeline scrubs and keys, opening the paint samples.

It fails on: an exception on any thread (``sys.excepthook``, ``threading.excepthook``, Qt's
message handler, an "Unexpected error" report), an event-loop stall over :data:`STALL_S`, a
modal dialog or message box that the events did not ask for; and at the end it checks that
the drawing is still draggable and that undoing everything gives the file's rest exactly.

Seeds that once failed stay in :data:`SEEDS` (with what they found).
"""
from __future__ import annotations

import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from PySide6.QtCore import QEventLoop, QPointF, Qt, qInstallMessageHandler
from PySide6.QtGui import QAction, QKeySequence, QMouseEvent
from PySide6.QtTest import QTest
from PySide6.QtWidgets import QApplication, QDialog, QMenu, QMessageBox

from splineskin.core.svg import document as svgdoc

SAMPLES = Path(__file__).resolve().parents[2] / "sample_svgs"
PAINT = sorted((SAMPLES / "paint").glob("*.svg"))
#: (seed, events). Seeds that once failed stay here, with what they found.
SEEDS = [(27, 5000)]
STALL_S = 2.0
#: Qt messages that say nothing about the editor (the offscreen platform's own).
BENIGN_QT = ("propagateSizeHints", "This plugin does not support", "QFont::")
#: The actions the monkey never triggers: they end the session.
SKIPPED = ("&Quit",)


class Watch:
    """Everything the monkey must not see: exceptions on any thread, Qt warnings, stalls."""

    def __init__(self, monkeypatch):
        self.problems: list[str] = []
        monkeypatch.setattr(sys, "excepthook", self._exc)
        monkeypatch.setattr(threading, "excepthook",
                            lambda args: self.problems.append(
                                f"thread {args.thread.name}: {args.exc_type.__name__}: "
                                f"{args.exc_value}"))
        self._previous = qInstallMessageHandler(self._qt)
        self.worst = 0.0

    def _exc(self, exc_type, exc, tb):
        import traceback
        where = "".join(traceback.format_tb(tb)[-3:])
        self.problems.append(f"{exc_type.__name__}: {exc}\n{where}")

    def _qt(self, mode, context, message):
        serious = any(w in str(mode) for w in ("Warning", "Critical", "Fatal"))
        if serious and not any(b in message for b in BENIGN_QT):
            self.problems.append(f"Qt {mode}: {message}")

    def close(self):
        qInstallMessageHandler(self._previous)

    def timed(self, what: str, fn) -> None:
        t0 = time.perf_counter()
        fn()
        QApplication.processEvents(QEventLoop.AllEvents, 20)
        dt = time.perf_counter() - t0
        self.worst = max(self.worst, dt)
        if dt > STALL_S:
            self.problems.append(f"{what}: the event loop stalled {dt:.2f} s")


class Monkey:
    """Sends the random events to one window; counts them."""

    def __init__(self, win, rng, watch):
        self.win, self.rng, self.watch = win, rng, watch
        self.canvas = win.canvas
        self.events = 0
        self.asked = 0      # dialogs the events asked for (answered at once)
        win.ask_path = self._ask_path
        win.ask = lambda *a: (self._count_ask(), QMessageBox.Discard)[1]
        self.shortcuts = [a for a in win.findChildren(QAction)
                          if not a.shortcut().isEmpty() and a.text() not in SKIPPED]
        self.triggered: dict[str, int] = {}
        for a in self.shortcuts:
            a.triggered.connect(lambda *_, t=a.text(): self.triggered.__setitem__(
                t, self.triggered.get(t, 0) + 1))
        self.pushes = 0
        win.undo.indexChanged.connect(self._pushed)

    def _pushed(self, *_):
        self.pushes += 1

    def _count_ask(self):
        self.asked += 1

    def _ask_path(self, kind, caption, start, filters):
        self.asked += 1
        if kind == "open" and caption.startswith("Open drawing") and self.rng.random() < 0.5:
            return str(PAINT[self.rng.integers(len(PAINT))])
        return ""      # the user cancelled the dialog

    # -- the events ------------------------------------------------------------------------
    def send(self, kind, pos, button=Qt.NoButton, buttons=Qt.NoButton, mods=Qt.NoModifier):
        vp = self.canvas.viewport()
        ev = QMouseEvent(kind, QPointF(*pos), vp.mapToGlobal(QPointF(*pos)), button, buttons,
                         mods)
        QApplication.sendEvent(vp, ev)
        self.events += 1

    def a_point(self) -> np.ndarray:
        """A viewport point: on a handle, on the art or anywhere (off the art)."""
        r, c, doc = self.rng.random(), self.canvas, self.win.doc
        if r < 0.35 and doc.handle_count:
            user = doc.handle_positions()[self.rng.integers(doc.handle_count)]
            return c.map_to_view(np.asarray(user, float))[0] + self.rng.normal(0, 2, 2)
        if r < 0.8 and doc.source is not None and doc.points.size:
            X = doc.points.reshape(-1, 2)
            user = X[self.rng.integers(len(X))] + self.rng.normal(0, 3, 2)
            return c.map_to_view(user)[0]
        vp = c.viewport()
        return self.rng.uniform([0, 0], [vp.width(), vp.height()])

    def mods(self):
        return [Qt.NoModifier, Qt.NoModifier, Qt.ShiftModifier, Qt.ControlModifier,
                Qt.AltModifier, Qt.ControlModifier | Qt.ShiftModifier][self.rng.integers(6)]

    def click(self):
        p, m = self.a_point(), self.mods()
        self.send(QMouseEvent.Type.MouseButtonPress, p, Qt.LeftButton, Qt.LeftButton, m)
        self.send(QMouseEvent.Type.MouseButtonRelease, p, Qt.LeftButton, Qt.NoButton, m)

    def drag(self):
        p, m = self.a_point(), self.mods()
        button = Qt.LeftButton if self.rng.random() < 0.9 else Qt.MiddleButton
        self.send(QMouseEvent.Type.MouseButtonPress, p, button, button, m)
        d = self.rng.normal(0, 60, 2)
        steps = int(self.rng.integers(2, 9))
        for k in range(1, steps + 1):
            self.send(QMouseEvent.Type.MouseMove, p + d * k / steps, Qt.NoButton, button, m)
        if self.rng.random() < 0.1:   # right-click cancels the drag
            self.send(QMouseEvent.Type.MouseButtonPress, p + d, Qt.RightButton,
                      button | Qt.RightButton, m)
        self.send(QMouseEvent.Type.MouseButtonRelease, p + d, button, Qt.NoButton, m)

    def key(self):
        self.canvas.setFocus()
        keys = [Qt.Key_Escape, Qt.Key_Delete, Qt.Key_F, Qt.Key_1, Qt.Key_3, Qt.Key_4,
                Qt.Key_5, Qt.Key_Plus, Qt.Key_Minus]
        QTest.keyClick(self.canvas, keys[self.rng.integers(len(keys))])
        self.events += 1

    def shortcut(self):
        act = self.shortcuts[self.rng.integers(len(self.shortcuts))]
        seq = act.shortcut()
        self.canvas.setFocus()     # as a user's click on the canvas does first
        QTest.keySequence(self.win, seq)
        self.events += 1

    def undo_redo(self):
        seq = QKeySequence.StandardKey.Undo if self.rng.random() < 0.6 else \
            QKeySequence.StandardKey.Redo
        self.canvas.setFocus()
        QTest.keySequence(self.win, QKeySequence(seq))
        self.events += 1

    def tool(self):
        self.canvas.setFocus()
        QTest.keyClick(self.win, "HVJ"[self.rng.integers(3)])
        self.events += 1

    def timeline(self):
        tl = self.win.timeline
        if not tl.isVisible():
            tl.setVisible(True)
        view = tl.view
        x = float(self.rng.uniform(0, max(10, view.width())))
        y = float(self.rng.uniform(0, max(10, view.height())))
        for kind, buttons in ((QMouseEvent.Type.MouseButtonPress, Qt.LeftButton),
                              (QMouseEvent.Type.MouseMove, Qt.LeftButton),
                              (QMouseEvent.Type.MouseButtonRelease, Qt.NoButton)):
            x2 = x + (self.rng.normal(0, 40) if kind != QMouseEvent.Type.MouseButtonPress else 0)
            ev = QMouseEvent(kind, QPointF(x2, y), view.mapToGlobal(QPointF(x2, y)),
                             Qt.LeftButton if kind != QMouseEvent.Type.MouseMove else Qt.NoButton,
                             buttons, Qt.NoModifier)
            QApplication.sendEvent(view, ev)
            self.events += 1
        if self.rng.random() < 0.4:
            self.canvas.setFocus()
            QTest.keyClick(self.win, Qt.Key_K)        # a key at the current frame
            self.events += 1

    def pause(self):
        """A user who waits for the weights now and then (at most a few seconds)."""
        deadline = time.perf_counter() + 3.0
        while self.win.doc.busy and time.perf_counter() < deadline:
            QApplication.processEvents(QEventLoop.AllEvents, 50)

    def menu(self):
        """A menu the events opened (a handle's or a joint's): pick an item, or Escape."""
        popup = QApplication.activePopupWidget()
        items = [a for a in popup.actions() if a.isEnabled() and not a.isSeparator()
                 and a.menu() is None] if isinstance(popup, QMenu) else []
        if items and self.rng.random() < 0.6:
            popup.setActiveAction(items[self.rng.integers(len(items))])
            QTest.keyClick(popup, Qt.Key_Return)
        else:
            QTest.keyClick(popup, Qt.Key_Escape)
        self.events += 1

    def step(self):
        r = self.rng.random()
        doc = self.win.doc
        if QApplication.activePopupWidget() is not None:
            return self.menu
        if self.rng.random() < 0.04:
            return self.pause
        if doc.handle_count >= 9 and self.canvas.tool == "handle":
            self.canvas.setFocus()
            QTest.keyClick(self.win, "V")   # enough handles: the select tool
            self.events += 1
        table = ((0.30, self.click), (0.62, self.drag), (0.70, self.key),
                 (0.80, self.shortcut), (0.90, self.undo_redo), (0.95, self.tool),
                 (1.00, self.timeline))
        for edge, fn in table:
            if r < edge:
                return fn
        return self.click


def _unexpected_dialogs(win) -> list[str]:
    out = []
    modal = QApplication.activeModalWidget()
    if modal is not None:
        out.append(f"a modal {type(modal).__name__}: {modal.windowTitle()}")
    for w in QApplication.topLevelWidgets():
        if isinstance(w, QMessageBox) and w.isVisible():
            out.append(f"a message box: {w.text()}")
        elif isinstance(w, QDialog) and w.isVisible() and w is not win.help_dialog:
            out.append(f"a dialog: {w.windowTitle()}")
    return out


def _wait_idle(qtbot, win, timeout=60000):
    qtbot.waitUntil(lambda: not win.doc.busy, timeout=timeout)


@pytest.mark.parametrize("seed,count", SEEDS)
def test_monkey(make_window, qtbot, monkeypatch, seed, count):
    watch = Watch(monkeypatch)
    t0 = time.perf_counter()
    try:
        win = make_window(synchronous=False, rotations=None)
        _wait_idle(qtbot, win)
        monkey = Monkey(win, np.random.default_rng(seed), watch)
        while monkey.events < count and not watch.problems:
            fn = monkey.step()
            if fn == monkey.pause:
                fn()
                continue
            watch.timed(f"event {monkey.events} ({fn.__name__})", fn)
            found = _unexpected_dialogs(win)
            assert not found, f"seed {seed}, after {monkey.events} events: {found}"
        _wait_idle(qtbot, win)
        QApplication.processEvents()
        levels = {lvl: sum(1 for m, _ in win.messages if m == lvl) for lvl in
                  ("info", "warning", "error")}
        print(f"\nmonkey: shortcuts {len(monkey.triggered)} of {len(monkey.shortcuts)} "
              f"triggered, undo index moved {monkey.pushes} times")
        print(f"monkey: {win.doc.handle_count} handles, {win.undo.count()} undo steps, "
              f"{win.doc.path.name}, messages {levels}")
        for lvl, text in win.messages:
            if lvl != "info":
                print(f"  {lvl}: {text.splitlines()[0][:160]}")
        assert not watch.problems, f"seed {seed}: {watch.problems[:5]}"
        bugs = [t for lvl, t in win.messages if "Unexpected error" in t or "Traceback" in t]
        assert not bugs, f"seed {seed}: {bugs[0]}"
        _still_draggable(win, qtbot)
        _undo_all_gives_the_rest(win, qtbot)
        assert not watch.problems, f"seed {seed}: {watch.problems[:5]}"
    finally:
        watch.close()
    print(f"\nmonkey: seed {seed}, {monkey.events} events, {monkey.asked} dialogs asked for, "
          f"worst step {watch.worst:.2f} s, {time.perf_counter() - t0:.1f} s")


def _still_draggable(win, qtbot):
    from splineskin.app.model import commands
    doc = win.doc
    if doc.handle_count == 0:
        X = doc.points.reshape(-1, 2)
        win.undo.push(commands.AddHandleCommand(doc, X.mean(axis=0)))
    qtbot.waitUntil(lambda: doc.operator_ready or bool(doc.note), timeout=60000)
    win.canvas.fit()
    QApplication.processEvents()
    before = doc.points.copy()
    i = int(np.argmax(doc.handle_positions()[:, 0]))   # a handle in the view after the fit
    start = win.canvas.map_to_view(doc.handle_positions()[i])[0]
    win.canvas.set_tool("select")
    for kind, pos, button, buttons in (
            (QMouseEvent.Type.MouseButtonPress, start, Qt.LeftButton, Qt.LeftButton),
            (QMouseEvent.Type.MouseMove, start + (20, 10), Qt.NoButton, Qt.LeftButton),
            (QMouseEvent.Type.MouseMove, start + (40, 25), Qt.NoButton, Qt.LeftButton),
            (QMouseEvent.Type.MouseButtonRelease, start + (40, 25), Qt.LeftButton, Qt.NoButton)):
        vp = win.canvas.viewport()
        QApplication.sendEvent(vp, QMouseEvent(kind, QPointF(*pos), vp.mapToGlobal(QPointF(*pos)),
                                               button, buttons, Qt.NoModifier))
    _wait_idle(qtbot, win)
    assert not np.allclose(doc.points, before), f"not draggable: note {doc.note!r}"


def _undo_all_gives_the_rest(win, qtbot):
    doc = win.doc
    while win.undo.canUndo():
        win.undo.undo()
    _wait_idle(qtbot, win)
    rest = svgdoc.load(str(doc.path)).rest_points()
    assert doc.points.shape == rest.shape
    assert np.array_equal(doc.points, rest)


def test_a_refused_edit_leaves_no_undo_step(make_window):
    """Seed 27 found it: a bake refused inside QUndoCommand.redo (which Qt swallows) went to
    sys.excepthook and left a step on the stack; now the step is dropped and the reason said."""
    from splineskin.app.model import commands
    from splineskin.core.errors import SplineSkinError
    win = make_window()
    before = win.doc.points.copy()

    class Refused(commands.AddHandleCommand):
        def apply(self):
            super().apply()
            raise SplineSkinError("baking the deformed drawing changed its structure")

    win.undo.push(Refused(win.doc, [200.0, 150.0]))
    assert win.undo.count() == 0 and win.doc.handle_count == 0
    assert np.array_equal(win.doc.points, before)
    assert win.messages[-1] == ("error", "baking the deformed drawing changed its structure")
