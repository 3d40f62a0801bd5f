"""Forward kinematics: hand-computed chains, an independent per-frame
reference, and bone-length preservation."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mbmc.errors import ParameterError
from mbmc.motion import Joint, Skeleton
from mbmc.motion.fk import forward_kinematics, point_parents

ROT = {"X": "Xrotation", "Y": "Yrotation", "Z": "Zrotation"}


def chain(root_channels, child_offset=(1.0, 0.0, 0.0), *, root_offset=(0.0, 0.0, 0.0),
          end_site=None) -> Skeleton:
    return Skeleton([
        Joint("root", -1, root_offset, list(root_channels)),
        Joint("child", 0, child_offset, [], end_site=end_site),
    ])


def child_position(skeleton, frame):
    return forward_kinematics(skeleton, np.array([frame], dtype=float))[0, 1]


# --- hand-computed positions ----------------------------------------------


@pytest.mark.parametrize("axis, offset, expected", [
    ("Z", (1, 0, 0), (0, 1, 0)),   # Rz(90) turns x towards y
    ("X", (0, 1, 0), (0, 0, 1)),   # Rx(90) turns y towards z
    ("Y", (0, 0, 1), (1, 0, 0)),   # Ry(90) turns z towards x
    ("Y", (1, 0, 0), (0, 0, -1)),
])
def test_ninety_degrees_about_each_axis(axis, offset, expected):
    skeleton = chain([ROT[axis]], child_offset=offset)
    np.testing.assert_allclose(child_position(skeleton, [90.0]), expected, atol=1e-12)


def test_rotation_order_follows_channel_order():
    # Z = X = Y = 90 degrees on the root, child one unit along x.
    # ZXY: Rz Rx Ry (1,0,0): Ry -> (0,0,-1), Rx -> (0,1,0), Rz -> (-1,0,0).
    # ZYX: Rz Ry Rx (1,0,0): Rx -> (1,0,0), Ry -> (0,0,-1), Rz -> (0,0,-1).
    zxy = chain(["Zrotation", "Xrotation", "Yrotation"])
    zyx = chain(["Zrotation", "Yrotation", "Xrotation"])
    np.testing.assert_allclose(child_position(zxy, [90, 90, 90]), (-1, 0, 0), atol=1e-12)
    np.testing.assert_allclose(child_position(zyx, [90, 90, 90]), (0, 0, -1), atol=1e-12)


def test_rotations_accumulate_down_the_chain():
    skeleton = Skeleton([
        Joint("a", -1, (0, 0, 0), ["Zrotation"]),
        Joint("b", 0, (1, 0, 0), ["Zrotation"]),
        Joint("c", 1, (1, 0, 0), []),
    ])
    out = forward_kinematics(skeleton, np.array([[90.0, 90.0]]))[0]
    np.testing.assert_allclose(out, [(0, 0, 0), (0, 1, 0), (-1, 1, 0)], atol=1e-12)


def test_position_channels_replace_the_offset_in_channel_order():
    skeleton = chain(["Zposition", "Xposition", "Yposition", "Zrotation"], root_offset=(5, 6, 7))
    out = forward_kinematics(skeleton, np.array([[3.0, 1.0, 2.0, 90.0]]))[0]
    np.testing.assert_allclose(out, [(1, 2, 3), (1, 3, 3)], atol=1e-12)


def test_position_channels_added_to_the_offset_on_request():
    skeleton = chain(["Zposition", "Xposition", "Yposition", "Zrotation"], root_offset=(5, 6, 7))
    out = forward_kinematics(skeleton, np.array([[3.0, 1.0, 2.0, 90.0]]), positions="add")[0]
    np.testing.assert_allclose(out, [(6, 8, 10), (6, 9, 10)], atol=1e-12)


def test_six_channel_child_joint_is_placed_by_its_position_channels():
    # As in the Bandai Namco clips: every joint has 6 channels.
    six = ["Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation", "Yrotation"]
    skeleton = Skeleton([Joint("root", -1, (0, 0, 0), six), Joint("hips", 0, (9, 9, 9), six)])
    frame = [10, 0, 0, 90, 0, 0] + [0, 2, 0, 0, 0, 0]
    out = forward_kinematics(skeleton, np.array([frame], dtype=float))[0]
    # hips sits at root + Rz(90) (0, 2, 0) = (10, 0, 0) + (-2, 0, 0).
    np.testing.assert_allclose(out, [(10, 0, 0), (8, 0, 0)], atol=1e-12)


def test_end_sites_are_appended_after_the_joints():
    skeleton = chain(["Zrotation"], end_site=(0, 2, 0))
    out = forward_kinematics(skeleton, np.array([[90.0], [0.0]]), include_end_sites=True)
    assert out.shape == (2, 3, 3)
    np.testing.assert_allclose(out[0, 2], (-2, 1, 0), atol=1e-12)
    np.testing.assert_allclose(out[1, 2], (1, 2, 0), atol=1e-12)
    assert point_parents(skeleton, include_end_sites=True).tolist() == [-1, 0, 1]
    assert forward_kinematics(skeleton, np.zeros((2, 1))).shape == (2, 2, 3)


def test_zero_frames_give_an_empty_result():
    assert forward_kinematics(chain(["Zrotation"]), np.zeros((0, 1))).shape == (0, 2, 3)


@pytest.mark.parametrize("values", [np.zeros((3, 2)), np.zeros(1), [["a"]]])
def test_bad_values_raise_parameter_error(values):
    with pytest.raises(ParameterError):
        forward_kinematics(chain(["Zrotation"]), values)


def test_unknown_position_mode_is_refused():
    with pytest.raises(ParameterError):
        forward_kinematics(chain(["Zrotation"]), np.zeros((1, 1)), positions="absolute")


# --- random skeletons -------------------------------------------------------


@st.composite
def skeletons(draw, max_joints=7):
    """Random trees: each joint picks an earlier parent, a rotation order
    (0-3 axes, any order) and sometimes position channels."""
    count = draw(st.integers(1, max_joints))
    offsets = st.tuples(*[st.floats(-50, 50, allow_nan=False)] * 3)
    joints = []
    for i in range(count):
        parent = draw(st.integers(0, i - 1)) if i else -1
        axes = draw(st.permutations("XYZ"))[:draw(st.integers(0, 3))]
        channels = [ROT[a] for a in axes]
        if draw(st.booleans()) and draw(st.booleans()):
            channels = [f"{a}position" for a in draw(st.permutations("XYZ"))] + channels
        end_site = draw(st.one_of(st.none(), offsets))
        joints.append(Joint(f"j{i}", parent, draw(offsets), channels, end_site=end_site))
    return Skeleton(joints)


def frames_for(draw, skeleton, max_frames=4):
    frames = draw(st.integers(1, max_frames))
    dofs = skeleton.num_dofs
    flat = draw(st.lists(st.floats(-720, 720, allow_nan=False), min_size=frames * dofs,
                         max_size=frames * dofs))
    return np.array(flat, dtype=float).reshape(frames, dofs)


def axis_matrix(axis, degrees):
    """A textbook rotation matrix, written out independently of fk.py."""
    c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
    return {"X": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]),
            "Y": np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
            "Z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])}[axis]


def reference_fk(skeleton, values):
    """Per-frame 4x4 homogeneous transforms (slow, obviously right)."""
    out = np.zeros((values.shape[0], skeleton.num_joints, 3))
    for f, frame in enumerate(values):
        world, k = [], 0
        for joint in skeleton.joints:
            local = np.eye(4)
            local[:3, 3] = joint.offset
            rotation = np.eye(3)
            for channel in joint.channels:
                if channel.endswith("position"):
                    local[:3, 3]["XYZ".index(channel[0])] = frame[k]
                else:
                    rotation = rotation @ axis_matrix(channel[0], frame[k])
                k += 1
            local[:3, :3] = rotation
            transform = local if joint.parent < 0 else world[joint.parent] @ local
            world.append(transform)
            out[f, len(world) - 1] = transform[:3, 3]
    return out


@settings(max_examples=60, deadline=None)
@given(st.data())
def test_matches_a_per_frame_reference(data):
    skeleton = data.draw(skeletons())
    values = frames_for(data.draw, skeleton)
    expected = reference_fk(skeleton, values)
    np.testing.assert_allclose(forward_kinematics(skeleton, values), expected, atol=1e-9)


@settings(max_examples=60, deadline=None)
@given(st.data())
def test_bone_lengths_are_preserved(data):
    skeleton = data.draw(skeletons())
    values = frames_for(data.draw, skeleton)
    points = forward_kinematics(skeleton, values, include_end_sites=True)
    parents = point_parents(skeleton, include_end_sites=True)
    lengths = [np.linalg.norm(j.offset) for j in skeleton.joints]
    lengths += [np.linalg.norm(j.end_site) for j in skeleton.joints if j.end_site is not None]
    for point, parent in enumerate(parents):
        has_positions = point < skeleton.num_joints and any(
            c.endswith("position") for c in skeleton.joints[point].channels)
        if parent < 0 or has_positions:
            continue
        bone = np.linalg.norm(points[:, point] - points[:, parent], axis=1)
        np.testing.assert_allclose(bone, lengths[point], rtol=1e-12, atol=1e-9)


def local_translation_lengths(joint, columns):
    """|translation| per frame: the OFFSET with position channels replacing it."""
    translation = np.tile(np.asarray(joint.offset, dtype=float), (columns.shape[0], 1))
    for k, channel in enumerate(joint.channels):
        if channel.endswith("position"):
            translation[:, "XYZ".index(channel[0])] = columns[:, k]
    return np.linalg.norm(translation, axis=1)


def test_real_clips_keep_their_bone_lengths(real_clips):
    read_bvh = pytest.importorskip("mbmc.io.bvh").read_bvh
    for path in real_clips:
        motion = read_bvh(path)
        skeleton, values = motion.skeleton, motion.values[:50]
        points = forward_kinematics(skeleton, values)
        first = 0
        for index, joint in enumerate(skeleton.joints):
            columns = values[:, first:first + len(joint.channels)]
            first += len(joint.channels)
            if joint.parent < 0:
                continue
            bone = np.linalg.norm(points[:, index] - points[:, joint.parent], axis=1)
            np.testing.assert_allclose(bone, local_translation_lengths(joint, columns),
                                       rtol=1e-9, atol=1e-9, err_msg=f"{path.name}: {joint.name}")
