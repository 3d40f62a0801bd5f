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
DEFAULT_ANGLE_WEIGHT = 0.2     # length units a degree of angle difference counts in the VQ
DEFAULT_TABLE_DISTANCE = 0.25  # length units between table entries (8-11), before fitting


def train_posture_entries(skeleton, values: np.ndarray, samples: np.ndarray, group_dofs: list[int],
                          table_distance: float, max_entries: int) -> np.ndarray:
    """Integer table entries (M, K) from training values (frames, K) and their samples."""
    positions = group_positions(skeleton, values, group_dofs)
    table = build_posture_table(values, positions, table_distance, max_entries=max_entries)
    return samples[table.frames]


def posture_features(skeleton, values: np.ndarray, group_dofs: list[int], angle_weight: float) -> np.ndarray:
    """Vectors the posture VQ compares: the group's joint positions (8.4.1),
    and its rotation angles on the unit circle scaled so that one degree
    counts ``angle_weight`` length units. Near gimbal lock very different
    angles give the same joint positions; interpolating between such entries
    (8.4.4) sweeps the limb through other poses, so the angles count too."""
    positions = group_positions(skeleton, values, group_dofs)
    rotation = skeleton.dof_is_rotation[group_dofs]
    if angle_weight <= 0 or not rotation.any():
        return positions
    radians = np.deg2rad(values[:, rotation])
    radius = angle_weight * 180.0 / np.pi
    return np.concatenate([positions, radius * np.cos(radians), radius * np.sin(radians)], axis=1)


def nearest_postures(skeleton, values: np.ndarray, entry_values: np.ndarray, group_dofs: list[int],
                     angle_weight: float = DEFAULT_ANGLE_WEIGHT) -> np.ndarray:
    """Index of the nearest table entry (8.4.3) of every row of ``values``."""
    indices, _ = nearest_entries(posture_features(skeleton, values, group_dofs, angle_weight),
                                 posture_features(skeleton, entry_values, group_dofs, angle_weight))
    return indices


def code_posture_group(skeleton, values: np.ndarray, entries: np.ndarray, entry_values: np.ndarray,
                       group_dofs: list[int], distance: float, max_lag: int,
                       angle_weight: float = DEFAULT_ANGLE_WEIGHT):
    """(initial index, segments) for one group. ``values``: the group's float
    DOFs (frames, K); ``entry_values``: the table entries as floats."""
    boundaries = posture_segment(values, distance, max_lag=max_lag)
    indices = nearest_postures(skeleton, values[boundaries], entry_values, group_dofs, angle_weight)
    segments = [CodedSegment(KIND_POSTURE, int(b - a), int(i))
                for a, b, i in zip(boundaries[:-1], boundaries[1:], indices[1:])]
    return int(indices[0]), segments
