"""Generate the bundled OBJ control cages (deterministic; rerun to rebuild them).

    .venv/bin/python tools/make_cages.py

- ``cube.obj``        the cube [-1,1]³, 8 vertices of valence 3 (all extraordinary)
- ``pyramid.obj``     square base + 4 triangles (closed; a valence-4 apex over triangles)
- ``prism6.obj``      hexagonal prism: two hexagons + six quads (n-gons)
- ``torus.obj``       12×8 quad torus (regular: every vertex has valence 4)
- ``grid_patch.obj``  open 8×8 quad patch with bumps (boundary and 4 corners)
- ``creature.obj``    a bumpy rabbit-like blob, 4,058 vertices: a 26×26-per-face cube-sphere
  (valence-3 corners) displaced into body, head, ears, tail and feet, with quads merged into
  hexagons/octagons and split into triangles (valence-5 and valence-3 vertices)
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

OUT = Path(__file__).resolve().parents[1] / "resources" / "cages"

from splineskin.core.surface.obj import parse_obj, save_obj
from splineskin.core.surface.subdiv import PolyMesh


def cube() -> PolyMesh:
    V = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
    F = [[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]]
    return PolyMesh.from_faces(V, F)


def pyramid() -> PolyMesh:
    V = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0], [0, 0, 1.5]], float)
    F = [[0, 3, 2, 1], [0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]]
    return PolyMesh.from_faces(V, F)


def prism6() -> PolyMesh:
    a = np.arange(6) * np.pi / 3
    ring = np.stack([np.cos(a), np.sin(a)], axis=1)
    V = np.concatenate([np.c_[ring, -np.ones(6)], np.c_[ring, np.ones(6)]]).round(6)
    F = [list(range(5, -1, -1)), list(range(6, 12))]
    F += [[i, (i + 1) % 6, 6 + (i + 1) % 6, 6 + i] for i in range(6)]
    return PolyMesh.from_faces(V, F)


def torus(nu: int = 12, nv: int = 8, R: float = 2.0, r: float = 0.7) -> PolyMesh:
    u = np.arange(nu) * 2 * np.pi / nu
    v = np.arange(nv) * 2 * np.pi / nv
    U, W = np.meshgrid(u, v, indexing="ij")
    V = np.stack([(R + r * np.cos(W)) * np.cos(U), (R + r * np.cos(W)) * np.sin(U),
                  r * np.sin(W)], axis=-1).reshape(-1, 3).round(6)
    idx = lambda i, j: (i % nu) * nv + (j % nv)  # noqa: E731
    F = [[idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)]
         for i in range(nu) for j in range(nv)]
    return PolyMesh.from_faces(V, F)


def grid_patch(m: int = 8) -> PolyMesh:
    x = np.arange(m + 1, dtype=float)
    X, Y = np.meshgrid(x, x, indexing="ij")
    Z = np.round(0.6 * np.sin(X * 0.9) * np.cos(Y * 0.7) + 0.05 * X, 6)
    V = np.stack([X, Y, Z], axis=-1).reshape(-1, 3)
    F = [[i * (m + 1) + j, (i + 1) * (m + 1) + j, (i + 1) * (m + 1) + j + 1, i * (m + 1) + j + 1]
         for i in range(m) for j in range(m)]
    return PolyMesh.from_faces(V, F)


def _cube_sphere(N: int) -> tuple[np.ndarray, list[list[int]]]:
    """Quad cube-sphere, N×N quads per cube face; shared edge vertices merged."""
    t = np.linspace(-1, 1, N + 1)
    points, faces = [], []
    index: dict[tuple, int] = {}

    def vid(p):
        key = tuple(np.round(p, 9))
        if key not in index:
            index[key] = len(points)
            points.append(p)
        return index[key]

    for axis in range(3):
        for sign in (-1.0, 1.0):
            ids = np.empty((N + 1, N + 1), dtype=int)
            for i, a in enumerate(t):
                for j, b in enumerate(t):
                    p = np.empty(3)
                    p[axis] = sign
                    p[(axis + 1) % 3] = a
                    p[(axis + 2) % 3] = b
                    ids[i, j] = vid(p)
            for i in range(N):
                for j in range(N):
                    q = [ids[i, j], ids[i + 1, j], ids[i + 1, j + 1], ids[i, j + 1]]
                    faces.append(q if sign > 0 else q[::-1])
    P = np.array(points)
    # "Spherified cube": keeps quads even in size, better than normalising directly.
    x, y, z = P.T
    S = np.stack([x * np.sqrt(1 - y * y / 2 - z * z / 2 + y * y * z * z / 3),
                  y * np.sqrt(1 - z * z / 2 - x * x / 2 + z * z * x * x / 3),
                  z * np.sqrt(1 - x * x / 2 - y * y / 2 + x * x * y * y / 3)], axis=1)
    return S, faces


def _merge(fa: list[int], fb: list[int]) -> list[int] | None:
    """Merge two faces sharing exactly one edge into one loop (orientation kept)."""
    ea = {(fa[i], fa[(i + 1) % len(fa)]) for i in range(len(fa))}
    shared = [(p, q) for (q, p) in ((fb[i], fb[(i + 1) % len(fb)]) for i in range(len(fb)))
              if (p, q) in ea]
    if len(shared) != 1 or len(set(fa) & set(fb)) != 2:
        return None
    p, q = shared[0]
    ia = fa.index(q)
    A = fa[ia:] + fa[:ia]              # q ... p
    ib = fb.index(p)
    B = fb[ib:] + fb[:ib]              # p ... q
    return A + B[1:-1]


def creature(N: int = 26, seed: int = 7) -> PolyMesh:
    P, faces = _cube_sphere(N)
    d = P / np.linalg.norm(P, axis=1, keepdims=True)

    def bump(center, width, amp):
        c = np.asarray(center, float)
        c /= np.linalg.norm(c)
        ang = np.arccos(np.clip(d @ c, -1, 1))
        return amp * np.exp(-(ang / width) ** 2)

    r = (1.0
         + bump([1, 0, 0.55], 0.45, 0.45)            # head
         + bump([0.55, 0.22, 1], 0.11, 0.95)          # ears
         + bump([0.55, -0.22, 1], 0.11, 0.95)
         + bump([-1, 0, 0.2], 0.18, 0.25)             # tail
         + bump([0.5, 0.5, -1], 0.22, 0.22)           # feet
         + bump([0.5, -0.5, -1], 0.22, 0.22)
         + bump([-0.5, 0.5, -1], 0.25, 0.28)
         + bump([-0.5, -0.5, -1], 0.25, 0.28))
    rng = np.random.default_rng(seed)
    for c in rng.normal(size=(24, 3)):                # small lumps: "bumpy"
        r += bump(c, 0.2, 0.03)
    V = np.round(d * r[:, None] * np.array([1.35, 0.9, 0.95]), 6)

    # n-gons and triangles: merge a few neighbouring quads (hexagons, octagons) and split
    # others along a diagonal, away from the cube corners and from each other.
    n = V.shape[0]
    valence = np.zeros(n, int)
    for f in faces:
        for v in f:
            valence[v] += 1
    edge_face: dict[tuple, int] = {}
    for i, f in enumerate(faces):
        for k in range(4):
            edge_face[(f[k], f[(k + 1) % 4])] = i
    used = np.zeros(n, bool)
    order = rng.permutation(len(faces))
    new_faces = {i: f for i, f in enumerate(faces)}
    made = {"hex": 0, "oct": 0, "tri": 0}
    for i in order:
        f = faces[i]
        if i not in new_faces or used[f].any() or (valence[f] != 4).any():
            continue
        if made["tri"] < 14:
            del new_faces[i]
            new_faces[("t", i, 0)] = [f[0], f[1], f[2]]
            new_faces[("t", i, 1)] = [f[0], f[2], f[3]]
            used[f] = True
            made["tri"] += 1
            continue
        j = edge_face.get((f[2], f[1]))
        if j is None or j not in new_faces:
            continue
        g = faces[j]
        if used[g].any() or (valence[g] != 4).any():
            continue
        merged = _merge(f, g)
        if made["hex"] >= 10:
            s_ = g.index(f[2])                 # continue the row across g's opposite edge
            k = edge_face.get((g[(s_ + 3) % 4], g[(s_ + 2) % 4]))
            if made["oct"] >= 4 or k is None or k not in new_faces or \
                    used[faces[k]].any() or (valence[faces[k]] != 4).any():
                continue
            merged = _merge(merged, faces[k])
            if merged is None:
                continue
            used[faces[k]] = True
            del new_faces[k]
            made["oct"] += 1
        else:
            made["hex"] += 1
        used[f] = used[g] = True
        del new_faces[i], new_faces[j]
        new_faces[("m", i)] = merged
        if made["oct"] >= 4 and made["tri"] >= 14:
            break
    return PolyMesh.from_faces(V, list(new_faces.values()))


def main() -> None:
    cages = {"cube": cube(), "pyramid": pyramid(), "prism6": prism6(), "torus": torus(),
             "grid_patch": grid_patch(), "creature": creature()}
    for name, mesh in cages.items():
        path = OUT / f"{name}.obj"
        save_obj(mesh, path, comment=f"SplineSkin sample cage '{name}', made by make_cages.py")
        back = parse_obj(path.read_text())           # validates: manifold, no unused vertices
        sizes = np.bincount(back.face_sizes)
        print(f"{name:11s} {back.n_vertices:5d} vertices {back.n_faces:5d} faces  sizes "
              + ", ".join(f"{k}:{c}" for k, c in enumerate(sizes) if c))


if __name__ == "__main__":
    main()
