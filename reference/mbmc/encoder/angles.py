"""Canonical angle branches for table-based coding (informative).

``prepare`` unwraps each clip from its own first frame, so the same pose
can be 170 degrees in one clip and -190 in another. Posture and gesture
tables hold absolute angles and are matched in joint-position space, so a
table entry may sit a whole turn away from the clip it codes, and the
decoder would then interpolate through a full turn. Table-coded groups
therefore work on a canonical branch: every rotation DOF is mapped into
the 360-degree window centred on its circular mean over the training data
(the table's own entries when a table is given). Wrapping happens only
where a joint passes the antipode of its mean, which real joints rarely do.
Hybrid groups keep the continuous unwrapped angles.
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
