"""Rigs: handles with transforms, weight and solve settings, joint overrides.

Our format (``*.skin.json``)::

    {"format": "splineskin-rig", "version": 1,
     "source": {"name": "art.svg", "sha256": "..."},            # optional; mismatch = warning
     "handles": [{"position": [x, y], "transform": [a, b, c, d, e, f],
                  "kind": "pin" | "posed" | "starch"}],            # kind: optional
     "rotations": "auto" | "manual",                            # optional, default manual
     "weights": {"kind": "bbw" | "shepard" | "harmonic", "vertex_budget": 3000,
                 "region": "shape" | "rectangle", "expand": 2.0},
     "solve": "regular" | "flexible",
     "joints": [{"spline": i, "joint": j, "kind": "C1", "pinned": false}],
     "measure": "length" | "arclength",
     "adaptive": {"max_error": 0.5, "max_curves": null},       # optional
     "animation": {"fps": 24, "frames": 48, "keys": [...]}}    # optional, core.anim.keys

Only ``format``, ``version`` and ``handles`` are required. ``rotations`` (absent: ``manual``,
so older rigs replay as they did; a manual rig is written without it): under ``auto`` the
transforms are solved as puppet pins (:mod:`splineskin.core.skin2d.puppet`) — a ``pin``'s
says only where its position goes (the writer stores the solved one, so a manual replay
reproduces the pose), a ``posed`` handle keeps its whole transform, ``starch`` constrains
nothing and stiffens the art around it. ``kind`` (default ``pin``) is written under ``auto``
and wherever it is not ``pin``. ``weights.region`` is BBW's domain (painted shape or padded
rectangle); a rig saved before regions existed loads as ``"rectangle"``, reference rigs get
``"shape"``. Transforms are in SVG matrix order
(x' = a x + c y + e, y' = b x + d y + f) and apply to rest positions. The ``animation``
block (keyframed poses, :mod:`splineskin.core.anim.keys`) is for ``splineskin animate`` and
the editor's timeline; ``deform`` uses the handles' own transforms. Joint indices follow
:mod:`splineskin.core.skin2d.joints` (a spline whose two ends coincide counts as closed).

The reference implementation's ``*-deformation.json`` (``../shared/paper/README.md``) is the
other format; :func:`load_rig` tells them apart (:func:`is_reference_rig`) and reads both, and
:func:`native_rig` maps the reference's joint indices onto our splines. :func:`load_drawing`
turns an SVG path and/or a rig path into a drawing and its rig (CLI, benchmarks, editor bench).

Joint settings have one form from file to solver: a :data:`JointMap`, ``{(spline, joint):
Joint}`` of the joints that differ from those the shape implies; :func:`apply_joint_overrides`
lays it over the inferred joints (per spline lists of Joint, what the solver takes).
"""
from __future__ import annotations

import json
import math
import warnings
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Dict, Tuple

import numpy as np

from splineskin.core import fileio, jsonio, limits
from splineskin.core.anim.keys import Animation, animation_from_dict, animation_to_dict
from splineskin.core.errors import RigError, SplineSkinWarning, SvgError
from splineskin.core.geometry import affine
from splineskin.core.skin2d import baselines
from splineskin.core.skin2d.joints import JOINT_KINDS, Joint, joint_count
from splineskin.core.skin2d.operator import MEASURES
from splineskin.core.skin2d.puppet import KINDS as HANDLE_KINDS
from splineskin.core.svg import document as svgdoc, outlines
from splineskin.core.weights.fields import REGIONS, WEIGHT_KINDS, close_handles

FORMAT = "splineskin-rig"
VERSION = 1
SOLVE_MODES = ("regular", "flexible")
#: ``rotations``: solved as puppet pins (auto) or as given (manual, the default).
ROTATIONS = ("auto", "manual")
#: The region of rigs saved before ``weights.region`` existed (they keep deforming as they did).
LEGACY_REGION = "rectangle"
#: The reference's baselines (``engineType``) besides its method ``ours``.
ENGINES = ("ours", *baselines.ENGINES)
#: Joint settings that differ from the inferred ones: ``(spline, joint)`` → Joint.
JointMap = Dict[Tuple[int, int], Joint]
MAX_RIG_BYTES = 20 * 2**20
IDENTITY = (1.0, 0.0, 0.0, 1.0, 0.0, 0.0)


@dataclass
class Handle:
    """A point handle: rest ``position`` (2,), affine ``transform`` (2,3) and ``kind`` (one of
    :data:`HANDLE_KINDS`; only a rig with ``rotations`` ``auto`` reads it)."""

    position: np.ndarray
    transform: np.ndarray = field(default_factory=lambda: np.array([[1.0, 0, 0], [0, 1.0, 0]]))
    kind: str = "pin"


@dataclass
class Rig:
    """Everything a deformation needs besides the drawing."""

    handles: list = field(default_factory=list)
    weights: dict = field(default_factory=lambda: {"kind": "bbw"})
    solve: str = "regular"
    #: :data:`JointMap`: the joints whose kind or pin differs from the inferred one.
    joints: dict = field(default_factory=dict)
    measure: str = "length"
    source: dict | None = None
    adaptive: dict | None = None
    #: reference rigs only: joint ``spline`` indices count sub-paths of ``<path>`` elements.
    reference_paths: bool = False
    #: reference rigs only: which engine made it (``ours`` or a naive baseline).
    engine: str = "ours"
    #: reference rigs only: the input drawing the file carries (``gInputSVGText``), or None.
    svg_text: str | None = None
    #: keyframed poses (:mod:`splineskin.core.anim.keys`), or None.
    animation: Animation | None = None
    #: "auto": pins' rotations solved (puppet), "manual": transforms as given (:data:`ROTATIONS`).
    rotations: str = "manual"

    @property
    def weight_kind(self) -> str:
        return self.weights.get("kind", "bbw")

    def transforms(self) -> np.ndarray:
        """(k,2,3) transforms of all handles."""
        return np.array([h.transform for h in self.handles], dtype=np.float64).reshape(-1, 2, 3)

    def kinds(self) -> tuple[str, ...]:
        """The kind of every handle (:data:`HANDLE_KINDS`)."""
        return tuple(h.kind for h in self.handles)

    def to_dict(self) -> dict:
        """Our JSON form (:func:`rig_to_dict`)."""
        return rig_to_dict(self)

    def rest_handles(self) -> np.ndarray:
        """(k,2) rest positions of all handles."""
        return np.array([h.position for h in self.handles], dtype=np.float64).reshape(-1, 2)


# -- validation helpers ----------------------------------------------------------------------
def _number(v, what: str) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise RigError(f"{what} must be a number, got {v!r}")
    if isinstance(v, int) and abs(v) > limits.MAX_RIG_NUMBER:
        raise RigError(f"{what} is beyond ±{limits.MAX_RIG_NUMBER:g}")
    x = float(v)
    if not math.isfinite(x):
        raise RigError(f"{what} must be finite, got {v!r}")
    return limits.rig_number(x, what)


def _vector(v, n: int, what: str) -> np.ndarray:
    if not isinstance(v, (list, tuple)) or len(v) != n:
        raise RigError(f"{what} must be a list of {n} numbers, got {v!r}")
    return np.array([_number(x, f"{what}[{i}]") for i, x in enumerate(v)])


def _choice(value, choices: tuple, what: str):
    if value not in choices:
        raise RigError(f"{what} must be one of {', '.join(choices)}, got {value!r}")
    return value


def _check_transform(T: np.ndarray, what: str) -> np.ndarray:
    det = T[0, 0] * T[1, 1] - T[0, 1] * T[1, 0]
    scale = max(1.0, float(np.abs(T[:, :2]).max()))
    if abs(det) < 1e-12 * scale * scale:
        raise RigError(f"{what} is singular (determinant {det:g}); it would collapse the art")
    return T


def _items(raw, where: str, kind: type = dict, noun: str = "an object"):
    """(index, item) of the JSON list ``raw`` (named ``where``), each checked to be ``kind``."""
    if not isinstance(raw, list):
        raise RigError(f"'{where}' must be a list, got {type(raw).__name__}")
    for i, item in enumerate(raw):
        if not isinstance(item, kind):
            raise RigError(f"{where}[{i}] must be {noun}, got {type(item).__name__}")
        yield i, item


def _parse_handles(raw, where="handles") -> list[Handle]:
    if isinstance(raw, list) and len(raw) > limits.MAX_HANDLES:
        raise RigError(f"'{where}' has {len(raw)} handles; the limit is {limits.MAX_HANDLES}")
    out = []
    for i, h in _items(raw, where, noun="an object with 'position' and 'transform'"):
        if "position" not in h:
            raise RigError(f"{where}[{i}] has no 'position'")
        pos = _vector(h["position"], 2, f"{where}[{i}].position")
        T = affine.from_abcdef(_vector(h.get("transform", list(IDENTITY)), 6,
                                       f"{where}[{i}].transform"))
        kind = _choice(h.get("kind", "pin"), HANDLE_KINDS, f"{where}[{i}].kind")
        out.append(Handle(pos, _check_transform(T, f"{where}[{i}].transform"), kind))
    return out


def _parse_joints(raw) -> JointMap:
    out: JointMap = {}
    for i, j in _items(raw, "joints"):
        for key in ("spline", "joint"):
            v = j.get(key)
            if isinstance(v, bool) or not isinstance(v, int) or v < 0:
                raise RigError(f"joints[{i}].{key} must be a non-negative integer, got {v!r}")
        kind = j.get("kind", "C0")
        if kind not in JOINT_KINDS:
            raise RigError(f"joints[{i}].kind must be one of {', '.join(JOINT_KINDS)}, got {kind!r}")
        pinned = j.get("pinned", False)
        if not isinstance(pinned, bool):
            raise RigError(f"joints[{i}].pinned must be true or false, got {pinned!r}")
        out[(j["spline"], j["joint"])] = Joint(kind, pinned)
    return out


def _read_text(path_or_text) -> tuple[str, str | None]:
    """(text, path-or-None); accepts a path, a JSON string or bytes (:mod:`.jsonio` decodes)."""
    if isinstance(path_or_text, bytes):
        return jsonio.decode(path_or_text, "rig", RigError), None
    if isinstance(path_or_text, str) and path_or_text.lstrip().startswith("{"):
        return path_or_text, None
    return jsonio.read_text(path_or_text, MAX_RIG_BYTES, RigError), str(path_or_text)


def _parse_json(text: str, where: str):
    data = jsonio.loads(text, where, RigError)
    if not isinstance(data, dict):
        raise RigError(f"{where}: a rig must be a JSON object")
    return data


def is_reference_rig(data: dict) -> bool:
    """True when the parsed JSON object ``data`` is the reference's ``*-deformation.json``."""
    return "gHandles" in data


def load_rig(path_or_text) -> Rig:
    """Read and validate a rig of either format (a path, JSON text or bytes). Raises RigError.

    Ours (``*.skin.json``) or the reference's ``*-deformation.json`` (:func:`is_reference_rig`);
    a reference rig comes back with ``reference_paths`` set (map it with :func:`native_rig`)
    and the drawing it carries, if any, in ``svg_text``.
    """
    text, path = _read_text(path_or_text)
    where = path or "rig"
    data = _parse_json(text, where)
    if is_reference_rig(data):
        return reference_rig_from_dict(data, where)
    return _rig_from_dict(data, where)


def _rig_from_dict(data: dict, where: str) -> Rig:
    """Validate our format's parsed JSON ``data``."""
    if data.get("format") != FORMAT:
        raise RigError(f"{where}: 'format' must be {FORMAT!r}, got {data.get('format')!r}")
    if data.get("version") != VERSION or isinstance(data.get("version"), bool):
        raise RigError(f"{where}: unsupported rig version {data.get('version')!r} (this build reads {VERSION})")
    if "handles" not in data:
        raise RigError(f"{where}: 'handles' is required")
    try:
        handles = _parse_handles(data["handles"])
        weights = data.get("weights", {"kind": "bbw"})
        if not isinstance(weights, dict):
            raise RigError("'weights' must be an object like {\"kind\": \"bbw\"}")
        weights = dict(weights)
        weights.setdefault("kind", "bbw")
        if weights["kind"] not in WEIGHT_KINDS:
            raise RigError(f"weights.kind must be one of {', '.join(WEIGHT_KINDS)}, got {weights['kind']!r}")
        _check_region(weights)
        if "vertex_budget" in weights:
            limits.check_vertex_budget(weights["vertex_budget"], "weights.vertex_budget")
        solve = _choice(data.get("solve", "regular"), SOLVE_MODES, "'solve'")
        rotations = _choice(data.get("rotations", "manual"), ROTATIONS, "'rotations'")
        measure = _choice(data.get("measure", "length"), MEASURES, "'measure'")
        joints = _parse_joints(data.get("joints", []))
        source = data.get("source")
        if source is not None and not isinstance(source, dict):
            raise RigError("'source' must be an object with 'name' and 'sha256'")
        adaptive = data.get("adaptive")
        if adaptive is not None:
            if not isinstance(adaptive, dict):
                raise RigError("'adaptive' must be an object like {\"max_error\": 0.5}")
            if adaptive.get("max_error") is not None and _number(adaptive["max_error"], "adaptive.max_error") <= 0:
                raise RigError("adaptive.max_error must be positive")
            mc = adaptive.get("max_curves")
            if mc is not None and (isinstance(mc, bool) or not isinstance(mc, int) or mc < 1):
                raise RigError(f"adaptive.max_curves must be a positive integer, got {mc!r}")
        animation = None
        if data.get("animation") is not None:
            animation = animation_from_dict(data["animation"], len(handles), _number,
                                            _check_transform)
    except RigError as err:
        raise RigError(f"{where}: {err}") from None
    return Rig(handles=handles, weights=weights, solve=solve, joints=joints, measure=measure,
               source=source, adaptive=adaptive, animation=animation, rotations=rotations)


def _check_region(weights: dict) -> None:
    """Validate ``region`` / ``expand`` of a loaded rig's weights (missing region: legacy)."""
    weights.setdefault("region", LEGACY_REGION)
    if weights["region"] not in REGIONS:
        raise RigError(f"weights.region must be one of {', '.join(REGIONS)}, got {weights['region']!r}")
    if "expand" in weights and _number(weights["expand"], "weights.expand") < 0:
        raise RigError(f"weights.expand must be ≥ 0 (user units), got {weights['expand']!r}")


def rig_to_dict(rig: Rig) -> dict:
    """Our JSON form of ``rig``."""
    out = {
        "format": FORMAT,
        "version": VERSION,
        "handles": [_handle_dict(h, rig.rotations == "auto") for h in rig.handles],
        # A rig always states its region: in memory a missing one means the new default,
        # while a file without one is a legacy rig (rectangle).
        "weights": {"region": "shape", **rig.weights},
        "solve": rig.solve,
        **({"rotations": "auto"} if rig.rotations == "auto" else {}),
        "joints": [{"spline": s, "joint": j, "kind": jt.kind, "pinned": jt.pinned}
                   for (s, j), jt in sorted(rig.joints.items())],
        "measure": rig.measure,
    }
    if rig.source:
        out["source"] = dict(rig.source)
    if rig.adaptive:
        out["adaptive"] = dict(rig.adaptive)
    if rig.animation is not None:
        out["animation"] = animation_to_dict(rig.animation)
    return out


def _handle_dict(h: Handle, auto: bool) -> dict:
    out = {"position": [float(h.position[0]), float(h.position[1])],
           "transform": affine.to_abcdef(h.transform)}
    if auto or h.kind != "pin":
        out["kind"] = h.kind
    return out


def rig_to_json(rig: Rig) -> str:
    """``rig`` as pretty JSON text (round-trips through :func:`load_rig`)."""
    if rig.reference_paths:
        raise RigError("convert reference joint indices with rig.native_rig() before saving")
    return json.dumps(rig_to_dict(rig), indent=2) + "\n"


def save_rig(rig: Rig, path) -> None:
    """Write ``rig`` to ``path`` atomically (temporary file in the same folder, then rename)."""
    fileio.write_atomic(path, rig_to_json(rig).encode("utf-8"))


# -- the reference implementation's rigs ------------------------------------------------------
_REF_KINDS = {"C0": "C0", "C1": "C1", "G1": "G1", "A": "A", "None": "free", None: "free"}


def reference_rig_from_dict(data: dict, where: str = "reference rig") -> Rig:
    """Validate the reference's parsed ``*-deformation.json`` ``data`` → Rig.

    Joint keys count the reference's "paths" (sub-paths of ``<path>`` elements), flagged by
    ``rig.reference_paths``; :func:`native_rig` maps them to our splines. ``rig.svg_text`` is
    ``gInputSVGText`` when the file carries its input drawing.
    """
    try:
        handles = _reference_handles(data.get("gHandles"))
        kind = _choice(data.get("weightFunction", "bbw"), WEIGHT_KINDS, "weightFunction")
        engine = _choice(data.get("engineType", "ours") or "ours", ENGINES, "engineType")
        joints = _reference_joints(data.get("gPathsControlPointConstraints", []))
        svg = data.get("gInputSVGText")
        if svg is not None and not isinstance(svg, str):
            raise RigError("gInputSVGText must be a string")
    except RigError as err:
        raise RigError(f"{where}: {err}") from None
    measure = "arclength" if data.get("usingArcLengthParameterization") else "length"
    flexible = any(jt.kind in ("G1", "A") for jt in joints.values())
    # the reference meshes the art's own outline (no margin): reference rigs do the same
    return Rig(handles=handles, weights={"kind": kind, "region": "shape", "expand": 0.0},
               solve="flexible" if flexible else "regular",
               joints=joints, measure=measure, reference_paths=True, engine=engine, svg_text=svg)


def _reference_handles(raw) -> list[Handle]:
    handles = []
    for i, h in _items(raw, "gHandles", noun="an object with 'pos'"):
        if "pos" not in h:
            raise RigError(f"gHandles[{i}] has no 'pos'")
        pos = _vector(h["pos"], 2, f"gHandles[{i}].pos")
        t = h.get("transform", {})
        if not isinstance(t, dict):
            raise RigError(f"gHandles[{i}].transform must be an object with a..f")
        m = [_number(t.get(key, dflt), f"gHandles[{i}].transform.{key}")
             for key, dflt in zip("abcdef", IDENTITY)]
        handles.append(Handle(pos, _check_transform(affine.from_abcdef(m), f"gHandles[{i}].transform")))
    return handles


def _reference_joints(cons) -> JointMap:
    where = "gPathsControlPointConstraints"
    joints: JointMap = {}
    for p, row in _items(cons, where, list, "a list"):
        for j, c in _items(row, f"{where}[{p}]"):
            cont = c.get("continuity", "C0")
            if cont not in _REF_KINDS:
                raise RigError(f"gPathsControlPointConstraints[{p}][{j}].continuity "
                               f"{cont!r} is not one of C0, C1, G1, A, None")
            joints[(p, j)] = Joint(_REF_KINDS[cont], bool(c.get("fixed", False)))
    return joints


def reference_path_splines(doc) -> list[int]:
    """Our spline indices of the reference's "paths": sub-paths of ``<path>`` elements, in order."""
    return [i for i, s in enumerate(doc.splines) if doc.elements[s.element].tag == "path"]


def native_rig(doc, rig: Rig) -> Rig:
    """``rig`` with reference joint indices mapped to the splines of ``doc`` (a Document).

    Our own rigs come back unchanged. Raises RigError when the rig names a path the drawing
    does not have.
    """
    if not rig.reference_paths:
        return rig
    paths = reference_path_splines(doc)
    offsets, closed = doc.spline_offsets(), doc.closed_flags()
    joints: JointMap = {}
    for (p, j), jt in rig.joints.items():
        if p >= len(paths):
            raise RigError(f"the rig constrains path {p}, but the drawing has {len(paths)} paths")
        sp = paths[p]
        # The reference decides open/closed and drops zero-length curves differently at times
        # (an open chain whose ends meet after a zero-length tail): one joint more or less than
        # ours. Its extra end entry is dropped; a missing one leaves our open end free.
        if j < joint_count(int(offsets[sp + 1] - offsets[sp]), bool(closed[sp])):
            joints[(sp, j)] = jt
    return replace(rig, weights=dict(rig.weights), joints=joints)


def apply_joint_overrides(default_joints, overrides: JointMap) -> list[list[Joint]]:
    """Default joints (per spline lists of Joint) with ``overrides`` laid over them.

    RigError when an override names a spline or joint the drawing does not have.
    """
    out = [list(js) for js in default_joints]
    for (s, j), jt in sorted(overrides.items()):
        if s >= len(out):
            raise RigError(f"joint override for spline {s}, but the drawing has {len(out)} splines")
        if j >= len(out[s]):
            raise RigError(f"joint override for joint {j} of spline {s}, "
                           f"which has {len(out[s])} joints")
        out[s][j] = jt
    return out


def joint_map(joints) -> JointMap:
    """Every joint of per spline lists ``joints`` as a :data:`JointMap` (to keep them all)."""
    return {(s, j): jt for s, row in enumerate(joints) for j, jt in enumerate(row)}


# -- a drawing and its rig --------------------------------------------------------------------
def load_drawing(path: str | None, rig_path: str | None = None, *, text_to_paths=False):
    """(Document, Rig | None) from an SVG path and/or a rig path of either format.

    ``path`` may itself be a reference ``*-deformation.json`` that carries its drawing; with no
    ``path``, the rig must carry one. ``text_to_paths``: text as glyph outlines
    (:func:`splineskin.core.svg.outlines.load`). Raises SvgError / RigError.
    """
    rig = load_rig(rig_path) if rig_path else None
    read = outlines.load if text_to_paths else svgdoc.load
    if path and path.endswith(".json"):
        ref = load_rig(path)
        if ref.svg_text is None:
            raise RigError(f"{path}: this rig does not carry its input SVG")
        doc, rig, rig_path = read(ref.svg_text.encode("utf-8"),
                                  name=Path(path).stem + ".svg"), rig or ref, rig_path or path
    elif path:
        doc = read(path)
    elif rig is None or rig.svg_text is None:
        raise SvgError("no input SVG given (and the rig does not carry one)")
    else:
        doc = read(rig.svg_text.encode("utf-8"), name=Path(rig_path).stem + ".svg")
    if rig is not None:
        check_handles(doc, rig, Path(rig_path).name)
    return doc, rig


def check_handles(doc, rig: Rig, where: str = "rig") -> None:
    """RigError (one line) when two of ``rig``'s handles are closer than the weights allow on
    ``doc`` (:func:`splineskin.core.weights.fields.close_handles`): refused on load, before any
    work, rather than merged — a merge would have to drop a handle from every pose and key."""
    close = close_handles(rig.rest_handles(), doc.rest_points().reshape(-1, 2))
    if close is not None:
        i, j, dist, tol = close
        raise RigError(f"{where}: handles {i} and {j} are {dist:.3g} apart (minimum {tol:.3g}); "
                       "move one away or remove it")


def source_mismatch(doc, rig: Rig) -> str | None:
    """The warning to give when ``rig`` was saved for another drawing than ``doc`` (its
    ``source.sha256`` differs), else None."""
    src = rig.source or {}
    if src.get("sha256") and src["sha256"] != doc.sha256:
        return (f"the rig was made for {src.get('name', 'another file')!r} (different SHA-256); "
                "its handles may not fit this drawing")
    return None


def check_source(doc, rig: Rig) -> None:
    """Warn (SplineSkinWarning) when ``rig`` was made for another drawing (:func:`source_mismatch`)."""
    text = source_mismatch(doc, rig)
    if text:
        warnings.warn(text, SplineSkinWarning, stacklevel=2)

