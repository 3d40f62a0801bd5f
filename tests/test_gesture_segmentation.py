"""Gesture level segmentation (seed 8.2.2) and its least-squares derivative."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from mbmc.encoder.derivatives import derivative_weights, least_squares_derivative
from mbmc.encoder.gesture_segmentation import (GestureSegmentationParams, gesture_segment,
                                               lowpass_kernel, normalise_segment, smoothed_speed,
                                               speed_and_acceleration, threshold)
from mbmc.errors import ParameterError

from conftest import mocap_clips

SETTINGS = settings(max_examples=60, deadline=None)

PINNED_WALK_BOUNDARIES = [0, 15, 23, 28, 33, 37, 45, 49, 58, 69, 74, 88, 100, 109, 120, 125, 131,
                          137, 144, 148, 154, 166, 170, 179, 190, 196, 208, 213, 217, 230, 240,
                          246, 251, 257, 267, 273, 282, 290, 299]


# --------------------------------------------------------------------------- signals


def raised_cosine_strokes(durations, targets):
    """Piecewise motion: from each target to the next along (1 - cos(pi t)) / 2.

    The speed is zero exactly at the stroke boundaries, which are returned too.
    """
    pieces, start = [], targets[0]
    for duration, target in zip(durations, targets[1:]):
        t = np.arange(duration) / duration
        w = (1.0 - np.cos(np.pi * t)) / 2.0
        pieces.append(start + w[:, None] * (target - start))
        start = target
    pieces.append(start[None, :])
    return np.concatenate(pieces), np.concatenate(([0], np.cumsum(durations)))


def signal_from_seed(seed: int, kind: str, frames: int, dofs: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    if kind == "walk":
        return np.cumsum(rng.normal(size=(frames, dofs)), axis=0)
    if kind == "noise":
        return rng.normal(size=(frames, dofs))
    if kind == "hold":          # long stationary stretches between moves, plus jitter
        values = np.repeat(rng.normal(0, 30, size=(frames // 50 + 1, dofs)), 50, axis=0)[:frames]
        return values + rng.normal(0, 1e-3, size=values.shape)
    if kind == "constant":
        return np.full((frames, dofs), rng.normal())
    durations = rng.integers(5, 40, size=frames // 5 + 1)
    targets = rng.normal(0, 20, size=(durations.size + 1, dofs))
    return raised_cosine_strokes(durations, targets)[0][:frames]


params_strategy = st.builds(
    lambda min_length, extra, cap_extra, beta, step, levels, rule: GestureSegmentationParams(
        min_length=min_length, max_length=min_length + extra,
        absolute_max_length=max(min_length + extra + cap_extra, 2 * min_length - 1),
        beta=beta, beta_step=step, beta_max=beta + levels * step, candidates_per_window=rule),
    st.integers(1, 12), st.integers(0, 40), st.integers(0, 40),
    st.floats(0.3, 2.0), st.floats(0.05, 0.5), st.integers(0, 10),
    st.sampled_from(["lowest", "all"]))


def check_invariants(boundaries: np.ndarray, frames: int, p: GestureSegmentationParams) -> None:
    """The guarantees stated in the gesture_segmentation module docstring."""
    assert boundaries.dtype == np.int64
    assert boundaries[0] == 0 and boundaries[-1] == frames - 1
    lengths = np.diff(boundaries)
    if frames == 1:
        assert boundaries.tolist() == [0]
        return
    assert np.all(lengths >= 1)
    assert np.all(lengths <= p.absolute_max_length)
    if frames - 1 < p.min_length:       # the only exception to min_length
        assert boundaries.tolist() == [0, frames - 1]
    else:
        assert np.all(lengths >= p.min_length)


# --------------------------------------------------------------------------- derivative


def test_seven_point_cubic_weights_are_savitzky_golay():
    # Classical 7-point cubic first-derivative filter: (22, -67, -58, 0, 58, 67, -22) / 252.
    expected = np.array([22, -67, -58, 0, 58, 67, -22]) / 252.0
    assert np.allclose(derivative_weights(7, 3)[3], expected, atol=1e-12)


@SETTINGS
@given(coefficients=st.lists(st.floats(-10, 10), min_size=4, max_size=4),
       frames=st.integers(4, 80), origin=st.floats(-20, 20), scale=st.floats(0.05, 1.0),
       window=st.sampled_from([5, 7, 9, 25]))
@example(coefficients=[1.0, -2.0, 0.5, 0.25], frames=4, origin=0.0, scale=1.0, window=7)
def test_derivative_is_exact_for_cubics(coefficients, frames, origin, scale, window):
    """Every estimate, centred or at the ends, is exact for a cubic."""
    a0, a1, a2, a3 = coefficients
    x = origin + scale * np.arange(frames)          # the cubic in units of x; one frame = scale
    y = a0 + a1 * x + a2 * x**2 + a3 * x**3
    dy_dframe = scale * (a1 + 2 * a2 * x + 3 * a3 * x**2)
    size = 1.0 + sum(abs(c) for c in coefficients) * (1.0 + np.abs(x).max()) ** 3
    got = least_squares_derivative(y, window)
    assert np.allclose(got, dy_dframe, rtol=0, atol=1e-9 * size)


def test_derivative_of_several_columns_matches_column_by_column():
    values = np.cumsum(np.random.default_rng(3).normal(size=(40, 3)), axis=0)
    together = least_squares_derivative(values)
    for j in range(3):
        assert np.allclose(together[:, j], least_squares_derivative(values[:, j]))


def test_derivative_of_tiny_signals():
    assert least_squares_derivative(np.array([5.0])).tolist() == [0.0]
    assert np.allclose(least_squares_derivative(np.array([1.0, 3.0])), [2.0, 2.0])
    with pytest.raises(ParameterError):
        least_squares_derivative(np.zeros(0))
    with pytest.raises(ParameterError):
        least_squares_derivative(np.zeros(10), window=6)


# --------------------------------------------------------------------------- speed, threshold


def test_speed_is_norm_of_dof_derivatives_and_alpha_its_derivative():
    values = signal_from_seed(7, "walk", 90, 4)
    omega, alpha = speed_and_acceleration(values)
    theta_dot = least_squares_derivative(values)
    assert np.allclose(omega, np.linalg.norm(theta_dot, axis=1))
    assert np.allclose(alpha, least_squares_derivative(omega))
    assert np.all(omega >= 0)


@pytest.mark.parametrize("shape", ["hann", "box"])
def test_threshold_of_constant_speed_is_beta_times_it_from_frame_zero(shape):
    p = GestureSegmentationParams(filter_shape=shape, beta=1.7)
    assert np.allclose(threshold(np.full(50, 2.0), p), 3.4)


@pytest.mark.parametrize("length", [1, 2, 15, 60])
def test_hann_taps_match_numpy_and_sum_to_one(length):
    reference = np.hanning(length + 2)[1:-1]
    reference = reference / reference.sum()
    h = lowpass_kernel(length, "hann")
    assert np.allclose(h, reference, rtol=0, atol=1e-15)
    assert h.sum() == pytest.approx(1.0, abs=1e-15)


def test_box_threshold_is_a_causal_moving_average():
    omega = np.random.default_rng(1).random(60)
    p = GestureSegmentationParams(filter_shape="box", filter_length=5, beta=2.0)
    zeta = threshold(omega, p)
    for n in range(4, 60):
        assert zeta[n] == pytest.approx(2.0 * omega[n - 4:n + 1].mean())
    assert zeta[0] == pytest.approx(2.0 * omega[0])   # head: average of what exists
    assert np.allclose(smoothed_speed(omega, p) * 2.0, zeta)


# --------------------------------------------------------------------------- segmentation


@SETTINGS
@given(seed=st.integers(0, 2**32 - 1),
       kind=st.sampled_from(["walk", "noise", "hold", "constant", "strokes"]),
       frames=st.integers(1, 400), dofs=st.integers(1, 6), p=params_strategy)
@example(seed=0, kind="constant", frames=200, dofs=2, p=GestureSegmentationParams())
@example(seed=0, kind="walk", frames=3, dofs=1, p=GestureSegmentationParams())
@example(seed=0, kind="noise", frames=5, dofs=1, p=GestureSegmentationParams())
def test_segmentation_invariants(seed, kind, frames, dofs, p):
    values = signal_from_seed(seed, kind, frames, dofs)
    boundaries = gesture_segment(values, p)
    check_invariants(boundaries, frames, p)
    assert np.array_equal(boundaries, gesture_segment(values.copy(), p))   # deterministic


@SETTINGS
@given(values=hnp.arrays(np.float64, st.tuples(st.integers(1, 60), st.integers(1, 3)),
                         elements=st.floats(-1e3, 1e3)))
def test_segmentation_invariants_on_arbitrary_arrays(values):
    p = GestureSegmentationParams()
    check_invariants(gesture_segment(values, p), values.shape[0], p)


def test_long_hold_is_split_evenly_within_the_level_limit():
    values = np.zeros((200, 3))                       # no speed minimum anywhere
    p = GestureSegmentationParams()
    boundaries = gesture_segment(values, p)
    assert boundaries.tolist() == [0, 49, 99, 149, 199]   # ceil(199 / 64) = 4 pieces


@SETTINGS
@given(seed=st.integers(0, 2**32 - 1), strokes=st.integers(2, 25),
       rule=st.sampled_from(["lowest", "all"]))
def test_stroke_boundaries_are_found(seed, strokes, rule):
    """Strokes of 10..28 frames, each moving the group by a clear amount.

    Every detected inner boundary is a stroke boundary (within 2 frames),
    since the speed has no other minima.  With ``"all"`` every stroke
    boundary is found; with ``"lowest"`` one per window of interest, so a
    short, slow stroke after a fast one can be skipped, but the segments
    stay within max_length and most boundaries are found.
    """
    rng = np.random.default_rng(seed)
    durations = rng.integers(10, 29, size=strokes)
    steps = rng.normal(size=(strokes, 3))
    steps *= rng.uniform(10, 30, size=(strokes, 1)) / np.linalg.norm(steps, axis=1, keepdims=True)
    targets = np.concatenate((np.zeros((1, 3)), np.cumsum(steps, axis=0)))
    values, truth = raised_cosine_strokes(durations, targets)
    p = GestureSegmentationParams(candidates_per_window=rule)
    found = gesture_segment(values, p)
    inner_found, inner_truth = found[1:-1], truth[1:-1]
    distance_to_truth = np.abs(inner_found[:, None] - inner_truth[None, :]).min(axis=1, initial=99)
    assert np.all(distance_to_truth <= 2), (found, truth)
    if inner_truth.size:
        recalled = np.abs(inner_truth[:, None] - found[None, :]).min(axis=1) <= 2
        if rule == "all":
            assert recalled.all(), (found, truth)
        else:
            # One boundary per window of interest: at least every other one is found
            # (a fast stroke can hide the minimum before a short, slow one).
            assert recalled.sum() >= inner_truth.size // 2, (found, truth)
    assert np.diff(found).max() <= p.max_length


def test_pinned_boundaries_of_a_fixed_signal():
    """Regression pin: the exact output for one fixed input.  Weights and taps are
    exact rationals / decimals and applied elementwise, so this must hold on
    every machine; a change here changes every encoded stream."""
    values = signal_from_seed(2024, "walk", 300, 5)
    found = gesture_segment(values, GestureSegmentationParams())
    assert found.tolist() == PINNED_WALK_BOUNDARIES


def test_strokes_example_finds_every_boundary():
    durations = [15, 20, 12, 25, 18, 14]
    targets = np.array([[0, 0], [20, 5], [5, 15], [25, 0], [0, -10], [15, 10], [0, 0]], float)
    values, truth = raised_cosine_strokes(durations, targets)
    found = gesture_segment(values)
    assert len(found) == len(truth)
    assert np.abs(found - truth).max() <= 1


def test_group_without_dofs_is_a_hold():
    # A group can be empty on a skeleton (no fingers captured): it never moves.
    assert gesture_segment(np.zeros((100, 0))).tolist() == [0, 49, 99]


def test_bad_input_raises_parameter_error():
    with pytest.raises(ParameterError):
        gesture_segment(np.zeros(10))
    with pytest.raises(ParameterError):
        gesture_segment(np.zeros((0, 3)))
    bad = np.zeros((20, 2))
    bad[7, 1] = np.nan
    with pytest.raises(ParameterError, match="frame 7"):
        gesture_segment(bad)


# --------------------------------------------------------------------------- parameters


@pytest.mark.parametrize("changes", [
    {"window": 6}, {"window": 3}, {"filter_length": 0}, {"filter_shape": "gauss"},
    {"beta": 0.0}, {"beta_step": -0.1}, {"beta_max": 0.5}, {"min_length": 0},
    {"min_length": 40}, {"max_length": 100}, {"min_length": 33, "max_length": 40},
    {"candidates_per_window": "some"}, {"beta": float("nan")}, {"min_length": 4.0},
])
def test_bad_parameters_raise(changes):
    with pytest.raises(ParameterError):
        GestureSegmentationParams(**changes)


def test_beta_levels_count_exact_steps():
    assert GestureSegmentationParams().beta_levels == 21          # 1.0, 1.1, ..., 3.0
    assert GestureSegmentationParams(beta=2.0, beta_max=2.0).beta_levels == 1


def test_for_frame_rate_keeps_durations():
    p = GestureSegmentationParams()
    assert p.for_frame_rate(30.0) == p
    q = p.for_frame_rate(60.0)
    assert (q.window, q.filter_length, q.min_length, q.max_length) == (13, 30, 8, 60)
    r = p.for_frame_rate(120.0)
    assert (r.window, r.filter_length, r.min_length, r.max_length) == (25, 60, 16, 64)
    assert r.absolute_max_length == 64 and r.beta == p.beta
    s = p.for_frame_rate(10.0)
    assert s.window == 5 and s.min_length >= 1
    with pytest.raises(ParameterError):
        p.for_frame_rate(0.0)


# --------------------------------------------------------------------------- time warp


@SETTINGS
@given(segment=hnp.arrays(np.float64, st.tuples(st.integers(1, 70), st.integers(1, 4)),
                          elements=st.floats(-1e4, 1e4)),
       length=st.integers(2, 64))
def test_normalise_segment_keeps_end_points(segment, length):
    warped = normalise_segment(segment, length)
    assert warped.shape == (length, segment.shape[1])
    assert np.array_equal(warped[0], segment[0])
    assert np.allclose(warped[-1], segment[-1])
    assert np.all(warped <= segment.max(axis=0) + 1e-9)
    assert np.all(warped >= segment.min(axis=0) - 1e-9)


def test_normalise_segment_is_linear_interpolation():
    line = np.arange(11.0)[:, None] * np.array([[1.0, -2.0]])   # n = 10
    warped = normalise_segment(line, 30)
    assert np.allclose(warped[:, 0], np.linspace(0, 10, 30))
    assert np.allclose(warped[:, 1], np.linspace(0, -20, 30))
    assert np.array_equal(normalise_segment(line[:1], 4), np.repeat(line[:1], 4, axis=0))
    same = np.random.default_rng(0).random((30, 2))
    assert np.allclose(normalise_segment(same, 30), same)
    with pytest.raises(ParameterError):
        normalise_segment(line, 1)
    with pytest.raises(ParameterError):
        normalise_segment(np.zeros(5), 30)


# --------------------------------------------------------------------------- real capture


@pytest.mark.parametrize("clip", [c for c in mocap_clips()
                                  if c.stem in ("bandai_wave_right_hand_normal", "cmu_60_04_salsa")]
                         or [pytest.param(None, marks=pytest.mark.skip("real clips absent"))])
def test_real_clip_segments_satisfy_the_invariants(clip):
    from mbmc.io.bvh import read_bvh

    motion = read_bvh(clip)
    rotation = motion.skeleton.dof_is_rotation
    values = np.rad2deg(np.unwrap(np.deg2rad(motion.values[:, rotation]), axis=0))
    moving = values[:, values.std(axis=0) > 1.0]
    p = GestureSegmentationParams().for_frame_rate(motion.frame_rate)
    boundaries = gesture_segment(moving, p)
    check_invariants(boundaries, motion.num_frames, p)
    seconds_per_segment = motion.duration / (len(boundaries) - 1)
    assert 0.1 < seconds_per_segment < 1.0
