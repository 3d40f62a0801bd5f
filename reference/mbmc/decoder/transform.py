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

Where it does not, a segment may instead follow a stretch of the layout's
dictionary (8.8.5, 9.9.5): motion from a corpus of the skeleton family (a
gesture table over every DOF, named by the layout), entry m from frame t on,
copied from the last sample the same way. It serves where the group's own
past does not reach: the first cycle of a walk, the first wave of a hand,
every random access point. The dictionary never changes, so a decoder that
starts at a random access point has it too.
"""

from __future__ import annotations

from ..entropy.binarization import SvlcModel, UvlcModel, decode_bits, decode_nonzero_svlc, decode_svlc, decode_uvlc
from ..entropy.context import Context
from ..syntax.levels import SAMPLE_MAX, SAMPLE_MIN
from .constant_tables import BASIS_BITS, TRANSFORM_BASIS
from .conventions import CeilLog2, Clip3, Round2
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
DICT_FLAG_CONTEXTS = 2             # 9.9.1: contexts of dict_flag, by the group's previous dict_flag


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
        # 9.9.5 Dictionary prediction: fresh contexts
        self.dict_flag = [Context() for _ in range(DICT_FLAG_CONTEXTS)]
        self.prev_dict_flag = 0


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


def decode_transform_segment(dec, state: TransformState, group, lag: int, s: int, trace) -> tuple[tuple, tuple]:
    # 9.9.3 A transform segment: its prediction (9.9.4, 9.9.5), then its coefficients
    distance = decode_ltp(dec, state, lag, s, trace)
    source = (distance,) if distance else decode_dictionary(dec, state, group.dictionary, lag, s, trace)
    coeffs = decode_transform_coeffs(dec, state, group, lag, s, trace)
    state.available = AvailableAfter(state.available, lag)
    return source, coeffs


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


def decode_dictionary(dec, state: TransformState, dictionary, lag: int, s: int, trace) -> tuple:
    # 9.9.5 Dictionary prediction: where an entry of the layout's dictionary holds more than lag
    # frames, a flag; when set, the entry and the frame of it the prediction starts from
    if dictionary is None or dictionary.length <= lag:
        return ()
    flag = dec.decode_bit(state.dict_flag[state.prev_dict_flag])
    trace(f"segment[{s}].dict_flag", flag)
    state.prev_dict_flag = flag
    if not flag:
        return ()
    entry = decode_bits(dec, CeilLog2(len(dictionary.entries)))
    trace(f"segment[{s}].dict_entry", entry)
    if entry >= len(dictionary.entries):
        raise dec.error(f"dict_entry {entry} but the dictionary has {len(dictionary.entries)} entries", "range")
    offset = decode_bits(dec, CeilLog2(dictionary.length - lag))
    trace(f"segment[{s}].dict_offset", offset)
    if offset > dictionary.length - lag - 1:
        raise dec.error(f"dict_offset {offset} leaves fewer than {lag} frames of the {dictionary.length}-frame "
                        f"entry after it", "range")
    return (entry, offset)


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
    # frame f - T to frame f - T + 1 + i, f the frame of the last sample (history[-1]); T > 0
    # (segment_prediction gives the segments with T = 0 no prediction)
    return copied_motion(history[-1 - distance], [history[i - distance] for i in range(lag)], num_dofs)


def dictionary_prediction(dictionary, entry: int, offset: int, lag: int, num_dofs: int) -> list[list[int]]:
    # 8.8.5 Dictionary prediction of DOF j at frame i of the segment: how far the DOF moved in
    # the dictionary's entry from its frame offset to frame offset + 1 + i
    frames = dictionary.entries[entry]
    return copied_motion(frames[offset], frames[offset + 1:offset + 1 + lag], num_dofs)


def copied_motion(base, rows, num_dofs: int) -> list[list[int]]:
    # 8.8.4 The motion of rows from base, DOF by DOF: P[j][i] = rows[i][j] - base[j]
    return [[row[j] - base[j] for row in rows] for j in range(num_dofs)]


def segment_prediction(history, dictionary, source: tuple, lag: int, num_dofs: int) -> list[list[int]]:
    # 8.8.3 The prediction of a transform segment: none (source ()), long-term (source (T,),
    # 8.8.4) or from the dictionary (source (entry, offset), 8.8.5)
    if not source:
        return [[0] * lag for _ in range(num_dofs)]
    if len(source) == 1:
        return ltp_prediction(history, source[0], lag, num_dofs)
    return dictionary_prediction(dictionary, source[0], source[1], lag, num_dofs)


def transform_segment(prev: list[int], coeffs: tuple, lag: int, pred: list[list[int]]) -> list[list[int]]:
    # 8.8.3 Transform segment: lag frames of every DOF of the group, each its last sample,
    # its prediction and its inverse transform
    columns = [transform_dof(prev[j], coeffs[j], lag, pred[j]) for j in range(len(prev))]
    return [[columns[j][i] for j in range(len(prev))] for i in range(lag)]
