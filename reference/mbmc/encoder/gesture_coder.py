"""Gesture-mode coding of one group (informative, seed 8.4.2 and 8.4.4).

Gesture segmentation (8.2.2) cuts the group at its speed minima; each
segment, time-normalised to the table length, is matched against the
gesture table by the weighted measure (8-12)/(8-13). When the best match
is worse than the threshold e, the segment falls back to raised-cosine
interpolation towards the posture table entry nearest its end sample
(the seed: "revert to posture interpolation"), signalled by a flag.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..decoder.segments import KIND_FALLBACK, KIND_GESTURE
from .angles import segments_to_window
from .gesture_segmentation import GestureSegmentationParams, gesture_segment, normalise_segment
from .gesture_table import nearest_gestures, select_gestures
from .posture_coder import nearest_postures
from .stream_writer import CodedSegment

DEFAULT_THRESHOLD = 5.0       # e, mean weighted squared error per sample and DOF (deg^2)
DEFAULT_TABLE_THRESHOLD = 2.0  # spacing of gesture table entries, same units
WINDOW_A = 2.0                # (8-13): ends weigh twice the interior
WINDOW_B = 1.0
MEASURE = "mean"


def segmentation_params(frame_rate: float, max_lag: int,
                        base: GestureSegmentationParams | None = None) -> GestureSegmentationParams:
    base = base or GestureSegmentationParams()
    cap = min(base.absolute_max_length, max_lag)
    base = replace(base, absolute_max_length=cap, max_length=min(base.max_length, cap),
                   min_length=min(base.min_length, (cap + 1) // 2))
    return base.for_frame_rate(frame_rate)


def normalised_segments(values: np.ndarray, boundaries: np.ndarray, length: int) -> np.ndarray:
    return np.stack([normalise_segment(values[a:b + 1], length)
                     for a, b in zip(boundaries[:-1], boundaries[1:])]) if len(boundaries) > 1 \
        else np.zeros((0, length, values.shape[1]))


def train_gesture_entries(values_list: list[np.ndarray], steps: np.ndarray, params, length: int,
                          threshold: float, max_entries: int, max_lag: int,
                          centres: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """Integer gesture entries (M, L, K) from training clips of one group (float values)."""
    pieces = []
    for values in values_list:
        boundaries = gesture_segment(values, params)
        if len(boundaries) > 1:
            pieces.append(segments_to_window(normalised_segments(values, boundaries, length), centres, rotation))
    segments = np.concatenate(pieces) if pieces else np.zeros((0, length, len(steps)))
    if segments.shape[0] == 0:
        segments = np.stack([normalise_segment(v[:2], length) for v in values_list])
    kept = select_gestures(segments, threshold, a=WINDOW_A, b=WINDOW_B, max_entries=max_entries,
                           measure=MEASURE)
    return np.rint(segments[kept] / steps).astype(np.int64)


def code_gesture_group(skeleton, values: np.ndarray, gesture_entries: np.ndarray, steps: np.ndarray,
                       posture_entry_values: np.ndarray, group_dofs: list[int], params,
                       threshold: float, centres: np.ndarray):
    """(initial posture index, segments) for one group's float values."""
    boundaries = gesture_segment(values, params)
    table = gesture_entries * steps
    queries = segments_to_window(normalised_segments(values, boundaries, table.shape[1]), centres,
                                 skeleton.dof_is_rotation[group_dofs])
    indices, errors = nearest_gestures(queries, table, WINDOW_A, WINDOW_B, measure=MEASURE)
    posture_idx = nearest_postures(skeleton, values[boundaries], posture_entry_values, group_dofs)
    segments = []
    for s, (a, b) in enumerate(zip(boundaries[:-1], boundaries[1:])):
        lag = int(b - a)
        if errors[s] > threshold:
            segments.append(CodedSegment(KIND_FALLBACK, lag, int(posture_idx[s + 1])))
        else:
            segments.append(CodedSegment(KIND_GESTURE, lag, int(indices[s])))
    return int(posture_idx[0]), segments
