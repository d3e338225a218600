"""The editor as Inkscape's Extensions ▸ SplineSkin ▸ Deform… runs it.

``splineskin --inkscape-apply RESULT.svg FILE.svg`` opens FILE (resumed on its rest drawing
and embedded rig, :func:`splineskin.core.resume.load`) with an **Apply to Inkscape**
toolbar button and File menu entry (Ctrl+Return): Apply writes the deformed drawing, with its
rig embedded, to RESULT and closes the window; closing without Apply writes nothing (Inkscape
keeps its document). ``--headless-apply [--rig RIG]`` opens no window: FILE is resumed, posed
by RIG (else its embedded rig) and written to RESULT — the path the tests drive.

Called from :func:`splineskin.app.shell.launch.main`; Qt loads only on the window's path.
"""
from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

from splineskin.core.errors import SplineSkinError
from splineskin.core.fileio import write_atomic
from splineskin.core.inkscape.extension import reposed
from splineskin.core import resume


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="splineskin --inkscape-apply")
    p.add_argument("--inkscape-apply", dest="result", metavar="RESULT.svg", required=True)
    p.add_argument("--headless-apply", action="store_true",
                   help="no window: pose FILE with RIG (else its embedded rig) and write RESULT")
    p.add_argument("--rig", help="rig to pose FILE with")
    p.add_argument("file", metavar="FILE.svg")
    return p


def main(argv: list[str]) -> int:
    args = parser().parse_args(argv)
    if args.headless_apply:
        data = Path(args.file).read_bytes()
        out = reposed(data, args.rig)
        if out is None:      # no rig anywhere: nothing to apply, Inkscape keeps its document
            print("splineskin: no rig to apply", file=sys.stderr)
            return 1
        write_atomic(args.result, out)
        return 0
    return _window(args)


def _window(args) -> int:
    from PySide6.QtGui import QAction, QKeySequence
    from splineskin.app.shell import files
    from splineskin.app.shell.main import application
    from splineskin.app.shell.window import MainWindow

    app = application()
    win = MainWindow()
    opened = resume.load(args.file)
    with tempfile.TemporaryDirectory(prefix="splineskin-apply-") as tmp:
        rest = Path(tmp) / Path(args.file).name
        rest.write_bytes(opened.rest if opened.rest is not None else Path(args.file).read_bytes())
        win.show()
        if not win.open_path(rest, confirm=False):
            return 2
        if opened.rig is not None:
            win.doc.apply_rig(opened.rig)
        for note in opened.notes:
            win.report("warning", note)
        act = QAction("Apply to Inkscape", win)
        act.setShortcut(QKeySequence("Ctrl+Return"))

        def apply() -> None:
            # the editor's own export (pictures bent at the Export Settings' resolution, text
            # as outlines when set, the paint options), rig included
            try:
                files.export_svg(win.doc, Path(args.result), allow_overwrite_input=True,
                                 text_to_paths=win.export_prefs.value.text_outlines,
                                 image_dpi=win.export_prefs.value.image_dpi,
                                 **win.canvas.export_options)
            except (SplineSkinError, OSError) as err:
                win.report("error", str(err))
                return
            win.undo.setClean()   # the work went back to Inkscape, rig included: nothing to ask
            win.close()

        act.triggered.connect(apply)
        win.addToolBar("Inkscape").addAction(act)
        win.menuBar().actions()[0].menu().addAction(act)
        rc = app.exec()
        win.doc.shutdown()
    return int(rc)
