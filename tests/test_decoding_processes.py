"""Properties of the normative reconstruction processes (clauses 8.4 - 8.6)."""

import math
import subprocess
import sys
from pathlib import Path

from hypothesis import example, given, settings, strategies as st

from mbmc.decoder.constant_tables import DCT_BASIS, RCOS
from mbmc.decoder.conventions import CeilLog2, Clip3, Round2, RoundDiv
from mbmc.decoder.gesture import fallback_segment, gesture_segment, warp_sample
from mbmc.decoder.hybrid import hybrid_segment, inverse_dct
from mbmc.decoder.posture import end_slope, hermite_sample, hermite_segment, key_slope
from mbmc.decoder.window import WINDOW_ONE, mix, window_weight
from mbmc.syntax.levels import MAX_TRANSFORM_SIZE, SAMPLE_MAX, SAMPLE_MIN

REPO = Path(__file__).resolve().parents[1]
SETTINGS = settings(max_examples=100, deadline=None)
samples = st.integers(SAMPLE_MIN, SAMPLE_MAX)
lags = st.integers(1, 1024)


def test_conventions_by_hand():
    assert Round2(5, 1) == 3 and Round2(-5, 1) == -2 and Round2(7, 0) == 7
    assert RoundDiv(7, 2) == 4 and RoundDiv(-7, 2) == -4 and RoundDiv(5, 3) == 2
    assert Clip3(0, 10, -1) == 0 and Clip3(0, 10, 11) == 10 and Clip3(0, 10, 5) == 5
    assert [CeilLog2(x) for x in (1, 2, 3, 4, 5, 256, 257)] == [0, 1, 2, 2, 3, 8, 9]


@SETTINGS
@given(samples, samples, st.integers(-(1 << 32), 1 << 32), st.integers(-(1 << 32), 1 << 32), lags)
@example(SAMPLE_MIN, SAMPLE_MAX, 1 << 32, -(1 << 32), 1024)
def test_hermite_passes_through_both_keys(v0, v1, s0, s1, lag):
    assert hermite_sample(v0, v1, s0, s1, 0, lag) == v0
    assert hermite_sample(v0, v1, s0, s1, lag, lag) == v1


@SETTINGS
@given(samples, samples, lags)
def test_hermite_with_secant_slopes_is_a_straight_line(v0, v1, lag):
    # With both slopes equal to the secant the cubic terms vanish: w = v0 + D t.
    # Errors: rounding of the slope (1/256 per frame of lag) and of t (2^-20 of D).
    slope = end_slope(v0, v1, lag)
    rows = hermite_segment([v0], [v1], [slope], [slope], lag)
    bound = 1 + abs(slope * lag - ((v1 - v0) << 8)) / 256 + abs(v1 - v0) / (1 << 19)
    for k, (value,) in enumerate(rows, start=1):
        assert abs(value - (v0 + (v1 - v0) * k / lag)) <= bound


@SETTINGS
@given(st.integers(-1000, 1000), st.integers(-1000, 1000), st.integers(1, 50), st.integers(1, 50))
def test_key_slope_is_exact_on_parabolas(a, b, r1, r2):
    # The slope estimate is the derivative of the parabola through the keys (8.4.2).
    f = lambda t: a * t * t + b * t  # noqa: E731
    slope = key_slope(f(-r1), f(0), f(r2), r1, r2)
    assert abs(slope - b * 256) <= 1


def test_window_table_is_the_raised_cosine():
    for i, w in enumerate(RCOS):
        assert abs(w - 32768 * (1 + math.cos(math.pi * i / 256)) / 2) <= 0.5
        assert RCOS[i] + RCOS[256 - i] == 32768


@SETTINGS
@given(st.integers(1, 2000), st.data())
def test_window_endpoints_and_monotone(length, data):
    assert window_weight(0, length) == WINDOW_ONE
    assert window_weight(length, length) == 0
    k = data.draw(st.integers(0, length - 1))
    assert window_weight(k, length) >= window_weight(k + 1, length)


@SETTINGS
@given(samples, samples, st.integers(0, WINDOW_ONE))
def test_window_weights_sum_to_unity(a, b, w):
    # mix(a, b, w) = w a + (1 - w) b: the two weights are w and 2^15 - w exactly.
    assert mix(a, a, w) == a
    assert mix(a, b, WINDOW_ONE) == a and mix(a, b, 0) == b
    assert min(a, b) <= mix(a, b, w) <= max(a, b)


@SETTINGS
@given(st.lists(samples, min_size=2, max_size=64), lags)
def test_warp_endpoints_exact(column, lag):
    assert warp_sample(column, 0, lag) == column[0]
    assert warp_sample(column, lag, lag) == column[-1]


@SETTINGS
@given(st.lists(st.lists(st.integers(-10000, 10000), min_size=2, max_size=2), min_size=2, max_size=32),
       st.lists(st.integers(-10000, 10000), min_size=2, max_size=2), st.integers(1, 64), st.integers(0, 16))
def test_gesture_segment_ends_on_the_entry_and_starts_near_prev(entry, prev, lag, blend):
    rows = gesture_segment(entry, prev, lag, blend, [0, 0])
    assert len(rows) == lag
    assert rows[-1] == entry[-1] or blend > lag
    if blend >= 2 and lag >= 2:
        # The first frame moves from prev by at most the blended step plus the entry's own step.
        for j in range(2):
            jump = abs(rows[0][j] - prev[j])
            step = abs(warp_sample([e[j] for e in entry], 1, lag) - entry[0][j])
            offset = abs(prev[j] - entry[0][j])
            assert jump <= step + offset * (1 - window_weight(1, blend) / WINDOW_ONE) + 1


@SETTINGS
@given(st.lists(samples, min_size=1, max_size=4), st.data(), lags)
def test_fallback_reaches_the_target(target, data, lag):
    prev = [data.draw(samples) for _ in target]
    rows = fallback_segment(target, prev, lag, [0] * len(target))
    assert rows[-1] == target


TURN = 36000  # samples in 360 degrees at a step of 0.01 degree


@SETTINGS
@given(st.integers(-100 * TURN, 100 * TURN), st.integers(-100 * TURN, 100 * TURN), lags)
def test_fallback_moves_at_most_half_a_turn_and_lands_on_the_target_modulo_a_turn(prev, target, lag):
    # 8.5.5: the target is moved by whole turns next to prev before interpolating
    (last,) = fallback_segment([target], [prev], lag, [TURN])[-1]
    assert (last - target) % TURN == 0
    assert -TURN // 2 <= last - prev < TURN // 2


@SETTINGS
@given(st.lists(st.integers(-10 * TURN, 10 * TURN), min_size=2, max_size=8), st.integers(-10 * TURN, 10 * TURN),
       st.integers(1, 30), st.integers(0, 8))
def test_gesture_entry_is_moved_by_whole_turns_next_to_prev(column, prev, lag, blend):
    blend = min(blend, lag)  # the last frame is then past the blend: the entry itself, moved
    rows = gesture_segment([[v] for v in column], [prev], lag, blend, [TURN])
    shift = rows[-1][0] - column[-1]
    assert shift % TURN == 0
    assert -TURN // 2 <= column[0] + shift - prev < TURN // 2


def test_wrapdiff_by_hand():
    from mbmc.decoder.conventions import WrapDiff
    assert [WrapDiff(d, 360) for d in (0, 179, 180, -180, -181, 365, -365)] == [0, 179, -180, -180, 179, 5, -5]
    assert WrapDiff(12345, 0) == 12345


def test_dct_basis_equals_generator():
    result = subprocess.run([sys.executable, str(REPO / "tools" / "gen_tables.py"), "--check"],
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stderr


@settings(max_examples=200, deadline=None)
@given(st.integers(1, MAX_TRANSFORM_SIZE), st.data())
def test_dct_round_trip_within_stated_error(n, data):
    # A signal in the span of the first K basis functions comes back within
    # 1 + K/2 samples after a float forward DCT, rounding, and the integer IDCT.
    k = min(n, 8)
    coeffs = [data.draw(st.integers(-5000, 5000)) for _ in range(k)]
    signal = [sum(coeffs[c] * DCT_BASIS[n][c][i] for c in range(k)) / (1 << 14) for i in range(n)]
    forward = [round(sum(signal[i] * DCT_BASIS[n][c][i] for i in range(n)) / (1 << 14)) for c in range(k)]
    back = inverse_dct(forward, n)
    for i in range(n):
        assert abs(back[i] - signal[i]) <= 1 + k / 2


@SETTINGS
@given(st.lists(st.integers(-100000, 100000), min_size=1, max_size=3), st.integers(1, 64), st.integers(0, 16),
       st.data())
def test_hybrid_without_coefficients_holds_prev(prev, lag, blend, data):
    rows = hybrid_segment(prev, [[0] * min(3, lag + 1) for _ in prev], lag, blend)
    assert all(row == prev for row in rows)


@SETTINGS
@given(st.integers(-100000, 100000), st.integers(-3000, 3000), st.integers(2, 64), st.integers(2, 16))
def test_hybrid_blend_is_continuous_at_the_start(prev, dc, lag, blend):
    # A pure DC residual is faded in from prev: the first frame stays close to prev.
    rows = hybrid_segment([prev], [[dc * (1 << 14)]], lag, blend)
    residual = inverse_dct([dc * (1 << 14)], lag + 1)[0]
    assert abs(rows[0][0] - prev) <= abs(residual) * (1 - window_weight(1, blend) / WINDOW_ONE) + 1


def test_offsets_predicted_from_the_base_joint_hand_derived():
    # 7.3.4: joint 1 mirrored in x (offset_from_base 2) from joint 0's (100, 7, -3) with coded
    # (5, 0, 0) is (5 - 100, 0 + 7, 0 - 3) = (-95, 7, -3); its end site (1, 1, 1) from the
    # base's (10, 20, 30) is (-9, 21, 31); joint 2, the same as joint 1 (offset_from_base 1)
    # plus (0, 1, 0), is (-95, 8, -3) and has no end site, so its own is kept as coded
    from mbmc.decoder.sequence import named_joints

    def joint(n, base, pred, offset, end=None):
        j = {"name_base": base, "joint_name": f"j{n}", "splice_start": 2, "splice_delete": 0, "splice_insert": "",
             "channel_type": [3], "offset_from_base": pred, "end_site_present": int(end is not None),
             "joint_parent_up": 0}
        j.update({f"offset_{a}": v for a, v in zip("xyz", offset)})
        j.update({f"end_site_{a}": v for a, v in zip("xyz", end or ())})
        return j
    joints = named_joints([joint(0, 0, 0, (100, 7, -3), (10, 20, 30)), joint(1, 1, 2, (5, 0, 0), (1, 1, 1)),
                           joint(2, 2, 1, (0, 1, 0))], "sequence_header")
    xyz = [tuple(j[f"offset_{a}"] for a in "xyz") for j in joints]
    assert xyz == [(100, 7, -3), (-95, 7, -3), (-95, 8, -3)]
    assert tuple(joints[1][f"end_site_{a}"] for a in "xyz") == (-9, 21, 31)


def test_joint_parents_from_steps_up_hand_derived():
    # 7.3.4: a BVH hierarchy Hips { Spine { Head }, LeftLeg { LeftFoot }, RightLeg }, a
    # second root Prop. In file order the parents are -1, 0, 1, 0, 3, 0, -1. Joint 3
    # (LeftLeg) follows Head (chain Head, Spine, Hips): up 2 -> Hips. Joint 5 (RightLeg)
    # follows LeftFoot (chain LeftFoot, LeftLeg, Hips): up 2 -> Hips. Joint 6 (Prop)
    # follows RightLeg (chain RightLeg, Hips, 2 joints): up 2 -> no parent.
    from mbmc.decoder.sequence import joint_parent
    ups = [0, 0, 0, 2, 0, 2, 2]
    out = []
    for n, up in enumerate(ups):
        out.append({"joint_parent": joint_parent(out, n, up, None)})
    assert [j["joint_parent"] for j in out] == [-1, 0, 1, 0, 3, 0, -1]
    # and the writer's inverse gives the same steps
    from mbmc.encoder.stream_writer import parent_up
    assert [parent_up(out, n) for n in range(len(out))] == ups
    # one more step than the chain holds is an error [range]
    import pytest
    from mbmc.errors import BitstreamError
    with pytest.raises(BitstreamError) as err:
        joint_parent(out, 7, 3, None)   # chain of joint 6 (a root) is 1 joint
    assert err.value.error_class == "range"


def test_qp_offset_predicted_from_the_base_joint_hand_derived():
    # 7.3.2 with 8.8.1 and 9.9.2: deltas 8, 8, 0 give DofQpOffset 8, 16, 8 (Hand_R's from
    # Hand_L's, not from Arm's 16); qps 16, 24, 16 at base_qp 8; QStep(16) = (8 + 0) << 2 = 32,
    # QStep(24) = 8 << 3 = 64; initial level 1 -> Round2(32, 3) = 4 and Round2(64, 3) = 8
    from mbmc.conformance.invalid import qp_offset_from_base
    from mbmc.decoder.decoder import decode_stream
    assert decode_stream(qp_offset_from_base()).samples().tolist() == [[4, 8, 4], [4, 8, 4]]


def test_offsets_from_base_reach_the_samples_through_rest_sample():
    # the conformance stream st_offsets_from_base_rest: position channels in steps of 10^-4 cm
    # make each RestSample (7.3.2) the predicted offset itself, and with levels 0 the decoded
    # samples are those; values derived by hand in the builder's comment
    from mbmc.conformance.invalid import offsets_from_base_rest
    from mbmc.decoder.decoder import decode_stream
    want = [100, 200, 300, 101, 202, 303, -99, 202, 303, 101, -198, 303, 101, 202, -297]
    assert decode_stream(offsets_from_base_rest()).samples().tolist() == [want, want]
