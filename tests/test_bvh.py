"""BVH reader and writer: round trips, the real clips, and malformed input."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from conftest import mocap_dir
from mbmc.errors import BvhError, ParameterError
from mbmc.io.bvh import format_bvh, parse_bvh_text, read_bvh, write_bvh
from mbmc.motion.motion import Motion
from mbmc.motion.skeleton import ALL_CHANNELS, Joint, Skeleton

FAST = settings(max_examples=60, deadline=None,
                suppress_health_check=[HealthCheck.too_slow])


# --------------------------------------------------------------------------
# Generated skeletons and motions
# --------------------------------------------------------------------------

NAME = st.text(alphabet="abcdefghijklmnopqrstuvwxyzABCXYZ0123456789_:-.éß", min_size=1,
               max_size=8)
COORD = st.floats(allow_nan=False, allow_infinity=False, width=64)
OFFSET = st.tuples(COORD, COORD, COORD)
CHANNELS = st.lists(st.sampled_from(ALL_CHANNELS), unique=True, max_size=6)


@st.composite
def skeletons(draw) -> Skeleton:
    """Random forests in depth-first order: each joint's parent is on the
    path from a root to the previous joint (or it starts a new ROOT)."""
    count = draw(st.integers(1, 12))
    names = draw(st.lists(NAME, min_size=count, max_size=count, unique=True))
    joints, path = [], []
    for i, name in enumerate(names):
        depth = draw(st.integers(0, len(path)))
        path = path[:depth]
        parent = path[-1] if path else -1
        end_site = draw(st.none() | OFFSET)
        joints.append(Joint(name, parent, draw(OFFSET), draw(CHANNELS), end_site))
        path.append(i)
    if not any(j.channels for j in joints):
        joints[0].channels = [draw(st.sampled_from(ALL_CHANNELS))]
    return Skeleton(joints)


@st.composite
def motions(draw) -> Motion:
    skeleton = draw(skeletons())
    frames = draw(st.integers(0, 5))
    value = st.floats(-1e6, 1e6, allow_nan=False) | st.sampled_from([0.0, -0.0, 1.2e-14])
    values = draw(st.lists(st.lists(value, min_size=skeleton.num_dofs,
                                    max_size=skeleton.num_dofs),
                           min_size=frames, max_size=frames))
    rate = draw(st.sampled_from([30.0, 120.0, 1 / 0.0083333, 1 / 0.0333333])
                | st.floats(0.01, 10000.0))
    return Motion(skeleton, rate, np.array(values, dtype=float).reshape(frames, skeleton.num_dofs))


def assert_same_motion(got: Motion, want: Motion, precision: int) -> None:
    assert got.skeleton.signature() == want.skeleton.signature()
    for a, b in zip(got.skeleton.joints, want.skeleton.joints):
        assert a.offset == b.offset and a.end_site == b.end_site, a.name
    # Exact for rates read from a BVH (1/decimal); within rounding otherwise,
    # since not every float is the reciprocal of some float.
    assert math.isclose(got.frame_rate, want.frame_rate, rel_tol=4e-16)
    assert got.values.shape == want.values.shape
    tolerance = 0.5 * 10.0 ** -precision + 4 * np.spacing(np.abs(want.values))
    assert (np.abs(got.values - want.values) <= tolerance).all()


@FAST
@given(motions(), st.integers(0, 9))
@example(Motion(Skeleton([Joint("r", -1, (-0.0, 1e-300, 1e300), ["Zrotation"])]),
                120.0, np.array([[-0.4]])), 0)
def test_round_trip_generated(motion, precision):
    text = format_bvh(motion, precision=precision)
    assert "\r" not in text and text.endswith("\n")
    assert_same_motion(parse_bvh_text(text), motion, precision)


@FAST
@given(motions(), st.sampled_from(["\r\n", "\r", "\n"]), st.sampled_from([" ", "  ", "\t", " \t "]))
def test_whitespace_and_line_endings_do_not_matter(motion, newline, space):
    """Real files mix CRLF and LF and indent with tabs or spaces."""
    text = format_bvh(motion)
    lines = text.split("\n")
    varied = newline.join(space + line.replace(" ", space) + space for line in lines)
    assert_same_motion(parse_bvh_text(varied), parse_bvh_text(text), 6)


@pytest.mark.parametrize("frame_time, written", [
    ("0.0083333", "0.0083333"), (".0333333", "0.0333333"), ("0.008333334", "0.008333334"),
    ("0.01", "0.01"), ("0.00833333", "0.00833333"), ("0.033333333333333333", "0.03333333333333333"),
])
def test_frame_rate_read_from_bvh_survives_exactly(frame_time, written):
    motion = parse_bvh_text(GOOD.replace(".0083333", frame_time))
    text = format_bvh(motion)
    assert f"\nFrame Time: {written}\n" in text
    assert parse_bvh_text(text).frame_rate == motion.frame_rate == 1 / float(frame_time)


def test_write_bvh_file_is_read_back(tmp_path):
    motion = Motion(Skeleton([Joint("hip", -1, (0, 1, 2), list(ALL_CHANNELS)),
                              Joint("knée", 0, (0, -4, 0), ["Xrotation"], (0, -1.5, 0))]),
                    30.0, np.arange(14.0).reshape(2, 7) / 3)
    path = tmp_path / "clip.bvh"
    write_bvh(motion, path, precision=4)
    got = read_bvh(path)
    assert got.name == "clip" and got.length_unit == "unit"
    assert_same_motion(got, motion, 4)
    assert [p.name for p in tmp_path.iterdir()] == ["clip.bvh"]  # no temporary left


@pytest.mark.parametrize("motion, message", [
    (Motion(Skeleton([Joint("a b", -1, (0, 0, 0), ["Xrotation"])]), 30, np.zeros((1, 1))),
     "whitespace"),
    (Motion(Skeleton([Joint("a", -1, (0, 0, 0), ["Xrotation"]),
                      Joint("b", 0, (0, 0, 0), ["Xrotation"]),
                      Joint("c", 0, (0, 0, 0), ["Xrotation"]),
                      Joint("d", 1, (0, 0, 0), ["Xrotation"])]), 30, np.zeros((1, 4))),
     "depth-first"),
    (Motion(Skeleton([Joint("a", -1, (0, 0, 0), ["Xrotation"])]), 30, [[math.nan]]),
     "not finite"),
    (Motion(Skeleton([Joint("a", -1, (0, 0, 0), ["Xrotation"])]), 0.0, np.zeros((1, 1))),
     "frame rate"),
    (Motion(Skeleton([Joint("a", -1, (0, 0, 0), [])]), 30, np.zeros((1, 0))),
     "at least one"),
])
def test_writer_refuses_what_bvh_cannot_hold(motion, message):
    with pytest.raises(ParameterError, match=message):
        format_bvh(motion)


# --------------------------------------------------------------------------
# Real clips (counts from ../shared/mocap/README.md)
# --------------------------------------------------------------------------

REAL = {  # name: (joints, channels, frames, fps from the header)
    "bandai_byebye_both_hands_happy.bvh": (22, 132, 220, 30),
    "bandai_call_normal.bvh": (22, 132, 171, 30),
    "bandai_dance_short_normal.bvh": (22, 132, 1901, 30),
    "bandai_guide_feminine.bvh": (22, 132, 300, 30),
    "bandai_punch_normal.bvh": (22, 132, 224, 30),
    "bandai_run_normal.bvh": (22, 132, 68, 30),
    "bandai_walk_normal.bvh": (22, 132, 273, 30),
    "bandai_wave_right_hand_normal.bvh": (22, 132, 187, 30),
    "cmu_131_01_start_walk_stop.bvh": (31, 96, 994, 120),
    "cmu_131_03_start_hop_stop.bvh": (31, 96, 1102, 120),
    "cmu_60_04_salsa.bvh": (43, 132, 1872, 120),
    "cmu_indian_dance_07.bvh": (43, 132, 2314, 120),
    "cmu_martial_arts_04.bvh": (43, 132, 1317, 120),
    "manipnet_cube_med2_right_hand.bvh": (17, 54, 4611, 120),
    "manipnet_cup1_right_hand.bvh": (17, 54, 4000, 120),
    "manipnet_cyl_med3_left_hand.bvh": (17, 54, 6761, 120),
    "manipnet_teapot2_left_hand.bvh": (17, 54, 4000, 120),
}


@pytest.mark.parametrize("name", sorted(REAL))
def test_real_clip_loads_and_round_trips(name):
    path = mocap_dir() / name
    if not path.is_file():
        pytest.skip(f"real clip {name} is absent")
    joints, channels, frames, fps = REAL[name]
    motion = read_bvh(path)
    assert (motion.skeleton.num_joints, motion.skeleton.num_dofs, motion.num_frames) == (
        joints, channels, frames)
    assert motion.frame_rate == pytest.approx(fps, rel=1e-5)
    assert motion.name == path.stem and np.isfinite(motion.values).all()
    assert any(j.end_site is not None for j in motion.skeleton.joints)
    again = parse_bvh_text(format_bvh(motion))
    assert_same_motion(again, motion, 6)
    assert again.frame_rate == motion.frame_rate


def test_real_clips_rotation_orders(real_clips):
    """The families' quirks survive parsing: mixed ZYX/ZXY orders in CMU,
    6 channels everywhere in Bandai, a YXZ WRIST root in ManipNet."""
    by_name = {p.name: p for p in real_clips}
    checks = {
        "cmu_60_04_salsa.bvh": lambda s: (s.joints[0].rotation_order, s.joints[1].rotation_order)
        == ("ZYX", "ZXY"),
        "bandai_walk_normal.bvh": lambda s: all(len(j.channels) == 6 for j in s.joints),
        "manipnet_cup1_right_hand.bvh": lambda s: s.joints[0].name == "WRIST"
        and {j.rotation_order for j in s.joints} == {"YXZ"},
    }
    for name, check in checks.items():
        if name in by_name:
            assert check(read_bvh(by_name[name]).skeleton), name


# --------------------------------------------------------------------------
# Malformed input: BvhError naming the line
# --------------------------------------------------------------------------

GOOD = """\
HIERARCHY
ROOT hip
{
\tOFFSET 0 0 0
\tCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
\tJOINT knee
\t{
\t\tOFFSET 0 -10.5 .25
\t\tCHANNELS 3 Zrotation Xrotation Yrotation
\t\tEnd Site
\t\t{
\t\t\tOFFSET 0 -1.2e-14 0
\t\t}
\t}
}
MOTION
Frames:\t3
Frame Time:\t.0083333
1 2 3 -0.0000 5 6 7 8 9
1 2 3 4 5 6 7 8 9
1 2 3 4 5 6 7 8 9e-1
"""
# Line numbers in GOOD.
L_ROOT_CHANNELS, L_KNEE_OPEN, L_KNEE_OFFSET, L_KNEE_CHANNELS = 5, 7, 8, 9
L_MOTION, L_FRAMES, L_TIME, L_DATA = 16, 17, 18, 19


def replace_line(number: int, new: str, text: str = GOOD) -> str:
    lines = text.split("\n")
    lines[number - 1] = new
    return "\n".join(lines)


def test_good_sample_parses():
    motion = parse_bvh_text(GOOD.replace("\n", "\r\n", 10))
    assert motion.skeleton.dof_names[3:6] == ["hip.Zrotation", "hip.Yrotation", "hip.Xrotation"]
    assert motion.skeleton.joints[1].offset == (0.0, -10.5, 0.25)
    assert motion.skeleton.joints[1].end_site == (0.0, -1.2e-14, 0.0)
    assert motion.frame_rate == 1 / 0.0083333 and motion.values[2, 8] == 0.9
    assert motion.values.shape == (3, 9) and motion.length_unit == "unit"


MALFORMED = [  # (text, line, words in the message)
    (GOOD[:GOOD.index("7 8 9e-1")], L_DATA + 2, "has 6 values, expected 9"),
    (GOOD[:GOOD.index("\tJOINT knee")], L_ROOT_CHANNELS, "end of file"),
    (GOOD[:GOOD.index("MOTION")], 15, "expected MOTION"),
    (GOOD[:GOOD.index("Frame Time")], L_FRAMES, "expected 'Frame Time:'"),
    (GOOD[:GOOD.index("1 2 3 4 5 6 7 8 9\n1")], L_FRAMES, "says 3 but only 1"),
    (replace_line(L_KNEE_CHANNELS, "\t\tCHANNELS 3 Zrotation Xrotation"), L_KNEE_CHANNELS,
     "count says 3 but 2"),
    (replace_line(L_KNEE_CHANNELS, "\t\tCHANNELS 3 Zrotation Xrotation Wrotation"),
     L_KNEE_CHANNELS, "unknown channel name 'Wrotation'"),
    (replace_line(L_KNEE_CHANNELS, "\t\tCHANNELS 2 Zrotation Zrotation"), L_KNEE_CHANNELS,
     "listed twice"),
    (replace_line(L_KNEE_CHANNELS, "\t\tCHANNELS 7 Zrotation"), L_KNEE_CHANNELS,
     "more than 6"),
    (replace_line(L_KNEE_CHANNELS, "\t\tCHANNELS three"), L_KNEE_CHANNELS, "channel count"),
    (replace_line(L_KNEE_OFFSET, "\t\tOFFSET 0 -10.5"), L_KNEE_OFFSET, "3 numbers, found 2"),
    (replace_line(L_KNEE_OFFSET, "\t\tOFFSET 0 x1 0"), L_KNEE_OFFSET, "'x1'"),
    (replace_line(L_KNEE_OFFSET, "\t\tOFFSET 0 nan 0"), L_KNEE_OFFSET, "'nan'"),
    (replace_line(L_DATA + 1, "1 2 3 4 abc 6 7 8 9"), L_DATA + 1, "value 5: expected a number"),
    (replace_line(L_DATA + 1, "1 2 3 4 1_0 6 7 8 9"), L_DATA + 1, "'1_0'"),
    (replace_line(L_DATA + 1, "1 2 3 4 5 6 7 8 1.2.3"), L_DATA + 1, "'1.2.3'"),
    (replace_line(L_DATA + 2, "1 2 3 NaN 5 6 7 8 9"), L_DATA + 2, "'NaN'"),
    (replace_line(L_DATA, "1 2 3 4 inf 6 7 8 9"), L_DATA, "'inf'"),
    (replace_line(L_DATA, "1 2 3 4 1e999 6 7 8 9"), L_DATA, "finite"),
    (replace_line(L_FRAMES, "Frames: 999999999999"), L_FRAMES, "says 999999999999 but only 3"),
    (replace_line(L_FRAMES, "Frames: 2"), L_DATA + 2, "beyond Frames: 2"),
    (replace_line(L_FRAMES, "Frames: -3"), L_FRAMES, "whole number"),
    (replace_line(L_FRAMES, "Frame: 3"), L_FRAMES, "expected 'Frames:"),
    (replace_line(L_TIME, "Frame Time: 0"), L_TIME, "positive"),
    (replace_line(L_TIME, "Frame Time: fast"), L_TIME, "expected a number"),
    (replace_line(L_MOTION, "MOTIONS"), L_MOTION, "expected ROOT or MOTION, found 'MOTIONS'"),
    (replace_line(14, ""), L_MOTION, "unbalanced braces"),
    (replace_line(14, "\t}\n\t}"), 16, "'}' without a matching '{'"),
    (replace_line(L_KNEE_OPEN, ""), L_KNEE_OFFSET, "expected '{'"),
    (replace_line(2, "ROOT"), 2, "joint name"),
    (replace_line(6, "\tJOINT hip"), 6, "used twice"),
    (replace_line(6, "\tBONE knee"), 6, "found 'BONE'"),
    (replace_line(4, "\tCHANNELS 0"), 5, "second CHANNELS"),
    (replace_line(10, "\t\tEnd Sight"), 10, "End Site"),
    (replace_line(1, "HIERARCH"), 1, "expected HIERARCHY"),
    ("", 1, "expected HIERARCHY"),
    (GOOD.replace("6 Xposition Yposition Zposition Zrotation Yrotation Xrotation", "0")
     .replace("3 Zrotation Xrotation Yrotation", "0"), 15, "no channels"),
]


@pytest.mark.parametrize("text, line, words", MALFORMED)
def test_malformed_input_names_the_line(text, line, words):
    with pytest.raises(BvhError) as info:
        parse_bvh_text(text, path="bad.bvh")
    assert info.value.line == line, str(info.value)
    assert words in info.value.message
    assert str(info.value).startswith(f"bad.bvh:line {line}: ")


def test_line_numbers_count_crlf_and_cr_as_one_break():
    text = replace_line(L_DATA + 1, "1 2 3 4 abc 6 7 8 9")
    lines = text.split("\n")
    breaks = ["\r\n", "\n", "\r"] * len(lines)
    mixed = "".join(line + brk for line, brk in zip(lines, breaks))
    with pytest.raises(BvhError) as info:
        parse_bvh_text(mixed)
    assert info.value.line == L_DATA + 1


def test_zero_frames_is_legal():
    text = GOOD[:GOOD.index("1 2 3 -0.0000")].replace("Frames:\t3", "Frames: 0")
    motion = parse_bvh_text(text)
    assert motion.values.shape == (0, 9)
    assert_same_motion(parse_bvh_text(format_bvh(motion)), motion, 6)


def test_read_bvh_names_the_file(tmp_path):
    path = tmp_path / "broken.bvh"
    path.write_text(replace_line(L_DATA + 1, "1 2 3 4 abc 6 7 8 9"))
    with pytest.raises(BvhError) as info:
        read_bvh(path)
    assert str(info.value).startswith(f"{path}:line {L_DATA + 1}: ")
    with pytest.raises(BvhError) as info:
        read_bvh(str(path), path_for_errors="shown.bvh")
    assert info.value.path == "shown.bvh"
    assert read_bvh(GOOD).num_frames == 3  # text is accepted too


@settings(max_examples=150, deadline=None)
@given(st.data())
@example(None)
def test_damaged_text_gives_bvh_error_or_motion(data):
    """Whatever is cut, changed or inserted, the reader answers with a Motion
    or a BvhError, never another exception."""
    text = GOOD
    if data is not None:
        for _ in range(data.draw(st.integers(1, 3))):
            start = data.draw(st.integers(0, len(text)))
            stop = data.draw(st.integers(start, min(len(text), start + 12)))
            junk = data.draw(st.text(alphabet="{} \t\n\r.-+eE0123456789xnaJOINTEnd", max_size=6))
            text = text[:start] + junk + text[stop:]
    try:
        motion = parse_bvh_text(text)
    except BvhError as exc:
        assert exc.line is None or exc.line >= 1
    else:
        assert np.isfinite(motion.values).all() and motion.frame_rate > 0
