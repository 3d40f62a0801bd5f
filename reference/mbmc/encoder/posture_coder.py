"""Posture-mode coding of one group (informative, seed 8.4.3).

Posture segmentation (8-1) of the group's DOFs gives the non-uniform
samples; each is vector quantised to the posture table entry nearest in
joint-position space (8.4.1); the lags and entry indices are the symbols.
"""

from __future__ import annotations

import numpy as np

from ..decoder.segments import KIND_POSTURE
from .group_positions import group_positions
from .posture_segmentation import posture_segment
from .posture_table import build_posture_table
from .stream_writer import CodedSegment
from .vq import nearest_entries

DEFAULT_DISTANCE = 20.0        # seed Fig. 8-6b: d = 20 for the dance sequence
DEFAULT_TABLE_DISTANCE = 0.25  # length units between table entries (8-11), before fitting


def train_posture_entries(skeleton, values: np.ndarray, samples: np.ndarray, group_dofs: list[int],
                          table_distance: float, max_entries: int) -> np.ndarray:
    """Integer table entries (M, K) from training values (frames, K) and their samples."""
    positions = group_positions(skeleton, values, group_dofs)
    table = build_posture_table(values, positions, table_distance, max_entries=max_entries)
    return samples[table.frames]


def code_posture_group(skeleton, values: np.ndarray, entries: np.ndarray, entry_values: np.ndarray,
                       group_dofs: list[int], distance: float, max_lag: int):
    """(initial index, segments) for one group. ``values``: the group's float
    DOFs (frames, K); ``entry_values``: the table entries as floats."""
    boundaries = posture_segment(values, distance, max_lag=max_lag)
    query = group_positions(skeleton, values[boundaries], group_dofs)
    table_pos = group_positions(skeleton, entry_values, group_dofs)
    indices, _ = nearest_entries(query, table_pos)
    segments = [CodedSegment(KIND_POSTURE, int(b - a), int(i))
                for a, b, i in zip(boundaries[:-1], boundaries[1:], indices[1:])]
    return int(indices[0]), segments
