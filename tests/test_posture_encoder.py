"""Posture segmentation (8.2.1), posture table (8.4.1) and posture VQ (8.4.3).

The fast greedy pass and the VQ search are checked against naive loops
written here from the seed's description; both must agree bit for bit.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from mbmc.encoder.posture_segmentation import DEFAULT_MAX_LAG, path_length, posture_segment
from mbmc.encoder.posture_table import (build_posture_table, select_postures,
                                        select_postures_fitted)
from mbmc.encoder.vq import greedy_spread, nearest_entries, nearest_entries_weighted
from mbmc.errors import ParameterError

SETTINGS = settings(max_examples=60, deadline=None)


# ----------------------------------------------------------------- strategies

def frames_array(min_frames=1, max_frames=120, max_dims=6, elements=None):
    """(frames, dims) float arrays: smooth-ish reals, or small integers that
    make exact ties at distance d likely."""
    shape = st.tuples(st.integers(min_frames, max_frames), st.integers(1, max_dims))
    reals = st.floats(-50, 50, allow_nan=False, allow_infinity=False, width=64)
    ints = st.integers(-3, 3).map(float)
    return shape.flatmap(lambda s: hnp.arrays(np.float64, s, elements=elements or st.one_of(
        reals, ints)))


def grid_array(max_frames=200, max_dims=4):
    """Integer grid points: many exact duplicates and exact-distance ties."""
    shape = st.tuples(st.integers(1, max_frames), st.integers(1, max_dims))
    return shape.flatmap(lambda s: hnp.arrays(np.float64, s, elements=st.integers(0, 3).map(float)))


# --------------------------------------------------------- naive references

def naive_greedy(vectors: np.ndarray, threshold: float) -> np.ndarray:
    """The seed's O(N^2) pass, literally: keep a row when its squared
    distance to every kept row is >= threshold."""
    kept: list[int] = []
    for i in range(vectors.shape[0]):
        if all(((vectors[kept] - vectors[i]) ** 2).sum(axis=1) >= threshold):
            kept.append(i)
    return np.array(kept, dtype=np.int64)


def naive_segment(values: np.ndarray, d: float, max_lag: int) -> list[int]:
    s = [0.0]
    for n in range(1, values.shape[0]):
        s.append(s[-1] + float(np.sqrt(((values[n] - values[n - 1]) ** 2).sum())))
    bounds = [0] + [n for n in range(1, len(s)) if math.floor(s[n] / d) > math.floor(s[n - 1] / d)]
    if bounds[-1] != len(s) - 1:
        bounds.append(len(s) - 1)
    out = [bounds[0]]
    for b in bounds[1:]:
        while b - out[-1] > max_lag:
            out.append(out[-1] + max_lag)
        out.append(b)
    return out


# ------------------------------------------------------- posture segmentation

@SETTINGS
@given(frames_array(max_frames=300), st.floats(0.05, 200), st.integers(1, 80))
@example(np.zeros((1, 1)), 1.0, 1)
@example(np.zeros((2, 3)), 1.0, 1)
def test_segment_boundaries_are_well_formed(values, d, max_lag):
    b = posture_segment(values, d, max_lag=max_lag)
    assert b.dtype == np.int64
    assert b[0] == 0 and b[-1] == values.shape[0] - 1
    assert (np.diff(b) > 0).all()
    assert (np.diff(b) <= max_lag).all()
    assert np.array_equal(b, posture_segment(values.copy(), d, max_lag=max_lag))


@SETTINGS
@given(frames_array(max_frames=200), st.floats(0.05, 200), st.integers(1, 80))
def test_segment_matches_naive_rule(values, d, max_lag):
    assert posture_segment(values, d, max_lag=max_lag).tolist() == naive_segment(values, d, max_lag)


@SETTINGS
@given(frames_array(max_frames=200), st.floats(0.05, 200), st.integers(1, 80))
def test_smaller_distance_gives_more_boundaries(values, d, max_lag):
    coarse = posture_segment(values, d, max_lag=max_lag)
    fine = posture_segment(values, d / 2, max_lag=max_lag)
    assert fine.shape[0] >= coarse.shape[0]
    # Without lag inserts every crossing of a multiple of d is also one of d/2.
    unlimited = values.shape[0]
    assert set(posture_segment(values, d, max_lag=unlimited).tolist()) <= \
        set(posture_segment(values, d / 2, max_lag=unlimited).tolist())


def test_static_group_gets_max_lag_boundaries():
    b = posture_segment(np.full((150, 4), 7.0), 1.0)
    assert b.tolist() == [0, 64, 128, 149]
    assert DEFAULT_MAX_LAG == 64
    assert posture_segment(np.zeros((129, 2)), 1.0).tolist() == [0, 64, 128]


def test_segment_cuts_at_first_frame_at_or_after_crossing():
    values = np.array([[0.0], [0.4], [1.0], [1.5], [3.7], [3.8]])
    # s = 0, 0.4, 1.0, 1.5, 3.7, 3.8: multiples of 1 crossed at frames 2 (s = 1
    # exactly) and 4 (2 and 3 crossed in one jump: one boundary).
    assert path_length(values).tolist() == pytest.approx([0, 0.4, 1.0, 1.5, 3.7, 3.8])
    assert posture_segment(values, 1.0).tolist() == [0, 2, 4, 5]


@pytest.mark.parametrize("values, d, lag", [
    (np.zeros(5), 1.0, 4),
    (np.zeros((0, 3)), 1.0, 4),
    (np.array([[0.0], [np.nan]]), 1.0, 4),
    (np.zeros((5, 2)), 0.0, 4),
    (np.zeros((5, 2)), -1.0, 4),
    (np.zeros((5, 2)), float("inf"), 4),
    (np.zeros((5, 2)), "x", 4),
    (np.zeros((5, 2)), 1.0, 0),
    (np.zeros((5, 2)), 1.0, 2.5),
    ([["a"]], 1.0, 4),
])
def test_segment_rejects_bad_input(values, d, lag):
    with pytest.raises(ParameterError, match="posture_segment"):
        posture_segment(values, d, max_lag=lag)


# -------------------------------------------------------------- posture table

@SETTINGS
@given(frames_array(max_frames=200), st.floats(0, 60))
@example(np.zeros((3, 2)), 0.0)
@example(np.array([[0.0], [1.0], [2.0]]), 1.0)
def test_fast_greedy_equals_naive(positions, d):
    expected = naive_greedy(positions, d * d)
    assert np.array_equal(select_postures(positions, d), expected)


@SETTINGS
@given(grid_array(), st.sampled_from([0.0, 1.0, math.sqrt(2), 1.5, 2.0, 3.0]),
       st.integers(1, 9))
def test_fast_greedy_equals_naive_across_chunks_with_ties(positions, d, chunk):
    expected = naive_greedy(positions, d * d)
    assert np.array_equal(greedy_spread(positions, d * d, chunk=chunk), expected)
    assert np.array_equal(select_postures(positions, d), expected)


@SETTINGS
@given(frames_array(max_frames=150), st.floats(0.01, 60), st.floats(-1e6, 1e6))
def test_greedy_is_exact_far_from_the_origin(positions, d, offset):
    moved = positions + offset
    assert np.array_equal(select_postures(moved, d), naive_greedy(moved, d * d))


@SETTINGS
@given(frames_array(max_frames=150), st.floats(0, 60))
def test_kept_are_spread_and_discarded_are_covered(positions, d):
    kept = select_postures(positions, d)
    assert kept[0] == 0 and (np.diff(kept) > 0).all()
    table = positions[kept]
    sq = ((table[:, None, :] - table[None, :, :]) ** 2).sum(axis=2)
    off_diagonal = ~np.eye(kept.shape[0], dtype=bool)
    assert (sq[off_diagonal] >= d * d).all()
    for i in np.setdiff1d(np.arange(positions.shape[0]), kept):
        earlier = kept[kept < i]
        assert (((positions[earlier] - positions[i]) ** 2).sum(axis=1) < d * d).any()


def test_distance_extremes():
    rng = np.random.default_rng(5)
    p = rng.normal(size=(300, 6))
    assert np.array_equal(select_postures(p, 0.0), np.arange(300))
    assert select_postures(p, 1e3).tolist() == [0]
    assert select_postures(np.ones((50, 3)), 1e-9).tolist() == [0]


@SETTINGS
@given(frames_array(min_frames=2, max_frames=150), st.floats(0, 5), st.integers(1, 20))
@example(np.zeros((2, 1)), 1.1620799877565508e-212, 2)   # d * d underflows to 0
def test_max_entries_is_respected(positions, d, max_entries):
    kept, used = select_postures_fitted(positions, d, max_entries=max_entries)
    assert 1 <= kept.shape[0] <= max_entries
    assert used >= d
    unlimited = select_postures(positions, d)
    if unlimited.shape[0] <= max_entries:
        assert np.array_equal(kept, unlimited) and used == d
    assert np.array_equal(kept, select_postures(positions, d, max_entries=max_entries))


def test_max_entries_on_smooth_motion():
    rng = np.random.default_rng(11)
    p = np.cumsum(rng.normal(scale=0.01, size=(2000, 9)), axis=0)
    kept, used = select_postures_fitted(p, 0.01, max_entries=64)
    assert 32 <= kept.shape[0] <= 64  # bisection lands near the limit here
    assert used > 0.01
    # It is the greedy table at the distance reported (up to one rounding).
    sq = ((p[:, None, :] - p[None, kept, :]) ** 2).sum(axis=2)
    for pos, i in enumerate(kept):
        assert (sq[i, :pos] >= used * used * (1 - 1e-12)).all()
    for i in np.setdiff1d(np.arange(p.shape[0]), kept):
        assert (sq[i, kept < i] < used * used * (1 + 1e-12)).any()


def test_build_posture_table_keeps_angles_with_positions():
    rng = np.random.default_rng(3)
    angles = rng.uniform(-90, 90, size=(400, 7))
    positions = rng.normal(size=(400, 12))
    table = build_posture_table(angles, positions, 3.0)
    assert table.num_entries == table.frames.shape[0] > 1
    assert np.array_equal(table.angles, angles[table.frames])
    assert np.array_equal(table.positions, positions[table.frames])
    assert table.distance == 3.0
    limited = build_posture_table(angles, positions, 3.0, max_entries=5)
    assert limited.num_entries <= 5 and limited.distance >= 3.0


@pytest.mark.parametrize("call", [
    lambda: select_postures(np.zeros((0, 3)), 1.0),
    lambda: select_postures(np.zeros(3), 1.0),
    lambda: select_postures(np.zeros((3, 3)), -1.0),
    lambda: select_postures(np.zeros((3, 3)), float("nan")),
    lambda: select_postures(np.array([[np.inf]]), 1.0),
    lambda: select_postures(np.zeros((3, 3)), 1.0, max_entries=0),
    lambda: select_postures(np.zeros((3, 3)), 1.0, max_entries=2.5),
    lambda: select_postures(np.zeros((3, 3)), True),
    lambda: build_posture_table(np.zeros((3, 2)), np.zeros((4, 3)), 1.0),
])
def test_posture_table_rejects_bad_input(call):
    with pytest.raises(ParameterError):
        call()


def test_greedy_on_real_capture(real_clips):
    from mbmc.io.bvh import read_bvh

    motion = read_bvh(real_clips[0])
    values = motion.values[:600, :30]
    spread = float(np.sqrt(((values - values.mean(0)) ** 2).sum(1).mean()))
    for fraction in (0.05, 0.2):
        d = fraction * spread
        assert np.array_equal(select_postures(values, d), naive_greedy(values, d * d))


# ------------------------------------------------------------------------- VQ

def brute_nearest(queries, table, weights=None):
    w = np.ones(table.shape[1]) if weights is None else weights
    idx, dist = [], []
    for q in queries:
        sq = (((table - q) ** 2) * w).sum(axis=1) if weights is not None \
            else ((table - q) ** 2).sum(axis=1)
        j = int(np.argmin(sq))  # argmin returns the first minimum
        idx.append(j)
        dist.append(sq[j])
    return np.array(idx), np.array(dist)


@SETTINGS
@given(frames_array(max_frames=60), st.data())
def test_nearest_entries_is_the_true_argmin(table, data):
    elements = st.floats(-50, 50, allow_nan=False, allow_infinity=False)
    queries = data.draw(hnp.arrays(np.float64, (data.draw(st.integers(0, 40)), table.shape[1]),
                                   elements=elements))
    # Some queries equal to table rows, and duplicated table rows, for ties.
    table = np.concatenate([table, table[: data.draw(st.integers(0, table.shape[0]))]])
    queries = np.concatenate([queries, table[::3]])
    idx, dist = nearest_entries(queries, table)
    ref_idx, ref_sq = brute_nearest(queries, table)
    assert np.array_equal(idx, ref_idx)
    assert np.array_equal(dist, np.sqrt(ref_sq))


@SETTINGS
@given(grid_array(max_frames=80), st.data())
def test_nearest_entries_ties_go_to_lowest_index(table, data):
    queries = data.draw(hnp.arrays(np.float64, (data.draw(st.integers(1, 40)), table.shape[1]),
                                   elements=st.integers(0, 3).map(float)))
    idx, _ = nearest_entries(queries, table)
    assert np.array_equal(idx, brute_nearest(queries, table)[0])


@SETTINGS
@given(frames_array(max_frames=60), st.data())
def test_nearest_entries_weighted_is_the_true_argmin(table, data):
    dims = table.shape[1]
    weights = np.array(data.draw(st.lists(st.sampled_from([0.0, 0.5, 1.0, 3.0, 1 / 3]),
                                          min_size=dims, max_size=dims)))
    queries = np.concatenate([table[::2] + 0.25, table[1::4]])
    idx, sq = nearest_entries_weighted(queries, table, weights)
    ref_idx, ref_sq = brute_nearest(queries, table, weights)
    assert np.array_equal(idx, ref_idx)
    assert np.array_equal(sq, ref_sq)


def test_nearest_entries_far_from_origin_and_in_chunks():
    rng = np.random.default_rng(9)
    table = 1e6 + rng.normal(size=(3000, 20))
    queries = 1e6 + rng.normal(size=(900, 20))
    idx, dist = nearest_entries(queries, table)  # 2.7 M pairs: several chunks
    ref_idx, ref_sq = brute_nearest(queries, table)
    assert np.array_equal(idx, ref_idx) and np.array_equal(dist, np.sqrt(ref_sq))


@pytest.mark.parametrize("call", [
    lambda: nearest_entries(np.zeros((2, 3)), np.zeros((0, 3))),
    lambda: nearest_entries(np.zeros((2, 3)), np.zeros((4, 2))),
    lambda: nearest_entries(np.zeros(3), np.zeros((4, 3))),
    lambda: nearest_entries_weighted(np.zeros((2, 3)), np.zeros((4, 3)), [1.0, 1.0]),
    lambda: nearest_entries_weighted(np.zeros((2, 3)), np.zeros((4, 3)), [1.0, -1.0, 1.0]),
])
def test_vq_rejects_bad_input(call):
    with pytest.raises(ParameterError):
        call()
