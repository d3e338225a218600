"""Round trips: load → save must render like the input (QtSvg rasterisation).

Identity export must give the input bytes; a 1e-7 perturbation rewrites every element as a
path (proving the writer); splitting curves (adaptive refinement) must not change the render.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from splineskin.core.geometry import bezier
from splineskin.core.svg import document as svgdoc
from splineskin.core.svg import writer as svgwriter

HERE = Path(__file__).resolve().parent
SAMPLES = sorted((HERE.parents[2] / "sample_svgs").glob("*.svg"))
PAPER = HERE.parents[3] / "shared" / "paper"


def _paper_inputs() -> list[tuple[str, bytes]]:
    """Input SVGs of the paper's cases: case-level *.svg, before/ folders, and the
    gInputSVGText of every *-deformation.json (deduplicated). Overlays are outputs: skipped."""
    if not PAPER.is_dir():
        return []
    out, seen = [], set()
    files = sorted(PAPER.glob("*/*.svg")) + sorted(PAPER.glob("*/before/*.svg"))
    for f in files:
        data = f.read_bytes()
        if "-svg-overlay-" not in f.name and data not in seen:
            seen.add(data)
            out.append((str(f.relative_to(PAPER)), data))
    for f in sorted(PAPER.rglob("*-deformation.json")):
        text = json.loads(f.read_text(encoding="utf-8")).get("gInputSVGText")
        if text and text.encode("utf-8") not in seen:
            seen.add(text.encode("utf-8"))
            out.append((str(f.relative_to(PAPER)) + ":gInputSVGText", text.encode("utf-8")))
    return out


PAPER_INPUTS = _paper_inputs()
PAPER_PARAMS = [pytest.param(d, id=n) for n, d in PAPER_INPUTS] or [
    pytest.param(None, marks=pytest.mark.skip(reason=f"the paper's cases are absent ({PAPER})"))]


def assert_same_render(a: np.ndarray, b: np.ndarray, what: str) -> None:
    """Anti-aliasing may differ a little where a renderer's own arc approximation met ours;
    anything visibly moved, missing or recoloured exceeds these bounds."""
    diff = np.abs(a.astype(int) - b.astype(int)).max(axis=-1)
    bad = float((diff > 32).mean())
    assert diff.max() <= 64 and bad <= 0.002, (
        f"{what}: renders differ (max channel difference {diff.max()}, "
        f"{bad:.2%} of pixels off by more than 32)")


def _check_roundtrip(data: bytes, render, name: str) -> None:
    doc = svgdoc.load(data, name=name)
    rest = doc.rest_points()
    # Identity: byte-for-byte.
    assert svgwriter.save(doc, rest) == doc.source
    before = render(data)
    # A tiny perturbation rewrites every element as a path with new d.
    moved = svgwriter.save(doc, rest + 1e-7)
    assert moved != data
    assert_same_render(before, render(moved), f"{name} (perturbed)")
    # The rewritten document loads back to the same control points.
    again = svgdoc.load(moved)
    assert again.curve_count() == doc.curve_count()
    np.testing.assert_allclose(again.rest_points(), rest + 1e-7, atol=1e-6, rtol=1e-9)
    np.testing.assert_array_equal(again.closed_flags(), doc.closed_flags())


@pytest.mark.parametrize("path", SAMPLES, ids=[p.name for p in SAMPLES])
def test_sample_roundtrip_renders_alike(path, render):
    _check_roundtrip(path.read_bytes(), render, path.name)


@pytest.mark.parametrize("data", PAPER_PARAMS)
def test_paper_input_roundtrip_renders_alike(data, render):
    _check_roundtrip(data, render, "paper input")


def test_samples_exist_and_are_many():
    names = {p.name for p in SAMPLES}
    assert {"shell.svg", "calligraphy.svg", "corners.svg", "groups.svg", "shapes.svg"} <= names


def _split_all(doc) -> list[np.ndarray]:
    """Every art curve split in two at t=0.4 (de Casteljau): same shape, twice the curves
    (companions — the text's box — stay as they are)."""
    out = []
    for sp in doc.splines:
        if doc.elements[sp.element].role != "art":
            out.append(sp.points)
            continue
        halves = [bezier.split(P, 0.4) for P in sp.points]
        out.append(np.array([h for pair in halves for h in pair]))
    return out


@pytest.mark.parametrize("name", ["shell.svg", "shapes.svg", "groups.svg"])
def test_split_curves_render_alike(name, render):
    data = (HERE.parents[2] / "sample_svgs" / name).read_bytes()
    doc = svgdoc.load(data)
    split = _split_all(doc)
    out = svgwriter.save(doc, split)
    assert_same_render(render(data), render(out), f"{name} split")
    again = svgdoc.load(out)
    art = [i for i, sp in enumerate(doc.splines) if doc.elements[sp.element].role == "art"]
    assert [i for i, sp in enumerate(again.splines) if again.elements[sp.element].role == "art"] == art
    assert sum(len(split[i]) for i in art) == 2 * sum(len(doc.splines[i].points) for i in art)
    # closed stays closed, open stays open
    np.testing.assert_array_equal(again.closed_flags(), doc.closed_flags())
    np.testing.assert_allclose(again.rest_points(), np.concatenate(split), atol=1e-7)


def test_a_real_change_is_caught_by_the_render_check(render):
    """The render comparison must fail when geometry really moves (guards the guard)."""
    data = (HERE.parents[2] / "sample_svgs" / "shell.svg").read_bytes()
    doc = svgdoc.load(data)
    moved = svgwriter.save(doc, doc.rest_points() + np.array([4.0, 0.0]))
    with pytest.raises(AssertionError, match="renders differ"):
        assert_same_render(render(data), render(moved), "shell shifted")
