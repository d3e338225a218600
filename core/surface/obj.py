"""Wavefront OBJ control cages: read with validation, write atomically.

Read: ``v x y z [w]`` vertices and ``f`` faces of any size (triangles, quads, n-gons) with
``f v``, ``f v/vt``, ``f v//vn`` or ``f v/vt/vn`` corners; positive (1-based) and negative
(relative: ``-1`` is the latest vertex) indices; ``#`` comments and line continuations with a
trailing backslash. Texture coordinates, normals, groups, materials, smoothing groups, lines
and points are ignored: a cage is positions and faces only. Open boundaries are fine.

Rejected with an ``ObjError`` naming the line (and where useful, the vertex or face): numbers
that do not parse, NaN or infinite coordinates, indices that are 0 or out of range, faces with
fewer than 3 or repeated vertices, vertices no face uses, non-manifold edges or vertices,
inconsistent orientation, an empty file. Size limit: :data:`MAX_BYTES` (256 MiB) of text and
:data:`MAX_VERTICES` (2,000,000) vertices and :data:`MAX_FACE_VERTICES` (64) per face; larger
cages are refused before any work. A file ending in a continuation line is refused.

Write: :func:`save_obj` writes ``v``/``f`` lines with the shortest digits that round-trip
float64 exactly, atomically (:func:`splineskin.core.fileio.write_atomic`: temporary file in the same folder +
``os.replace``).

Example
-------
>>> mesh = parse_obj("v 0 0 0\\nv 1 0 0\\nv 0 1 0\\nf 1 2 -1\\n")
>>> mesh.n_vertices, mesh.faces()[0].tolist()
(3, [0, 1, 2])
"""
from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from splineskin.core.errors import ObjError
from splineskin.core.fileio import refuse_overwrite, write_atomic
from splineskin.core.surface.subdiv import PolyMesh, Topology

#: Largest OBJ text accepted, in bytes.
MAX_BYTES = 256 * 2 ** 20
#: Largest number of vertices accepted.
MAX_VERTICES = 2_000_000
#: Most vertices of one face: Catmull-Clark turns an n-gon into n quads around one point, and
#: the region mesh of BBW weights degrades with it (a 2,000-gon took minutes).
MAX_FACE_VERTICES = 64

_IGNORED = {"vt", "vn", "vp", "g", "o", "s", "usemtl", "mtllib", "l", "p", "cstype", "deg",
            "curv", "curv2", "surf", "parm", "trim", "hole", "end", "bmat", "step", "mg",
            "lod", "shadow_obj", "trace_obj", "usemap", "maplib", "bevel", "c_interp",
            "d_interp", "ctech", "stech", "con", "sp", "call", "csh"}


def load_obj(path: str | os.PathLike) -> PolyMesh:
    """Read and validate an OBJ cage file → :class:`~splineskin.core.surface.subdiv.PolyMesh` (0-based faces).

    Raises ``ObjError`` (message starts with the file name) for anything listed in the module
    docstring, including a missing or unreadable file.
    """
    path = Path(path)
    if path.is_dir():
        raise ObjError(f"cannot read OBJ cage {str(path)!r}: it is a folder")
    try:
        size = path.stat().st_size
        if size > MAX_BYTES:
            raise ObjError(f"{path.name}: {size} bytes is over the {MAX_BYTES}-byte OBJ limit")
        data = path.read_bytes()
    except OSError as err:
        raise ObjError(f"cannot read OBJ cage {str(path)!r}: {err.strerror or err}") from err
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        text = data.decode("latin-1")       # OBJ is ASCII in practice; names may be Latin-1
    try:
        return parse_obj(text)
    except ObjError as err:
        raise ObjError(f"{path.name}: {err}") from err


def parse_obj(text: str) -> PolyMesh:
    """Parse OBJ ``text`` into a validated :class:`~splineskin.core.surface.subdiv.PolyMesh`. Raises ``ObjError``.

    Cost: one Python pass over the lines (about 1 s per 10⁶ lines) plus O(c log c) checks.
    """
    if not isinstance(text, str):
        raise TypeError(f"text must be str, got {type(text).__name__}")
    if len(text) > MAX_BYTES:
        raise ObjError(f"{len(text)} characters is over the {MAX_BYTES}-byte OBJ limit")
    coords: list[float] = []
    corners: list[int] = []
    sizes: list[int] = []
    face_lines: list[int] = []
    n = 0
    pending = ""
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = pending + raw.split("#", 1)[0]
        if line.endswith("\\"):
            pending = line[:-1] + " "
            continue
        pending = ""
        parts = line.split()
        if not parts:
            continue
        tag = parts[0]
        if tag == "v":
            if len(parts) not in (4, 5):
                raise ObjError(f"line {lineno}: 'v' needs 3 coordinates (x y z [w]), "
                               f"got {len(parts) - 1}")
            try:
                xyz = [float(t) for t in parts[1:]]
            except ValueError:
                bad = next(t for t in parts[1:] if not _is_float(t))
                raise ObjError(f"line {lineno}: bad number {bad!r} in vertex") from None
            if not all(math.isfinite(x) for x in xyz):
                raise ObjError(f"line {lineno}: vertex {n + 1} has a NaN or infinite coordinate")
            if len(xyz) == 4:           # rational weight: OBJ positions are x/w, y/w, z/w
                if xyz[3] == 0.0:
                    raise ObjError(f"line {lineno}: vertex {n + 1} has weight w = 0")
                xyz = [x / xyz[3] for x in xyz[:3]]
            coords.extend(xyz[:3])
            n += 1
            if n > MAX_VERTICES:
                raise ObjError(f"more than {MAX_VERTICES} vertices (the OBJ cage limit)")
        elif tag == "f":
            if len(parts) < 4:
                raise ObjError(f"line {lineno}: a face needs at least 3 vertices, "
                               f"got {len(parts) - 1}")
            if len(parts) - 1 > MAX_FACE_VERTICES:
                raise ObjError(f"line {lineno}: a face with {len(parts) - 1} vertices; faces "
                               f"are limited to {MAX_FACE_VERTICES}")
            for token in parts[1:]:
                corners.append(_face_index(token, n, lineno))
            sizes.append(len(parts) - 1)
            face_lines.append(lineno)
        elif tag not in _IGNORED:
            raise ObjError(f"line {lineno}: unknown OBJ statement {tag!r}")
    if pending.strip():
        raise ObjError("the file ends in a continuation line (a trailing backslash with no "
                       "line after it)")
    if n == 0 and not sizes:
        raise ObjError("empty OBJ file: no vertices and no faces")
    if n == 0:
        raise ObjError("OBJ file has faces but no vertices")
    if not sizes:
        raise ObjError(f"OBJ file has {n} vertices but no faces")
    V = np.array(coords, dtype=np.float64).reshape(n, 3)
    fv = np.array(corners, dtype=np.int64)
    fo = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
    try:
        Topology.build(n, fv, fo)
    except ObjError as err:
        raise ObjError(_with_line(str(err), face_lines)) from None
    return PolyMesh(V, fv, fo)


def _is_float(token: str) -> bool:
    try:
        float(token)
    except ValueError:
        return False
    return True


def _face_index(token: str, n: int, lineno: int) -> int:
    """0-based vertex index of one ``f`` corner ``v[/vt][/vn]`` with ``n`` vertices read so far."""
    head = token.split("/", 1)[0]
    try:
        i = int(head)
    except ValueError:
        raise ObjError(f"line {lineno}: bad vertex index {token!r} in face") from None
    if i > 0:
        if i > n:
            raise ObjError(f"line {lineno}: vertex index {i} out of range (only {n} vertices "
                           "defined so far)")
        return i - 1
    if i < 0:
        if -i > n:
            raise ObjError(f"line {lineno}: relative vertex index {i} out of range (only {n} "
                           "vertices defined so far)")
        return n + i
    raise ObjError(f"line {lineno}: vertex index 0 is invalid (OBJ indices start at 1)")


def _with_line(message: str, face_lines: list[int]) -> str:
    """Add the OBJ line of the face a topology message names (``face 12 ...``)."""
    words = message.split()
    if len(words) > 1 and words[0] == "face" and words[1].isdigit():
        i = int(words[1])
        if i < len(face_lines):
            return f"line {face_lines[i]}: {message}"
    return message


def obj_text(mesh: PolyMesh, *, comment: str | None = None) -> str:
    """OBJ text of ``mesh``: optional ``#`` comment lines, ``v`` lines (exact), ``f`` lines."""
    out = []
    if comment:
        out.extend(f"# {c}" for c in comment.splitlines())
    # repr() is the shortest text that reads back as the same float64.
    out.extend(f"v {x!r} {y!r} {z!r}" for x, y, z in mesh.vertices.tolist())
    fv = (mesh.face_vertices + 1).tolist()
    fo = mesh.face_offsets.tolist()
    out.extend("f " + " ".join(map(str, fv[fo[i]:fo[i + 1]])) for i in range(mesh.n_faces))
    return "\n".join(out) + "\n"


def save_obj(mesh: PolyMesh, path: str | os.PathLike, *, comment: str | None = None,
             forbid: str | os.PathLike | None = None) -> None:
    """Write ``mesh`` to ``path`` atomically; ``forbid`` names a file that must not be replaced
    (the input cage): writing onto it raises ``ObjError``."""
    path = Path(path)
    refuse_overwrite(path, forbid, error=ObjError, what="input cage")
    _write_atomic(path, obj_text(mesh, comment=comment).encode("utf-8"))


def _write_atomic(path: Path, data: bytes) -> None:
    """:func:`splineskin.core.fileio.write_atomic`, with ``OSError`` turned into ``ObjError``."""
    try:
        write_atomic(path, data)
    except OSError as err:
        raise ObjError(f"cannot write {str(path)!r}: {err.strerror or err}") from err
