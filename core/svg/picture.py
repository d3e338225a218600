"""Pictures that bend: an ``<image>`` whose local map is not affine is written as a resampled
copy that follows the deformation (DESIGN.md, "Pictures and text that bend").

**Which map.** The picture follows the *LBS field* itself — ``x ↦ Σ_j w_j(x) T_j [x; 1]`` with
the weights ``w_j`` the operator was built from (:meth:`WeightField.evaluate
<splineskin.core.weights.fields.WeightField.evaluate>`) and the handle transforms ``T_j`` of
the pose. Every curve of the drawing is the least-squares fit of its cubic to that same field
over its rest points (Liu, Jacobson, Gingold 2014, §3), so a line drawn on the picture at rest
(a grid on a checkerboard's edges, an outline inked over a scan) and the pixels under it are
carried to the same place, up to the curve's own fit error — which adaptive refinement
(``--max-error``) bounds. The element's best-fit affine map ``L`` (:func:`.follow.local_map`,
the map the picture had before) becomes its new ``transform`` (``own · L``), so the new
picture only holds the residual bend and keeps about its source's pixel grid; an image with a
clip path or mask of its own keeps its transform instead (their copies are written in its
user space).

**How.** A grid over the visible part of the picture (``preserveAspectRatio``'s crop for
``slice``), its cells halved until the piecewise-linear map misses the LBS field by less than
half an output pixel: a grid's error is measured at its edge midpoints (the vertices of the
grid of half its cells), and the finer grid is used once the coarser one misses by at most
0.8 px — halving the cells at least halves the error (:data:`SAFETY`; the tests check the
bound on dense samples); its vertices mapped; the triangles drawn forward
(:mod:`splineskin.core.raster.triangles`: barycentric, bilinear, premultiplied, antialiased
rim, no seams) at the picture's own resolution — or ``dpi`` pixels per inch of the page, both
capped at :data:`~splineskin.core.limits.MAX_WARPED_PIXELS` — into a PNG data URI with the new
box (``x``, ``y``, ``width``, ``height``, ``preserveAspectRatio="none"``). A picture whose
residual stays within :data:`AFFINE_TOLERANCE` output pixels keeps its affine map only.

**Sources.** ``data:`` URIs (base64 or percent-encoded) and files beside the SVG (relative
``href`` inside the SVG's folder; never above it, never absolute), PNG, JPEG, WebP and GIF
(:mod:`splineskin.core.raster.codec`, its limits). ``http(s):`` and other schemes are never
fetched: such a picture keeps its affine map, with a warning — as does one that is broken,
too big, or not found (one line each, :class:`~splineskin.core.errors.SplineSkinWarning`).
``opacity``, filters and every other attribute stay on the element as they were.

Cost: the weights at the grid's vertices (cached per picture and grid, so frames of an
animation reuse them), one (n,k)·(k,6) product per pose, the raster pass and the PNG encode —
about 0.1–0.3 s per megapixel. Thread: any; a :class:`Pictures` is used by one export at a time.

Example
-------
>>> T = np.stack([affine.IDENTITY, affine.translate(4, 0)])
>>> lbs(np.array([[0.5, 0.5]]), np.array([[2.0, 0.0]]), T)     # halfway between the handles
array([[4., 0.]])
>>> placement(np.array([0, 0, 100, 100]), 200, 100, "xMidYMid slice")[1]   # the crop shown
array([ 50.,   0., 150., 100.])
"""
from __future__ import annotations

import base64
import dataclasses
import re
import warnings
from pathlib import Path
from typing import Callable
from urllib.parse import unquote, unquote_to_bytes

import numpy as np

from splineskin.core import limits
from splineskin.core.errors import SplineSkinWarning, SvgError
from splineskin.core.geometry import affine
from splineskin.core.raster import codec   # (triangles loads numba: imported when drawing)
from splineskin.core.svg.companions import XLINK_HREF
from splineskin.core.svg.follow import matrix_text
from splineskin.core.svg.numbers import format_number
from splineskin.core.svg.tags import ATTR_RE, NAME_RE
from splineskin.core.svg.transform import parse_transform, viewbox_transform

#: A picture whose residual bend (after its affine map) stays within this many output pixels
#: keeps the affine map alone (it is written exactly as before pictures could bend).
AFFINE_TOLERANCE = 0.25
#: The grid's bound: piecewise-linear map vs the LBS field, in output pixels.
GRID_TOLERANCE = 0.5
#: The grid used halves the cells of the one measured (its error is the midpoint error there):
#: halving a cell at least halves the error (first order across the weights' kinks, a
#: quarter where they are smooth), so the measured grid may miss by 2·SAFETY·GRID_TOLERANCE.
SAFETY = 0.8
#: Largest grid, in cells along the longer side (the finest grid is twice this).
MAX_CELLS = 256
#: User units (CSS px) per inch, for ``dpi``.
PX_PER_INCH = 96.0


@dataclasses.dataclass
class Pictures:
    """What the writer needs to warp pictures: the LBS field of one pose.

    ``weights``: (q,2) document points → (q,k) weights (the operator's field, e.g.
    ``deformer.field.evaluate``); ``transforms`` (k,2,3) the pose; ``dpi``: pixels per inch of
    the page for warped pictures (None: each picture's own resolution, at least 96 dpi);
    ``base``: the folder that relative ``href``s are read from (None: linked pictures keep
    their affine map).
    """

    weights: Callable[[np.ndarray], np.ndarray]
    transforms: np.ndarray
    dpi: float | None = None
    base: Path | None = None
    _cache: dict = dataclasses.field(default_factory=dict, repr=False)
    _warned: set = dataclasses.field(default_factory=set, repr=False)

    def __post_init__(self):
        T = np.asarray(self.transforms, dtype=np.float64)
        if T.ndim != 3 or T.shape[1:] != (2, 3):
            raise ValueError(f"transforms must be (k,2,3), got {T.shape}")
        self.transforms = T
        check_dpi(self.dpi)

    def at(self, transforms: np.ndarray) -> "Pictures":
        """The same field at another pose, sharing the caches (the frames of an animation)."""
        return dataclasses.replace(self, transforms=transforms, _cache=self._cache,
                                   _warned=self._warned)

    def warn(self, message: str) -> None:
        """One warning per message and export (frames repeat them)."""
        if message not in self._warned:
            self._warned.add(message)
            warnings.warn(SplineSkinWarning(message), stacklevel=3)


def for_pose(deformer, transforms, path=None, dpi: float | None = None) -> "Pictures | None":
    """The :class:`Pictures` of ``deformer``'s weight field at the pose ``transforms`` (k,2,3),
    copied; linked pictures are read beside ``path`` (the drawing's file). None when there is no
    field for these handles (no operator yet, or one of another handle count)."""
    T = np.array(transforms, dtype=np.float64)
    field = field_for(deformer, len(T))
    if field is None:
        return None
    return Pictures(field.evaluate, T, dpi=dpi, base=Path(path).parent if path else None)


def field_for(deformer, count: int):
    """``deformer``'s weight field when it was built for ``count`` handles, else None (no
    operator yet, or one of another handle count: the pose would not fit its weights)."""
    field = getattr(deformer, "field", None)
    if field is None or getattr(deformer, "handles", np.zeros((0, 2))).shape[0] != count:
        return None
    return field


def check_dpi(dpi: float | None) -> None:
    """SvgError unless ``dpi`` (``--image-dpi``) is None or a number from 1 to 10,000."""
    if dpi is not None and not (isinstance(dpi, (int, float)) and 1.0 <= float(dpi) <= 10_000.0):
        raise SvgError(f"--image-dpi must be a number from 1 to 10000, got {dpi!r}")


def lbs(W: np.ndarray, P: np.ndarray, T: np.ndarray) -> np.ndarray:
    """The LBS field ``Σ_j W[:, j] T_j [p; 1]`` at points ``P`` (q,2) with weights ``W`` (q,k)
    and transforms ``T`` (k,2,3) → (q,2)."""
    M = W @ T.reshape(len(T), 6)                       # (q,6): each point's blended matrix
    return np.stack([M[:, 0] * P[:, 0] + M[:, 1] * P[:, 1] + M[:, 2],
                     M[:, 3] * P[:, 0] + M[:, 4] * P[:, 1] + M[:, 5]], axis=1)


# -- the picture and where it lies ---------------------------------------------------------------

def href_of(node) -> str | None:
    """The picture an ``<image>`` element names (``href``, else ``xlink:href``), or None."""
    return node.get("href") or node.get(XLINK_HREF)


def label_of(node) -> str:
    """How messages name an ``<image>``: ``<image id='photo'>``, or ``<image>``."""
    return f"<image{' id=' + repr(node.get('id')) if node.get('id') else ''}>"


def href_attributes(tag: bytes) -> list[str]:
    """The raw names of the ``href`` attributes of start tag ``tag`` (``href``, ``xlink:href``)."""
    m = NAME_RE.match(tag)
    return [a.group(2).decode("utf-8", "replace") for a in ATTR_RE.finditer(tag, 1 + len(m.group(1)))
            if a.group(2).split(b":")[-1] == b"href"]


def picture_bytes(href: str, base: Path | None, label: str) -> bytes:
    """The bytes ``href`` names: a ``data:`` URI, or a relative file inside ``base``.

    Raises SvgError (one line) for anything else: another scheme (never fetched), an absolute
    path or one that leaves ``base``, a missing or too big file, a broken data URI.
    """
    href = href.strip()
    if href[:5].lower() == "data:":
        head, sep, body = href[5:].partition(",")
        if not sep:
            raise SvgError(f"{label}: its data URI has no ',' before the data")
        try:
            # (b64decode skips white space and every other byte outside the alphabet)
            return (base64.b64decode(body) if head.lower().endswith(";base64")
                    else unquote_to_bytes(body))
        except ValueError as err:
            raise SvgError(f"{label}: its data URI is not valid base64 ({err})") from None
    if re.match(r"^[A-Za-z][A-Za-z0-9+.-]*:", href):
        raise SvgError(f"{label}: its picture {href[:60]!r} is not fetched (only data URIs and "
                       "files beside the SVG are read)")
    if base is None:
        raise SvgError(f"{label}: its picture {href[:60]!r} is a linked file, and the drawing "
                       "was not read from a folder")
    rel = Path(unquote(href.split("#", 1)[0].split("?", 1)[0]))
    folder = Path(base).resolve()
    path = (folder / rel).resolve()
    if rel.is_absolute() or folder not in path.parents:
        raise SvgError(f"{label}: its picture {href[:60]!r} is outside the SVG's folder (only "
                       "relative paths beside or below it are read)")
    if not path.is_file():
        raise SvgError(f"{label}: its picture {href[:60]!r} is not found beside the SVG")
    if path.stat().st_size > limits.MAX_PICTURE_BYTES:
        raise SvgError(f"{label}: its picture {href[:60]!r} is over the "
                       f"{limits.MAX_PICTURE_BYTES} byte limit of a picture to warp")
    return path.read_bytes()


def placement(box: np.ndarray, iw: int, ih: int, par: str | None) -> tuple[np.ndarray, np.ndarray]:
    """(P (2,3): source pixels → the element's user space, crop (4,) u0 v0 u1 v1: the source
    pixels the box shows) of a ``iw`` × ``ih`` picture in ``box`` (x0 y0 x1 y1) with
    ``preserveAspectRatio`` ``par`` (``slice`` crops, ``meet`` shows all of it)."""
    x0, y0, x1, y1 = (float(v) for v in box)
    P = affine.compose(affine.translate(x0, y0),
                       viewbox_transform((0.0, 0.0, float(iw), float(ih)), x1 - x0, y1 - y0, par))
    inv = affine.invert(P)
    lo = affine.apply(inv, np.array([[x0, y0]]))[0]
    hi = affine.apply(inv, np.array([[x1, y1]]))[0]
    crop = np.array([max(0.0, lo[0]), max(0.0, lo[1]), min(float(iw), hi[0]), min(float(ih), hi[1])])
    return P, crop


def grid(crop: np.ndarray, nx: int, ny: int) -> np.ndarray:
    """Vertices (ny+1, nx+1, 2) of an ``nx`` × ``ny`` cell grid over ``crop`` (source pixels)."""
    u = np.linspace(crop[0], crop[2], nx + 1)
    v = np.linspace(crop[1], crop[3], ny + 1)
    return np.stack(np.meshgrid(u, v), axis=-1)


def grid_triangles(nx: int, ny: int) -> np.ndarray:
    """(2·nx·ny, 3) the triangles of an ``nx`` × ``ny`` cell grid (row-major vertices)."""
    i, j = np.meshgrid(np.arange(nx), np.arange(ny))
    a = (j * (nx + 1) + i).ravel()
    b, c, d = a + 1, a + nx + 1, a + nx + 2
    return np.concatenate([np.stack([a, b, c], 1), np.stack([b, d, c], 1)]).astype(np.int64)


def grid_rim(nx: int, ny: int) -> np.ndarray:
    """(2·(nx+ny), 2) the outer edges of an ``nx`` × ``ny`` cell grid (vertex index pairs)."""
    i, j = np.arange(nx), np.arange(ny)
    row, col = nx + 1, (nx + 1) * np.arange(ny + 1)
    return np.concatenate([np.stack([i, i + 1], 1), np.stack([ny * row + i, ny * row + i + 1], 1),
                           np.stack([col[j], col[j + 1]], 1),
                           np.stack([col[j] + nx, col[j + 1] + nx], 1)]).astype(np.int64)


def midpoint_error(X: np.ndarray) -> float:
    """Largest distance (X's units) between the values ``X`` (2ny+1, 2nx+1, 2) at the odd
    positions of a grid and the linear interpolation of the even ones (the coarse grid's
    triangles, split along the ``b–c`` diagonal of :func:`grid_triangles`)."""
    C = X[::2, ::2]
    errs = [np.abs(X[::2, 1::2] - (C[:, :-1] + C[:, 1:]) / 2),          # horizontal edges
            np.abs(X[1::2, ::2] - (C[:-1] + C[1:]) / 2),                # vertical edges
            np.abs(X[1::2, 1::2] - (C[:-1, 1:] + C[1:, :-1]) / 2)]      # diagonals b–c
    return max(float(np.hypot(e[..., 0], e[..., 1]).max()) if e.size else 0.0 for e in errs)


# -- one picture ----------------------------------------------------------------------------------

@dataclasses.dataclass
class Placed:
    """A picture read and placed: ``src`` (h,w,4) premultiplied, ``P`` source px → local,
    ``crop`` (4,) the source pixels shown, ``density`` (2,) output px per frame unit."""

    src: np.ndarray
    P: np.ndarray
    crop: np.ndarray
    density: np.ndarray


def warp_attributes(pictures: Pictures, doc, owner, L: np.ndarray, frame_follows: bool
                    ) -> dict[str, str] | None:
    """The attributes to set on ``owner``'s ``<image>`` (a proxy :class:`~.companions.Owner`)
    for its warped copy, or None when it keeps its affine map ``L`` (2,3): its bend is within
    :data:`AFFINE_TOLERANCE`, or its picture cannot be read (then with a warning).

    ``frame_follows``: the new ``transform`` takes ``L`` (else the element keeps its own, for
    a clip path or mask of its own)."""
    label = label_of(owner.node)
    tag = doc.source[owner.span[0]:owner.span[1]]
    names = href_attributes(tag)
    href = href_of(owner.node)
    if not names or not href or owner.box is None:
        return None
    frame = affine.compose(owner.ctm, L) if frame_follows else owner.ctm
    try:
        placed = _placed(pictures, owner, href, frame, label)
    except SvgError as err:
        pictures.warn(f"{err}; it keeps its affine map")
        return None
    uv, shape = _fitted_grid(pictures, owner, placed, frame)
    if uv is None:
        return None
    return _drawn(pictures, owner, placed, uv, shape, names, frame_follows, L, label)


def _placed(pictures: Pictures, owner, href: str, frame: np.ndarray, label: str) -> Placed:
    key = ("src", href if len(href) < 4096 else hash(href), pictures.base)
    src = pictures._cache.get(key)
    if src is None:
        src = codec.decode(picture_bytes(href, pictures.base, label), f"{label}'s picture")
        pictures._cache[key] = src
    ih, iw = src.shape[:2]
    P, crop = placement(owner.box, iw, ih, owner.node.get("preserveAspectRatio"))
    if not (crop[2] > crop[0] and crop[3] > crop[1]):
        raise SvgError(f"{label}: its box shows none of its picture")
    page = np.linalg.norm(frame[:, :2], axis=0)      # document units per frame unit
    if pictures.dpi is None:
        # the picture's own pixels (one output px per source px), and never coarser than the
        # page at 96 dpi (a 4-pixel swatch stretched over a page is drawn at page pixels)
        density = np.maximum(1.0 / np.abs(np.diag(P[:, :2])), page)
    else:                         # dpi px per inch of the page (96 document units)
        density = pictures.dpi / PX_PER_INCH * page
    return Placed(src, P, crop, density)


def _fitted_grid(pictures: Pictures, owner, placed: Placed, frame: np.ndarray):
    """(vertices (n,2) in the frame's units, (ny+1, nx+1)) of the finest grid the bound needs,
    or (None, None) when the residual bend is within :data:`AFFINE_TOLERANCE`."""
    crop = placed.crop
    cw, ch = crop[2] - crop[0], crop[3] - crop[1]
    inv = affine.invert(frame)
    cell = max(cw, ch) / 4.0
    while True:
        nx, ny = max(1, int(np.ceil(cw / cell - 1e-9))), max(1, int(np.ceil(ch / cell - 1e-9)))
        G = grid(crop, 2 * nx, 2 * ny)
        key = ("w", owner.span[0], owner.ctm.tobytes(), G.shape, tuple(crop))
        doc_pts = affine.apply(owner.ctm, affine.apply(placed.P, G.reshape(-1, 2)))
        if key not in pictures._cache:
            pictures._cache[key] = np.asarray(pictures.weights(doc_pts), dtype=np.float64)
        X = affine.apply(inv, lbs(pictures._cache[key], doc_pts, pictures.transforms))
        X = (X * placed.density).reshape(G.shape)     # output pixels (up to a shift)
        if cell == max(cw, ch) / 4.0:
            rest = (affine.apply(placed.P, G.reshape(-1, 2)) * placed.density).reshape(G.shape)
            if np.hypot(*(X - rest).reshape(-1, 2).T).max() <= AFFINE_TOLERANCE:
                return None, None
        if midpoint_error(X) <= 2 * SAFETY * GRID_TOLERANCE or max(nx, ny) >= MAX_CELLS:
            return X.reshape(-1, 2) / placed.density, (2 * ny + 1, 2 * nx + 1)
        cell /= 2.0


def _drawn(pictures: Pictures, owner, placed: Placed, X: np.ndarray, shape, names, frame_follows,
           L, label) -> dict[str, str]:
    """Rasterise the grid ``X`` (n,2, frame units) and the attributes that place the result."""
    from splineskin.core.raster import triangles     # numba: loaded by the first warp only
    density = placed.density.copy()
    lo, hi = X.min(axis=0), X.max(axis=0)
    for _ in range(8):
        size = np.ceil((hi - lo) * density + 2.0).astype(np.int64)    # a pixel of rim each side
        if int(size[0]) * int(size[1]) > limits.MAX_WARPED_PIXELS:
            density *= np.sqrt(limits.MAX_WARPED_PIXELS / float(size[0] * size[1])) * 0.999
            pictures.warn(f"{label}: its warped picture is drawn at a lower resolution (the "
                          f"limit is {limits.MAX_WARPED_PIXELS} pixels)")
            continue
        origin = lo - 1.0 / density
        ny, nx = shape[0] - 1, shape[1] - 1
        uv = grid(placed.crop, nx, ny).reshape(-1, 2)
        out = triangles.draw(placed.src, uv, (X - origin) * density, grid_triangles(nx, ny),
                             (int(size[0]), int(size[1])), grid_rim(nx, ny))
        uri = "data:image/png;base64," + base64.b64encode(codec.encode(out)).decode("ascii")
        if len(uri) < limits.MAX_ATTRIBUTE_BYTES:
            break
        density /= 2.0
        pictures.warn(f"{label}: its warped picture is drawn at a lower resolution (its PNG "
                      f"would reach the {limits.MAX_ATTRIBUTE_BYTES} byte attribute limit)")
    extent = size / density
    attrs = {"x": format_number(origin[0]), "y": format_number(origin[1]),
             "width": format_number(extent[0]), "height": format_number(extent[1]),
             "preserveAspectRatio": "none"}
    attrs.update({name: uri for name in names})
    if frame_follows:
        own = parse_transform(owner.node.get("transform"))
        attrs["transform"] = matrix_text(affine.compose(own, L))
    return attrs
