"""Start the editor: ``run_editor`` is what ``splineskin [FILE] [--rig R] [--screenshot OUT]``
calls (``app/shell/launch.py``)."""
from __future__ import annotations

import os
import sys
from pathlib import Path


def parse_size(size: str) -> tuple[int, int]:
    """(width, height) of a ``WxH`` window size; ValueError naming what was expected."""
    try:
        w, h = (int(v) for v in str(size).lower().split("x"))
    except ValueError:
        raise ValueError(f"size must look like 1280x800, got {size!r}") from None
    if w < 200 or h < 150:
        raise ValueError(f"size must be at least 200x150, got {size!r}")
    return w, h


def application():
    """The QApplication (created once; high-DPI scale factors passed through unrounded)."""
    from PySide6.QtCore import Qt
    from PySide6.QtGui import QGuiApplication
    from PySide6.QtWidgets import QApplication
    app = QApplication.instance()
    if app is None:
        QGuiApplication.setHighDpiScaleFactorRoundingPolicy(
            Qt.HighDpiScaleFactorRoundingPolicy.PassThrough)
        app = QApplication(sys.argv[:1])
        app.setOrganizationName("SplineSkin")
        app.setApplicationName("SplineSkin")
    return app


def wait_until(predicate, timeout_s: float = 120.0) -> bool:
    """Run the event loop until ``predicate()`` is true (offscreen tools only)."""
    import time
    from PySide6.QtCore import QCoreApplication, QEventLoop
    deadline = time.monotonic() + timeout_s
    while not predicate():
        if time.monotonic() > deadline:
            return False
        QCoreApplication.processEvents(QEventLoop.AllEvents, 50)
    return True


def run_editor(file=None, rig=None, screenshot=None, size="1280x800") -> int:
    """Open the editor on ``file`` (an SVG or a rig; default: the bundled sample).

    With ``screenshot`` (a PNG path) the window is rendered offscreen at ``size``, the drawing
    fitted (and, with ``rig``, deformed once its weights are ready), saved with QWidget.grab,
    and the function returns without entering the event loop. Returns the exit code.
    """
    width, height = parse_size(size)
    if screenshot and not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
        os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
    app = application()
    from splineskin.app.shell.messages import route_python_warnings
    from splineskin.app.shell.window import SAMPLE, MainWindow
    win = MainWindow(quiet=bool(screenshot))
    route_python_warnings(win)  # to the status bar and the Problems dock, not the terminal

    def hook(exc_type, exc, tb):
        sys.__excepthook__(exc_type, exc, tb)
        try:
            win.report_exception(exc_type, exc, tb)
        except Exception:  # the hook must never raise itself
            pass

    sys.excepthook = hook
    path = Path(file) if file else SAMPLE
    win.resize(width, height)
    win.show()
    ok = True
    if path.exists() or file:
        ok = win.open_path(path, confirm=False)
    else:
        win.report("warning", f"the sample drawing {path} is missing; use File ▸ Open")
    if ok and rig:
        ok = win.load_rig_onto_current(rig)
    if not screenshot:
        win.recovery.offer()   # a session that crashed: restore or discard (non-modal)
    if screenshot:
        app.processEvents()
        if win.doc.handle_count:
            wait_until(lambda: win.doc.operator_ready or not win.doc.busy, 300)
            app.processEvents()
        win.canvas.fit()
        app.processEvents()
        image = win.grab()
        out = Path(screenshot)
        out.parent.mkdir(parents=True, exist_ok=True)
        if not image.save(str(out)):
            print(f"splineskin: error: cannot write {out}", file=sys.stderr)
            return 2
        for level, text in win.messages:
            if level in ("error", "warning"):
                print(f"splineskin: {level}: {text.splitlines()[0]}", file=sys.stderr)
        win.doc.shutdown()
        return 0 if ok else 2
    rc = app.exec()
    win.doc.shutdown()
    return int(rc)
