"""Rigs: handles with transforms, weight and solve settings, joint overrides.

Our format (``*.skin.json``)::

    {"format": "splineskin-rig", "version": 1,
     "source": {"name": "art.svg", "sha256": "..."},            # optional; mismatch = warning
     "handles": [{"position": [x, y], "transform": [a, b, c, d, e, f]}],
     "weights": {"kind": "bbw" | "shepard" | "harmonic", "vertex_budget": 3000,
                 "region": "shape" | "rectangle", "expand": 2.0},
     "solve": "regular" | "flexible",
     "joints": [{"spline": i, "joint": j, "kind": "C1", "pinned": false}],
     "measure": "length" | "arclength",
     "adaptive": {"max_error": 0.5, "max_curves": null}}       # optional

Only ``format``, ``version`` and ``handles`` are required. ``weights.region`` is BBW's domain
(the drawing's painted shape or a padded rectangle, :mod:`core.weights.fields`); a rig saved
before regions existed has no ``region`` and loads as ``"rectangle"``, so it deforms as it did.
Reference rigs (``*-deformation.json``) get ``"shape"``, as the reference meshed the drawing. Transforms are in SVG matrix order
(x' = a x + c y + e, y' = b x + d y + f) and apply to rest positions. Joint indices follow
:mod:`core.joints` (a spline whose two ends coincide counts as closed).

The reference implementation's ``*-deformation.json`` (``../shared/paper/README.md``) is read by
:func:`load_reference_rig`.
"""
from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from splineskin.core.errors import RigError
from splineskin.core.geometry import affine
from splineskin.core.skin2d.joints import JOINT_KINDS

FORMAT = "splineskin-rig"
VERSION = 1
SOLVE_MODES = ("regular", "flexible")
MEASURES = ("length", "arclength")
WEIGHT_KINDS = ("bbw", "shepard", "harmonic")
REGIONS = ("shape", "rectangle")
#: The region of rigs saved before ``weights.region`` existed (they keep deforming as they did).
LEGACY_REGION = "rectangle"
#: The reference's baselines (``engineType``) besides its method ``ours``.
ENGINES = ("ours", "fourcontrols", "twoendpoints", "jacobian")
MAX_RIG_BYTES = 20 * 2**20
IDENTITY = (1.0, 0.0, 0.0, 1.0, 0.0, 0.0)


@dataclass
class Handle:
    """A point handle: rest ``position`` (2,) and affine ``transform`` (2,3)."""

    position: np.ndarray
    transform: np.ndarray = field(default_factory=lambda: np.array([[1.0, 0, 0], [0, 1.0, 0]]))


@dataclass(frozen=True)
class JointOverride:
    """Kind/pin of joint ``joint`` of spline ``spline`` (indices as :mod:`core.joints`)."""

    spline: int
    joint: int
    kind: str
    pinned: bool = False


@dataclass
class Rig:
    """Everything a deformation needs besides the drawing."""

    handles: list = field(default_factory=list)
    weights: dict = field(default_factory=lambda: {"kind": "bbw"})
    solve: str = "regular"
    joints: list = field(default_factory=list)
    measure: str = "length"
    source: dict | None = None
    adaptive: dict | None = None
    #: reference rigs only: joint ``spline`` indices count sub-paths of ``<path>`` elements.
    reference_paths: bool = False
    #: reference rigs only: which engine made it (``ours`` or a naive baseline).
    engine: str = "ours"

    @property
    def weight_kind(self) -> str:
        return self.weights.get("kind", "bbw")

    def transforms(self) -> np.ndarray:
        """(k,2,3) transforms of all handles."""
        return np.array([h.transform for h in self.handles], dtype=np.float64).reshape(-1, 2, 3)

    def rest_handles(self) -> np.ndarray:
        """(k,2) rest positions of all handles."""
        return np.array([h.position for h in self.handles], dtype=np.float64).reshape(-1, 2)


def transforms(rig: Rig) -> np.ndarray:
    """(k,2,3) transforms of ``rig``'s handles."""
    return rig.transforms()


def rest_handles(rig: Rig) -> np.ndarray:
    """(k,2) rest positions of ``rig``'s handles."""
    return rig.rest_handles()


# -- validation helpers ----------------------------------------------------------------------
def _number(v, what: str) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise RigError(f"{what} must be a number, got {v!r}")
    x = float(v)
    if not math.isfinite(x):
        raise RigError(f"{what} must be finite, got {v!r}")
    return x


def _vector(v, n: int, what: str) -> np.ndarray:
    if not isinstance(v, (list, tuple)) or len(v) != n:
        raise RigError(f"{what} must be a list of {n} numbers, got {v!r}")
    return np.array([_number(x, f"{what}[{i}]") for i, x in enumerate(v)])


def _check_transform(T: np.ndarray, what: str) -> np.ndarray:
    det = T[0, 0] * T[1, 1] - T[0, 1] * T[1, 0]
    scale = max(1.0, float(np.abs(T[:, :2]).max()))
    if abs(det) < 1e-12 * scale * scale:
        raise RigError(f"{what} is singular (determinant {det:g}); it would collapse the art")
    return T


def _parse_handles(raw, where="handles") -> list[Handle]:
    if not isinstance(raw, list):
        raise RigError(f"'{where}' must be a list, got {type(raw).__name__}")
    out = []
    for i, h in enumerate(raw):
        if not isinstance(h, dict):
            raise RigError(f"{where}[{i}] must be an object with 'position' and 'transform'")
        if "position" not in h:
            raise RigError(f"{where}[{i}] has no 'position'")
        pos = _vector(h["position"], 2, f"{where}[{i}].position")
        T = affine.from_abcdef(_vector(h.get("transform", list(IDENTITY)), 6,
                                       f"{where}[{i}].transform"))
        out.append(Handle(pos, _check_transform(T, f"{where}[{i}].transform")))
    return out


def _parse_joints(raw) -> list[JointOverride]:
    if not isinstance(raw, list):
        raise RigError("'joints' must be a list")
    out = []
    for i, j in enumerate(raw):
        if not isinstance(j, dict):
            raise RigError(f"joints[{i}] must be an object")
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
        out.append(JointOverride(j["spline"], j["joint"], kind, pinned))
    return out


def _read_text(path_or_text) -> tuple[str, str | None]:
    """(text, path-or-None); accepts a path, a JSON string or bytes."""
    if isinstance(path_or_text, bytes):
        return path_or_text.decode("utf-8", errors="replace"), None
    if isinstance(path_or_text, str) and path_or_text.lstrip().startswith("{"):
        return path_or_text, None
    p = Path(path_or_text)
    try:
        if p.stat().st_size > MAX_RIG_BYTES:
            raise RigError(f"{p}: rig files are limited to {MAX_RIG_BYTES // 2**20} MB")
        return p.read_text(encoding="utf-8"), str(p)
    except FileNotFoundError:
        raise RigError(f"{p}: no such rig file") from None
    except (OSError, UnicodeDecodeError) as err:
        raise RigError(f"{p}: cannot read the rig ({err})") from None


def _parse_json(text: str, where: str):
    try:
        data = json.loads(text)
    except json.JSONDecodeError as err:
        raise RigError(f"{where}: not JSON ({err.msg} at line {err.lineno} column {err.colno})") from None
    if not isinstance(data, dict):
        raise RigError(f"{where}: a rig must be a JSON object")
    return data


def load_rig(path_or_text) -> Rig:
    """Read and validate a ``*.skin.json`` rig (a path, JSON text or bytes). Raises RigError.

    A reference ``*-deformation.json`` is recognised and read with :func:`load_reference_rig`.
    """
    text, path = _read_text(path_or_text)
    where = path or "rig"
    data = _parse_json(text, where)
    if "gHandles" in data:
        return reference_rig_from_dict(data, where)[0]
    if data.get("format") != FORMAT:
        raise RigError(f"{where}: 'format' must be {FORMAT!r}, got {data.get('format')!r}")
    if data.get("version") != VERSION:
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
            vb = weights["vertex_budget"]
            if isinstance(vb, bool) or not isinstance(vb, int) or vb < 50:
                raise RigError(f"weights.vertex_budget must be an integer ≥ 50, got {vb!r}")
        solve = data.get("solve", "regular")
        if solve not in SOLVE_MODES:
            raise RigError(f"'solve' must be one of {', '.join(SOLVE_MODES)}, got {solve!r}")
        measure = data.get("measure", "length")
        if measure not in MEASURES:
            raise RigError(f"'measure' must be one of {', '.join(MEASURES)}, got {measure!r}")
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
    except RigError as err:
        raise RigError(f"{where}: {err}") from None
    return Rig(handles=handles, weights=weights, solve=solve, joints=joints, measure=measure,
               source=source, adaptive=adaptive)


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
        "handles": [{"position": [float(h.position[0]), float(h.position[1])],
                     "transform": affine.to_abcdef(h.transform)} for h in rig.handles],
        # A rig always states its region: in memory a missing one means the new default,
        # while a file without one is a legacy rig (rectangle).
        "weights": {"region": "shape", **rig.weights},
        "solve": rig.solve,
        "joints": [{"spline": j.spline, "joint": j.joint, "kind": j.kind, "pinned": j.pinned}
                   for j in rig.joints],
        "measure": rig.measure,
    }
    if rig.source:
        out["source"] = dict(rig.source)
    if rig.adaptive:
        out["adaptive"] = dict(rig.adaptive)
    return out


def rig_to_json(rig: Rig) -> str:
    """``rig`` as pretty JSON text (round-trips through :func:`load_rig`)."""
    if rig.reference_paths:
        raise RigError("convert reference joint indices with pipeline.native_rig() before saving")
    return json.dumps(rig_to_dict(rig), indent=2) + "\n"


def save_rig(rig: Rig, path) -> None:
    """Write ``rig`` to ``path`` atomically (temporary file in the same folder, then rename)."""
    from splineskin.core.fileio import write_atomic

    write_atomic(os.fspath(path), rig_to_json(rig).encode("utf-8"))


# -- the reference implementation's rigs ------------------------------------------------------
_REF_KINDS = {"C0": "C0", "C1": "C1", "G1": "G1", "A": "A", "None": "free", None: "free"}


def load_reference_rig(path_or_text) -> tuple[Rig, str | None]:
    """Read the reference implementation's ``*-deformation.json``.

    Returns
    -------
    (Rig, svg_text or None)
        ``svg_text`` is ``gInputSVGText`` when the file carries its input drawing. Joint overrides
        count the reference's "paths" (sub-paths of ``<path>`` elements), flagged by
        ``rig.reference_paths``; :func:`core.pipeline.native_rig` maps them to our splines.
    """
    text, path = _read_text(path_or_text)
    where = path or "reference rig"
    return reference_rig_from_dict(_parse_json(text, where), where)


def reference_rig_from_dict(data: dict, where: str = "reference rig") -> tuple[Rig, str | None]:
    try:
        raw = data.get("gHandles")
        if not isinstance(raw, list):
            raise RigError("'gHandles' must be a list")
        handles = []
        for i, h in enumerate(raw):
            if not isinstance(h, dict) or "pos" not in h:
                raise RigError(f"gHandles[{i}] must be an object with 'pos'")
            pos = _vector(h["pos"], 2, f"gHandles[{i}].pos")
            t = h.get("transform", {})
            if not isinstance(t, dict):
                raise RigError(f"gHandles[{i}].transform must be an object with a..f")
            m = [_number(t.get(key, dflt), f"gHandles[{i}].transform.{key}")
                 for key, dflt in zip("abcdef", IDENTITY)]
            handles.append(Handle(pos, _check_transform(affine.from_abcdef(m), f"gHandles[{i}].transform")))
        kind = data.get("weightFunction", "bbw")
        if kind not in WEIGHT_KINDS:
            raise RigError(f"weightFunction must be one of {', '.join(WEIGHT_KINDS)}, got {kind!r}")
        engine = data.get("engineType", "ours") or "ours"
        if engine not in ENGINES:
            raise RigError(f"engineType must be one of {', '.join(ENGINES)}, got {engine!r}")
        joints = []
        cons = data.get("gPathsControlPointConstraints", [])
        if not isinstance(cons, list):
            raise RigError("gPathsControlPointConstraints must be a list of lists")
        flexible = False
        for p, row in enumerate(cons):
            if not isinstance(row, list):
                raise RigError(f"gPathsControlPointConstraints[{p}] must be a list")
            for j, c in enumerate(row):
                if not isinstance(c, dict):
                    raise RigError(f"gPathsControlPointConstraints[{p}][{j}] must be an object")
                cont = c.get("continuity", "C0")
                if cont not in _REF_KINDS:
                    raise RigError(f"gPathsControlPointConstraints[{p}][{j}].continuity "
                                   f"{cont!r} is not one of C0, C1, G1, A, None")
                k = _REF_KINDS[cont]
                flexible |= k in ("G1", "A")
                joints.append(JointOverride(p, j, k, bool(c.get("fixed", False))))
        svg = data.get("gInputSVGText")
        if svg is not None and not isinstance(svg, str):
            raise RigError("gInputSVGText must be a string")
    except RigError as err:
        raise RigError(f"{where}: {err}") from None
    measure = "arclength" if data.get("usingArcLengthParameterization") else "length"
    rig = Rig(handles=handles, weights={"kind": kind, "region": "shape"},
              solve="flexible" if flexible else "regular",
              joints=joints, measure=measure, reference_paths=True, engine=engine)
    return rig, svg


def apply_joint_overrides(default_joints, overrides) -> list[list]:
    """Default joints (per spline lists) with ``overrides`` applied; RigError if out of range."""
    from splineskin.core.skin2d.joints import Joint

    out = [list(js) for js in default_joints]
    for o in overrides:
        if o.spline >= len(out):
            raise RigError(f"joint override for spline {o.spline}, but the drawing has {len(out)} splines")
        if o.joint >= len(out[o.spline]):
            raise RigError(f"joint override for joint {o.joint} of spline {o.spline}, "
                           f"which has {len(out[o.spline])} joints")
        out[o.spline][o.joint] = Joint(o.kind, o.pinned)
    return out
