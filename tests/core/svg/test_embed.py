"""The rig inside the export (core/svg/embed.py, core/resume.py)."""
from __future__ import annotations

import numpy as np
import pytest

from splineskin.core import rig as rigs
from splineskin.core import resume
from splineskin.core.svg import document, embed, writer

SVG = (b'<svg xmlns="http://www.w3.org/2000/svg" width="100" height="100">'
       b'<rect id="r" x="10" y="10" width="30" height="20" fill="red"/>'
       b'<path id="p" d="M60 60 C70 50 80 70 90 60" stroke="black" fill="none"/></svg>')


def _rig(dx=5.0):
    return rigs.Rig(handles=[rigs.Handle(np.array([20.0, 20.0]),
                                         np.array([[1.0, 0, dx], [0, 1.0, 0]]))])


def test_export_carries_rig_and_rest_exactly():
    doc = document.load(SVG)
    out = writer.save(doc, doc.rest_points() + 5.0, rig=_rig())
    assert embed.NS.encode() in out and b"<metadata" in out
    r = embed.restore(out)
    assert r.rest == SVG                       # the rest drawing, byte for byte
    assert r.rig["handles"][0]["transform"] == [1.0, 0.0, 0.0, 1.0, 5.0, 0.0]
    assert r.notes == []


def test_inkscape_shape_parameters_come_back_with_the_rest():
    """The writer drops ``sodipodi:type`` and the like where it rewrote ``d`` (Inkscape would
    rebuild the shape undeformed); the rest state keeps the start tag as it was."""
    svg = (b'<svg xmlns="http://www.w3.org/2000/svg" xmlns:sodipodi="http://sodipodi.sourceforge'
           b'.net/DTD/sodipodi-0.dtd" width="100" height="100"><path sodipodi:type="arc" '
           b'sodipodi:cx="50" sodipodi:cy="50" sodipodi:rx="20" sodipodi:ry="10" '
           b'd="M70,50 A20,10 0 1 1 30,50 A20,10 0 1 1 70,50 Z" fill="red"/></svg>')
    doc = document.load(svg)
    out = writer.save(doc, doc.rest_points() + 5.0, rig=_rig())
    body = out.split(b"<metadata")[0]
    assert b'sodipodi:type="arc"' not in body.split(b"splineskin:rest")[0]
    assert embed.restore(out).rest == svg


def test_no_rig_no_metadata():
    doc = document.load(SVG)
    assert writer.save(doc, doc.rest_points()) == SVG
    assert embed.restore(SVG) is None
    assert resume.load(SVG).rig is None


def test_edit_elsewhere_becomes_rest_with_a_note():
    doc = document.load(SVG)
    out = writer.save(doc, doc.rest_points() + 5.0, rig=_rig())
    start = out.index(b'id="p"')
    d0 = out.index(b' d="', start) + 4
    edited = out[:d0] + b"M0 0 L1 1 " + out[d0:]          # the path edited in another program
    deleted_end = edited.index(b"/>", edited.index(b"<path")) + 2
    r = resume.load(edited)
    assert any("edited outside" in n for n in r.notes)
    rest = r.doc.rest_points()
    assert np.allclose(rest[:4], document.load(SVG).rest_points()[:4])   # the rect's rest
    assert deleted_end > 0


def test_deleted_element_drops_its_rest():
    doc = document.load(SVG)
    out = writer.save(doc, doc.rest_points() + 5.0, rig=_rig())
    a = out.index(b"<path")
    b = out.index(b"</path>", a) + 7 if b"</path>" in out[a:] else out.index(b"/>", a) + 2
    r = resume.load(out[:a] + out[b:])
    assert any("deleted" in n for n in r.notes)
    assert len(r.doc.splines) == 1 and r.rig is not None


def test_attribute_values_with_line_breaks_come_back():
    svg = SVG.replace(b'fill="red"', b'fill="red" class="a\nb"')
    doc = document.load(svg)
    out = writer.save(doc, doc.rest_points() * 1.1, rig=_rig())
    assert embed.restore(out).rest == svg


@pytest.mark.parametrize("name", ["shell.svg", "paint.svg"])
def test_samples_round_trip(sample_dir, name):
    path = sample_dir / name
    if not path.is_file():
        pytest.skip(f"{name} is not a sample here")
    doc = document.load(path)
    out = writer.save(doc, doc.rest_points() * 1.05 + 3.0, rig=_rig())
    r = resume.load(out)
    assert np.allclose(r.doc.rest_points(), doc.rest_points(), atol=1e-9)
