"""Segment data parsing (clause 9.8, the arithmetic-coded payload of a
segment_data unit). Normative.

Posture, gesture and hybrid contexts start in their initial state at the
start of every segment_data unit. Transform-mode contexts (9.9) persist
from unit to unit of a group and start again at a random access point.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..entropy.binarization import SvlcModel, decode_svlc, decode_tree, new_tree_contexts
from ..entropy.context import Context
from ..entropy.range_decoder import RangeDecoder
from ..syntax.levels import MODE_GESTURE, MODE_HYBRID, MODE_POSTURE, MODE_TRANSFORM, SAMPLE_MAX, SAMPLE_MIN
from .conventions import CeilLog2
from .transform import decode_initial_values, decode_transform_segment

# 9.8 Segment kinds
KIND_POSTURE = 0    # a posture key (posture mode)
KIND_GESTURE = 1    # a gesture table entry (gesture mode)
KIND_FALLBACK = 2   # a posture entry reached by raised-cosine interpolation (gesture mode)
KIND_HYBRID = 3     # transform-coded segment (hybrid mode)
KIND_TRANSFORM = 4  # block-transform segment (transform mode)

MAX_COEFF_MAGNITUDE = 1 << 30  # 9.8.4: |coefficient * step| shall not exceed 2^30


@dataclass(frozen=True)
class Segment:
    kind: int
    lag: int
    index: int = 0                       # table entry (posture, gesture, fallback)
    coeffs: tuple[tuple[int, ...], ...] = ()  # dequantised coefficients per DOF (hybrid, transform)
    source: tuple = ()                   # transform: its prediction, () none, (T,) long-term, (entry, offset) dictionary


@dataclass
class SegmentPayload:
    initial_index: int | None = None             # posture entry of frame 0 (posture, gesture)
    initial_values: list[int] | None = None      # frame 0 samples (hybrid)
    segments: list[Segment] | None = None


class _Models:
    """9.8.1 The contexts of one segment_data unit, in their initial state."""

    def __init__(self, group, posture_entries: int, gesture_entries: int):
        # 9.8.1 Contexts of a segment_data unit, all in their initial state
        self.posture_bits = CeilLog2(posture_entries)
        self.gesture_bits = CeilLog2(gesture_entries)
        self.lag = new_tree_contexts(group.lag_bits)
        self.posture_index = new_tree_contexts(self.posture_bits)
        self.gesture_index = new_tree_contexts(self.gesture_bits)
        self.kind = Context()
        self.initial = SvlcModel()
        self.coeff = [SvlcModel() for _ in range(group.num_coeffs)]


def decode_segment_payload(dec: RangeDecoder, group, num_segments: int, has_initial: bool,
                           posture_entries: int, gesture_entries: int, frames_left: int,
                           trace=None, transform_state=None) -> SegmentPayload:
    # 9.8.2 Segment data: the initial sample, then num_segments segments; the lags
    # together shall not run past the last frame (frames_left frames after first_frame)
    models = _Models(group, posture_entries, gesture_entries)
    models.transform = transform_state
    out = SegmentPayload(segments=[])
    if has_initial:
        if group.mode == MODE_TRANSFORM:
            out.initial_values = decode_initial_values(dec, transform_state, group, _tracer(trace, dec))
        elif group.mode == MODE_HYBRID:
            out.initial_values = [_initial_value(dec, models, trace, j) for j in range(len(group.dofs))]
        else:
            out.initial_index = _entry_index(dec, models.posture_index, models.posture_bits,
                                             posture_entries, "initial_posture_index", trace)
    for s in range(num_segments):
        segment = _segment(dec, group, models, posture_entries, gesture_entries, s, trace)
        frames_left -= segment.lag
        if frames_left < 0:
            raise dec.error(f"segment {s} runs past the last frame", "range")
        out.segments.append(segment)
    return out


def _segment(dec, group, models, posture_entries, gesture_entries, s, trace) -> Segment:
    # 9.8.3 One segment: its lag, then what fills it
    lag = decode_tree(dec, models.lag, group.lag_bits) + 1
    _trace(trace, dec, f"segment[{s}].lag", lag)
    if group.mode == MODE_POSTURE:
        index = _entry_index(dec, models.posture_index, models.posture_bits, posture_entries,
                             f"segment[{s}].posture_index", trace)
        return Segment(KIND_POSTURE, lag, index)
    if group.mode == MODE_GESTURE:
        fallback = dec.decode_bit(models.kind)
        _trace(trace, dec, f"segment[{s}].fallback_flag", fallback)
        if fallback:
            index = _entry_index(dec, models.posture_index, models.posture_bits, posture_entries,
                                 f"segment[{s}].posture_index", trace)
            return Segment(KIND_FALLBACK, lag, index)
        index = _entry_index(dec, models.gesture_index, models.gesture_bits, gesture_entries,
                             f"segment[{s}].gesture_index", trace)
        return Segment(KIND_GESTURE, lag, index)
    if group.mode == MODE_TRANSFORM:
        source, coeffs = decode_transform_segment(dec, models.transform, group, lag, s, _tracer(trace, dec))
        return Segment(KIND_TRANSFORM, lag, coeffs=coeffs, source=source)
    return Segment(KIND_HYBRID, lag, coeffs=_hybrid_coeffs(dec, group, models, lag, s, trace))


def _hybrid_coeffs(dec, group, models, lag, s, trace) -> tuple:
    # 9.8.4 Hybrid coefficients: Min(num_coeffs, lag + 1) per DOF, dequantised
    count = min(group.num_coeffs, lag + 1)
    coeffs = []
    for j in range(len(group.dofs)):
        row = []
        for k in range(count):
            q = decode_svlc(dec, models.coeff[k])
            _trace(trace, dec, f"segment[{s}].coeff[{j}][{k}]", q)
            step = group.coeff_steps[k][group.dof_kinds[j]]
            value = q * step
            if value > MAX_COEFF_MAGNITUDE or value < -MAX_COEFF_MAGNITUDE:
                raise dec.error(f"coefficient {q} x step {step} exceeds 2^30", "range")
            row.append(value)
        coeffs.append(tuple(row))
    return tuple(coeffs)


def _initial_value(dec, models, trace, j) -> int:
    # 9.8.2 Initial sample of a hybrid group: each DOF's frame 0 value
    value = decode_svlc(dec, models.initial)
    _trace(trace, dec, f"initial_value[{j}]", value)
    if not SAMPLE_MIN <= value <= SAMPLE_MAX:
        raise dec.error(f"initial value {value} outside the sample range", "range")
    return value


def _entry_index(dec, ctxs, nbits, num_entries, name, trace) -> int:
    # 9.8.5 Table entry index: a tree symbol of CeilLog2(num_entries) bits
    # (8.1.5 has checked that the table exists, so num_entries >= 1)
    index = decode_tree(dec, ctxs, nbits)
    _trace(trace, dec, name, index)
    if index >= num_entries:
        raise dec.error(f"{name} {index} is not below the table size {num_entries}", "range")
    return index


def _tracer(trace, dec):
    return lambda name, value: _trace(trace, dec, name, value)


def _trace(trace, dec, name, value) -> None:
    if trace is not None:
        trace(dec.position, name, value)
