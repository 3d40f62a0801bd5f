"""Posture table construction (informative, 8.4.1, eq. 8-11).

A posture table of one group is a codebook of training frames spread at
least ``d`` apart in *joint-position* space (the seed found positions work
better than angles), each stored with the frame's DOF angles so a decoder
can animate it. Entries are chosen by the seed's greedy pass: scan the
training frames in order and keep a frame when its position vector is at
least ``d`` away (L2, a = b = 1 in 8-11) from every entry kept so far.

The seed's (8-11) keeps pairs with squared distance ``> d^2``; we keep at
``>= d`` so that ``d = 0`` keeps every frame and "discarded" means "closer
than d to a kept entry". The two differ only on exact ties.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from .vq import GreedySpread, checked_array, checked_number, fit_to_max_entries, greedy_spread, sq_distances

__all__ = ["PostureTableData", "select_postures", "select_postures_fitted", "build_posture_table"]


@dataclass
class PostureTableData:
    """One group's posture table: entry m is training frame ``frames[m]``.

    ``angles`` (M, K) and ``positions`` (M, P) are float64; ``distance`` is
    the spacing actually used (larger than requested when ``max_entries``
    forced it up).
    """

    angles: np.ndarray
    positions: np.ndarray
    frames: np.ndarray
    distance: float

    @property
    def num_entries(self) -> int:
        return int(self.frames.shape[0])


def select_postures(positions, distance: float, *, max_entries: int | None = None) -> np.ndarray:
    """Indices (increasing, int64) of the training frames kept by the greedy pass.

    ``positions`` is (frames, P). Exactly the result of the naive O(N^2)
    loop, in a fraction of its time. With ``max_entries``, when more than
    that would be kept, the distance is raised by bisection (see
    :func:`select_postures_fitted`).
    """
    return select_postures_fitted(positions, distance, max_entries=max_entries)[0]


def select_postures_fitted(positions, distance: float, *,
                           max_entries: int | None = None) -> tuple[np.ndarray, float]:
    """Like :func:`select_postures`, also returning the distance used.

    The greedy pass compares squared distances with ``distance * distance``;
    a distance raised by the bisection is returned as the square root of
    the squared threshold actually used.

    Over the limit, the distance grows geometrically by bisection between
    ``distance`` and one that keeps a single entry, to within 0.1 %, and the
    table of the smallest fitting distance tried is returned. The greedy
    count is not strictly monotone in ``d``, so that is a deterministic
    fitting table near the limit, not necessarily the largest possible.
    """
    where = "select_postures"
    p = checked_array(positions, name="positions", where=where, ndim=2)
    distance = checked_number(distance, name="distance", where=where)
    if p.shape[0] == 0:
        raise ParameterError(f"{where}: positions has no frames")
    if max_entries is None:
        return greedy_spread(p, distance * distance), distance
    if isinstance(max_entries, bool) or not isinstance(max_entries, (int, np.integer)) \
            or max_entries < 1:
        raise ParameterError(f"{where}: max_entries must be >= 1, got {max_entries}")

    spread = GreedySpread(p)

    def select(sq_threshold: float, limit: int | None):
        return spread.run(sq_threshold, limit=limit)

    # Every frame is within this of frame 0 (kept first), so it keeps one entry.
    upper = 2.0 * float(sq_distances(p[0], p).max()) + np.finfo(np.float64).tiny
    kept, sq_used = fit_to_max_entries(select, distance * distance, max_entries, upper)
    # sqrt(d * d) can come out below d: d * d rounds, and underflows to 0 for d < 1e-154
    return kept, max(distance, float(np.sqrt(sq_used)))


def build_posture_table(angles, positions, distance: float, *,
                        max_entries: int | None = None) -> PostureTableData:
    """The posture table of one group from its training frames.

    ``angles`` (frames, K): the group's DOF values; ``positions`` (frames, P):
    the flattened x, y, z world positions of its joints, from forward
    kinematics. Both rows of a kept frame go into the table.
    """
    where = "build_posture_table"
    a = checked_array(angles, name="angles", where=where, ndim=2)
    p = checked_array(positions, name="positions", where=where, ndim=2)
    if a.shape[0] != p.shape[0]:
        raise ParameterError(f"{where}: angles has {a.shape[0]} frames, positions {p.shape[0]}")
    frames, used = select_postures_fitted(p, distance, max_entries=max_entries)
    return PostureTableData(angles=a[frames].copy(), positions=p[frames].copy(),
                            frames=frames, distance=used)

