"""Gesture table (8.4.2): window (8-13), measure (8-12), greedy selection, matching."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from mbmc.encoder.gesture_table import (gesture_distance, gesture_window, nearest_gesture,
                                        nearest_gestures, select_gestures,
                                        select_gestures_fitted)
from mbmc.errors import ParameterError

SETTINGS = settings(max_examples=60, deadline=None)

window_params = st.tuples(st.integers(1, 64), st.floats(0.01, 10), st.floats(0, 1)).map(
    lambda t: (t[0], t[1], t[1] * t[2]))  # b = a * fraction, so a >= b


def segment_sets(max_segments=60, max_length=8, max_dofs=4, ints=False):
    shape = st.tuples(st.integers(1, max_segments), st.integers(1, max_length),
                      st.integers(1, max_dofs))
    elements = (st.integers(-2, 2).map(float) if ints
                else st.floats(-30, 30, allow_nan=False, allow_infinity=False))
    return shape.flatmap(lambda s: hnp.arrays(np.float64, s, elements=elements))


def literal_eps(x, y, w):
    """(8-12) as written: sum over n of w(n) times the sum over j."""
    return sum(w[n] * sum((x[n, j] - y[n, j]) ** 2 for j in range(x.shape[1]))
               for n in range(x.shape[0]))


def naive_select(segments, threshold, w):
    kept: list[int] = []
    for i in range(segments.shape[0]):
        if all(gesture_distance(segments[i], segments[k], w) >= threshold for k in kept):
            kept.append(i)
    return np.array(kept, dtype=np.int64)


# -------------------------------------------------------------------- window

@SETTINGS
@given(window_params)
@example((1, 2.0, 1.0))
@example((2, 2.0, 1.0))
@example((1, 7.0963316572673785, 1.108801821448028))
def test_window_is_symmetric_and_bounded(params):
    length, a, b = params
    w = gesture_window(length, a, b)
    assert w.shape == (length,)
    assert np.array_equal(w, w[::-1])
    assert w[0] == w[-1] == pytest.approx(a, rel=1e-15)  # b + (a - b) rounds
    assert (w >= b).all() and (w <= w[0]).all()


@SETTINGS
@given(st.integers(1, 64), st.floats(0.01, 10))
def test_window_is_constant_when_a_equals_b(length, a):
    assert (gesture_window(length, a, a) == a).all()


def test_window_values_follow_8_13():
    # L = 6, a = 3, b = 1: n = 1..3 -> 1 + 2/n; n = 4..6 -> 1 + 2/(7 - n).
    assert gesture_window(6, 3.0, 1.0) == pytest.approx([3, 2, 5 / 3, 5 / 3, 2, 3])
    # L = 5: n <= 2.5 -> n = 1, 2; n = 3 -> 1 + 2/(5 - 3 + 1).
    assert gesture_window(5, 3.0, 1.0) == pytest.approx([3, 2, 5 / 3, 2, 3])


@pytest.mark.parametrize("args", [(0, 1.0, 1.0), (4, 1.0, 2.0), (4, 0.0, 0.0), (4, 1.0, -0.5),
                                  (4, float("nan"), 1.0), (2.5, 1.0, 1.0), (True, 1.0, 1.0)])
def test_window_rejects_bad_parameters(args):
    with pytest.raises(ParameterError, match="gesture_window"):
        gesture_window(*args)


# ------------------------------------------------------------------- measure

@SETTINGS
@given(segment_sets(max_segments=2), window_params)
def test_distance_is_8_12(pair, params):
    _, a, b = params
    if pair.shape[0] < 2:
        pair = np.concatenate([pair, pair + 1.0])
    x, y = pair[0], pair[1]
    w = gesture_window(x.shape[0], a, b)
    eps = gesture_distance(x, y, w)
    assert eps == pytest.approx(literal_eps(x, y, w), rel=1e-12, abs=1e-12)
    assert eps == gesture_distance(y, x, w)
    assert gesture_distance(x, x, w) == 0.0
    mean = gesture_distance(x, y, w, measure="mean")
    assert mean == pytest.approx(eps / (x.shape[1] * w.sum()), rel=1e-12, abs=1e-300)


def test_distance_units_example():
    # A constant 2-degree offset on every sample of 3 DOFs over 30 samples:
    # sum = 30 * 3 * 4 = 360 deg^2 with a = b = 1; the mean is 4 deg^2.
    x = np.zeros((30, 3))
    w = gesture_window(30, 1.0, 1.0)
    assert gesture_distance(x, x + 2.0, w) == 360.0
    assert gesture_distance(x, x + 2.0, w, measure="mean") == 4.0


@pytest.mark.parametrize("call", [
    lambda: gesture_distance(np.zeros((3, 2)), np.zeros((3, 3)), np.ones(3)),
    lambda: gesture_distance(np.zeros((3, 2)), np.zeros((3, 2)), np.ones(4)),
    lambda: gesture_distance(np.zeros((3, 2)), np.zeros((3, 2)), -np.ones(3)),
    lambda: gesture_distance(np.zeros((3, 2)), np.zeros((3, 2)), np.ones(3), measure="rms"),
    lambda: gesture_distance(np.zeros(3), np.zeros(3), np.ones(3)),
])
def test_distance_rejects_bad_input(call):
    with pytest.raises(ParameterError, match="gesture_distance"):
        call()


# ----------------------------------------------------------------- selection

@SETTINGS
@given(segment_sets(), st.floats(0, 2000), window_params)
@example(np.zeros((3, 2, 1)), 0.0, (2, 1.0, 1.0))
def test_select_equals_naive_greedy(segments, threshold, params):
    _, a, b = params
    w = gesture_window(segments.shape[1], a, b)
    kept = select_gestures(segments, threshold, a=a, b=b)
    assert np.array_equal(kept, naive_select(segments, threshold, w))


@SETTINGS
@given(segment_sets(ints=True), st.sampled_from([0.0, 1.0, 2.0, 4.0, 8.0]),
       st.sampled_from([(1.0, 1.0), (2.0, 1.0), (3.0, 0.0)]))
def test_select_equals_naive_greedy_with_ties(segments, threshold, ab):
    a, b = ab
    w = gesture_window(segments.shape[1], a, b)
    assert np.array_equal(select_gestures(segments, threshold, a=a, b=b),
                          naive_select(segments, threshold, w))


@SETTINGS
@given(segment_sets(), st.floats(0, 500), window_params)
def test_kept_are_spread_and_discarded_are_covered(segments, threshold, params):
    _, a, b = params
    w = gesture_window(segments.shape[1], a, b)
    kept = select_gestures(segments, threshold, a=a, b=b)
    assert kept[0] == 0 and (np.diff(kept) > 0).all()
    for i, k in enumerate(kept):
        for other in kept[i + 1:]:
            assert gesture_distance(segments[k], segments[other], w) >= threshold
    for i in np.setdiff1d(np.arange(segments.shape[0]), kept):
        assert any(gesture_distance(segments[i], segments[k], w) < threshold
                   for k in kept[kept < i])


@SETTINGS
@given(segment_sets(), st.floats(0, 50))
def test_mean_threshold_is_the_scaled_sum_threshold(segments, threshold):
    length, dofs = segments.shape[1:]
    w = gesture_window(length, 2.0, 1.0)
    by_mean = select_gestures(segments, threshold, a=2.0, b=1.0, measure="mean")
    scaled = threshold * float(np.repeat(w, dofs).sum())
    assert np.array_equal(by_mean, naive_select(segments, scaled, w))


@SETTINGS
@given(segment_sets(), st.floats(0, 100), st.integers(1, 10))
def test_max_entries_is_respected(segments, threshold, max_entries):
    kept, used = select_gestures_fitted(segments, threshold, max_entries=max_entries)
    assert 1 <= kept.shape[0] <= max_entries and used >= threshold
    unlimited = select_gestures(segments, threshold)
    if unlimited.shape[0] <= max_entries:
        assert np.array_equal(kept, unlimited)
    assert np.array_equal(kept, select_gestures(segments, threshold, max_entries=max_entries))


@pytest.mark.parametrize("call", [
    lambda: select_gestures(np.zeros((0, 3, 2)), 1.0),
    lambda: select_gestures(np.zeros((4, 3)), 1.0),
    lambda: select_gestures(np.zeros((4, 3, 2)), -1.0),
    lambda: select_gestures(np.zeros((4, 3, 2)), 1.0, a=1.0, b=2.0),
    lambda: select_gestures(np.zeros((4, 3, 2)), 1.0, max_entries=0),
    lambda: select_gestures(np.zeros((4, 3, 2)), 1.0, measure="max"),
    lambda: select_gestures(np.full((4, 3, 2), np.nan), 1.0),
])
def test_select_rejects_bad_input(call):
    with pytest.raises(ParameterError):
        call()


# ------------------------------------------------------------------ matching

@SETTINGS
@given(segment_sets(max_segments=30), st.data())
def test_nearest_gestures_is_the_true_argmin(table, data):
    a, b = data.draw(st.sampled_from([(1.0, 1.0), (3.0, 1.0), (2.0, 0.0)]))
    w = gesture_window(table.shape[1], a, b)
    shift = data.draw(st.sampled_from([0.0, 0.5, 3.0]))
    queries = np.concatenate([table[::2] + shift, table[::-3]])
    table = np.concatenate([table, table[:3]])  # duplicates: ties to the lowest index
    idx, err = nearest_gestures(queries, table, a, b)
    for q, i, e in zip(queries, idx, err):
        dists = [gesture_distance(q, entry, w) for entry in table]
        assert i == int(np.argmin(dists)) and e == dists[i]
    one_idx, one_err = nearest_gesture(queries[0], table, a, b)
    assert (one_idx, one_err) == (idx[0], err[0])
    mean_idx, mean_err = nearest_gestures(queries, table, a, b, measure="mean")
    assert np.array_equal(mean_idx, idx)
    assert mean_err == pytest.approx(err / (table.shape[2] * w.sum()))


def test_nearest_gesture_on_realistic_sizes():
    rng = np.random.default_rng(4)
    table = np.cumsum(rng.normal(size=(300, 30, 12)), axis=1)
    queries = table[rng.integers(0, 300, size=50)] + rng.normal(scale=0.1, size=(50, 30, 12))
    idx, err = nearest_gestures(queries, table, 3.0, 1.0)
    w = gesture_window(30, 3.0, 1.0)
    for q, i, e in zip(queries, idx, err):
        dists = np.array([gesture_distance(q, entry, w) for entry in table])
        assert i == int(np.argmin(dists)) and e == dists[i]


@pytest.mark.parametrize("call", [
    lambda: nearest_gesture(np.zeros((3, 2)), np.zeros((4, 3, 3))),
    lambda: nearest_gesture(np.zeros((3, 2)), np.zeros((0, 3, 2))),
    lambda: nearest_gestures(np.zeros((3, 2)), np.zeros((4, 3, 2))),
    lambda: nearest_gestures(np.zeros((1, 3, 2)), np.zeros((4, 3, 2)), 1.0, 2.0),
])
def test_nearest_rejects_bad_input(call):
    with pytest.raises(ParameterError):
        call()
