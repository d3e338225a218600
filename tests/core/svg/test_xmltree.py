"""core.svg.xmltree: safe XML (DOCTYPE entities, expansion limits)."""
from __future__ import annotations

import pytest

from splineskin.core.svg import document as svgdoc
from splineskin.core.svg import writer as svgwriter
from splineskin.core.errors import SvgError
from splineskin.core.svg.xmltree import SVG_NS, split_tag

NS = f'xmlns="{SVG_NS}"'


def test_illustrator_namespace_entities_are_allowed():
    src = (b'<!DOCTYPE svg PUBLIC "-//W3C//DTD SVG 1.1//EN" "http://www.w3.org/Graphics/SVG/1.1/DTD/svg11.dtd" ['
           b'<!ENTITY ns_svg "http://www.w3.org/2000/svg">]>'
           b'<svg xmlns="&ns_svg;"><path d="M0 0 L1 1"/></svg>')
    doc = svgdoc.load(src)
    assert doc.curve_count() == 1
    assert svgwriter.save(doc, doc.rest_points() + 1).startswith(src[:150])


def test_entity_expansion_is_bounded():
    ents = "".join(f'<!ENTITY e{i} "{"x" * 1000}">' for i in range(3))
    refs = "&e0;&e1;&e2;" * 2000   # 6 MB of text from a 40 kB file
    data = f'<!DOCTYPE svg [{ents}]><svg {NS}><desc>{refs}</desc></svg>'.encode()
    with pytest.raises(SvgError, match="entity expansion"):
        svgdoc.load(data)


def test_split_tag():
    assert split_tag(f"{{{SVG_NS}}}path") == (SVG_NS, "path")
    assert split_tag("path") == ("", "path")
    assert split_tag(None) == ("", "")   # comments and processing instructions


def test_an_undeclared_prefix_is_declared_and_said():
    """Old Inkscape files write inkscape:zoom without declaring the prefix: read them anyway."""
    from splineskin.core.svg import document as svgdoc
    from splineskin.core.svg import writer as svgwriter

    data = (b'<svg xmlns="http://www.w3.org/2000/svg"><sodipodi:namedview inkscape:zoom="2"/>'
            b'<path d="M0 0 L5 5" inkscape:label="a"/></svg>')
    doc = svgdoc.load(data)
    assert doc.curve_count() == 1
    assert any("inkscape, sodipodi" in w for w in doc.warnings)
    out = svgwriter.save(doc, doc.rest_points() + 1.0)
    assert svgdoc.load(out).warnings == []       # the export declares them: well-formed XML
    with pytest.raises(SvgError, match="not a well-formed XML file"):
        svgdoc.load(b'<svg xmlns="http://www.w3.org/2000/svg"><path d="M0 0 L1 1"></svg>')


def test_tag_end_skips_quoted_angle_brackets_and_refuses_an_open_tag():
    from splineskin.core.svg.xmltree import tag_end
    src = b'<g><path d="M0 0>1 1" id=\'a>b\' data-x="\'" >text</path></g>'
    at = src.index(b"<path")
    assert src[at:tag_end(src, at)] == b'<path d="M0 0>1 1" id=\'a>b\' data-x="\'" >'
    assert tag_end(src, 0) == 3
    for broken in (b'<path d="M0 0', b"<path d='x'", b'<path d="x" '):
        with pytest.raises(SvgError, match="start tag"):
            tag_end(broken, 0)


@pytest.mark.parametrize("encoding, text", [("ISO-8859-1", "Café"), ("windows-1252", "€uro"),
                                            ("KOI8-R", "Привет"), ("Shift_JIS", "日本語")])
def test_declared_encodings_are_read_and_a_rewrite_writes_utf8(encoding, text):
    """Issue 27: a style the writer rewrites (a rect styled by a CSS rule) keeps its text; the
    identity export is the input's own bytes."""
    src = (f'<?xml version="1.0" encoding="{encoding}"?><svg {NS}><style>rect {{ font-family: '
           f'"{text}" }}</style><rect id="{text}" width="4" height="2" style="stroke:#000"/>'
           '</svg>').encode(encoding)
    doc = svgdoc.load(src)
    assert doc.elements[0].id == text
    assert svgwriter.save(doc, doc.rest_points()) == src
    out = svgwriter.save(doc, doc.rest_points() * 2)
    assert out.startswith(b'<?xml version="1.0" encoding="UTF-8"?>')
    again = svgdoc.load(out)
    assert again.elements[0].id == text and text in again.elements[0].node.get("style")


def test_bytes_invalid_in_the_declared_encoding_are_refused():
    src = b'<?xml version="1.0" encoding="windows-1252"?><svg ' + NS.encode() + \
        b'><path id="\x81" d="M0 0 L1 1"/></svg>'
    with pytest.raises(SvgError, match="not valid windows-1252"):
        svgdoc.load(src)
