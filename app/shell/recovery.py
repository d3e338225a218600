"""Autosave and recovery: a copy of the session that survives a crash or a ``kill -9``.

:class:`Recovery` (one per window, built by the window) owns the session's recovery copy: a
rig (``*.skin.json``, :mod:`splineskin.core.rig`'s format: handles, the current pose, kinds,
keys, settings) whose ``source`` names the drawing (its absolute path and SHA-256) and whose
``recovery`` object says which session wrote it (name, path, sha256, pid, token, time). It
lives in :func:`recovery_folder` (``$XDG_STATE_HOME/splineskin/``, ``~/.local/state/splineskin/``
when unset, Qt's AppLocalDataLocation off Linux), one file per session,
``session-PID-TOKEN.skin.json`` (a random token: two windows of one process never share a
name), with ``session-PID-TOKEN.lock`` held under an exclusive ``flock`` for the session's life
(the kernel drops it when the process dies, however it dies) and, when the drawing is not a
file on disk (a bake, an SVG carried by a reference rig), ``session-PID-TOKEN-rest.svg``.

Rules that live here:

* a change (the undo stack's index, the pose, the handles, keys, settings) starts a one-shot
  timer of :data:`DELAY_MS`; when it fires the rig is serialised on the UI thread (a few
  microseconds per handle) and written atomically (:func:`splineskin.core.fileio.write_atomic`)
  on :func:`splineskin.core.parallel.side_thread`, never on the UI thread; ``written(path)``
  follows on the UI thread. A clean undo stack (nothing unsaved) removes the copy instead;
* a clean close (:meth:`Recovery.close`) removes the copy and its lock;
* another session's copy is offered (:meth:`Recovery.leftovers`) only when its lock can be
  taken, i.e. the session that wrote it is gone; restoring (:meth:`Recovery.restore`) opens
  the drawing (the recorded file when its SHA-256 matches, else the rest copy beside the rig)
  and the rig, and leaves the window modified; restoring or discarding removes the old copy.

Thread: UI thread, except the write job (the side thread), which touches only its own bytes,
paths and :attr:`Recovery._lock` (a ``threading.Lock`` that keeps a write from landing after
:meth:`Recovery.close` removed the copy).
"""
from __future__ import annotations

import json
import os
import secrets
import sys
import threading
import time
from pathlib import Path

from PySide6.QtCore import QObject, QStandardPaths, QTimer, Signal
from PySide6.QtWidgets import QMessageBox

from splineskin.core import fileio, parallel
from splineskin.core import rig as crig
from splineskin.core.errors import SplineSkinError
from splineskin.core.svg import document as svgdoc

try:   # Linux and macOS: an advisory lock the kernel drops with the process
    import fcntl
except ImportError:   # pragma: no cover - Windows: liveness by pid only
    fcntl = None

#: Milliseconds from the last change to the write (the issue asks for at most 5 s).
DELAY_MS = 1500
PREFIX = "session-"
SUFFIX = ".skin.json"


def recovery_folder() -> Path:
    """``$XDG_STATE_HOME/splineskin``; ``~/.local/state/splineskin`` when it is unset (Linux
    and the BSDs); Qt's AppLocalDataLocation + ``/recovery`` elsewhere. Not created here."""
    state = os.environ.get("XDG_STATE_HOME")
    if state:
        return Path(state) / "splineskin"
    if sys.platform.startswith(("linux", "freebsd", "openbsd", "netbsd")):
        return Path.home() / ".local" / "state" / "splineskin"
    base = QStandardPaths.writableLocation(QStandardPaths.AppLocalDataLocation)
    return Path(base) / "recovery"


def _take_lock(path: Path):
    """An open file holding an exclusive lock on ``path``, or None when another holds it."""
    f = open(path, "a+")
    if fcntl is None:   # pragma: no cover
        return f
    try:
        fcntl.flock(f.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        f.close()
        return None
    return f


def _pid_alive(pid: int) -> bool:   # pragma: no cover - only where there is no flock
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:
        return True
    return True


def _companions(copy: Path) -> list[Path]:
    stem = copy.name[:-len(SUFFIX)]
    return [copy, copy.with_name(stem + ".lock"), copy.with_name(stem + "-rest.svg")]


def describe(copy: Path) -> dict:
    """The ``recovery`` object of a copy (drawing name, path, sha256, pid, time); {} when it
    cannot be read."""
    try:
        data = json.loads(copy.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    info = data.get("recovery") if isinstance(data, dict) else None
    return info if isinstance(info, dict) else {}


class Recovery(QObject):
    """The window's recovery copy (module docstring). ``win`` is the
    :class:`~splineskin.app.shell.window.MainWindow` (its document, undo stack, ``opened()``,
    ``report()``, ``quiet``).

    Signals: written(str path) after each write, failed(str why) when one could not be
    written (both on the UI thread); offered(list of paths) when :meth:`offer` found copies
    of sessions that are gone.
    """

    written = Signal(str)
    failed = Signal(str)
    offered = Signal(list)

    def __init__(self, win, folder: Path | None = None, delay_ms: int = DELAY_MS):
        super().__init__(win)
        self._win = win
        self.folder = Path(folder) if folder is not None else recovery_folder()
        stem = f"{PREFIX}{os.getpid()}-{secrets.token_hex(4)}"
        self.path = self.folder / (stem + SUFFIX)
        self._rest_path = self.folder / (stem + "-rest.svg")
        self._lock = threading.Lock()
        self._closed = False
        self._lock_file = None
        self._rest_of = None           # the source whose rest copy is written
        self._restored = False         # restored work not saved to any file yet
        self.pending: list[Path] = []  # copies offered and not yet restored or discarded
        self.box: QMessageBox | None = None
        self._timer = QTimer(self)
        self._timer.setSingleShot(True)
        self._timer.setInterval(int(delay_ms))
        self._timer.timeout.connect(self.save_now)
        d = win.doc
        for sig in (win.undo.indexChanged, d.transformsChanged, d.handlesChanged,
                    d.keysChanged, d.settingsChanged, d.jointsChanged, d.sourceChanged):
            sig.connect(self.changed)
        win.undo.cleanChanged.connect(self._clean_changed)
        self.failed.connect(lambda why: win.report("warning", f"no recovery copy: {why}"))

    def _clean_changed(self, clean: bool) -> None:
        if clean:
            self._restored = False
        self.changed()

    # ------------------------------------------------------------------ writing
    def changed(self, *_args) -> None:
        """Something in the session changed: write within :data:`DELAY_MS` of the last one."""
        if not self._closed:
            self._timer.start()

    def save_now(self) -> bool:
        """Serialise the session now and write it on the side thread (False: nothing to keep,
        the copy is removed)."""
        win, doc = self._win, self._win.doc
        if self._closed:
            return False
        if doc.source is None or win.undo.isClean() and not self._restored:
            self._remove_files()
            return False
        data, rest = self._serialise()
        if self._lock_file is None:
            self.folder.mkdir(parents=True, exist_ok=True)
            self._lock_file = _take_lock(self.path.with_name(self.path.name[:-len(SUFFIX)]
                                                            + ".lock"))
        parallel.side_thread().submit(self._write, data, rest)
        return True

    def _serialise(self) -> tuple[bytes, bytes | None]:
        doc = self._win.doc
        on_disk = doc.path is not None and not doc.baked
        path = str(Path(doc.path).resolve()) if on_disk else None
        rest = None
        if not on_disk and self._rest_of is not doc.source:
            rest, self._rest_of = doc.source.source, doc.source
        name = path if on_disk else self._rest_path.name
        data = crig.rig_to_dict(doc.to_rig({"name": name, "sha256": doc.source.sha256}))
        data["recovery"] = {
            "drawing": Path(doc.source.name or "drawing.svg").name, "path": path,
            "sha256": doc.source.sha256, "pid": os.getpid(), "saved": time.time(),
            "rig_path": str(self._win.rig_path) if self._win.rig_path else None,
            "frame": int(doc.frame)}
        return (json.dumps(data, indent=1) + "\n").encode("utf-8"), rest

    def _write(self, data: bytes, rest: bytes | None) -> None:   # the side thread
        with self._lock:
            if self._closed:
                return
            try:
                if rest is not None:
                    fileio.write_atomic(self._rest_path, rest)
                fileio.write_atomic(self.path, data)
            except OSError as err:
                self.failed.emit(str(err))
                return
        self.written.emit(str(self.path))

    def _remove_files(self) -> None:
        with self._lock:
            for p in (self.path, self._rest_path):
                p.unlink(missing_ok=True)
        self._rest_of = None

    def close(self) -> None:
        """A clean close: no more writes, the copy, its rest drawing and its lock removed."""
        self._timer.stop()
        with self._lock:
            self._closed = True
        for p in _companions(self.path):
            p.unlink(missing_ok=True)
        self._release()

    def abandon(self) -> None:
        """Stop as a crash would (tests): no more writes, the copy left, the lock dropped."""
        self._timer.stop()
        with self._lock:
            self._closed = True
        self._release()

    def _release(self) -> None:
        if self._lock_file is not None:
            self._lock_file.close()
            self._lock_file = None

    # ------------------------------------------------------------------ offering
    def leftovers(self) -> list[Path]:
        """Copies of sessions that are gone (their lock is free), newest first."""
        if not self.folder.is_dir():
            return []
        out = []
        for copy in self.folder.glob(PREFIX + "*" + SUFFIX):
            if copy == self.path or not self._is_orphan(copy):
                continue
            out.append(copy)
        return sorted(out, key=lambda p: p.stat().st_mtime if p.exists() else 0, reverse=True)

    def _is_orphan(self, copy: Path) -> bool:
        lock = _companions(copy)[1]
        if fcntl is None:   # pragma: no cover
            return not _pid_alive(int(describe(copy).get("pid", 0)))
        held = _take_lock(lock)
        if held is None:
            return False
        held.close()
        return True

    def offer(self) -> list[Path]:
        """Look for copies of sessions that are gone; offer the newest: a non-modal question
        (Restore / Discard) unless the window is quiet (then :meth:`accept` or :meth:`decline`).
        Returns the copies found."""
        self.pending = self.leftovers()
        if not self.pending:
            return []
        self.offered.emit(list(self.pending))
        info = describe(self.pending[0])
        when = time.strftime("%Y-%m-%d %H:%M", time.localtime(info.get("saved", 0)))
        text = (f"SplineSkin stopped without closing while {info.get('drawing', 'a drawing')} "
                f"was open (last saved for recovery {when}). Restore that drawing and its pose?")
        self._win.report("info", f"a recovery copy of {info.get('drawing', 'a drawing')} "
                                 f"from {when} is there: restore or discard it")
        if not self._win.quiet:
            self.box = QMessageBox(QMessageBox.Question, "Recover unsaved work", text,
                                   QMessageBox.Yes | QMessageBox.Discard, self._win)
            self.box.button(QMessageBox.Yes).setText("Restore")
            self.box.setModal(False)
            self.box.finished.connect(self._answered)
            self.box.show()
        return list(self.pending)

    def _answered(self, _result: int) -> None:
        box, self.box = self.box, None
        if box is not None and box.clickedButton() is box.button(QMessageBox.Yes):
            self.accept()
        else:
            self.decline()

    def accept(self) -> bool:
        """Restore the newest offered copy (:meth:`restore`); the others stay for later."""
        return bool(self.pending) and self.restore(self.pending.pop(0))

    def decline(self) -> None:
        """Discard the newest offered copy (its files removed)."""
        if self.pending:
            for p in _companions(self.pending.pop(0)):
                p.unlink(missing_ok=True)

    def restore(self, copy: Path) -> bool:
        """Open ``copy``'s drawing and rig in the window (modified: the restored work is not in
        any file yet); the copy is removed once restored. False (and a message) on failure."""
        win = self._win
        try:
            rig = crig.load_rig(copy)
            svg, drawing = self._drawing_of(copy, rig)
            win.doc.set_source(drawing, svg)
            win.doc.apply_rig(rig)
        except (SplineSkinError, OSError) as err:
            win.report("error", f"cannot restore {copy.name}: {err}")
            return False
        info = describe(copy)
        win.opened()
        win.rig_path = Path(info["rig_path"]) if info.get("rig_path") else None
        self._restored = True
        win.undo.resetClean()          # the restored work is in no file: closing asks
        if info.get("frame"):
            win.doc.frame = int(info["frame"])
        for p in _companions(copy):
            p.unlink(missing_ok=True)
        win.report("info", f"restored {info.get('drawing', copy.name)} and its pose")
        self.changed()
        return True

    @staticmethod
    def _drawing_of(copy: Path, rig):
        """(path or None, drawing): the recorded file when its SHA-256 matches, else the rest
        copy beside the rig; RigError when neither is there."""
        want = (rig.source or {}).get("sha256")
        info = describe(copy)
        recorded = Path(info["path"]) if info.get("path") else None
        if recorded is not None and recorded.is_file():
            drawing = svgdoc.load(str(recorded))
            if not want or drawing.sha256 == want:
                return recorded, drawing
        rest = _companions(copy)[2]
        if rest.is_file():
            return None, svgdoc.load(rest.read_bytes(), name=info.get("drawing") or rest.name)
        raise SplineSkinError(f"the drawing {info.get('path') or info.get('drawing')} is gone "
                              "or changed since the copy was written")
