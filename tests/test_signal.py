"""Angle unwrapping, wrapping and frame-rate conversion."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from mbmc.errors import ParameterError
from mbmc.motion import Joint, Motion, Skeleton
from mbmc.motion.signal import resample, resampled_frame_count, unwrap_angles, wrap_to_180

angles = st.floats(-2000, 2000, allow_nan=False)


def two_dof_motion(values, rate):
    """Root with one translation and one rotation channel."""
    skeleton = Skeleton([Joint("root", -1, (0, 0, 0), ["Xposition", "Zrotation"])])
    return Motion(skeleton, rate, values)


def assert_whole_turns_apart(a, b):
    turns = (np.asarray(a) - np.asarray(b)) / 360.0
    np.testing.assert_allclose(turns, np.round(turns), atol=1e-9)


# --- wrapping and unwrapping ---------------------------------------------


def test_wrap_to_180_range_and_congruence():
    values = np.array([-540.0, -180.0, -179.5, 0.0, 179.5, 180.0, 190.0, 720.0])
    wrapped = wrap_to_180(values)
    assert wrapped.tolist() == [-180.0, -180.0, -179.5, 0.0, 179.5, -180.0, -170.0, 0.0]


def test_unwrapping_a_sawtooth_gives_a_line():
    ramp = np.linspace(0.0, 2000.0, 401)[:, None]
    sawtooth = wrap_to_180(ramp)
    assert np.abs(np.diff(sawtooth[:, 0])).max() > 300  # it really wraps
    np.testing.assert_allclose(unwrap_angles(sawtooth, [True]), ramp, atol=1e-9)
    falling = wrap_to_180(-ramp)
    np.testing.assert_allclose(unwrap_angles(falling, [True]), -ramp, atol=1e-9)


def test_translations_are_left_untouched():
    table = np.array([[0.0, 170.0], [300.0, -170.0], [-300.0, 175.0]])
    out = unwrap_angles(table, [False, True])
    assert out[:, 0].tolist() == table[:, 0].tolist()
    assert out[:, 1].tolist() == [170.0, 190.0, 175.0]


def test_a_step_of_exactly_180_is_kept():
    table = np.array([[0.0], [180.0], [0.0], [-180.0]])
    assert unwrap_angles(table, [True]).tolist() == table.tolist()


@settings(max_examples=100, deadline=None)
@given(arrays(np.float64, st.tuples(st.integers(0, 30), st.integers(1, 4)), elements=angles),
       st.lists(st.booleans(), min_size=4, max_size=4))
@example(np.array([[0.0], [540.0]]), [True] * 4)
def test_unwrap_is_idempotent_and_moves_only_by_whole_turns(values, flags):
    mask = np.array(flags[:values.shape[1]])
    once = unwrap_angles(values, mask)
    assert_whole_turns_apart(once, values)
    assert (once[:, ~mask] == values[:, ~mask]).all()
    if len(values):
        assert (once[0] == values[0]).all()
        steps = np.abs(np.diff(once[:, mask], axis=0))
        assert (steps <= 180.0 + 1e-9).all()
    np.testing.assert_array_equal(unwrap_angles(once, mask), once)


def test_unwrap_rejects_mismatched_flags():
    with pytest.raises(ParameterError):
        unwrap_angles(np.zeros((3, 2)), [True])
    with pytest.raises(ParameterError):
        unwrap_angles(np.zeros(3), [True])
    with pytest.raises(ParameterError):
        unwrap_angles([["a"]], [True])


# --- resampling -----------------------------------------------------------


def sinusoids(rate, seconds=10.0, hz=1.5):
    t = np.arange(int(seconds * rate)) / rate
    position = 30.0 * np.sin(2 * np.pi * hz * t + 0.3)
    rotation = 170.0 + 40.0 * np.sin(2 * np.pi * hz * t)  # crosses +180
    return t, position, rotation


@pytest.mark.parametrize("new_rate, tolerance", [(30.0, 0.02), (24.0, 0.02), (50.0, 0.02),
                                                 (240.0, 0.01)])
def test_resampled_sinusoid_matches_the_analytic_signal(new_rate, tolerance):
    _, position, rotation = sinusoids(120.0)
    motion = two_dof_motion(np.stack([position, wrap_to_180(rotation)], axis=1), 120.0)
    out = resample(motion, new_rate)
    assert out.frame_rate == new_rate
    assert out.num_frames == math.floor((motion.num_frames - 1) * new_rate / 120.0) + 1
    t = np.arange(out.num_frames) / new_rate
    expected_position = 30.0 * np.sin(2 * np.pi * 1.5 * t + 0.3)
    expected_rotation = 170.0 + 40.0 * np.sin(2 * np.pi * 1.5 * t)
    assert np.abs(out.values[:, 0] - expected_position).max() < tolerance
    assert np.abs(wrap_to_180(out.values[:, 1] - expected_rotation)).max() < tolerance
    # Rotations stay in the clip's own range (re-wrapped), not unwrapped past it.
    assert np.abs(out.values[:, 1]).max() <= 181.0


def test_integer_ratio_keeps_the_first_frame_and_the_frame_grid():
    _, position, _ = sinusoids(120.0, seconds=2.0)
    out = resample(two_dof_motion(np.stack([position, position], 1), 120.0), 30.0)
    assert out.num_frames == (240 - 1) // 4 + 1
    # A 1.5 Hz signal passes the 15 Hz low-pass unchanged, so decimation
    # returns (almost) the input frames 0, 4, 8, ...
    np.testing.assert_allclose(out.values[:, 0], position[::4], atol=0.02)


def test_identity_resample_returns_the_same_values():
    _, position, rotation = sinusoids(120.0, seconds=1.0)
    values = np.stack([position, wrap_to_180(rotation)], axis=1)
    motion = two_dof_motion(values, 120.0)
    out = resample(motion, 120.0)
    assert out is not motion and out.values is not motion.values
    np.testing.assert_array_equal(out.values, values)


def test_constant_channels_stay_exactly_constant():
    values = np.tile([[0.1, -33.3]], (500, 1))
    out = resample(two_dof_motion(values, 120.0), 30.0)
    assert (out.values == values[0]).all()


def test_resample_is_deterministic():
    rng = np.random.default_rng(7)
    motion = two_dof_motion(rng.normal(size=(333, 2)) * 50, 120.0)
    first, second = resample(motion, 50.0), resample(motion, 50.0)
    assert first.values.tobytes() == second.values.tobytes()


def test_linear_motion_is_kept_to_the_ends():
    # Point reflection at the ends keeps a trend such as root travel intact.
    ramp = np.linspace(0.0, 300.0, 600)
    out = resample(two_dof_motion(np.stack([ramp, ramp * 0], 1), 120.0), 25.0)
    expected = np.arange(out.num_frames) * (120.0 / 25.0) * (300.0 / 599)
    np.testing.assert_allclose(out.values[:, 0], expected, atol=1e-6)


@settings(max_examples=80, deadline=None)
@given(st.integers(1, 400), st.sampled_from([24.0, 25.0, 29.97, 30.0, 50.0, 60.0, 100.0, 120.0]),
       st.sampled_from([24.0, 25.0, 30.0, 60.0, 120.0, 240.0]))
@example(8, 120.0, 30.0)
@example(1, 120.0, 30.0)
def test_output_frame_count(frames, old_rate, new_rate):
    motion = two_dof_motion(np.zeros((frames, 2)), old_rate)
    expected = math.floor((frames - 1) * new_rate / old_rate + 1e-9) + 1
    assert resample(motion, new_rate).num_frames == expected
    assert resampled_frame_count(frames, old_rate, new_rate) == expected


def test_empty_clip_resamples_to_empty():
    assert resample(two_dof_motion(np.zeros((0, 2)), 120.0), 30.0).num_frames == 0


@pytest.mark.parametrize("rate", [0, -30, float("nan"), float("inf"), "fast"])
def test_bad_frame_rate_is_refused(rate):
    with pytest.raises(ParameterError):
        resample(two_dof_motion(np.zeros((4, 2)), 120.0), rate)


def test_real_clip_root_angles_unwrap(real_clips):
    read_bvh = pytest.importorskip("mbmc.io.bvh").read_bvh
    for path in real_clips:
        motion = read_bvh(path)
        mask = motion.skeleton.dof_is_rotation
        unwrapped = unwrap_angles(motion.values, mask)
        assert_whole_turns_apart(unwrapped, motion.values)
        assert np.abs(np.diff(unwrapped[:, mask], axis=0)).max(initial=0) <= 180.0


def test_continuous_euler_keeps_the_pose_and_removes_flips():
    # A joint switching to the equivalent solution (a+180, 180-b, c+180) mid-clip
    # is switched back; forward kinematics is unchanged.
    from mbmc.motion.euler import continuous_euler
    from mbmc.motion.fk import forward_kinematics
    from mbmc.motion.skeleton import Joint, Skeleton
    sk = Skeleton([Joint("root", -1, (0, 0, 0), ["Zrotation", "Xrotation", "Yrotation"]),
                   Joint("tip", 0, (0, 10, 3), [])])
    t = np.linspace(0, 1, 20)
    values = np.stack([30 * t, 20 * t + 10, -40 * t], axis=1)
    flipped = values.copy()
    flipped[10:] = np.stack([values[10:, 0] + 180, 180 - values[10:, 1], values[10:, 2] + 180], axis=1)
    fixed = continuous_euler(sk, flipped)
    assert np.allclose(forward_kinematics(sk, fixed), forward_kinematics(sk, flipped))
    assert np.allclose(((fixed - values) + 180) % 360 - 180, 0)


def _continuous_euler_frame_by_frame(skeleton, values):
    """The definition of continuous_euler, one frame after another (the
    vectorised pass must give exactly these floats)."""
    from mbmc.motion.euler import _wrapped, euler_triples
    out = np.array(values, dtype=np.float64, copy=True)
    for i, j, k in euler_triples(skeleton):
        a, b, c = out[:, i].copy(), out[:, j].copy(), out[:, k].copy()
        alt = (a + 180.0, 180.0 - b, c + 180.0)
        if abs(_wrapped(np.float64(b[0]))) > 90.0:
            out[0, i], out[0, j], out[0, k] = alt[0][0], alt[1][0], alt[2][0]
        prev = (out[0, i], out[0, j], out[0, k])
        for n in range(1, out.shape[0]):
            same = (a[n], b[n], c[n])
            other = (alt[0][n], alt[1][n], alt[2][n])
            cost_same = sum(abs(_wrapped(np.float64(x - p))) for x, p in zip(same, prev))
            cost_other = sum(abs(_wrapped(np.float64(x - p))) for x, p in zip(other, prev))
            chosen = other if cost_other < cost_same else same
            out[n, i], out[n, j], out[n, k] = chosen
            prev = chosen
    return out


@settings(max_examples=80, deadline=None)
@given(st.integers(1, 40), st.integers(0, 2 ** 32 - 1), st.floats(0.0, 1.0))
def test_continuous_euler_is_the_frame_by_frame_choice(frames, seed, flip_rate):
    # Random walks near gimbal lock (middle angle near 90), with solutions
    # switched at random: every branch of the choice is taken.
    from mbmc.motion.euler import continuous_euler
    from mbmc.motion.skeleton import Joint, Skeleton
    sk = Skeleton([Joint("root", -1, (0, 0, 0), ["Xposition", "Zrotation", "Xrotation", "Yrotation"]),
                   Joint("arm", 0, (0, 10, 3), ["Yrotation", "Zrotation", "Xrotation"]),
                   Joint("tip", 1, (0, 5, 0), ["Zrotation"])])
    rng = np.random.default_rng(seed)
    values = np.cumsum(rng.normal(scale=20.0, size=(frames, sk.num_dofs)), axis=0)
    values[:, 2] = 90 + rng.normal(scale=5.0, size=frames)
    flips = rng.random(frames) < flip_rate
    for i, j, k in ((1, 2, 3), (4, 5, 6)):
        values[flips, i] += 180
        values[flips, j] = 180 - values[flips, j]
        values[flips, k] -= 180
    assert np.array_equal(continuous_euler(sk, values), _continuous_euler_frame_by_frame(sk, values))
