"""OBJ cage reading/writing: accepted forms, exact round trip, and every rejected input."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from splineskin.core.errors import ObjError
from splineskin.core.surface.obj import MAX_VERTICES, load_obj, obj_text, parse_obj, save_obj

CAGES = Path(__file__).resolve().parents[3] / "resources" / "cages"

QUAD = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"


def test_faces_of_any_size_and_index_forms():
    text = ("# a comment\n" + QUAD + "v 2 0 0\nv 2 1 0 # trailing comment\n"
            "vt 0 0\nvn 0 0 1\ng part\ns off\nusemtl skin\n"
            "f 1/1 2/1/1 3//1 4\n"          # v/vt, v/vt/vn, v//vn, plain
            "f 2 5 -1 3\n")                  # negative = relative to the latest vertex
    mesh = parse_obj(text)
    assert mesh.n_vertices == 6 and mesh.n_faces == 2
    assert [f.tolist() for f in mesh.faces()] == [[0, 1, 2, 3], [1, 4, 5, 2]]
    assert mesh.vertices[5].tolist() == [2.0, 1.0, 0.0]


def test_triangles_ngons_continuation_and_w():
    text = ("v 0 0 0\nv 1 0 0\nv 2 1 0\nv 1 2 0\nv 0 2 0 2\n"   # w = 2 halves the last vertex
            "f 1 2 3 \\\n 4 5\n")                                 # pentagon over two lines
    mesh = parse_obj(text)
    assert mesh.faces()[0].tolist() == [0, 1, 2, 3, 4]
    assert mesh.vertices[4].tolist() == [0.0, 1.0, 0.0]
    tri = parse_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    assert tri.face_sizes.tolist() == [3]


def test_open_boundary_is_accepted():
    mesh = parse_obj(QUAD + "v 2 0 0\nv 2 1 0\nf 1 2 3 4\nf 2 5 6 3\n")
    assert mesh.n_faces == 2


def test_round_trip_is_exact_and_atomic(tmp_path):
    rng = np.random.default_rng(3)
    mesh = load_obj(CAGES / "torus.obj")
    mesh = mesh.with_vertices(rng.normal(size=mesh.vertices.shape) * 1e3)
    out = tmp_path / "out.obj"
    save_obj(mesh, out, comment="two\nlines")
    back = load_obj(out)
    assert np.array_equal(back.vertices, mesh.vertices)          # bit-exact floats
    assert np.array_equal(back.face_vertices, mesh.face_vertices)
    assert np.array_equal(back.face_offsets, mesh.face_offsets)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.obj"]   # no temp file left
    assert out.read_text().startswith("# two\n# lines\nv ")


def test_save_refuses_to_overwrite_the_forbidden_input(tmp_path):
    src = tmp_path / "cage.obj"
    src.write_text(obj_text(load_obj(CAGES / "cube.obj")))
    before = src.read_bytes()
    with pytest.raises(ObjError, match="overwrite the input cage"):
        save_obj(load_obj(src), tmp_path / "." / "cage.obj", forbid=src)
    assert src.read_bytes() == before


TETRA = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n"


@pytest.mark.parametrize("text, message", [
    ("", "empty OBJ file"),                                         # nothing at all
    ("# only a comment\n\n", "empty OBJ file"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\n", "no faces"),
    ("f 1 2 3\n", "out of range"),                                  # index before any vertex
    ("v 0 0 zero\n", "bad number 'zero'"),
    ("v 0 0\n", "needs 3 coordinates"),
    ("v 0 nan 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "NaN or infinite"),
    ("v 0 inf 0\n", "NaN or infinite"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", "vertex index 4 out of range"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", "index 0 is invalid"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n", "relative vertex index -4"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 x 3\n", "bad vertex index 'x'"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", "at least 3 vertices"),
    (QUAD + "f 1 2 3 1\n", "line 5: face 0 uses vertex 0 more than once"),
    (QUAD + "v 5 5 5\nf 1 2 3 4\n", "vertex 4 is not used"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nv 0 0 -1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n",
     "non-manifold edge (0, 1) is shared by 3 faces"),
    (QUAD + "f 1 2 3\nf 1 2 4\n", "same direction"),                # flipped neighbour
    # two triangles touching only at vertex 0: a bowtie (two boundary fans)
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nv -1 0 0\nv 0 -1 0\nf 1 2 3\nf 1 4 5\n",
     "non-manifold vertex 0"),
    # two closed tetrahedra sharing one apex: two closed fans at one vertex
    (TETRA + "v 0 0 -1\nv -1 0 0\nv 0 -1 0\nf 1 5 6\nf 1 6 7\nf 1 7 5\nf 5 7 6\n",
     "non-manifold vertex 0: its faces form 2 separate fans"),
    (QUAD + "f 1 2 3 4\nbogus 1 2\n", "unknown OBJ statement 'bogus'"),
])
def test_bad_input_is_an_obj_error(text, message):
    with pytest.raises(ObjError, match=message.replace("(", r"\(").replace(")", r"\)")):
        parse_obj(text)


def test_load_names_the_file_and_missing_files(tmp_path):
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n")
    with pytest.raises(ObjError, match=r"^bad\.obj: line 4: vertex index 9"):
        load_obj(bad)
    with pytest.raises(ObjError, match="cannot read OBJ cage"):
        load_obj(tmp_path / "missing.obj")


def test_vertex_limit_is_enforced(monkeypatch):
    import splineskin.core.surface.obj as obj

    monkeypatch.setattr(obj, "MAX_VERTICES", 3)
    with pytest.raises(ObjError, match="more than 3 vertices"):
        obj.parse_obj(QUAD + "f 1 2 3 4\n")
    assert MAX_VERTICES >= 1_000_000


def test_bundled_cages_are_valid_and_varied():
    names = {p.stem for p in CAGES.glob("*.obj")}
    assert {"cube", "pyramid", "prism6", "torus", "grid_patch", "creature"} <= names
    creature = load_obj(CAGES / "creature.obj")
    assert 3900 <= creature.n_vertices <= 4200
    sizes = set(creature.face_sizes.tolist())
    assert {3, 4}.issubset(sizes) and max(sizes) > 4              # triangles and n-gons
    from splineskin.core.surface.subdiv import Topology
    topo = Topology.build(creature.n_vertices, creature.face_vertices, creature.face_offsets)
    assert {3, 5} <= set(topo.valence.tolist())                   # extraordinary vertices
    assert np.count_nonzero(topo.boundary_edge) == 0               # closed
    grid = load_obj(CAGES / "grid_patch.obj")
    gt = Topology.build(grid.n_vertices, grid.face_vertices, grid.face_offsets)
    assert np.count_nonzero(gt.vertex_class == Topology.CORNER) == 4
