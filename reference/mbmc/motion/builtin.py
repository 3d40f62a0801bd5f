"""The built-in humanoid skeleton (with fingers) and its procedural motions.

The repository's demo and conformance streams must come from motion the
project generates itself, so this module synthesises four clips in the
spirit of the seed's test sequences: ``walk``, ``wave``, ``dance`` and
``counting`` (counting one to five on the fingers, about 1.5 gestures per
second, seed 9.3).

Skeleton (99 DOFs, lengths in cm, Y up, the figure faces +Z, its left is +X,
T-pose with palms down):

* ``Hips`` root: Xposition Yposition Zposition Zrotation Xrotation Yrotation;
* ``Spine``, ``Spine1``, ``Chest``, ``Neck``, ``Head``: 3 rotations (Z X Y);
* per arm ``Collar``, ``Shoulder``, ``Wrist``: 3 rotations; ``Elbow``: flexion
  and twist only (Y X);
* per hand five fingers of three joints. To stay under 100 DOFs the knuckle
  (``Index1`` ...) has flexion and spread (Z Y), the middle and distal joints
  flexion only (Z); the thumb base ``Thumb1`` has 3 rotations, ``Thumb2`` and
  ``Thumb3`` flexion only (X);
* per leg ``Hip`` 3 rotations, ``Knee`` flexion (X), ``Ankle`` flexion and
  inversion (Z X), ``Toe`` flexion (X).

Angles are written in *left-side convention* and mirrored for the right side
(a mirror in the sagittal plane keeps X rotations and negates Y and Z ones).
Left-side signs: shoulder Z raises the arm (about -80 hangs it at the side),
shoulder Y negative swings it forward, elbow Y negative flexes, wrist and
finger Z negative curl toward the palm, thumb X positive flexes; hip X
negative flexes the thigh forward, knee X positive flexes, ankle X positive
points the foot, toe X negative lifts the toes; spine X positive bends forward,
spine Y positive turns the chest toward the left, spine Z positive leans right.
``JOINT_LIMITS`` holds the range every generated rotation stays in.

Determinism: the curves are built from sin/cos of time and from smooth noise
(uniform cubic B-splines through knots drawn from a fixed-seed PCG64 stream per
curve, one knot stream per label), then every value is rounded to 1e-4 (deg or
cm). The same call gives bitwise the same array; the noise depends on time in
seconds, not on frames, so 120 fps samples the same motion as 30 fps, and a
shorter clip is a prefix of a longer one.
"""

from __future__ import annotations

import math
import zlib

import numpy as np

from ..errors import ParameterError
from .motion import Motion
from .skeleton import Joint, Skeleton

# Name -> default duration in seconds.
BUILTIN_MOTIONS: dict[str, float] = {"walk": 10.0, "wave": 10.0, "dance": 16.0, "counting": 12.0}

MAX_FRAMES = 1_000_000  # keeps a mistyped duration from allocating gigabytes

_SEEDS = {"walk": 1001, "wave": 1002, "dance": 1003, "counting": 1004}
_SIDES = (("Left", 1.0), ("Right", -1.0))
_FINGERS = ("Index", "Middle", "Ring", "Pinky")
_ROOT = ["Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation", "Yrotation"]
_ZXY = ["Zrotation", "Xrotation", "Yrotation"]
_TAU = 2.0 * math.pi

# --- skeleton -----------------------------------------------------------------

# Left-side finger offsets from the wrist (cm): knuckle, then two phalanges, then tip.
_FINGER_BONES = {
    "Thumb": ((2.5, -1.0, 2.8), (2.6, 0.0, 2.2), (2.0, 0.0, 1.6), (1.6, 0.0, 1.2)),
    "Index": ((9.5, 0.2, 2.6), (3.8, 0.0, 0.0), (2.3, 0.0, 0.0), (2.0, 0.0, 0.0)),
    "Middle": ((9.8, 0.2, 0.8), (4.3, 0.0, 0.0), (2.6, 0.0, 0.0), (2.1, 0.0, 0.0)),
    "Ring": ((9.3, 0.1, -1.0), (3.9, 0.0, 0.0), (2.5, 0.0, 0.0), (2.0, 0.0, 0.0)),
    "Pinky": ((8.5, 0.0, -2.8), (3.0, 0.0, 0.0), (1.9, 0.0, 0.0), (1.8, 0.0, 0.0)),
}
_FINGER_CHANNELS = {
    "Thumb": (_ZXY, ["Xrotation"], ["Xrotation"]),
    "other": (["Zrotation", "Yrotation"], ["Zrotation"], ["Zrotation"]),
}
STANDING_HIP_HEIGHT = 96.5  # root Yposition of the upright figure, cm


def builtin_skeleton() -> Skeleton:
    """The built-in 99-DOF humanoid (see the module docstring)."""
    joints: list[Joint] = []

    def add(name, parent, offset, channels, end_site=None) -> int:
        joints.append(Joint(name, parent, tuple(float(v) for v in offset),
                            list(channels), end_site))
        return len(joints) - 1

    hips = add("Hips", -1, (0, 0, 0), _ROOT)
    spine = add("Spine", hips, (0, 9, -1), _ZXY)
    spine1 = add("Spine1", spine, (0, 10, 0), _ZXY)
    chest = add("Chest", spine1, (0, 12, 0.5), _ZXY)
    neck = add("Neck", chest, (0, 22, -1), _ZXY)
    add("Head", neck, (0, 9, 1.5), _ZXY, end_site=(0.0, 18.0, 0.0))
    for side, s in _SIDES:
        _add_arm(add, chest, side, s)
    for side, s in _SIDES:
        _add_leg(add, hips, side, s)
    return Skeleton(joints)


def _add_arm(add, chest: int, side: str, s: float) -> None:
    collar = add(f"{side}Collar", chest, (3.5 * s, 17, 0), _ZXY)
    shoulder = add(f"{side}Shoulder", collar, (15 * s, 1, -1.5), _ZXY)
    elbow = add(f"{side}Elbow", shoulder, (29 * s, 0, 0), ["Yrotation", "Xrotation"])
    wrist = add(f"{side}Wrist", elbow, (26 * s, 0, 0), _ZXY)
    for finger, bones in _FINGER_BONES.items():
        channels = _FINGER_CHANNELS["Thumb" if finger == "Thumb" else "other"]
        parent = wrist
        for k in range(3):
            x, y, z = bones[k]
            tip = bones[3] if k == 2 else None
            end = (tip[0] * s, tip[1], tip[2]) if tip else None
            parent = add(f"{side}{finger}{k + 1}", parent, (x * s, y, z), channels[k], end)


def _add_leg(add, hips: int, side: str, s: float) -> None:
    hip = add(f"{side}Hip", hips, (9 * s, -7, 0), _ZXY)
    knee = add(f"{side}Knee", hip, (0, -42, 0.5), ["Xrotation"])
    ankle = add(f"{side}Ankle", knee, (0, -40, -1), ["Zrotation", "Xrotation"])
    add(f"{side}Toe", ankle, (0, -6, 13), ["Xrotation"], end_site=(0.0, 0.0, 6.0))


# --- joint limits -----------------------------------------------------------------

# Left-side convention, degrees; keyed by joint name without side.
_LEFT_LIMITS = {
    "Spine": {"X": (-25, 45), "Y": (-35, 35), "Z": (-25, 25)},
    "Neck": {"X": (-40, 50), "Y": (-60, 60), "Z": (-35, 35)},
    "Collar": {"X": (-30, 30), "Y": (-30, 30), "Z": (-20, 35)},
    "Shoulder": {"X": (-100, 100), "Y": (-130, 45), "Z": (-100, 130)},
    "Elbow": {"X": (-90, 90), "Y": (-150, 5)},
    "Wrist": {"X": (-60, 60), "Y": (-35, 35), "Z": (-80, 80)},
    "Thumb1": {"X": (-20, 60), "Y": (-45, 45), "Z": (-45, 45)},
    "Thumb2": {"X": (-15, 90)}, "Thumb3": {"X": (-15, 90)},
    "Finger1": {"Y": (-25, 25), "Z": (-100, 30)},
    "Finger2": {"Z": (-115, 10)}, "Finger3": {"Z": (-90, 10)},
    "Hip": {"X": (-120, 30), "Y": (-45, 45), "Z": (-30, 50)},
    "Knee": {"X": (-5, 145)}, "Ankle": {"X": (-35, 55), "Z": (-25, 25)},
    "Toe": {"X": (-60, 40)},
}
_ROOT_LIMITS = {"X": (-35, 35), "Y": (-180, 180), "Z": (-35, 35)}


def _limit_key(joint: str) -> tuple[str, float]:
    """The ``_LEFT_LIMITS`` key of a joint and its mirror sign."""
    for side, s in _SIDES:
        if joint.startswith(side):
            part = joint[len(side):]
            if part[:-1] in _FINGERS:
                part = "Finger" + part[-1]
            return part, s
    return ("Spine" if joint.startswith(("Spine", "Chest")) else
            "Neck" if joint in ("Neck", "Head") else joint), 1.0


def _joint_limits() -> dict[str, tuple[float, float]]:
    limits: dict[str, tuple[float, float]] = {}
    for joint in builtin_skeleton().joints:
        key, s = _limit_key(joint.name)
        table = _ROOT_LIMITS if joint.parent < 0 else _LEFT_LIMITS[key]
        for channel in joint.channels:
            if channel.endswith("rotation"):
                lo, hi = table[channel[0]]
                if s < 0 and channel[0] != "X":
                    lo, hi = -hi, -lo
                limits[f"{joint.name}.{channel}"] = (float(lo), float(hi))
    return limits


JOINT_LIMITS: dict[str, tuple[float, float]] = _joint_limits()
"""Rotation DOF name -> (low, high) degrees that every built-in motion respects."""


# --- smooth deterministic noise -------------------------------------------------------

class _Noise:
    """Smooth noise in [-1, 1]: a uniform cubic B-spline through random knots.

    Each label has its own PCG64 stream, so adding a curve does not change the
    others, and the knots depend on time in seconds, not on the frame rate.
    Only + - * / and floor are used, which are exact the same everywhere.
    """

    def __init__(self, seed: int, t: np.ndarray):
        self.seed = seed
        self.t = t

    def stream(self, label: str) -> np.random.Generator:
        return np.random.Generator(np.random.PCG64([self.seed, zlib.crc32(label.encode())]))

    def __call__(self, label: str, spacing: float, amplitude: float = 1.0) -> np.ndarray:
        count = int(self.t[-1] // spacing) + 4
        knots = self.stream(label).random(count) * 2.0 - 1.0
        u = self.t / spacing
        i = np.floor(u).astype(np.int64)
        f = u - i
        w0 = (1 - f) ** 3 / 6
        w1 = (3 * f ** 3 - 6 * f ** 2 + 4) / 6
        w2 = (-3 * f ** 3 + 3 * f ** 2 + 3 * f + 1) / 6
        w3 = f ** 3 / 6
        value = w0 * knots[i] + w1 * knots[i + 1] + w2 * knots[i + 2] + w3 * knots[i + 3]
        return amplitude * value


def _smoothstep(x: np.ndarray) -> np.ndarray:
    """0 below 0, 1 above 1, C2-smooth in between (the "smootherstep")."""
    x = np.clip(x, 0.0, 1.0)
    return x * x * x * (x * (6 * x - 15) + 10)


def _bump(cycles: np.ndarray, centre: float, sharpness: float) -> np.ndarray:
    """A periodic bump of height 1 at phase ``centre`` (a von Mises shape)."""
    return np.exp(sharpness * (np.cos(_TAU * (cycles - centre)) - 1.0))


# --- poses ---------------------------------------------------------------------

Pose = dict  # DOF name -> float or array over frames


def _limb(pose: Pose, side: str, joint: str, **angles) -> None:
    """Set ``X=``/``Y=``/``Z=`` rotations of a sided joint, given in left-side convention."""
    s = 1.0 if side == "Left" else -1.0
    for axis, value in angles.items():
        pose[f"{side}{joint}.{axis}rotation"] = value if axis == "X" else s * value


def _rest_pose() -> Pose:
    """Standing upright, arms hanging, hands relaxed."""
    pose: Pose = {"Hips.Yposition": STANDING_HIP_HEIGHT}
    for side, _ in _SIDES:
        _limb(pose, side, "Shoulder", Z=-80.0)
        _limb(pose, side, "Elbow", Y=-12.0)
        _limb(pose, side, "Knee", X=3.0)
        _hand(pose, side, {f: 0.2 for f in ("Thumb",) + _FINGERS})
    return pose


def _hand(pose: Pose, side: str, curl: dict, spread=0.0) -> None:
    """Fingers from a curl per finger: 0 straight, 1 a closed fist."""
    for k, finger in enumerate(_FINGERS):
        c = curl[finger]
        _limb(pose, side, f"{finger}1", Z=-85.0 * c + 3.0, Y=(1.5 - k) * 6.0 * spread)
        _limb(pose, side, f"{finger}2", Z=-100.0 * c)
        _limb(pose, side, f"{finger}3", Z=-65.0 * c)
    c = curl["Thumb"]
    _limb(pose, side, "Thumb1", X=45.0 * c - 5.0, Y=-20.0 * c, Z=10.0 * spread)
    _limb(pose, side, "Thumb2", X=45.0 * c)
    _limb(pose, side, "Thumb3", X=55.0 * c)


def _blend(poses: list[Pose], weights: list[np.ndarray]) -> Pose:
    """Weighted sum of poses (the weights sum to 1 at every frame)."""
    keys = set().union(*poses)
    rest = _rest_pose()
    return {k: sum(w * p.get(k, rest.get(k, 0.0)) for p, w in zip(poses, weights))
            for k in keys}


def _assemble(skeleton: Skeleton, pose: Pose, noise: _Noise) -> np.ndarray:
    """Frames x DOFs array: rest pose, overwritten by ``pose``, plus micro-motion."""
    names = skeleton.dof_names
    unknown = set(pose) - set(names)
    if unknown:  # a typo in a curve name would otherwise vanish silently
        raise RuntimeError(f"built-in motion sets unknown DOFs {sorted(unknown)}")
    rest = _rest_pose()
    n = len(noise.t)
    values = np.empty((n, len(names)))
    for d, name in enumerate(names):
        base = np.broadcast_to(np.asarray(pose.get(name, rest.get(name, 0.0)), float), (n,))
        # Nobody holds perfectly still: a little slow drift on every rotation.
        jitter = noise(f"micro.{name}", 0.7, 0.4) if name.endswith("rotation") else 0.0
        values[:, d] = base + jitter
    return values


# --- the motions ------------------------------------------------------------------

def _walk(noise: _Noise) -> Pose:
    """Straight walk: phase-coupled hip/knee/ankle curves, counter-swinging arms."""
    t = noise.t
    phase = 0.9 * t + 0.05 * noise("walk.tempo", 1.7)  # gait cycles, 0.9 Hz with drift
    stride = 1.0 + 0.06 * noise("walk.stride", 2.3)
    pose: Pose = {
        "Hips.Xposition": -2.5 * np.sin(_TAU * phase),
        "Hips.Yposition": 96.5 + 1.8 * np.cos(2 * _TAU * (phase - 0.25)),
        "Hips.Zposition": 133.0 * phase + 2.0 * np.sin(2 * _TAU * phase),
        "Hips.Xrotation": 2.0 + 1.5 * np.cos(2 * _TAU * phase),
        "Hips.Yrotation": 4.0 * np.cos(_TAU * (phase - 0.9)) + noise("walk.heading", 3.0, 2.0),
        "Hips.Zrotation": 3.0 * np.sin(_TAU * phase),
        "Spine1.Yrotation": -2.0 * np.cos(_TAU * (phase - 0.9)),
        "Chest.Yrotation": -5.0 * np.cos(_TAU * (phase - 0.9)),
        "Spine.Xrotation": 3.0 + noise("walk.lean", 2.5, 1.5),
        "Head.Xrotation": -2.0 * np.cos(2 * _TAU * phase),
        "Head.Yrotation": noise("walk.look", 1.5, 12.0),
    }
    for side, offset in (("Right", 0.0), ("Left", 0.5)):
        q = phase + offset  # 0 = heel strike of this leg
        _walk_leg(pose, side, q, stride)
        swing = (12.0 * stride) * np.cos(_TAU * (q - 0.4))  # arm forward as this leg goes back
        _limb(pose, side, "Shoulder", Z=-79.0 + noise(f"walk.{side}.abd", 1.9, 2.0),
              Y=-swing - 3.0, X=noise(f"walk.{side}.twist", 2.1, 5.0))
        _limb(pose, side, "Elbow", Y=-(18.0 + 8.0 * np.cos(_TAU * (q - 0.4))))
        _hand(pose, side, {f: 0.22 + 0.06 * noise(f"walk.{side}.{f}", 1.3) for f in
                           ("Thumb",) + _FINGERS})
    return pose


def _walk_leg(pose: Pose, side: str, q: np.ndarray, stride: np.ndarray) -> None:
    """One leg's gait curves, shaped after normal-gait joint-angle averages."""
    hip_flexion = 10.0 + 20.0 * stride * np.cos(_TAU * (q - 0.9))
    knee = 5.0 + 14.0 * _bump(q, 0.15, 12.0) + 55.0 * stride * _bump(q, 0.72, 4.0)
    ankle = (5.0 * _bump(q, 0.06, 14.0) - 10.0 * _bump(q, 0.42, 6.0)
             + 18.0 * _bump(q, 0.63, 14.0) - 3.0 * _bump(q, 0.85, 8.0))
    _limb(pose, side, "Hip", X=-hip_flexion, Y=4.0 * np.sin(_TAU * q),
          Z=1.5 + 3.0 * np.cos(_TAU * (q - 0.75)))
    _limb(pose, side, "Knee", X=knee)
    _limb(pose, side, "Ankle", X=ankle, Z=2.0 * np.sin(_TAU * q))
    _limb(pose, side, "Toe", X=-25.0 * _bump(q, 0.55, 18.0))


def _wave(noise: _Noise) -> Pose:
    """Standing, raising the right arm and waving, a few times, with varying vigour."""
    t = noise.t
    raised = _episodes(noise, "wave.schedule", rise=0.6, hold=(2.0, 3.5),
                       fall=0.7, rest=(0.5, 1.3))
    vigour = 1.0 + 0.3 * noise("wave.vigour", 1.1)
    beat = _TAU * (2.1 * t + 0.1 * noise("wave.tempo", 1.3))
    oscillation = raised ** 4 * vigour  # wave only once the arm is up
    pose = _standing(noise, "wave")
    _limb(pose, "Right", "Shoulder", Z=-80.0 + 100.0 * raised + 4.0 * oscillation * np.sin(beat),
          X=-85.0 * raised, Y=-10.0 * raised + noise("wave.reach", 1.7, 4.0))
    _limb(pose, "Right", "Elbow", Y=-(12.0 + 78.0 * raised + 22.0 * oscillation * np.sin(beat)))
    _limb(pose, "Right", "Wrist", Z=14.0 * oscillation * np.sin(beat - 0.9),
          X=noise("wave.wrist", 0.9, 8.0))
    open_hand = {f: 0.2 - 0.17 * raised for f in ("Thumb",) + _FINGERS}
    _hand(pose, "Right", open_hand, spread=raised)
    pose["Spine.Zrotation"] = -3.0 * raised
    pose["Head.Yrotation"] = pose["Head.Yrotation"] - 8.0 * raised
    return pose


def _standing(noise: _Noise, label: str) -> Pose:
    """Weight shifting, breathing and looking around, arms at rest."""
    t = noise.t
    shift = noise(f"{label}.shift", 2.5)
    pose: Pose = {
        "Hips.Xposition": 3.0 * shift,
        "Hips.Yposition": STANDING_HIP_HEIGHT - 0.6 + 0.4 * noise(f"{label}.height", 1.9),
        "Hips.Zposition": noise(f"{label}.drift", 3.0, 2.0),
        "Hips.Yrotation": noise(f"{label}.heading", 3.5, 8.0),
        "Hips.Zrotation": -2.0 * shift,
        "Spine.Xrotation": 1.5 * np.sin(_TAU * 0.25 * t),  # breathing
        "Chest.Xrotation": 1.0 * np.sin(_TAU * 0.25 * t - 0.5),
        "Neck.Xrotation": noise(f"{label}.nod", 1.6, 5.0),
        "Head.Yrotation": noise(f"{label}.look", 2.0, 15.0),
    }
    for side, s in _SIDES:
        _limb(pose, side, "Hip", Z=2.0 + 2.0 * s * shift)
        unloaded = ((1.0 - s * shift) / 2.0) ** 2  # 1 when the weight is on the other leg
        _limb(pose, side, "Knee", X=4.0 + 3.0 * unloaded)
    return pose


def _counting(noise: _Noise) -> Pose:
    """Right hand held up, palm out, counting one..five on the fingers (seed 9.3)."""
    held = _episodes(noise, "count.schedule", rise=0.8, hold=(8.0, 12.0),
                     fall=0.8, rest=(0.6, 1.0), start=0.3)
    pose = _standing(noise, "count")
    # Hand in front of the shoulder, fingers up, palm to the viewer (angles fitted by FK).
    _limb(pose, "Right", "Shoulder", Z=-80.0 - 12.0 * held, X=-10.0 * held,
          Y=-25.0 * held + noise("count.reach", 2.0, 4.0))
    _limb(pose, "Right", "Elbow", Y=-(12.0 + 93.0 * held), X=62.0 * held)
    _limb(pose, "Right", "Wrist", Z=43.0 * held + noise("count.wrist", 1.2, 6.0),
          X=10.0 * held + noise("count.prono", 1.5, 6.0), Y=-23.0 * held)
    openness = _count_fingers(noise)
    curl = {f: 0.2 + held * (0.78 - 0.76 * openness[f] - 0.2) for f in openness}
    _hand(pose, "Right", curl, spread=held * openness["Index"] * openness["Middle"])
    pose["Head.Xrotation"] = 6.0 * held + noise("count.gaze", 1.3, 3.0)
    return pose


# Which fingers are open for each count (seed figure 9-3: "one" starts at the index finger).
_COUNT_FINGERS = ("Index", "Middle", "Ring", "Pinky", "Thumb")


def _count_fingers(noise: _Noise) -> dict[str, np.ndarray]:
    """Openness 0..1 per finger: rounds of fist, one, two, ... up to three..five, fist."""
    t = noise.t
    draw = noise.stream("count.symbols")
    targets = np.zeros(5)
    openness = {f: np.zeros_like(t) for f in _COUNT_FINGERS}
    when = 0.9
    while when < t[-1]:
        top = int(draw.integers(3, 6))  # this round counts up to three, four or five
        for count in list(range(1, top + 1)) + [0]:
            new = np.array([1.0 if k < count else 0.0 for k in range(5)])
            for k, finger in enumerate(_COUNT_FINGERS):
                start = when + 0.03 * k * (count == 0)  # a closing hand folds finger by finger
                openness[finger] += (new[k] - targets[k]) * _smoothstep((t - start) / 0.28)
            targets = new
            when += float(draw.uniform(0.45, 0.75))
        when += float(draw.uniform(0.2, 0.6))  # a pause: about 1.5 gestures per second overall
    return openness


def _episodes(noise: _Noise, label: str, *, rise: float, hold: tuple, fall: float,
              rest: tuple, start: float = 0.0) -> np.ndarray:
    """0..1 envelope: rest, rise, hold, fall, repeated with drawn durations."""
    t = noise.t
    draw = noise.stream(label)
    level = np.zeros_like(t)
    when = start
    while when < t[-1]:
        up = when + float(draw.uniform(*rest))
        down = up + rise + float(draw.uniform(*hold))
        level += _smoothstep((t - up) / rise) - _smoothstep((t - down) / fall)
        when = down + fall
    return level


def _dance(noise: _Noise) -> Pose:
    """Energetic dance at 120 bpm: four moves in 4 s sections, turning between them."""
    t = noise.t
    beats = 2.0 * t + 0.05 * noise("dance.tempo", 2.0)
    moves = (_dance_bounce, _dance_sway, _dance_steps, _dance_kicks)
    order = _section_order(noise, len(moves))
    weights = _section_weights(t, order, len(moves), section=4.0, fade=0.5)
    pose = _blend([m(noise, beats) for m in moves], weights)
    pose["Hips.Yrotation"] = _dance_heading(noise) + pose.get("Hips.Yrotation", 0.0)
    return pose


def _section_order(noise: _Noise, count: int) -> list[int]:
    """Move index of each 4 s section: drawn, never the same move twice in a row."""
    draw = noise.stream("dance.order")
    sections = int(noise.t[-1] // 4.0) + 2
    order = [0]
    while len(order) < sections:
        order.append((order[-1] + int(draw.integers(1, count))) % count)
    return order


def _section_weights(t, order, count, *, section, fade) -> list[np.ndarray]:
    """Per-move weights: 1 inside its sections, cross-faded over ``fade`` seconds."""
    weights = [np.zeros_like(t) for _ in range(count)]
    for k, move in enumerate(order):
        start, end = k * section, (k + 1) * section
        rise = np.ones_like(t) if k == 0 else _smoothstep((t - start + fade / 2) / fade)
        weights[move] += rise - _smoothstep((t - end + fade / 2) / fade)
    return weights


def _dance_heading(noise: _Noise) -> np.ndarray:
    """Root turns: a new facing (within +-150 deg) eased in over 1.5 s every section."""
    t = noise.t
    draw = noise.stream("dance.heading")
    heading = np.zeros_like(t)
    facing, when = 0.0, 3.4
    while when < t[-1]:
        target = float(draw.uniform(-150.0, 150.0))
        if abs(target - facing) < 60.0:
            target = facing - math.copysign(90.0, facing or 1.0)
        heading += (target - facing) * _smoothstep((t - when) / 1.5)
        facing, when = target, when + 4.0
    return heading


def _squat(pose: Pose, side: str, knee: np.ndarray) -> None:
    """Bend a supporting leg by ``knee`` degrees keeping the foot flat."""
    _limb(pose, side, "Hip", X=-0.5 * knee)
    _limb(pose, side, "Knee", X=knee)
    _limb(pose, side, "Ankle", X=-0.5 * knee)


def _hip_drop(knee: np.ndarray) -> np.ndarray:
    """How far the hips sink (cm) when both legs bend by ``knee`` degrees."""
    return 82.0 * (1.0 - np.cos(np.radians(0.5 * knee)))


def _dance_bounce(noise: _Noise, beats: np.ndarray) -> Pose:
    """Bounce on every beat, fists pumping overhead in turn."""
    knee = 12.0 + 28.0 * (0.5 - 0.5 * np.cos(_TAU * beats))
    pose: Pose = {"Hips.Yposition": STANDING_HIP_HEIGHT - _hip_drop(knee),
                  "Spine.Xrotation": 6.0 + 4.0 * np.cos(_TAU * beats),
                  "Neck.Xrotation": 8.0 * np.sin(_TAU * beats)}
    for side, s in _SIDES:
        _squat(pose, side, knee)
        pump = 0.5 + 0.5 * np.sin(_TAU * (beats / 2.0) + (0.0 if s > 0 else math.pi))
        _limb(pose, side, "Shoulder", Z=-60.0 + 160.0 * pump, Y=-20.0 * (1 - pump), X=-30.0 * pump)
        _limb(pose, side, "Elbow", Y=-(100.0 - 80.0 * pump))
        _hand(pose, side, {f: 0.9 for f in ("Thumb",) + _FINGERS})
    return pose


def _dance_sway(noise: _Noise, beats: np.ndarray) -> Pose:
    """Both arms up, swaying side to side with the hips, hands open."""
    sway = np.sin(_TAU * beats / 2.0)
    pose: Pose = {"Hips.Xposition": 10.0 * sway, "Hips.Zrotation": -8.0 * sway,
                  "Hips.Yposition": STANDING_HIP_HEIGHT - 1.0 * np.cos(_TAU * beats),
                  "Spine.Zrotation": 10.0 * sway, "Chest.Zrotation": 6.0 * sway,
                  "Head.Zrotation": -8.0 * sway, "Spine.Yrotation": 10.0 * np.cos(_TAU * beats / 4)}
    for side, s in _SIDES:
        _limb(pose, side, "Shoulder", Z=105.0 + 12.0 * s * sway,
              Y=-15.0 + 10.0 * np.cos(_TAU * beats))
        _limb(pose, side, "Elbow", Y=-(25.0 + 15.0 * np.sin(_TAU * beats)))
        _limb(pose, side, "Wrist", Z=20.0 * np.sin(_TAU * beats - 1.0))
        _limb(pose, side, "Hip", Z=3.0 + 4.0 * s * sway)
        _limb(pose, side, "Knee", X=10.0 + 8.0 * ((1.0 - s * sway) / 2.0) ** 2)
        _hand(pose, side, {f: 0.05 for f in ("Thumb",) + _FINGERS}, spread=1.0)
    return pose


def _dance_steps(noise: _Noise, beats: np.ndarray) -> Pose:
    """Side steps, one per beat, arms swinging across the body."""
    step = np.sin(_TAU * beats / 2.0)
    pose: Pose = {"Hips.Xposition": 18.0 * step,
                  "Hips.Yposition": STANDING_HIP_HEIGHT - 1.0 - 1.5 * np.cos(_TAU * beats),
                  "Hips.Zrotation": 5.0 * step, "Chest.Yrotation": 15.0 * step,
                  "Head.Yrotation": -10.0 * step}
    for side, s in _SIDES:
        lift = ((1.0 + s * np.cos(_TAU * beats / 2.0)) / 2.0) ** 3  # this leg is stepping
        _limb(pose, side, "Hip", X=-(10.0 + 30.0 * lift), Z=6.0 + 10.0 * lift)
        _limb(pose, side, "Knee", X=12.0 + 45.0 * lift)
        _limb(pose, side, "Ankle", X=15.0 * lift - 6.0)
        _limb(pose, side, "Shoulder", Z=-30.0, Y=-40.0 - 45.0 * s * step, X=-20.0)
        _limb(pose, side, "Elbow", Y=-(60.0 + 20.0 * s * step))
        _hand(pose, side, {f: 0.35 for f in ("Thumb",) + _FINGERS})
    return pose


def _dance_kicks(noise: _Noise, beats: np.ndarray) -> Pose:
    """Alternate knee lifts on the beat with the opposite arm punching forward."""
    pose: Pose = {"Hips.Yposition": STANDING_HIP_HEIGHT - 1.0 + 1.5 * np.cos(_TAU * beats),
                  "Spine.Xrotation": 8.0 + 4.0 * np.cos(_TAU * beats)}
    twist = np.sin(_TAU * beats / 2.0)
    pose["Chest.Yrotation"] = 18.0 * twist
    pose["Spine1.Yrotation"] = 8.0 * twist
    for side, s in _SIDES:
        lift = (0.5 + 0.5 * s * twist) ** 2  # the left knee comes up as the chest turns left
        punch = (0.5 - 0.5 * s * twist) ** 2  # ...while the left arm is pulled back
        _limb(pose, side, "Hip", X=-(8.0 + 72.0 * lift), Z=4.0)
        _limb(pose, side, "Knee", X=8.0 + 82.0 * lift)
        _limb(pose, side, "Ankle", X=25.0 * lift)
        _limb(pose, side, "Shoulder", Z=-60.0 + 50.0 * punch, Y=-20.0 - 70.0 * punch)
        _limb(pose, side, "Elbow", Y=-(110.0 - 95.0 * punch))
        _hand(pose, side, {f: 0.9 for f in ("Thumb",) + _FINGERS})
    return pose


_GENERATORS = {"walk": _walk, "wave": _wave, "dance": _dance, "counting": _counting}


def builtin_motion(name: str, *, frame_rate: float = 30.0, seconds: float | None = None) -> Motion:
    """A built-in motion of the built-in skeleton (degrees and cm, rounded to 1e-4)."""
    if name not in _GENERATORS:
        raise ParameterError(f"unknown built-in motion {name!r}; known: {list(BUILTIN_MOTIONS)}")
    seconds = BUILTIN_MOTIONS[name] if seconds is None else seconds
    for label, value in (("frame_rate", frame_rate), ("seconds", seconds)):
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise ParameterError(f"built-in motion {name!r}: {label} must be a positive "
                                 f"number, not {value!r}")
    frames = int(round(seconds * frame_rate))
    if not 2 <= frames <= MAX_FRAMES:
        raise ParameterError(f"built-in motion {name!r}: {seconds} s at {frame_rate} fps gives "
                             f"{frames} frames; allowed 2..{MAX_FRAMES}")
    skeleton = builtin_skeleton()
    noise = _Noise(_SEEDS[name], np.arange(frames) / float(frame_rate))
    values = _assemble(skeleton, _GENERATORS[name](noise), noise)
    values = np.round(values, 4) + 0.0  # "+ 0.0" turns -0.0 into 0.0
    return Motion(skeleton, float(frame_rate), values, length_unit="cm", name=name)
