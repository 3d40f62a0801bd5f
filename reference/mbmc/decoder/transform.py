"""Transform mode (clauses 8.8 and 9.9). Normative.

A transform segment of lag r codes the r frames after the group's last known
sample. Each DOF is that sample plus an N-point inverse transform (N the
smallest of 4, 8, 16, 32 not below r; frames r .. N - 1 of the block are not
output) of its dequantised coefficients. The basis is the DST-VII (B.3): the
residual of a block predicted from a known last sample starts near 0 and
wanders off, which is what the DST-VII's functions do (each starts near 0
and is free at the far end), so it compacts that residual better than a
DCT, whose functions all have the same weight at both ends. Each DOF has its
own quantiser step, so an encoder can spend bits where a DOF moves the
figure most (a hip against a finger joint). A DOF's levels end at its last
non-zero level, which is coded as its magnitude minus one with contexts of
its own. The entropy contexts and each DOF's last coefficients persist from
segment to segment and from unit to unit of the group, and start again at a
random access point (8.1.5): the contexts in the trained states of Table B.4
(so a random access point does not pay for learning them again), each DOF
with no previous segment, a case with contexts of its own.

A segment may also name a distance T (8.8.4, 9.9.4): each DOF then follows
the motion of the T frames back, from its last sample, and the coefficients
code what differs. Walking, running and other repeated motion copies its own
past at the period; the prediction reaches back at most MaxLtpDistance frames
and never past the random access point, so a decoder that starts there has
every frame it needs.
"""

from __future__ import annotations

from ..entropy.binarization import SvlcModel, UvlcModel, decode_nonzero_svlc, decode_svlc, decode_uvlc
from ..entropy.context import Context
from ..syntax.levels import SAMPLE_MAX, SAMPLE_MIN
from .constant_tables import BASIS_BITS, TRANSFORM_BASIS
from .conventions import Clip3, Round2
from .transform_context_init import PREFIX_INIT, SUFFIX_INIT

QSTEP_BITS = 3                     # 8.8.1: quantiser steps in units of 2^-3 sample
MAX_QP = 127
MAX_SCALED_COEFF = 1 << 33         # 9.9.3: |level x QStep(qp)| shall not exceed 2^33
COUNT_CLASSES = 7                  # 9.9.1: contexts of coeff_count, by the previous count (5, 6 below)
COUNT_NO_PREVIOUS = 5              # 9.9.1: ... of a DOF with no previous segment
COUNT_STILL = 6                    # 9.9.1: ... of a DOF whose every segment since the random access point had count 0
LEVEL_CLASSES = 10                 # 9.9.1: contexts of coeff_level, by coefficient index
MAGNITUDE_CLASSES = 4              # 9.9.1: ... and by the same coefficient of the previous segment (3: none)
INITIAL_CLASSES = 2                # 9.9.1: contexts of initial_level, by dof_kind (rotation, translation)
NO_PREVIOUS = None                 # 9.9.1: a DOF's previous segment after a random access point
MAX_LTP_DISTANCE = 256             # 8.8.4: the farthest back a long-term prediction reaches, in frames
INITIAL_LTP_DISTANCE = 32          # 9.9.4: the distance a random access point predicts the first one from
LTP_FLAG_CONTEXTS = 2              # 9.9.1: contexts of ltp_flag, by the group's previous ltp_flag


def TransformSize(lag: int) -> int:
    # 8.8.2 Transform size: the smallest of 4, 8, 16, 32 that holds lag frames
    n = 4
    while n < lag:
        n = 2 * n
    return n


def QStep(qp: int) -> int:
    # 8.8.1 Quantiser step of qp in units of 2^-3 sample: (8 + qp % 8) * 2^(qp / 8)
    return (8 + (qp & 7)) << (qp >> 3)


def dof_qp(base_qp: int, qp_offset: int) -> int:
    # 8.8.1 A DOF's qp: the group's base_qp moved by the DOF's DofQpOffset (7.3.2)
    return Clip3(0, MAX_QP, base_qp + qp_offset)


def CountClass(count: int) -> int:
    # 9.9.1 Context class of coeff_count from the DOF's previous count
    if count <= 1:
        return count
    if count <= 3:
        return 2
    if count <= 7:
        return 3
    return 4


def CountContext(prev, moved: bool) -> int:
    # 9.9.1 Context of coeff_count: class 5 after a random access point, 6 while every segment
    # since it had count 0 (moved: a level coded since), else the previous count's class
    if prev is NO_PREVIOUS:
        return COUNT_NO_PREVIOUS
    if not moved:
        return COUNT_STILL
    return CountClass(len(prev))


def MagnitudeClass(prev, k: int) -> int:
    # 9.9.1 Context of coefficient k by the previous segment: 3 after a random access point, else Min(|level|, 2)
    if prev is NO_PREVIOUS:
        return MAGNITUDE_CLASSES - 1
    return min(abs(prev[k]), 2) if k < len(prev) else 0


def LevelClass(k: int) -> int:
    # 9.9.1 Context class of coefficient k: 0..3 alone, then two classes per octave
    if k < 4:
        return k
    b = k.bit_length() - 1
    return 4 + 2 * (b - 2) + ((k >> (b - 1)) & 1)


class TransformState:
    """9.9.1 The contexts of a transform group and each DOF's previous segment."""

    def __init__(self, num_dofs: int):
        # 9.9.1 State at a random access point: trained contexts (Table B.4), no previous coefficients
        self.count = [UvlcModel() for _ in range(COUNT_CLASSES)]
        self.level = [[SvlcModel() for _ in range(MAGNITUDE_CLASSES)] for _ in range(LEVEL_CLASSES)]
        self.initial = [SvlcModel() for _ in range(INITIAL_CLASSES)]
        self.last = [[SvlcModel() for _ in range(MAGNITUDE_CLASSES)] for _ in range(LEVEL_CLASSES)]
        self.prev_levels: list[list[int] | None] = [NO_PREVIOUS] * num_dofs
        self.moved = [False] * num_dofs   # a level coded since the random access point, per DOF
        initialise_contexts(transform_models(self))
        # 9.9.4 Long-term prediction: fresh contexts, no frames to reach back to
        self.ltp_flag = [Context() for _ in range(LTP_FLAG_CONTEXTS)]
        self.ltp_distance = SvlcModel()
        self.prev_ltp_flag = 0
        self.prev_distance = INITIAL_LTP_DISTANCE
        self.available = 0   # frames coded since the random access point, at most MAX_LTP_DISTANCE


def transform_models(state: TransformState) -> list[UvlcModel]:
    # 9.9.1 The uvlc models of a transform group, numbered as in Table B.4
    levels = [model.magnitude for row in state.level for model in row]
    lasts = [model.magnitude for row in state.last for model in row]
    return [*state.count, *levels, *(model.magnitude for model in state.initial), *lasts]


def initialise_contexts(models: list[UvlcModel]) -> None:
    # 9.9.1 Trained initial states: each context Table B.4 lists starts with its p and n
    for m, k, p, n in PREFIX_INIT:
        models[m].prefix[k].p, models[m].prefix[k].n = p, n
    for m, k, i, p, n in SUFFIX_INIT:
        models[m].suffix[k][i].p, models[m].suffix[k][i].n = p, n


def dequantise(dec, level: int, qp: int) -> int:
    # 9.9.3 A coefficient level times its DOF's step, within 2^33
    value = level * QStep(qp)
    if value > MAX_SCALED_COEFF or value < -MAX_SCALED_COEFF:
        raise dec.error(f"coefficient level {level} at qp {qp} exceeds 2^33", "range")
    return value


def decode_initial_values(dec, state: TransformState, group, trace) -> list[int]:
    # 9.9.2 Initial sample of a transform group: each DOF's default plus a quantised offset
    out = []
    for j in range(len(group.dofs)):
        level = decode_svlc(dec, state.initial[group.dof_kinds[j]])
        trace(f"initial_level[{j}]", level)
        offset = Round2(dequantise(dec, level, group.qps[j]), QSTEP_BITS)
        out.append(Clip3(SAMPLE_MIN, SAMPLE_MAX, group.defaults[j] + offset))
    return out


def decode_transform_segment(dec, state: TransformState, group, lag: int, s: int, trace) -> tuple[int, tuple]:
    # 9.9.3 A transform segment: its long-term prediction, then its coefficients
    distance = decode_ltp(dec, state, lag, s, trace)
    coeffs = decode_transform_coeffs(dec, state, group, lag, s, trace)
    state.available = AvailableAfter(state.available, lag)
    return distance, coeffs


def AvailableAfter(available: int, lag: int) -> int:
    # 9.9.4 AvailableFrames after a transform segment of lag frames: at most MaxLtpDistance
    return min(available + lag, MAX_LTP_DISTANCE)


def decode_ltp(dec, state: TransformState, lag: int, s: int, trace) -> int:
    # 9.9.4 Long-term prediction: where the group has coded lag frames since its random access
    # point, a flag; when set, the distance as a difference from the group's previous distance
    if state.available < lag:
        return 0
    flag = dec.decode_bit(state.ltp_flag[state.prev_ltp_flag])
    trace(f"segment[{s}].ltp_flag", flag)
    state.prev_ltp_flag = flag
    if not flag:
        return 0
    delta = decode_svlc(dec, state.ltp_distance)
    trace(f"segment[{s}].ltp_distance_delta", delta)
    distance = state.prev_distance + delta
    if not lag <= distance <= state.available:
        raise dec.error(f"long-term prediction distance {distance} outside {lag}..{state.available} "
                        f"(the lag, the frames coded since the random access point)", "range")
    state.prev_distance = distance
    return distance


def decode_transform_coeffs(dec, state: TransformState, group, lag: int, s: int, trace) -> tuple:
    # 9.9.3 Transform coefficients: per DOF a count, then that many levels, dequantised
    size = TransformSize(lag)
    coeffs = []
    for j in range(len(group.dofs)):
        prev = state.prev_levels[j]
        count = decode_uvlc(dec, state.count[CountContext(prev, state.moved[j])])
        trace(f"segment[{s}].coeff_count[{j}]", count)
        if count > size:
            raise dec.error(f"coeff_count {count} exceeds the transform size {size}", "range")
        state.moved[j] = state.moved[j] or count > 0
        levels = []
        for k in range(count):
            context = (LevelClass(k), MagnitudeClass(prev, k))
            if k < count - 1:
                level = decode_svlc(dec, state.level[context[0]][context[1]])
            else:   # the count ends at the last non-zero level
                level = decode_nonzero_svlc(dec, state.last[context[0]][context[1]])
            trace(f"segment[{s}].coeff_level[{j}][{k}]", level)
            levels.append(level)
        state.prev_levels[j] = levels
        coeffs.append(tuple(dequantise(dec, q, group.qps[j]) for q in levels))
    return tuple(coeffs)


def transform_dof(prev: int, coeffs: tuple, lag: int, pred: list[int]) -> list[int]:
    # 8.8.3 One DOF of a transform segment: the last sample plus its prediction (8.8.4) plus
    # the inverse DST-VII, frames 0 .. lag - 1
    basis = TRANSFORM_BASIS[TransformSize(lag)]
    out = []
    for i in range(lag):
        acc = 0
        for k in range(len(coeffs)):
            acc += coeffs[k] * basis[k][i]
        out.append(Clip3(SAMPLE_MIN, SAMPLE_MAX, prev + pred[i] + Round2(acc, BASIS_BITS + QSTEP_BITS)))
    return out


def ltp_prediction(history, distance: int, lag: int, num_dofs: int) -> list[list[int]]:
    # 8.8.4 Long-term prediction of DOF j at frame i of the segment: how far the DOF moved from
    # frame f - T to frame f - T + 1 + i, f the frame of the last sample (history[-1]); 0 for T = 0
    if distance == 0:
        return [[0] * lag for _ in range(num_dofs)]
    base = history[-1 - distance]
    rows = [history[i - distance] for i in range(lag)]   # frames f - T + 1 .. f - T + lag
    return [[row[j] - base[j] for row in rows] for j in range(num_dofs)]


def transform_segment(prev: list[int], coeffs: tuple, lag: int, history, distance: int) -> list[list[int]]:
    # 8.8.3 Transform segment: lag frames of every DOF of the group
    pred = ltp_prediction(history, distance, lag, len(prev))
    columns = [transform_dof(prev[j], coeffs[j], lag, pred[j]) for j in range(len(prev))]
    return [[columns[j][i] for j in range(len(prev))] for i in range(lag)]
