"""Click-to-drag: a new handle drags at once through a preview operator, the final weights
replace it without a jump at rest, and a preview is never exported."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from splineskin.app.shell import files
from splineskin.app.model.document import EditorDocument
from splineskin.core.errors import SolverError

SAMPLES = Path(__file__).resolve().parents[2] / "sample_svgs"


@pytest.fixture
def doc(qapp):
    d = EditorDocument(synchronous=True)
    d.load_svg(SAMPLES / "shell.svg")
    yield d
    d.shutdown()


def hold_worker(doc):
    """Submissions are kept, not run (the final weights 'take long'); returns the list."""
    held = []
    doc.worker.submit = lambda req: held.append(req) or req
    return held


def run_held(doc, held):
    del doc.worker.submit                       # back to the synchronous worker
    doc.worker.submit(held[-1])


def test_new_handle_drags_with_a_preview_until_the_final_weights(doc, tmp_path):
    box = doc.source.bbox()
    doc.add_handles([box[:2], box[2:]])
    assert doc.operator_ready and doc.preview is None
    rest = doc.source.rest_points()
    held = hold_worker(doc)
    new = doc.add_handle((box[:2] + box[2:]) / 2)
    assert held and held[-1].kind == "precompute"
    assert doc.preview_active and not doc.operator_ready and not doc.live_flexible()
    assert np.array_equal(doc.points, rest)                  # nothing moved at the click
    T = np.array([[1.0, 0.0, 8.0], [0.0, 1.0, -5.0]])
    doc.preview_transform(new, T)
    assert np.abs(doc.points - rest).max() > 1.0             # the new handle drags the art
    doc.solver.FINAL_WAIT_S = 0.05
    with pytest.raises(SolverError, match="still being computed"):
        doc.require_final()
    with pytest.raises(SolverError):
        files.export_svg(doc, tmp_path / "out.svg")
    assert not (tmp_path / "out.svg").exists()
    doc.preview_transform(new, np.eye(2, 3))
    assert np.array_equal(doc.points, rest)                  # back at rest: exactly the rest
    run_held(doc, held)
    assert doc.operator_ready and not doc.preview_active
    assert np.array_equal(doc.points, rest)                  # the swap at rest shows no jump
    doc.require_final()
    files.export_svg(doc, tmp_path / "out.svg")
    assert (tmp_path / "out.svg").exists()


def test_first_handle_previews_exactly_and_the_region_is_reused(doc):
    held = hold_worker(doc)
    box = doc.source.bbox()
    doc.add_handle(box[:2])
    assert doc.preview_active
    T = np.array([[0.0, -1.0, 3.0], [1.0, 0.0, 2.0]])
    doc.preview_transform(0, T)
    rest = doc.source.rest_points()
    assert np.allclose(doc.points, rest @ T[:, :2].T + T[:, 2])   # one handle: the affine image
    doc.preview_transform(0, np.eye(2, 3))
    run_held(doc, held)
    assert doc.operator_ready
    region = doc.deformer.field.shape.region
    doc.add_handle(box[2:])
    assert doc.operator_ready and doc.deformer.field.shape.region is region
