"""The status bar's permanent widgets: the job's name, its progress, Cancel, and the stats line.

:class:`StatusLine` owns those widgets, the frame times of the drag (for the fps figure) and
the timer that refreshes the stats twice a second. It reads the document and the canvas,
never writes them; Cancel calls the function it is given.
"""
from __future__ import annotations

import statistics
from collections import deque
from typing import Callable

import numpy as np
from PySide6.QtCore import QObject, Qt, QTimer
from PySide6.QtWidgets import QLabel, QProgressBar, QPushButton, QStatusBar

#: The progress label's width (px): long job names are elided, never wrapped.
PROGRESS_LABEL_PX = 260
#: Frame times kept for the fps figure (the median of the last ones).
FRAME_WINDOW = 30


class StatusLine(QObject):
    """Builds and owns ``lbl_job``, ``progress``, ``btn_cancel`` and ``lbl_stats`` in
    ``status_bar``. ``doc`` and ``canvas`` are read for the stats; ``cancel()`` is what the
    Cancel button calls. UI thread only."""

    def __init__(self, status_bar: QStatusBar, doc, canvas, cancel: Callable[[], None]):
        super().__init__(status_bar)
        self._doc, self._canvas = doc, canvas
        self._frames: deque[float] = deque(maxlen=FRAME_WINDOW)
        self.lbl_stats = QLabel()
        self.lbl_job = QLabel()   # the job's name, elided to one line beside the bar
        self.lbl_job.setFixedWidth(PROGRESS_LABEL_PX)
        self.lbl_job.setVisible(False)
        self.progress = QProgressBar()
        self.progress.setRange(0, 1000)
        self.progress.setFixedWidth(110)
        self.progress.setTextVisible(True)
        self.progress.setFormat("%p%")
        self.progress.setVisible(False)
        status_bar.addPermanentWidget(self.lbl_job)
        self.btn_cancel = QPushButton("Cancel")
        self.btn_cancel.setVisible(False)
        self.btn_cancel.clicked.connect(cancel)
        status_bar.addPermanentWidget(self.progress)
        status_bar.addPermanentWidget(self.btn_cancel)
        status_bar.addPermanentWidget(self.lbl_stats)
        self._fps_timer = QTimer(self)
        self._fps_timer.setInterval(500)
        self._fps_timer.timeout.connect(self.update_stats)
        self._fps_timer.start()
        self.update_stats()

    def on_busy(self, busy: bool, label: str) -> None:
        """A job started (``busy``, with its name) or ended."""
        self.progress.setVisible(busy)
        self.btn_cancel.setVisible(busy)
        self.lbl_job.setVisible(busy)
        if busy:
            self.progress.setValue(0)
            metrics = self.lbl_job.fontMetrics()
            self.lbl_job.setText(metrics.elidedText(label, Qt.ElideRight, PROGRESS_LABEL_PX - 8))
            self.lbl_job.setToolTip(label)
        self.update_stats()

    def on_progress(self, fraction: float, label: str = "") -> None:
        self.progress.setValue(int(1000 * max(0.0, min(1.0, fraction))))

    def on_frame(self, dt: float) -> None:
        """The canvas painted a frame in ``dt`` seconds."""
        if dt < 1.0:
            self._frames.append(dt)

    def fps(self) -> float:
        """Frames per second of the last frames (median), 0 before any."""
        if not self._frames:
            return 0.0
        return 1.0 / max(statistics.median(self._frames), 1e-6)

    def update_stats(self) -> None:
        """Curves, handles, the last solve's time, fps while dragging, the document's note."""
        d = self._doc
        solve = f"{d.last_solve_ms:.2f} ms" if np.isfinite(d.last_solve_ms) else "—"
        if d.note:
            state = f" · {d.note}"
        else:
            state = "" if d.operator_ready or d.handle_count == 0 else " · weights pending"
        # frames per second only while a drag makes frames (idle, the figure means nothing)
        fps = f" · {self.fps():.0f} fps" if self._canvas.dragging and self._frames else ""
        self.lbl_stats.setText(f"{d.art_curve_count} curves · {d.handle_count} handles · "
                               f"solve {solve}{fps}{state}")

