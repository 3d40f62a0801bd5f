"""Posture level segmentation (informative, 8.2.1, eq. 8-1).

The motion of one group is sampled at constant *path length* rather than
constant time: with

    s(n) = sum_{m=1..n} |theta(m) - theta(m-1)|      (8-1, s(0) = 0)

(the Euclidean norm over the group's K DOFs), a boundary is placed where
s crosses each multiple of the distance d. Busy motion is therefore cut
often, quiet motion rarely.

Choices the seed leaves open, fixed here:

* The boundary for a crossing is the *first frame at or after it*: frame n
  is a boundary when floor(s(n) / d) > floor(s(n-1) / d). A jump that
  crosses several multiples at once gives one boundary.
* Frames 0 and frames-1 are always boundaries.
* No lag (distance between consecutive boundaries) exceeds ``max_lag``
  (a stream-level limit, default 64): a longer gap gets boundaries every
  ``max_lag`` frames from its start. A static group therefore gets
  0, max_lag, 2 max_lag, ..., frames-1.

Angles should be unwrapped (no jumps at +-180 degrees) before this runs, or
a wrap counts as a 360 degree step.
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from .vq import checked_array, checked_number

__all__ = ["DEFAULT_MAX_LAG", "path_length", "posture_segment"]

DEFAULT_MAX_LAG = 64


def path_length(values) -> np.ndarray:
    """s(n) of (8-1) for n = 0..frames-1, float64, s(0) = 0."""
    v = checked_array(values, name="values", where="path_length", ndim=2)
    return _path_length(v)


def _path_length(v: np.ndarray) -> np.ndarray:
    s = np.zeros(v.shape[0], dtype=np.float64)
    if v.shape[0] > 1:
        np.cumsum(np.sqrt(np.square(np.diff(v, axis=0)).sum(axis=1)), out=s[1:])
    return s


def posture_segment(values, distance: float, *, max_lag: int = DEFAULT_MAX_LAG) -> np.ndarray:
    """Boundary frame indices (int64, strictly increasing, first 0, last
    frames-1) of one group's (frames, K) DOF values."""
    where = "posture_segment"
    v = checked_array(values, name="values", where=where, ndim=2)
    if v.shape[0] == 0:
        raise ParameterError(f"{where}: values has no frames")
    d = checked_number(distance, name="distance", where=where, positive=True)
    if isinstance(max_lag, bool) or not isinstance(max_lag, (int, np.integer)) or max_lag < 1:
        raise ParameterError(f"{where}: max_lag must be an integer >= 1, got {max_lag!r}")
    frames = v.shape[0]
    # The same frames as np.searchsorted(s, k d) over k = 1, 2, ..., but
    # O(frames) whatever d: a tiny d would make the list of multiples huge.
    level = np.floor(_path_length(v) / d)
    crossings = np.nonzero(level[1:] > level[:-1])[0] + 1
    ends = np.array([0, frames - 1], dtype=np.int64)
    boundaries = np.union1d(crossings.astype(np.int64), ends)
    return _limit_lag(boundaries, int(max_lag))


def _limit_lag(boundaries: np.ndarray, max_lag: int) -> np.ndarray:
    """Insert boundaries every ``max_lag`` frames into every longer gap."""
    starts = boundaries[:-1]
    gaps = np.diff(boundaries)
    extra = (gaps - 1) // max_lag  # inserts needed so no piece exceeds max_lag
    if not extra.any():
        return boundaries
    owner = np.repeat(np.arange(starts.shape[0]), extra)
    # Position of each insert within its gap: 1, 2, ... extra[g].
    first_of_gap = np.cumsum(extra) - extra
    step = np.arange(owner.shape[0]) - first_of_gap[owner] + 1
    inserted = starts[owner] + step * max_lag
    return np.union1d(boundaries, inserted)
