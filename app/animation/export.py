"""File ▸ Export Animation…: every frame of the timeline written in the background.

:class:`AnimationExporter` owns its own :class:`splineskin.app.model.workers.Worker` (an export must
not supersede the document's precompute, nor be superseded by a drag's flexible solve), builds
the request on the UI thread from copies (:func:`splineskin.app.model.jobs.animation_export_request`),
and reports progress, completion and failure as signals the window shows in its status bar
(one line; the Cancel button there stops the export). The formats are core's
(``splineskin.core.anim.export.EXPORT_FORMATS``): the extension picks animated SVG, Lottie JSON,
GIF, WebP; a name without one of those extensions (or ending in ``/``) is a folder of frames
(SVG and PNG). The window's export options follow: the paint options, Grow Page (animated
SVG only), the resolution of pictures that bend (File ▸ Export Settings: frames and movies
warp them per frame; animated SVG and Lottie give them their affine map, as ``splineskin
animate``), and adaptive refinement when the settings ask for it (not for Lottie, whose layers
keep the drawing's own curves).

Thread: UI thread; the export itself runs on the worker.
"""
from __future__ import annotations

from PySide6.QtCore import QObject, Signal

from splineskin.app.model import jobs
from splineskin.app.model.workers import Request, Worker
from splineskin.core.errors import SplineSkinError

#: Offered when core's export module (and its EXPORT_FORMATS) is not there.
FALLBACK_FORMATS = [("Animated SVG", "*.svg"), ("Lottie JSON", "*.json"), ("GIF", "*.gif"),
                    ("WebP", "*.webp")]
#: File extensions that name one file; any other name is a folder of frames.
FILE_SUFFIXES = (".svg", ".json", ".gif", ".webp")


def target(path: str) -> str:
    """``path`` as core's export reads it: a folder (``…/``) unless it ends in a file
    extension of :data:`FILE_SUFFIXES`."""
    p = str(path)
    if p.endswith("/") or p.lower().endswith(FILE_SUFFIXES):
        return p
    return p + "/"


def export_module():
    """core's animation export module, or None when this build has none."""
    try:
        from splineskin.core.anim import export
    except ImportError:
        return None
    return export


def file_filters() -> str:
    """The file dialog's filter string from core's formats."""
    mod = export_module()
    formats = list(getattr(mod, "EXPORT_FORMATS", None) or FALLBACK_FORMATS)
    return ";;".join(f"{label} ({pattern})" for label, pattern in formats)


class AnimationExporter(QObject):
    """Runs one animation export at a time (module docstring).

    Signals: started(str label), progress(float), done(str path written), failed(str one line),
    cancelled().
    """

    started = Signal(str)
    progress = Signal(float)
    done = Signal(str)
    failed = Signal(str)
    cancelled = Signal()

    def __init__(self, doc, parent=None, *, synchronous: bool = False):
        super().__init__(parent)
        self.doc = doc
        self.worker = Worker(synchronous=synchronous, parent=self)
        self.worker.progress.connect(lambda req, f, label: self.progress.emit(f))
        self.worker.finished.connect(self._finished)
        self.worker.failed.connect(self._failed)
        self.worker.cancelled.connect(lambda req: self._end(req) and self.cancelled.emit())
        self._job: Request | None = None

    @property
    def running(self) -> bool:
        return self._job is not None

    def start(self, path: str, *, paint: dict, fit_page: bool = False,
              image_dpi: float | None = None) -> None:
        """Export the document's animation to ``path``; SplineSkinError when it cannot start
        (no animation, no keys, no final weights, no export module). ``image_dpi``: pixels per
        inch of the page for pictures that bend (None: each picture's own resolution)."""
        d = self.doc
        if export_module() is None:
            raise SplineSkinError("this build has no animation export (core/anim/export.py)")
        if not d.has_keys:
            raise SplineSkinError("set at least one key on the timeline before exporting an "
                                  "animation")
        d.require_final()
        if not d.operator_ready:
            raise SplineSkinError("the weights are not computed yet; export when the status "
                                  "bar no longer says 'weights pending'")
        path = target(path)
        poses = d.animation.all_poses(d.handles, d.transforms)
        s = d.settings
        mode = "flexible" if s.flexible else "regular"
        options = dict(paint, image_dpi=image_dpi)
        if path.endswith("/"):
            options["png"] = True
        if fit_page and path.lower().endswith(".svg"):
            options["fit_page"] = True
        if s.adaptive and not path.lower().endswith(".json"):
            options.update(max_error=float(s.max_error), max_curves=int(s.max_curves))
        req = jobs.animation_export_request(d.source, d.deformer, poses, path, fps=d.fps,
                                            mode=mode, options=options)
        self._job = req
        self.started.emit(req.label)
        self.worker.submit(req)

    def cancel(self) -> None:
        if self._job is not None:
            self.worker.cancel()

    def shutdown(self) -> None:
        self.worker.shutdown()

    def _end(self, req: Request) -> bool:
        if req is not self._job:
            return False
        self._job = None
        return True

    def _finished(self, req: Request, result) -> None:
        if self._end(req):
            self.done.emit(str(result or req.context))

    def _failed(self, req: Request, text: str) -> None:
        if self._end(req):
            self.failed.emit(text.splitlines()[0] if text else "export failed")
