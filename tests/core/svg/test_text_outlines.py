"""Text as outlines (core/svg/outlines.py, textlayout.py, fonts.py): the outlines at rest render
like the text, judged by resvg, which lays text out itself (an independent judge)."""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from splineskin.core import pipeline
from splineskin.core.rig import Handle, Rig
from splineskin.core.svg import document, fonts, outlines, textlayout, writer
from tests.conftest import pixel_agreement, render_independent

SAMPLE = Path(__file__).resolve().parents[3] / "sample_svgs" / "paint" / "text.svg"
SVG = '<svg xmlns="http://www.w3.org/2000/svg" width="240" height="120" viewBox="0 0 240 120">{}</svg>'
ART = '<rect x="4" y="4" width="232" height="112" fill="#eef"/>'

pytestmark = pytest.mark.skipif(fonts.resolve("DejaVu Sans") is None,
                                reason="fontconfig finds no DejaVu Sans")


def _svg(body: str) -> bytes:
    return SVG.format(ART + body).encode()


def _ink_agreement(a: np.ndarray, b: np.ndarray, tolerance: int = 24) -> float:
    """pixel_agreement over the pixels either image inks (not the background): a stricter
    judge of where glyphs are than the whole page, which is mostly background."""
    bg = np.array([0xee, 0xee, 0xff])
    ink = (np.abs(a[..., :3].astype(int) - bg).max(-1) > tolerance) | \
        (np.abs(b[..., :3].astype(int) - bg).max(-1) > tolerance)
    return pixel_agreement(a[ink], b[ink], tolerance)


def _converted(data: bytes) -> bytes:
    out, notes = outlines.convert(data)
    assert notes == [] and b"<text" not in out
    return out


def test_sample_at_identity_renders_like_the_text():
    data = SAMPLE.read_bytes()
    doc = outlines.load(SAMPLE)
    assert not [w for w in doc.warnings if outlines.LEFT_AS_TEXT in w]
    out = writer.save(doc, doc.rest_points())
    assert out == doc.source and b"<text" not in out and b'aria-label="Skin"' in out
    a, b = render_independent(data, 400), render_independent(out, 400)
    assert pixel_agreement(a, b) >= 0.98


# each case: a layout feature, laid out by resvg from the text and by us into outlines
CASES = {
    "anchor middle": '<text x="120" y="60" font-family="DejaVu Sans" font-size="30" '
                     'text-anchor="middle">Wave</text>',
    "anchor end": '<text x="230" y="60" font-family="DejaVu Sans" font-size="30" '
                  'text-anchor="end">AVATAR</text>',
    "letter and word spacing": '<text x="10" y="60" font-family="DejaVu Sans" font-size="22" '
                               'letter-spacing="3" word-spacing="12">to be or not</text>',
    "tspans, dx, dy, x lists": '<text x="10 40 70" y="50" font-family="DejaVu Sans" '
                               'font-size="24">abcd<tspan dx="6" dy="20" fill="red">efg'
                               '</tspan><tspan x="150" y="100">h i</tspan></text>',
    # (the space before the tspan: resvg drops the advance of a space that starts a tspan,
    # where browsers and Inkscape keep it, as we do)
    "bold, italic, serif, em": '<g font-size="20"><text x="10" y="40" font-family="DejaVu Serif"'
                               ' font-weight="bold">Bold <tspan font-style="italic" '
                               'font-size="1.5em">Italic</tspan></text></g>',
    "white space collapse": '<text x="10" y="60" font-family="DejaVu Sans" font-size="24">'
                            '\n   two    words\t\n </text>',
    "css class and transform": '<style>.t { fill: #080; font-size: 26px }</style><text '
                               'class="t" transform="rotate(10 120 60)" x="20" y="60" '
                               'font-family="DejaVu Sans">Turned</text>',
}


@pytest.mark.parametrize("body", CASES.values(), ids=CASES.keys())
def test_layout_features_render_like_resvg(body):
    data = _svg(body)
    a, b = render_independent(data, 480), render_independent(_converted(data), 480)
    assert pixel_agreement(a, b) >= 0.98
    assert _ink_agreement(a, b) >= 0.85


def test_text_anchor_shifts_by_the_advance():
    def first_x(anchor):
        data = _svg(f'<text x="100" y="50" font-family="DejaVu Sans" font-size="20" '
                    f'text-anchor="{anchor}">Hello</text>')
        doc = document.load(data)
        node = next(n for n in doc.root.iter() if n.tag.endswith("text"))
        text = next(i for i, r in enumerate(doc.elements) if r.tag == "text")
        spans = textlayout.text_spans(node, doc.element_style(text), doc.stylesheet)
        lay = textlayout.layout(node, spans)
        face, size = lay.glyphs[0].span.face, 20.0
        width = sum(face.advance(g.name) for g in lay.glyphs) * size / face.units_per_em
        return lay.glyphs[0].x, width
    x0, w = first_x("start")
    assert x0 == 100.0
    assert first_x("middle")[0] == pytest.approx(100.0 - w / 2, abs=1.0)
    assert first_x("end")[0] == pytest.approx(100.0 - w, abs=1.0)


def test_paint_and_label_are_kept():
    data = _svg('<g fill="#123" stroke="#f00"><text id="t" x="10" y="60" opacity="0.5" '
                'stroke-width="2" font-family="DejaVu Sans" font-size="20">A&amp;B'
                '<tspan fill="blue">C</tspan></text></g>')
    out = _converted(data).decode()
    assert '<g id="t" opacity="0.5" stroke-width="2"' in out
    assert 'aria-label="A&amp;BC"' in out and 'style="fill:blue"' in out
    doc = document.load(out.encode())
    styles = [doc.element_style(i) for i, r in enumerate(doc.elements) if r.tag == "path"]
    assert [s["fill"] for s in styles] == ["#123", "blue"]
    assert all(s["stroke"] == "#f00" and s["stroke-width"] == "2" for s in styles)


def test_a_text_rule_is_inlined_and_evenodd_becomes_nonzero():
    data = _svg('<style>text { fill: #0a0 }</style><g fill-rule="evenodd"><text x="10" '
                'y="60" font-family="DejaVu Sans" font-size="20">Rule</text></g>')
    doc = document.load(_converted(data))
    path = next(i for i, r in enumerate(doc.elements) if r.tag == "path")
    style = doc.element_style(path)
    assert style["fill"] == "#0a0" and style["fill-rule"] == "nonzero"


@pytest.mark.parametrize("body, why", [
    ('<text x="5" y="50" font-family="NoSuchFamilyAtAll" font-size="20">Gone</text>',
     "no font"),
    ('<path id="c" d="M10 80 Q120 0 230 80"/><text font-family="DejaVu Sans" font-size="20">'
     '<textPath href="#c">On a curve</textPath></text>', "textPath"),
    ('<text x="5" y="50" font-family="DejaVu Sans" writing-mode="tb">Down</text>', "vertical"),
    ('<text x="5" y="50" font-family="DejaVu Sans">\u05e9\u05dc\u05d5\u05dd</text>', "right-to-left"),
], ids=["missing font", "textPath", "vertical", "bidi"])
def test_what_is_not_laid_out_stays_text_with_one_warning(body, why):
    data = _svg('<text id="ok" x="5" y="110" font-family="DejaVu Sans">fine</text>' + body)
    out, notes = outlines.convert(data)
    assert len(notes) == 1 and why in notes[0] and outlines.LEFT_AS_TEXT in notes[0]
    assert len(re.findall(rb"<text[\s>]", out)) == 1 and b'<path id="ok"' in out
    start = data.index(body.encode())
    assert body.encode() in out and out.endswith(data[start:])   # the rest as it was


def test_option_off_changes_nothing():
    data = SAMPLE.read_bytes()
    doc = document.load(SAMPLE)
    assert writer.save(doc, doc.rest_points()) == data
    assert b"<text" in data and len(doc.splines) == 2   # the art and the text's box


def test_a_drawing_without_text_loads_as_it_is():
    data = _svg("")
    doc = outlines.load(data)
    assert doc.source == data and writer.save(doc, doc.rest_points()) == data


def test_bent_outlines_follow_the_bend():
    doc = outlines.load(SAMPLE)
    lo, hi = doc.bbox()[:2], doc.bbox()[2:]
    turn = np.array([[np.cos(0.5), -np.sin(0.5), 0.0], [np.sin(0.5), np.cos(0.5), 0.0]])
    centre = lo + (hi - lo) * [0.85, 0.5]
    turn[:, 2] = centre - turn[:, :2] @ centre + [0.0, -25.0]
    eye = np.eye(2, 3)
    rig = Rig(handles=[Handle(lo + (hi - lo) * [0.15, 0.5], eye),
                       Handle(lo + (hi - lo) * [0.5, 0.5], eye),
                       Handle(centre, turn)], weights={"kind": "shepard"})
    per = pipeline.deform(doc, rig)
    glyphs = [i for i, s in enumerate(doc.splines) if doc.elements[s.element].node.get(
        "aria-label") == "Skin"]
    assert len(glyphs) >= 4
    rest = np.concatenate([doc.splines[i].points for i in glyphs]).reshape(-1, 2)
    bent = np.concatenate([per[i] for i in glyphs]).reshape(-1, 2)
    A = np.c_[rest, np.ones(len(rest))]
    fit, *_ = np.linalg.lstsq(A, bent, rcond=None)
    residual = np.abs(A @ fit - bent).max()
    assert residual > 1.0            # not one affine map: the words bend
    out = writer.save(doc, per)
    assert b"<text" not in out and b'aria-label="Skin"' in out


def test_text_outlines_are_made_once_and_posed_like_the_one_shot_export():
    """pipeline.text_outlines (the exact view's, once per rest state) posed at two poses gives
    what with_text_outlines (the export's, all at once) gives at each; a drawing without text
    has none to make, and its export is its own deformation."""
    doc = document.load(SAMPLE)
    lo, hi = doc.bbox()[:2], doc.bbox()[2:]
    eye = np.eye(2, 3)
    rig = Rig(handles=[Handle(lo + (hi - lo) * [0.15, 0.5], eye),
                       Handle(lo + (hi - lo) * [0.85, 0.5], eye)], weights={"kind": "shepard"})
    made = pipeline.text_outlines(doc, rig)
    assert made is not None and b"<text" not in made.drawing.source
    for dy in (-20.0, 30.0):
        posed = Rig(handles=[rig.handles[0], Handle(rig.handles[1].position,
                                                    np.array([[1, 0, 0], [0, 1, dy]]))],
                    weights=rig.weights)
        drawing, want = pipeline.with_text_outlines(doc, posed)
        got = made.points(posed)
        assert drawing.source == made.drawing.source
        assert len(got) == len(want) and all(np.allclose(a, b) for a, b in zip(got, want))
    assert not np.allclose(np.concatenate(got), np.concatenate(
        [s.points for s in made.drawing.splines]))                  # (the pose moved them)
    plain = document.load(_svg('<path d="M10 10 L90 40"/>'))
    assert pipeline.text_outlines(plain, rig) is None
    same, per = pipeline.with_text_outlines(plain, rig)
    assert same is plain and np.allclose(per[0], pipeline.deform(plain, rig)[0])


def test_joints_move_with_their_elements():
    data = _svg('<text x="10" y="60" font-family="DejaVu Sans" font-size="20">T</text>'
                '<path d="M10 100 L50 100 L90 110"/>')
    old, new = document.load(data), outlines.load(data)
    old_path = next(r for r in old.elements if r.tag == "path")
    new_path = [r for r in new.elements if r.tag == "path"][-1]
    moved = pipeline.moved_joints(old, new, {(old_path.first_spline, 1): "kept",
                                             (99, 0): "gone"})
    assert moved == {(new_path.first_spline, 1): "kept"}


def test_a_broken_font_file_means_no_face(tmp_path):
    bad = tmp_path / "broken.ttf"
    bad.write_bytes(b"\x00\x01\x00\x00" + b"\x00" * 40)
    assert not fonts.Face(str(bad), 0, "Broken").usable()
    assert fonts.resolve("DejaVu Sans").usable()
