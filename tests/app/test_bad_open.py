"""The editor's open paths get the hostile suite's inputs (tests/hostile): every bad drawing is
refused with a message and the current document stays; every bad rig leaves the drawing as it
was. Nothing raises, nothing is written over an input."""
from __future__ import annotations

from tests.conftest import SAMPLE_DIR
from tests.hostile import gen_rig, gen_svg


def _svg_cases():
    """The drawings that ``info`` refuses (a load error: the editor must refuse them too)."""
    for case in gen_svg.cases():
        if case.name.endswith("/info") and case.expect == "error" and not case.subprocess \
                and "art.svg" in case.files:
            yield case.name[:-5], case.files["art.svg"]


def test_bad_drawings_are_refused_and_the_document_stays(make_window, tmp_path):
    win = make_window(SAMPLE_DIR / "shell.svg")
    cases = list(_svg_cases())
    assert len(cases) > 40
    wrong = []
    for i, (name, data) in enumerate(cases):
        path = tmp_path / f"bad{i}.svg"
        path.write_bytes(data)
        before = len(win.messages)
        ok = win.open_path(path, confirm=False)
        said = [t for lvl, t in win.messages[before:] if lvl == "error"]
        if ok or not said or win.doc.source.name != "shell.svg":   # still the shell
            wrong.append(f"{name}: opened={ok} messages={said[:1]} now={win.doc.source.name}")
        if path.read_bytes() != data:
            wrong.append(f"{name}: the input changed")
    assert not wrong, "\n".join(wrong)


def test_bad_rigs_leave_the_drawing_as_it_was(make_window, tmp_path):
    win = make_window(SAMPLE_DIR / "shell.svg")
    points = win.doc.points.copy()
    cases = [c for c in gen_rig.cases()
             if not c.subprocess and c.expect == "error" and "rig.json" in c.files][:120]
    assert len(cases) > 50
    wrong = []
    for i, case in enumerate(cases):
        path = tmp_path / f"bad{i}.skin.json"
        path.write_bytes(case.files["rig.json"])
        before = len(win.messages)
        ok = win.load_rig_onto_current(path)
        if win.doc.source is None or win.doc.source.name != "shell.svg":
            wrong.append(f"{case.name}: the drawing changed to {win.doc.source}")
        if not ok and not [t for lvl, t in win.messages[before:] if lvl in ("error", "warning")]:
            wrong.append(f"{case.name}: refused without a message")
        if path.read_bytes() != case.files["rig.json"]:
            wrong.append(f"{case.name}: the rig file changed")
        if ok:   # accepted (a problem shows later, in the solve): back to the plain drawing
            win.doc.remove_all_handles() if hasattr(win.doc, "remove_all_handles") else None
    assert not wrong, "\n".join(wrong)
    assert win.doc.points.shape[1:] == points.shape[1:]
