"""Gesture-mode reconstruction (clause 8.5). Normative.

A gesture segment replays a gesture table entry (a captured motion segment,
seed 8.3.3 and 8.4.2) warped in time to the coded lag, blended into the
previous segment's last sample by the raised-cosine window (seed Figure
8-5). A fallback segment interpolates to a posture table entry with the
raised cosine (seed eq. 8-9, 8-10).
"""

from ..syntax.levels import SAMPLE_MAX, SAMPLE_MIN
from .conventions import Clip3, Round2, WrapDiff
from .window import mix, window_weight


def warp_sample(column: list[int], k: int, lag: int) -> int:
    # 8.5.3 Time warp of a table entry of length L to the lag: sample k of 0 .. lag
    length = len(column)
    x = (k * (length - 1) << 16) // lag   # position in the entry, units of 2^-16
    i = x >> 16
    f = x & 0xFFFF
    if i >= length - 1:
        return column[length - 1]
    return column[i] + Round2((column[i + 1] - column[i]) * f, 16)


def gesture_segment(entry: list[list[int]], prev: list[int], lag: int, blend_length: int,
                    turns: list[int]) -> list[list[int]]:
    # 8.5.4 Gesture segment: the warped entry, moved by whole turns next to prev, its
    # remaining start offset blended out; entry[t][j] is sample t of DOF j, the result
    # holds frames 1 .. lag.
    num_dofs = len(prev)
    columns = [[entry[t][j] for t in range(len(entry))] for j in range(num_dofs)]
    offsets = [WrapDiff(prev[j] - columns[j][0], turns[j]) for j in range(num_dofs)]
    shifts = [prev[j] - columns[j][0] - offsets[j] for j in range(num_dofs)]
    out = []
    for k in range(1, lag + 1):
        weight = window_weight(k, blend_length) if k < blend_length else 0
        row = []
        for j in range(num_dofs):
            value = warp_sample(columns[j], k, lag) + shifts[j]
            value = value + Round2(offsets[j] * weight, 15)
            row.append(Clip3(SAMPLE_MIN, SAMPLE_MAX, value))
        out.append(row)
    return out


def fallback_segment(target: list[int], prev: list[int], lag: int, turns: list[int]) -> list[list[int]]:
    # 8.5.5 Posture fallback: raised-cosine interpolation from prev to the target moved by
    # whole turns next to prev: theta(t) = w(t) prev + (1 - w(t)) target (seed eq. 8-10), t = k / lag
    near = [Clip3(SAMPLE_MIN, SAMPLE_MAX, prev[j] + WrapDiff(target[j] - prev[j], turns[j]))
            for j in range(len(prev))]
    return [[mix(prev[j], near[j], window_weight(k, lag)) for j in range(len(prev))]
            for k in range(1, lag + 1)]
