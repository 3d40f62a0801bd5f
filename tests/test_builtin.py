"""The built-in skeleton and its procedural motions: deterministic, smooth, plausible."""

from __future__ import annotations

import numpy as np
import pytest

from mbmc.errors import ParameterError
from mbmc.motion.builtin import (BUILTIN_MOTIONS, JOINT_LIMITS, MAX_FRAMES, builtin_motion,
                                 builtin_skeleton)
from mbmc.motion.groups import default_group_map

NAMES = list(BUILTIN_MOTIONS)
RATES = (30.0, 120.0)


def _motion(name, rate=30.0, seconds=None):
    return builtin_motion(name, frame_rate=rate, seconds=seconds)


def _dof(motion, name):
    return motion.values[:, motion.dof_names.index(name)]


def test_skeleton_shape():
    sk = builtin_skeleton()
    assert sk.num_dofs <= 100
    assert sk.joints[0].name == "Hips" and sk.joints[0].parent == -1
    assert sk.joints[0].channels == ["Xposition", "Yposition", "Zposition",
                                     "Zrotation", "Xrotation", "Yrotation"]
    names = {j.name for j in sk.joints}
    for side in ("Left", "Right"):
        for part in ("Collar", "Shoulder", "Elbow", "Wrist", "Hip", "Knee", "Ankle", "Toe"):
            assert side + part in names
        for finger in ("Thumb", "Index", "Middle", "Ring", "Pinky"):
            assert {f"{side}{finger}{k}" for k in (1, 2, 3)} <= names
    assert len(set(sk.dof_names)) == sk.num_dofs
    assert sk.signature() == builtin_skeleton().signature()


def test_skeleton_is_mirror_symmetric_and_human_sized():
    sk = builtin_skeleton()
    by_name = {j.name: j for j in sk.joints}
    for j in sk.joints:
        if j.name.startswith("Left"):
            twin = by_name["Right" + j.name[4:]]
            assert twin.offset == (-j.offset[0], j.offset[1], j.offset[2])
            assert twin.channels == j.channels
    arm = sum(abs(by_name[n].offset[0]) for n in ("LeftElbow", "LeftWrist"))
    leg = sum(abs(by_name[n].offset[1]) for n in ("LeftKnee", "LeftAnkle"))
    assert 45 < arm < 65 and 70 < leg < 95  # cm


def test_builtin_skeleton_groups():
    sk = builtin_skeleton()
    gm = default_group_map(sk)
    gm.validate(sk.num_dofs)
    sizes = dict(zip(gm.names, (len(d) for d in gm.dofs)))
    assert sizes["left_hand"] == sizes["right_hand"] == 21
    assert sizes["left_arm"] == sizes["right_arm"] == 11
    assert sizes["left_leg"] == sizes["right_leg"] == 7
    assert sizes["torso"] == 15 and sizes["head"] == 6


@pytest.mark.parametrize("name", NAMES)
def test_deterministic_bitwise(name):
    a, b = _motion(name), _motion(name)
    assert a.values.tobytes() == b.values.tobytes()


@pytest.mark.parametrize("rate", RATES)
@pytest.mark.parametrize("name", NAMES)
def test_shapes_units_and_rounding(name, rate):
    m = _motion(name, rate)
    assert m.name == name and m.length_unit == "cm" and m.frame_rate == rate
    assert m.values.shape == (round(BUILTIN_MOTIONS[name] * rate), builtin_skeleton().num_dofs)
    assert 5.0 <= BUILTIN_MOTIONS[name] <= 20.0
    assert np.isfinite(m.values).all()
    scaled = m.values * 1e4
    assert np.abs(scaled - np.round(scaled)).max() < 1e-3  # rounded to 1e-4
    assert not np.signbit(m.values[m.values == 0]).any()  # no -0.0


@pytest.mark.parametrize("name", NAMES)
def test_frame_rates_sample_the_same_motion(name):
    slow, fast = _motion(name, 30.0), _motion(name, 120.0)
    assert np.array_equal(slow.values, fast.values[::4][:slow.num_frames])


@pytest.mark.parametrize("name", NAMES)
def test_shorter_clip_is_a_prefix(name):
    short, full = _motion(name, seconds=4.0), _motion(name)
    assert np.array_equal(short.values, full.values[:short.num_frames])


@pytest.mark.parametrize("rate", RATES)
@pytest.mark.parametrize("name", NAMES)
def test_joint_limits_respected(name, rate):
    m = _motion(name, rate)
    rotations = [n for n in m.dof_names if n.endswith("rotation")]
    assert set(rotations) == set(JOINT_LIMITS)
    for n in rotations:
        lo, hi = JOINT_LIMITS[n]
        values = _dof(m, n)
        assert lo <= values.min() and values.max() <= hi, (n, values.min(), values.max())
    assert 40.0 < _dof(m, "Hips.Yposition").min() and _dof(m, "Hips.Yposition").max() < 110.0


@pytest.mark.parametrize("rate", RATES)
@pytest.mark.parametrize("name", NAMES)
def test_smooth(name, rate):
    """Speeds and accelerations stay within what a body does (no jumps, no kinks)."""
    m = _motion(name, rate)
    rot = m.skeleton.dof_is_rotation
    speed = np.abs(np.diff(m.values, axis=0)) * rate
    accel = np.abs(np.diff(m.values, 2, axis=0)) * rate * rate
    assert speed[:, rot].max() < 800.0  # deg/s
    assert speed[:, ~rot].max() < 300.0  # cm/s
    assert accel[:, rot].max() < 20000.0  # deg/s^2
    assert accel[:, ~rot].max() < 2000.0  # cm/s^2


@pytest.mark.parametrize("name", NAMES)
def test_not_periodic_and_not_static(name):
    m = _motion(name)
    body = m.values[:, 6:]
    assert (body.std(axis=0) > 0.05).all()  # every DOF moves at least a little
    for lag in range(15, m.num_frames // 2):
        assert np.abs(body[lag:] - body[:-lag]).max() > 1.0, lag


def test_walk_is_a_walk():
    m = _motion("walk")
    forward = _dof(m, "Hips.Zposition")
    assert (np.diff(forward) > 0).all()
    speed = (forward[-1] - forward[0]) / m.duration
    assert 90.0 < speed < 160.0  # cm/s
    bob = _dof(m, "Hips.Yposition")
    assert 2.0 < bob.max() - bob.min() < 8.0
    corr = lambda a, b: np.corrcoef(_dof(m, a), _dof(m, b))[0, 1]  # noqa: E731
    assert corr("LeftHip.Xrotation", "RightHip.Xrotation") < -0.8  # legs in anti-phase
    # The arm swings forward (Y negative on the left) while the same-side thigh goes back.
    assert corr("LeftHip.Xrotation", "LeftShoulder.Yrotation") < -0.8
    assert corr("RightHip.Xrotation", "RightShoulder.Yrotation") > 0.8  # mirrored signs
    knee = _dof(m, "LeftKnee.Xrotation")
    assert knee.min() < 12.0 and 50.0 < knee.max() < 90.0


def test_wave_uses_the_right_arm():
    m = _motion("wave")
    right = _dof(m, "RightElbow.Yrotation")
    left = _dof(m, "LeftElbow.Yrotation")
    assert right.std() > 10 * left.std()
    assert _dof(m, "RightShoulder.Zrotation").min() < -10.0  # raised above horizontal
    assert np.ptp(_dof(m, "Hips.Zposition")) < 10.0  # standing


def _finger_patterns(m) -> list[tuple]:
    """Open (True) / closed per finger of the right hand, frame by frame."""
    flex = [_dof(m, f"Right{f}1.Zrotation") for f in ("Index", "Middle", "Ring", "Pinky")]
    thumb = _dof(m, "RightThumb3.Xrotation")
    return [tuple(bool(v) for v in row) for row in
            zip(*(f < 35.0 for f in flex), thumb < 20.0)]


def test_counting_shows_one_to_five_at_about_1_5_gestures_per_second():
    m = _motion("counting", seconds=20.0)
    patterns = _finger_patterns(m)
    held = (_dof(m, "RightElbow.Yrotation") > 95.0)  # hand up in front of the shoulder
    seen = {p for p, h in zip(patterns, held) if h}
    counts = {tuple(k < c for k in range(5)) for c in range(6)}  # fist, one .. five
    assert counts <= seen
    # Gestures: pattern changes that persist for 0.2 s (a closing hand passes through others).
    stable = int(0.2 * m.frame_rate)
    changes, last = 0, None
    for i in range(len(patterns) - stable):
        window = patterns[i:i + stable]
        if held[i] and all(p == window[0] for p in window) and window[0] != last:
            changes, last = changes + (last is not None), window[0]
    rate = changes / (held.sum() / m.frame_rate)
    assert 1.2 < rate < 1.9, rate  # the seed: "about 1.5 symbols every second"


def test_dance_moves_everything_and_turns():
    m = _motion("dance")
    heading = _dof(m, "Hips.Yrotation")
    assert np.ptp(heading) > 90.0
    assert np.ptp(_dof(m, "Hips.Yposition")) > 4.0 and np.ptp(_dof(m, "Hips.Xposition")) > 15.0
    gm = default_group_map(m.skeleton)
    for name, dofs in zip(gm.names, gm.dofs):
        assert np.ptp(m.values[:, dofs], axis=0).max() > 15.0, name


@pytest.mark.parametrize("kwargs", [
    {"name": "jog"},
    {"name": "walk", "frame_rate": 0.0},
    {"name": "walk", "frame_rate": -30.0},
    {"name": "walk", "frame_rate": float("nan")},
    {"name": "walk", "seconds": -1.0},
    {"name": "walk", "seconds": float("inf")},
    {"name": "walk", "seconds": 0.01},
    {"name": "walk", "seconds": MAX_FRAMES},
    {"name": "walk", "seconds": "5"},
])
def test_bad_parameters(kwargs):
    name = kwargs.pop("name")
    with pytest.raises(ParameterError):
        builtin_motion(name, **kwargs)
