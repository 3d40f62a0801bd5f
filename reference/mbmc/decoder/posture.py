"""Posture-mode reconstruction (clause 8.4). Normative.

A posture-coded group is a sequence of key samples (the non-uniform samples
of the seed's 8.2.1) at frames n_0 = 0 < n_1 < ... < n_K, each a posture
table entry. Between keys, every DOF follows the Hermite cubic of seed
equations (8-5)/(8-6), with the slope at each key estimated from its
neighbours by (8-7)/(8-8).
"""

from ..syntax.levels import SAMPLE_MAX, SAMPLE_MIN
from .conventions import Clip3, Round2, RoundDiv

SLOPE_BITS = 8   # slopes are in units of 2^-8 sample per frame
T_BITS = 20      # the Hermite parameter t is in units of 2^-20


def key_slope(prev_value: int, value: int, next_value: int, lag_before: int, lag_after: int) -> int:
    # 8.4.2 Slope estimate at an interior key (seed eq. 8-7, 8-8)
    # The seed weighs the differences on both sides by s = r(m+1) / (r(m) + r(m+1)).
    # Read with each difference as a slope per frame, this is the derivative of
    # the parabola through the three keys:
    #   V = (d1 r2^2 + d2 r1^2) / (r1 r2 (r1 + r2)),  d1 = value - prev, d2 = next - value.
    d1 = value - prev_value
    d2 = next_value - value
    r1 = lag_before
    r2 = lag_after
    num = (d1 * r2 * r2 + d2 * r1 * r1) << SLOPE_BITS
    den = r1 * r2 * (r1 + r2)
    return RoundDiv(num, den)


def end_slope(value_a: int, value_b: int, lag: int) -> int:
    # 8.4.3 Slope at the first and the last key: the one-sided difference
    return RoundDiv((value_b - value_a) << SLOPE_BITS, lag)


def hermite_sample(v0: int, v1: int, slope0: int, slope1: int, k: int, lag: int) -> int:
    # 8.4.4 Hermite segment reconstruction (seed eq. 8-5, 8-6)
    # w(t) = v0 + T0 t + (3 D - 2 T0 - T1) t^2 + (T0 + T1 - 2 D) t^3 with
    # D = v1 - v0 and tangents T = slope * lag, written in the Hermite basis:
    # w = v0 + h01 D + h10 T0 + h11 T1.
    t = (k << T_BITS) // lag
    t2 = Round2(t * t, T_BITS)
    t3 = Round2(t2 * t, T_BITS)
    h01 = 3 * t2 - 2 * t3
    h10 = t3 - 2 * t2 + t
    h11 = t3 - t2
    d = (v1 - v0) << SLOPE_BITS
    tangent0 = slope0 * lag
    tangent1 = slope1 * lag
    value = v0 + Round2(h01 * d + h10 * tangent0 + h11 * tangent1, T_BITS + SLOPE_BITS)
    return Clip3(SAMPLE_MIN, SAMPLE_MAX, value)


def hermite_segment(v0: list[int], v1: list[int], slope0: list[int], slope1: list[int],
                    lag: int) -> list[list[int]]:
    # 8.4.4 The samples of frames n_(m-1) + 1 .. n_m of every DOF of the group
    return [[hermite_sample(v0[j], v1[j], slope0[j], slope1[j], k, lag) for j in range(len(v0))]
            for k in range(1, lag + 1)]
