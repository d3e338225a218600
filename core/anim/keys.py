"""Poses and keyframes: the rig's ``animation`` block and the pose at every frame.

A *pose* is one affine transform (2,3) per handle, (k,2,3). An :class:`Animation` holds keys —
poses at integer frames, each with the ease of the segment that leaves it — and named poses.
The rig file's block (other tools read it; fields may be added, never changed)::

    "animation": {"fps": 24, "frames": 48,
                  "keys": [{"frame": 0, "transforms": [[a, b, c, d, e, f], ...], "ease": "linear"},
                           {"frame": 24, "transforms": [...], "ease": [0.42, 0, 0.58, 1],
                            "angles": [180.0, ...]}],          # optional, degrees per handle
                  "poses": [{"name": "crouch", "transforms": [...]}]}   # optional

Interpolation (:meth:`Animation.poses_at`) never blends matrices — a blend of two half turns
shrinks the art to a point midway. Each key's linear part is decomposed as
``A = R(θ) · skewX(κ) · scale(sx, sy)``; between keys θ moves along the shorter way (or to the
key's ``angles``: 540 is one and a half turns), ``log sx`` and ``log |sy|`` linearly (a
reflection flip linearly), κ linearly. The motion between two keys turns about the fixed point
of their relative map (``T_b ∘ T_a⁻¹``), so a handle turned in place stays in place, a pure
translation moves in a straight line, and handles with the same keys get the same map at every
frame — one affine on all handles gives the exact affine image in between keys too. Where the
relative map has no fixed point (a translation, or a scale of 1 along one axis), the pivot falls
back to the handle itself along that direction and the rest of the motion is linear.

Frames before the first key hold the first key's pose, frames after the last hold the last.
An animation with no keys is the rig's own pose at every frame.

>>> import numpy as np
>>> from splineskin.core.geometry import affine
>>> half = affine.compose(affine.translate(10, 0), affine.compose(affine.rotate(180), affine.translate(-10, 0)))
>>> anim = Animation(fps=24, frames=11, keys=[Key(0, np.array([affine.IDENTITY])), Key(10, np.array([half]))])
>>> mid = anim.poses_at([5], np.array([[10.0, 0.0]]))[0, 0]
>>> bool(np.allclose(mid, affine.compose(affine.translate(10, 0), affine.compose(affine.rotate(90), affine.translate(-10, 0)))))
True
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from splineskin.core.anim import easing
from splineskin.core.errors import RigError
from splineskin.core.geometry import affine

#: Frame rates and lengths a rig may ask for (a guard against typos like fps 24000).
MAX_FPS = 240.0
MAX_FRAMES = 100_000
#: Below this singular value of ``I − A_M`` (dimensionless, relative to the linear part) the
#: relative map counts as having no fixed point along that direction.
PIVOT_EPS = 1e-5
#: How far a key's ``angles`` may be from its matrix's own angle (mod 360°), in degrees.
ANGLE_TOLERANCE = 1e-3
#: Longest name of a saved pose.
MAX_NAME_LENGTH = 200


@dataclass
class Key:
    """A pose at ``frame``: ``transforms`` (k,2,3); ``ease`` of the segment that leaves it;
    ``angles`` (k,) the handles' unwrapped rotation in degrees, or None (the shorter way)."""

    frame: int
    transforms: np.ndarray
    ease: object = "linear"
    angles: np.ndarray | None = None


@dataclass
class Animation:
    """Keys (sorted by frame, one per frame) and named poses of one rig."""

    fps: float = 24.0
    frames: int = 48
    keys: list = field(default_factory=list)
    #: name → (k,2,3) pose, in the order they were saved.
    poses: dict = field(default_factory=dict)

    @property
    def duration(self) -> float:
        """Seconds: ``frames / fps``."""
        return self.frames / self.fps

    # -- editing ----------------------------------------------------------------------------
    def key_at(self, frame: int) -> Key | None:
        """The key at ``frame``, or None."""
        return next((k for k in self.keys if k.frame == frame), None)

    def set_key(self, frame: int, transforms, ease=None, angles=None) -> Key:
        """Set (add or replace) the key at ``frame`` to the pose ``transforms`` (k,2,3).

        A replaced key keeps its ease unless ``ease`` is given. Returns the key.
        """
        frame = _frame(frame, self.frames, "key frame")
        T = np.array(transforms, dtype=np.float64).reshape(-1, 2, 3)
        old = self.key_at(frame)
        key = Key(frame, T, easing.check_ease(ease if ease is not None else
                                              (old.ease if old else "linear")),
                  None if angles is None else np.asarray(angles, dtype=np.float64))
        self.keys = sorted([k for k in self.keys if k.frame != frame] + [key], key=lambda k: k.frame)
        return key

    def delete_key(self, frame: int) -> bool:
        """Remove the key at ``frame``; False when there was none."""
        n = len(self.keys)
        self.keys = [k for k in self.keys if k.frame != frame]
        return len(self.keys) != n

    def move_key(self, frame: int, to: int) -> Key:
        """Move the key at ``frame`` to frame ``to`` (its pose, ease and angles with it).

        RigError when there is no key at ``frame``, ``to`` is outside the frames, or another key
        sits at ``to``.
        """
        key = self.key_at(frame)
        if key is None:
            raise RigError(f"there is no key at frame {frame}")
        to = _frame(to, self.frames, "the key's new frame")
        if to != frame and self.key_at(to) is not None:
            raise RigError(f"frame {to} already has a key: delete it first or pick another frame")
        key.frame = to
        self.keys.sort(key=lambda k: k.frame)
        return key

    def map_poses(self, pose, angles=lambda a: a) -> None:
        """Apply ``pose`` ((k,2,3) → (k',2,3)) to every key's transforms and every saved pose,
        and ``angles`` ((k,) → (k',) or None) to the keys' angles that are given."""
        for k in self.keys:
            k.transforms = pose(k.transforms)
            k.angles = None if k.angles is None else angles(k.angles)
        self.poses = {n: pose(p) for n, p in self.poses.items()}

    def add_handle(self, transform=affine.IDENTITY) -> None:
        """A handle was appended to the rig: every key and pose gets ``transform`` for it."""
        T = np.asarray(transform, dtype=np.float64).reshape(1, 2, 3)
        turn = math.degrees(_angle(T)[0])
        self.map_poses(lambda P: np.concatenate([P, T]), lambda a: np.append(a, turn))

    def remove_handle(self, index: int) -> None:
        """Handle ``index`` was removed from the rig: it leaves every key and pose."""
        self.map_poses(lambda P: np.delete(P, index, axis=0), lambda a: np.delete(a, index))

    def copy(self) -> "Animation":
        return Animation(self.fps, self.frames,
                         [Key(k.frame, k.transforms.copy(), k.ease,
                              None if k.angles is None else k.angles.copy()) for k in self.keys],
                         {n: p.copy() for n, p in self.poses.items()})

    # -- evaluation -------------------------------------------------------------------------
    def poses_at(self, frames, handles: np.ndarray, rest_pose: np.ndarray | None = None) -> np.ndarray:
        """The pose (F,k,2,3) at each of ``frames`` (array-like of numbers, fractions allowed).

        ``handles`` (k,2): the handles' rest positions (the pivot's fallback). ``rest_pose``
        (k,2,3): the pose of an animation without keys (default: identity).
        """
        frames = np.asarray(frames, dtype=np.float64).reshape(-1)
        k = len(handles)
        if not self.keys:
            base = affine.IDENTITY if rest_pose is None else rest_pose
            return np.broadcast_to(np.asarray(base, dtype=np.float64).reshape(-1, 2, 3),
                                   (len(frames), k, 2, 3)).copy()
        keys = self.keys
        for key in keys:
            if key.transforms.shape != (k, 2, 3):
                raise RigError(f"the key at frame {key.frame} has {len(key.transforms)} "
                               f"transforms for {k} handles")
        out = np.empty((len(frames), k, 2, 3))
        angles = unwrapped_angles(keys)                    # (n_keys, k) radians
        out[frames <= keys[0].frame] = keys[0].transforms
        out[frames >= keys[-1].frame] = keys[-1].transforms
        for key in keys:                      # a key's own frame is its pose, to the bit
            out[frames == key.frame] = key.transforms
        for i in range(len(keys) - 1):
            a, b = keys[i], keys[i + 1]
            inside = (frames > a.frame) & (frames < b.frame)
            if not inside.any():
                continue
            s = easing.ease_progress(a.ease, (frames[inside] - a.frame) / (b.frame - a.frame))
            out[inside] = interpolate(a.transforms, b.transforms, angles[i], angles[i + 1], s,
                                      affine.apply_each(a.transforms, handles))
        return out

    def all_poses(self, handles: np.ndarray, rest_pose: np.ndarray | None = None) -> np.ndarray:
        """(frames,k,2,3): the pose at every frame 0 … frames−1."""
        return self.poses_at(np.arange(self.frames), handles, rest_pose)


# -- decomposed interpolation -----------------------------------------------------------------
def _angle(T: np.ndarray) -> np.ndarray:
    """Rotation angle (k,) radians of the linear parts of ``T`` (k,2,3) (:func:`affine.decompose`)."""
    return affine.decompose(T)[0]


def unwrapped_angles(keys: list[Key]) -> np.ndarray:
    """(n_keys, k) each handle's rotation at each key in radians: a key's ``angles`` where
    given, else the angle closest to the previous key's (the shorter way; a half turn goes
    counter-clockwise in the SVG's y-down frame, i.e. positive)."""
    out = np.empty((len(keys), len(keys[0].transforms)))
    prev = None
    for n, key in enumerate(keys):
        own = _angle(key.transforms)
        if key.angles is not None:
            cur = np.radians(key.angles)
        elif prev is None:
            cur = own
        else:
            d = np.mod(own - prev + math.pi, 2 * math.pi) - math.pi     # [−π, π)
            d = np.where(np.isclose(d, -math.pi, rtol=0, atol=1e-12), math.pi, d)
            cur = prev + d
        out[n] = cur
        prev = cur
    return out


def _log_lerp(p: np.ndarray, q: np.ndarray, s: np.ndarray) -> np.ndarray:
    """(F,k) from ``p`` to ``q`` (k,) at ``s`` (F,1): geometric where both have one sign (a
    scale of 2 → 8 passes 4 halfway), linear through 0 where the sign flips (a mirror)."""
    same = np.sign(p) == np.sign(q)
    geo = np.sign(p) * np.abs(p) ** (1 - s) * np.abs(q) ** s
    return np.where(same, geo, p + (q - p) * s)


def interpolate(Ta: np.ndarray, Tb: np.ndarray, theta_a: np.ndarray, theta_b: np.ndarray,
                s: np.ndarray, pivots: np.ndarray) -> np.ndarray:
    """(F,k,2,3) maps between keys ``Ta`` and ``Tb`` (k,2,3) at eased progress ``s`` (F,).

    ``theta_a``/``theta_b`` (k,) the keys' unwrapped angles; ``pivots`` (k,2) where each handle
    is at key a (the pivot's fallback where the relative map has no fixed point).
    """
    s = np.asarray(s, dtype=np.float64)[:, None]                   # (F,1)
    _, sxa, sya, ka = affine.decompose(Ta)
    _, sxb, syb, kb = affine.decompose(Tb)
    A = affine.linear_from_parts(theta_a + (theta_b - theta_a) * s, _log_lerp(sxa, sxb, s), _log_lerp(sya, syb, s),
                ka + (kb - ka) * s)                                 # (F,k,2,2)
    # relative map M = T_b ∘ T_a⁻¹ = (A_M, t_M) and its (regularised) fixed point q
    Aa_inv = np.linalg.inv(Ta[:, :, :2])                            # (k,2,2)
    AM = Tb[:, :, :2] @ Aa_inv
    tM = Tb[:, :, 2] - np.einsum("kij,kj->ki", AM, Ta[:, :, 2])
    N = np.eye(2) - AM
    # q solves N q = t_M along N's well-conditioned directions (a truncated pseudo-inverse, so
    # the same keys give the same q for every handle) and is the handle's own position along
    # the rest (no fixed point there: that part of the motion is the linear remainder r)
    U, sig, Vt = np.linalg.svd(N)                                   # (k,2,2), (k,2), (k,2,2)
    scale = np.maximum(1.0, np.abs(AM).max(axis=(1, 2)))[:, None]
    solid = sig > PIVOT_EPS * scale
    along = np.where(solid, np.einsum("kji,kj->ki", U, tM) / np.where(solid, sig, 1.0),
                     np.einsum("kij,kj->ki", Vt, pivots))
    q = np.einsum("kji,kj->ki", Vt, along)                           # (k,2)
    r = tM - np.einsum("kij,kj->ki", N, q)                          # what the pivot leaves
    # T(s) p = A_M(s) (T_a p − q) + q + s r with A_M(s) = A(s) A_a⁻¹
    AMs = A @ Aa_inv                                                # (F,k,2,2)
    t = np.einsum("fkij,kj->fki", AMs, Ta[:, :, 2] - q) + q + s[..., None] * r
    out = np.empty(A.shape[:2] + (2, 3))
    out[..., :2] = A
    out[..., 2] = t
    return out


# -- the rig file's block ---------------------------------------------------------------------
def _frame(v, frames: int, what: str) -> int:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not float(v).is_integer():
        raise RigError(f"{what} must be a whole frame number, got {v!r}")
    v = int(v)
    if not 0 <= v < frames:
        raise RigError(f"{what} {v} is outside the animation's frames 0 … {frames - 1}")
    return v


def _pose(raw, k: int, what: str, number, check) -> np.ndarray:
    if not isinstance(raw, list) or len(raw) != k:
        got = f"{len(raw)}" if isinstance(raw, list) else type(raw).__name__
        raise RigError(f"{what} must list one [a, b, c, d, e, f] per handle ({k}), got {got}")
    out = []
    for h, t in enumerate(raw):
        if not isinstance(t, list) or len(t) != 6:
            raise RigError(f"{what}[{h}] must be [a, b, c, d, e, f], got {t!r}")
        T = affine.from_abcdef([number(x, f"{what}[{h}][{i}]") for i, x in enumerate(t)])
        out.append(check(T, f"{what}[{h}]"))
    return np.array(out, dtype=np.float64).reshape(k, 2, 3)


def animation_from_dict(raw, k: int, number, check_transform) -> Animation:
    """Validate a rig's ``animation`` block for ``k`` handles (RigError naming the field).

    ``number`` and ``check_transform`` are the rig reader's checks of one number and of one
    transform (finite, within limits, not singular), so a key is held to the handles' rules.
    """
    if not isinstance(raw, dict):
        raise RigError("'animation' must be an object like {\"fps\": 24, \"frames\": 48, \"keys\": []}")
    fps = number(raw.get("fps", 24), "animation.fps")
    if not 0 < fps <= MAX_FPS:
        raise RigError(f"animation.fps must be in (0, {MAX_FPS:g}], got {raw.get('fps')!r}")
    frames = raw.get("frames", 48)
    if isinstance(frames, bool) or not isinstance(frames, int) or not 1 <= frames <= MAX_FRAMES:
        raise RigError(f"animation.frames must be a whole number in 1 … {MAX_FRAMES}, got {frames!r}")
    keys_raw = raw.get("keys", [])
    if not isinstance(keys_raw, list):
        raise RigError("animation.keys must be a list")
    anim = Animation(fps=float(fps), frames=frames)
    seen = set()
    for i, kr in enumerate(keys_raw):
        where = f"animation.keys[{i}]"
        if not isinstance(kr, dict):
            raise RigError(f"{where} must be an object with 'frame' and 'transforms'")
        for need in ("frame", "transforms"):
            if need not in kr:
                raise RigError(f"{where} has no '{need}'")
        frame = _frame(kr["frame"], frames, f"{where}.frame")
        if frame in seen:
            raise RigError(f"{where}: a second key at frame {frame}")
        seen.add(frame)
        T = _pose(kr["transforms"], k, f"{where}.transforms", number, check_transform)
        ease = easing.check_ease(kr.get("ease", "linear"), f"{where}.ease")
        angles = kr.get("angles")
        if angles is not None:
            if not isinstance(angles, list) or len(angles) != k:
                raise RigError(f"{where}.angles must list one angle (degrees) per handle ({k})")
            angles = np.array([number(a, f"{where}.angles[{h}]") for h, a in enumerate(angles)])
            own = np.degrees(_angle(T))
            off = np.abs(np.mod(angles - own + 180.0, 360.0) - 180.0)
            if (off > ANGLE_TOLERANCE).any():
                h = int(np.argmax(off))
                raise RigError(f"{where}.angles[{h}] = {angles[h]:g}° is not the rotation of its "
                               f"transform ({own[h]:g}° plus whole turns)")
        anim.keys.append(Key(frame, T, ease, angles))
    anim.keys.sort(key=lambda key: key.frame)
    poses_raw = raw.get("poses", [])
    if not isinstance(poses_raw, list):
        raise RigError("animation.poses must be a list of {\"name\": ..., \"transforms\": [...]}")
    for i, pr in enumerate(poses_raw):
        where = f"animation.poses[{i}]"
        if not isinstance(pr, dict) or not isinstance(pr.get("name"), str) or not pr["name"].strip():
            raise RigError(f"{where} must be an object with a non-empty 'name' and 'transforms'")
        if len(pr["name"]) > MAX_NAME_LENGTH:
            raise RigError(f"{where}.name is longer than {MAX_NAME_LENGTH} characters")
        anim.poses[pr["name"]] = _pose(pr.get("transforms"), k, f"{where}.transforms", number,
                                       check_transform)
    return anim


def animation_to_dict(anim: Animation) -> dict:
    """The rig file's ``animation`` block of ``anim`` (round-trips :func:`animation_from_dict`)."""
    keys = []
    for key in anim.keys:
        d = {"frame": int(key.frame), "transforms": [affine.to_abcdef(T) for T in key.transforms],
             "ease": easing.ease_json(key.ease)}
        if key.angles is not None:
            d["angles"] = [float(a) for a in key.angles]
        keys.append(d)
    out = {"fps": anim.fps if not float(anim.fps).is_integer() else int(anim.fps),
           "frames": int(anim.frames), "keys": keys}
    if anim.poses:
        out["poses"] = [{"name": n, "transforms": [affine.to_abcdef(T) for T in p]}
                        for n, p in anim.poses.items()]
    return out
