"""Canonical angle branches for table-based coding (informative).

``prepare`` unwraps each clip from its own first frame, so the same pose
can be 170 degrees in one clip and -190 in another. The decoder moves
every table value by whole turns next to the sample it continues from
(8.4.1, 8.5.4, 8.5.5), so which branch a table entry is stored on does not
change the output; but tables are built and matched by measures that
compare angles literally. So table entries are stored on a canonical
branch - every rotation DOF mapped into the 360-degree window centred on
its circular mean over the training data - and gesture segments are moved
by whole turns into that window before they are compared.
"""

from __future__ import annotations

import numpy as np

TURN = 360.0


def circular_centres(values: np.ndarray) -> np.ndarray:
    """Circular mean (degrees) of each column of a (frames, K) angle array."""
    radians = np.deg2rad(values)
    return np.rad2deg(np.arctan2(np.sin(radians).mean(axis=0), np.cos(radians).mean(axis=0)))


def turns_to_window(values: np.ndarray, centres: np.ndarray) -> np.ndarray:
    """Whole turns to subtract from each value to bring it into [centre - 180, centre + 180)."""
    return np.floor((values - centres + TURN / 2) / TURN)


def canonical(values: np.ndarray, samples: np.ndarray, rotation: np.ndarray, steps: np.ndarray,
              centres: np.ndarray | None = None):
    """(values, samples, centres) of one group on its canonical branch.

    Only rotation DOFs whose step divides a turn into whole samples move, so
    the integer samples shift by exact multiples of a turn."""
    turn_samples = TURN / steps
    movable = rotation & np.isclose(turn_samples, np.round(turn_samples))
    if centres is None:
        centres = circular_centres(values)
    turns = np.where(movable, turns_to_window(values, centres), 0.0)
    return (values - turns * TURN,
            samples - (turns * np.round(turn_samples)).astype(np.int64),
            centres)


def segments_to_window(segments: np.ndarray, centres: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """(S, L, K) segments, each moved by whole turns per DOF so that its mean
    angle lies in the window around the centre: the gesture measure (8-12)
    compares angles literally, and the decoder moves entries by whole turns
    anyway (8.5.4), so only the shape within a turn matters."""
    turns = np.where(rotation, turns_to_window(segments.mean(axis=1), centres), 0.0)
    return segments - turns[:, None, :] * TURN
