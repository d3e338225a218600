"""The timeline dock: frame ruler and key rows, transport buttons, playback, key editing.

:class:`TimelineView` paints a frame ruler with the current-frame cursor (click or drag on it,
or on the rows, to scrub) and one row per handle with a diamond at every key (filled where that
handle's transform changes at the key; the selected handle's row is highlighted); drag a
diamond to retime its key (every handle's diamond of that key moves with it).
:class:`Player` advances the frame on a QTimer at ``1000 / fps`` ms (each step is the regular
solve, ``EditorDocument.set_frame``); it stops at the last frame unless looping.
:class:`TimelineDock` puts them together with the buttons (first / previous key / play / next
key / last, loop, Set Key, Delete Key, the ease of the key at the current frame, fps, frame
count, onion skin) and the poses list (``app/animation/poses.py``).

Every key edit is a :class:`splineskin.app.model.commands.SetAnimationCommand` on the window's undo
stack; the dock mirrors the document through ``frameChanged`` / ``keysChanged``.

Thread: UI thread only.
"""
from __future__ import annotations

import numpy as np
from PySide6.QtCore import QPointF, QRectF, QSize, Qt, QTimer, Signal
from PySide6.QtGui import QAction, QBrush, QColor, QKeySequence, QPainter, QPen, QPolygonF
from PySide6.QtWidgets import (QCheckBox, QComboBox, QDockWidget, QDoubleSpinBox, QHBoxLayout,
                               QLabel, QSpinBox, QSplitter, QToolButton, QVBoxLayout, QWidget)

from splineskin.app.model import commands
from splineskin.app.animation.poses import PosesPanel
from splineskin.core.anim import easing
from splineskin.core.anim.keys import MAX_FPS, MAX_FRAMES
from splineskin.core.errors import SplineSkinError

RULER_PX = 22
ROW_PX = 18
LABEL_PX = 70
DIAMOND_PX = 5.0
#: Merge ids of the spin boxes' undo commands (one undo step per run of edits).
MERGE_FPS, MERGE_FRAMES = 7101, 7102
CUSTOM_EASE = "custom"


class Player:
    """Plays the document's frames on a QTimer (``1000 / fps`` ms a frame)."""

    def __init__(self, doc, parent, held=lambda: False):
        self.doc = doc
        self.loop = True
        self.held = held          # True while the user drags a handle: the frame waits
        self.timer = QTimer(parent)
        self.timer.timeout.connect(self._step)

    @property
    def playing(self) -> bool:
        return self.timer.isActive()

    def play(self) -> None:
        if self.doc.frame >= self.doc.frames - 1 and not self.loop:
            self.doc.set_frame(0)
        self.timer.setInterval(max(1, round(1000.0 / self.doc.fps)))
        self.timer.start()

    def stop(self) -> None:
        if self.timer.isActive():
            self.timer.stop()
            self.doc.set_frame(self.doc.frame, final=True)   # the refined pose once stopped

    def toggle(self) -> None:
        self.stop() if self.playing else self.play()

    def _step(self) -> None:
        d = self.doc
        if not d.has_keys:
            self.stop()
            return
        if self.held():
            return
        nxt = d.frame + 1
        if nxt >= d.frames:
            if not self.loop:
                self.stop()
                return
            nxt = 0
        d.set_frame(nxt)


class TimelineView(QWidget):
    """Ruler + key rows (module docstring). ``scrubbed(int)`` while clicking / dragging the
    ruler or the rows; ``keyMoved(from, to)`` when a key's diamond is dragged to another frame
    (the diamonds of every handle move together: a key is a whole pose)."""

    scrubbed = Signal(int)
    keyMoved = Signal(int, int)
    spacePressed = Signal()

    def __init__(self, doc, parent=None):
        super().__init__(parent)
        self.doc = doc
        self.selected = -1
        self._drag_key: int | None = None      # the frame of the key being dragged
        self._drag_to: int | None = None
        self.setMinimumHeight(RULER_PX + ROW_PX)
        self.setFocusPolicy(Qt.ClickFocus)
        for sig in (doc.frameChanged, doc.keysChanged, doc.handlesChanged):
            sig.connect(self.update)

    def sizeHint(self) -> QSize:
        return QSize(600, RULER_PX + ROW_PX * max(3, self.doc.handle_count) + 4)

    def set_selected(self, index: int) -> None:
        self.selected = index
        self.update()

    # -- geometry ----------------------------------------------------------------------------
    def _step(self) -> float:
        return max(1.0, (self.width() - LABEL_PX - 10) / max(1, self.doc.frames))

    def x_of(self, frame: float) -> float:
        """Centre of ``frame``'s cell (widget px)."""
        return LABEL_PX + (frame + 0.5) * self._step()

    def frame_at(self, x: float) -> int:
        return int(np.clip(np.floor((x - LABEL_PX) / self._step()), 0, self.doc.frames - 1))

    # -- input -------------------------------------------------------------------------------
    def keyPressEvent(self, event) -> None:
        if event.key() == Qt.Key_Space and not event.isAutoRepeat():
            self.spacePressed.emit()
            event.accept()
            return
        super().keyPressEvent(event)

    def key_under(self, x: float, y: float) -> int | None:
        """The frame of the key whose diamond is under (x, y) in the rows, else None."""
        if y < RULER_PX or self.doc.animation is None:
            return None
        hits = [k.frame for k in self.doc.animation.keys
                if abs(self.x_of(k.frame) - x) <= DIAMOND_PX + 2]
        return min(hits, key=lambda f: abs(self.x_of(f) - x)) if hits else None

    def mousePressEvent(self, event) -> None:
        if event.button() == Qt.LeftButton:
            pos = event.position()
            self._drag_key = self.key_under(pos.x(), pos.y())
            self._drag_to = self._drag_key
            self.scrubbed.emit(self.frame_at(pos.x()) if self._drag_key is None else self._drag_key)
            event.accept()

    def mouseMoveEvent(self, event) -> None:
        if event.buttons() & Qt.LeftButton:
            f = self.frame_at(event.position().x())
            if self._drag_key is not None:     # retiming a key: show where it would land
                if f != self._drag_to:
                    self._drag_to = f
                    self.update()
            elif f != self.doc.frame:
                self.scrubbed.emit(f)
            event.accept()

    def mouseReleaseEvent(self, event) -> None:
        if event.button() == Qt.LeftButton and self._drag_key is not None:
            start, to = self._drag_key, self._drag_to
            self._drag_key = self._drag_to = None
            self.update()
            if to is not None and to != start:
                self.keyMoved.emit(start, to)
            event.accept()

    # -- painting ----------------------------------------------------------------------------
    def paintEvent(self, event) -> None:
        d = self.doc
        p = QPainter(self)
        p.setRenderHint(QPainter.Antialiasing, True)
        w, h, step, n = self.width(), self.height(), self._step(), d.frames
        p.fillRect(self.rect(), QColor("#f4f4f5"))
        p.fillRect(QRectF(0, 0, w, RULER_PX), QColor("#e3e4e7"))
        every = next(e for e in (1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 5000, 10000)
                     if e * step >= 28 or e >= n)
        p.setPen(QPen(QColor("#6b6e74"), 1))
        for f in range(n):
            x = self.x_of(f)
            if f % every == 0:
                p.drawLine(QPointF(x, RULER_PX - 8), QPointF(x, RULER_PX))
                p.drawText(QRectF(x - 20, 1, 40, RULER_PX - 9), Qt.AlignCenter, str(f))
            elif step >= 4:
                p.drawLine(QPointF(x, RULER_PX - 3), QPointF(x, RULER_PX))
        keys = d.animation.keys if d.animation is not None else []
        for j in range(d.handle_count):
            y = RULER_PX + j * ROW_PX
            if j == self.selected:
                p.fillRect(QRectF(0, y, w, ROW_PX), QColor(230, 126, 34, 60))
            p.setPen(QPen(QColor("#c9cacf"), 1))
            p.drawLine(QPointF(0, y + ROW_PX), QPointF(w, y + ROW_PX))
            p.setPen(QPen(QColor("#303236"), 1))
            p.drawText(QRectF(6, y, LABEL_PX - 8, ROW_PX), Qt.AlignVCenter | Qt.AlignLeft,
                       f"handle {j + 1}")
            prev = None
            for key in keys:
                T = key.transforms[j] if j < len(key.transforms) else None
                changed = prev is None or T is None or not np.allclose(T, prev, atol=1e-9)
                self._diamond(p, self.x_of(key.frame), y + ROW_PX / 2, changed)
                prev = T
        if self._drag_key is not None and self._drag_to not in (None, self._drag_key):
            gx = self.x_of(self._drag_to)        # where the dragged key would land
            p.setPen(QPen(QColor("#7a4b00"), 1, Qt.DashLine))
            p.drawLine(QPointF(gx, RULER_PX), QPointF(gx, h))
            for j in range(d.handle_count):
                self._diamond(p, gx, RULER_PX + j * ROW_PX + ROW_PX / 2, False)
        x = self.x_of(d.frame)
        p.setPen(QPen(QColor("#1f5fbf"), 2))
        p.drawLine(QPointF(x, RULER_PX), QPointF(x, h))
        label = str(d.frame)         # the cursor's flag carries the frame number
        half = max(step / 2, 5.0 + 3.5 * len(label))
        p.setPen(Qt.NoPen)
        p.setBrush(QBrush(QColor("#1f5fbf")))
        p.drawRoundedRect(QRectF(x - half, 1, 2 * half, RULER_PX - 2), 3, 3)
        p.setPen(QPen(QColor("white"), 1))
        p.drawText(QRectF(x - half, 1, 2 * half, RULER_PX - 2), Qt.AlignCenter, label)
        p.end()

    @staticmethod
    def _diamond(p: QPainter, x: float, y: float, filled: bool) -> None:
        r = DIAMOND_PX
        poly = QPolygonF([QPointF(x, y - r), QPointF(x + r, y), QPointF(x, y + r),
                          QPointF(x - r, y)])
        p.setPen(QPen(QColor("#7a4b00"), 1.2))
        p.setBrush(QBrush(QColor("#f5a623") if filled else QColor("#fff4dc")))
        p.drawPolygon(poly)


class TimelineDock(QDockWidget):
    """The dock (module docstring). ``onionToggled(bool)`` when its onion box changes."""

    onionToggled = Signal(bool)

    def __init__(self, window):
        super().__init__("Timeline", window)
        self.setObjectName("TimelineDock")
        self.win = window
        self.doc = doc = window.doc
        self.player = Player(doc, self, held=lambda: window.canvas.dragging)
        self.actions: dict[str, QAction] = {}
        self._syncing = False
        split = QSplitter(Qt.Horizontal, self)
        left, right = QWidget(split), QWidget(split)
        lay = QVBoxLayout(left)
        lay.setContentsMargins(4, 2, 2, 2)
        lay.setSpacing(2)
        timing = self._build_bar(lay)
        self.view = TimelineView(doc, left)
        self.view.scrubbed.connect(self.scrub)
        self.view.keyMoved.connect(self.move_key)
        lay.addWidget(self.view, 1)
        side = QVBoxLayout(right)
        side.setContentsMargins(2, 2, 4, 2)
        side.setSpacing(2)
        side.addLayout(timing)
        self.poses = PosesPanel(window, right)
        side.addWidget(self.poses, 1)
        split.addWidget(left)
        split.addWidget(right)
        split.setStretchFactor(0, 4)
        split.setStretchFactor(1, 1)
        split.setChildrenCollapsible(False)
        body = split
        self.setWidget(body)
        doc.frameChanged.connect(self._sync)
        doc.keysChanged.connect(self._sync)
        doc.handlesChanged.connect(self._sync)
        window.canvas.selectionChanged.connect(self.view.set_selected)
        window.canvas.spaceTapped.connect(self.toggle_play)
        self.view.spacePressed.connect(self.toggle_play)
        self._sync()

    # -- construction ------------------------------------------------------------------------
    def _button(self, text, slot, tip, shortcut=None, checkable=False, name=None):
        """A tool button and its action; the action (window-wide shortcut) is also in
        ``actions[name]`` for the Animation menu."""
        act = QAction(text, self)
        act.setToolTip(f"{tip} ({shortcut})" if shortcut else tip)
        act.setStatusTip(tip)
        act.setCheckable(checkable)
        if shortcut and shortcut != "Space":    # Space is the canvas's tap (pan on drag)
            act.setShortcut(QKeySequence(shortcut))
            self.win.addAction(act)
        act.triggered.connect(slot)
        b = QToolButton(self)
        b.setDefaultAction(act)
        b.setAutoRaise(True)
        self.actions[name or tip] = act
        return b, act

    def _build_bar(self, column: QVBoxLayout) -> QVBoxLayout:
        """The transport and key row (into ``column``); returns the timing rows (fps, frames,
        onion skin, frame number) for the side column."""
        bar = QHBoxLayout()
        bar.setSpacing(2)
        column.addLayout(bar)
        specs = [("|◀", self.first, "First frame", "Home", "first"),
                 ("◆◀", self.prev_key, "Previous key", "[", "prev_key"),
                 ("‹", self.prev_frame, "Previous frame", ",", "prev_frame"),
                 ("▶", self.toggle_play, "Play / pause", "Space", "play"),
                 ("›", self.next_frame, "Next frame", ".", "next_frame"),
                 ("▶◆", self.next_key, "Next key", "]", "next_key"),
                 ("▶|", self.last, "Last frame", "End", "last")]
        for text, slot, tip, sc, name in specs:
            b, act = self._button(text, slot, tip, sc, name=name)
            bar.addWidget(b)
        self.btn_play = bar.itemAt(3).widget()
        b, self.act_loop = self._button("Loop", self.set_loop, "Loop playback", "L",
                                        checkable=True, name="loop")
        self.act_loop.setChecked(self.player.loop)
        bar.addWidget(b)
        bar.addSpacing(8)
        b, _ = self._button("Set Key", self.set_key, "Set a key at this frame from the handles",
                            "K", name="set_key")
        bar.addWidget(b)
        b, _ = self._button("Delete Key", self.delete_key, "Delete the key at this frame",
                            "Shift+K", name="delete_key")
        bar.addWidget(b)
        self.ease = QComboBox(self)
        self.ease.addItems(list(easing.NAMES))
        self.ease.setToolTip("Ease of the segment leaving the key at this frame")
        self.ease.setMinimumContentsLength(8)
        self.ease.currentTextChanged.connect(self.set_ease)
        bar.addWidget(self.ease)
        bar.addStretch(1)
        self.fps = QDoubleSpinBox(self)
        self.fps.setRange(1, MAX_FPS)
        self.fps.setDecimals(0)
        self.fps.setSuffix(" fps")
        self.fps.valueChanged.connect(self.set_fps)
        self.frames = QSpinBox(self)
        self.frames.setRange(1, MAX_FRAMES)
        self.frames.setSuffix(" frames")
        self.frames.valueChanged.connect(self.set_frames)
        timing = QVBoxLayout()
        row = QHBoxLayout()
        row.addWidget(self.fps)
        row.addWidget(self.frames)
        timing.addLayout(row)
        row = QHBoxLayout()
        self.onion = QCheckBox("Onion skin", self)
        self.onion.setToolTip("Draw the previous and next frames faintly under the art (O)")
        self.onion.toggled.connect(self.onionToggled)
        row.addWidget(self.onion)
        row.addStretch(1)
        self.lbl_frame = QLabel(self)
        row.addWidget(self.lbl_frame)
        timing.addLayout(row)
        return timing

    # -- mirroring ---------------------------------------------------------------------------
    def _sync(self, *_) -> None:
        d = self.doc
        self._syncing = True
        try:
            self.fps.setValue(d.fps)
            keys = d.key_frames()
            self.frames.setMinimum(max(1, (max(keys) + 1) if keys else 1))
            self.frames.setValue(d.frames)
            key = d.animation.key_at(d.frame) if d.animation is not None else None
            self.ease.setEnabled(key is not None)
            if key is not None:
                name = key.ease if isinstance(key.ease, str) else CUSTOM_EASE
                if self.ease.findText(name) < 0:
                    self.ease.addItem(name)
                self.ease.setCurrentText(name)
            mark = " ◆" if key is not None else ""
            self.lbl_frame.setText(f"frame {d.frame} / {d.frames - 1}{mark}")
        finally:
            self._syncing = False
        self.btn_play.defaultAction().setText("||" if self.player.playing else "▶")
        self.view.updateGeometry()
        self.view.update()

    # -- commands ----------------------------------------------------------------------------
    def _push(self, new, text: str, merge: int = -1) -> None:
        try:
            self.win.undo.push(commands.SetAnimationCommand(self.doc, new, text, merge))
        except SplineSkinError as err:
            self.win.report("error", str(err))

    def scrub(self, frame: int) -> None:
        self.player.stop() if self.player.playing else None
        self.doc.set_frame(frame, final=True)

    def set_key(self) -> None:
        try:
            anim = self.doc.keyed()
        except SplineSkinError as err:
            self.win.report("error", str(err))
            return
        self._push(anim, f"Set Key at {self.doc.frame}")

    def delete_key(self) -> None:
        d = self.doc
        if d.animation is None or d.animation.key_at(d.frame) is None:
            self.win.report("info", f"no key at frame {d.frame}")
            return
        anim = d.edited_animation()
        anim.delete_key(d.frame)
        self._push(anim, f"Delete Key at {d.frame}")

    def move_key(self, frame: int, to: int) -> None:
        """Retime the key at ``frame`` to ``to`` (one undo step); the cursor follows it."""
        anim = self.doc.edited_animation()
        try:
            anim.move_key(frame, to)
        except SplineSkinError as err:
            self.win.report("error", str(err))
            return
        self.doc.frame = to
        self._push(anim, f"Move Key {frame} → {to}")

    def set_ease(self, name: str) -> None:
        d = self.doc
        if self._syncing or name == CUSTOM_EASE or d.animation is None:
            return
        key = d.animation.key_at(d.frame)
        if key is None or key.ease == name:
            return
        anim = d.edited_animation()
        anim.key_at(d.frame).ease = easing.check_ease(name)
        self._push(anim, f"Ease {name} at {d.frame}")

    def set_fps(self, value: float) -> None:
        if self._syncing or value == self.doc.fps:
            return
        anim = self.doc.edited_animation()
        anim.fps = float(value)
        self._push(anim, "Frame Rate", MERGE_FPS)
        if self.player.playing:
            self.player.timer.setInterval(max(1, round(1000.0 / anim.fps)))

    def set_frames(self, value: int) -> None:
        d = self.doc
        if self._syncing or value == d.frames:
            return
        keys = d.key_frames()
        if keys and value <= max(keys):
            self.win.report("error", f"the animation needs at least {max(keys) + 1} frames "
                                     f"(a key sits at frame {max(keys)})")
            return
        anim = d.edited_animation()
        anim.frames = int(value)
        self._push(anim, "Frame Count", MERGE_FRAMES)

    def set_loop(self, on: bool) -> None:
        self.player.loop = bool(on)

    def toggle_play(self) -> None:
        self.player.toggle()
        self._sync()

    def first(self) -> None:
        self.scrub(0)

    def last(self) -> None:
        self.scrub(self.doc.frames - 1)

    def prev_key(self) -> None:
        before = [f for f in self.doc.key_frames() if f < self.doc.frame]
        if before:
            self.scrub(before[-1])

    def prev_frame(self) -> None:
        self.scrub(self.doc.frame - 1)

    def next_frame(self) -> None:
        self.scrub(self.doc.frame + 1)

    def next_key(self) -> None:
        after = [f for f in self.doc.key_frames() if f > self.doc.frame]
        if after:
            self.scrub(after[0])
