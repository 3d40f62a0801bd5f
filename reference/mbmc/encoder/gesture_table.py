"""Gesture table construction and matching (informative, 8.4.2, eq. 8-12, 8-13).

A gesture table of one group is a codebook of training segments, each
time-normalised to the same length L (30 samples at 30 Hz in the seed) and
stored as an (L, K) array of the group's DOF values. Segments are compared
with the weighted mean-square measure of (8-12),

    eps = sum_{n=1..L} w(n) sum_{j=0..K-1} (theta_j(n) - theta'_j(n))^2,

whose window (8-13) weights the ends of a segment more than its interior
(a >= b; a == b is a constant window):

    w(n) = b + (a - b) / n            for 1 <= n <= L/2,
    w(n) = b + (a - b) / (L - n + 1)  for L/2 < n <= L.

Units. ``eps`` is in the squared DOF units summed over L samples and K
DOFs (degrees^2 for rotations), so the same threshold means different
things for different L, K and windows. Every function here therefore takes
``measure``:

* ``"sum"``: eps itself, as (8-12) writes it;
* ``"mean"``: eps / (K * sum_n w(n)), the weighted mean squared difference
  per sample and DOF (degrees^2); with a == b it is the plain MSE. It
  compares like with like across groups.

The seed's thresholds (e = 5 for the dance sequence) are small for the
"sum" form in degrees^2 (5 deg^2 over 30 x K values); they read naturally
as a per-sample-per-DOF mean (RMS about 2.2 degrees).

The table is built by the seed's greedy pass: scan the segments in order
and keep one unless it is closer than the threshold (eps < threshold) to a
segment already kept.
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from .vq import (GreedySpread, checked_array, checked_number, fit_to_max_entries, greedy_spread,
                 nearest_entries_weighted, sq_distances)

__all__ = [
    "GESTURE_MEASURES",
    "gesture_window",
    "gesture_distance",
    "select_gestures",
    "select_gestures_fitted",
    "nearest_gesture",
    "nearest_gestures",
]

GESTURE_MEASURES = ("sum", "mean")


def gesture_window(length: int, a: float = 1.0, b: float = 1.0) -> np.ndarray:
    """w(n) of (8-13) for n = 1..length, as a float64 array indexed n-1.

    Symmetric (w(n) = w(length + 1 - n)); the ends weigh a, the interior
    tends to b.
    """
    where = "gesture_window"
    if isinstance(length, bool) or not isinstance(length, (int, np.integer)) or length < 1:
        raise ParameterError(f"{where}: length must be an integer >= 1, got {length!r}")
    a = checked_number(a, name="a", where=where, positive=True)
    b = checked_number(b, name="b", where=where)
    if a < b:
        raise ParameterError(f"{where}: (8-13) needs a >= b, got a={a!r}, b={b!r}")
    n = np.arange(1, length + 1, dtype=np.float64)
    # 2 n <= L is "n <= L/2" without rounding L/2.
    first_half = 2 * np.arange(1, length + 1) <= length
    return b + (a - b) / np.where(first_half, n, length - n + 1)


def gesture_distance(first, second, weights, *, measure: str = "sum") -> float:
    """eps of (8-12) between two (L, K) segments under the window ``weights`` (L,).

    ``measure="mean"`` divides by K * sum(weights) (see the module text).
    """
    where = "gesture_distance"
    x = checked_array(first, name="first", where=where, ndim=2)
    y = checked_array(second, name="second", where=where, ndim=2)
    if x.shape != y.shape:
        raise ParameterError(f"{where}: segments differ in shape, {x.shape} and {y.shape}")
    flat_w = _flat_weights(weights, x.shape, where)
    eps = float(sq_distances(x.reshape(-1), y.reshape(1, -1), flat_w)[0])
    return eps / _mean_divisor(flat_w) if _checked_measure(measure, where) == "mean" else eps


def select_gestures(segments, threshold: float, *, a: float = 1.0, b: float = 1.0,
                    max_entries: int | None = None, measure: str = "sum") -> np.ndarray:
    """Indices (increasing, int64) of the (S, L, K) segments kept by the greedy pass.

    ``threshold`` is in ``measure`` units. With ``max_entries``, when more
    would be kept the threshold is raised by bisection (see
    :func:`select_gestures_fitted`).
    """
    return select_gestures_fitted(segments, threshold, a=a, b=b, max_entries=max_entries,
                                  measure=measure)[0]


def select_gestures_fitted(segments, threshold: float, *, a: float = 1.0, b: float = 1.0,
                           max_entries: int | None = None,
                           measure: str = "sum") -> tuple[np.ndarray, float]:
    """Like :func:`select_gestures`, also returning the threshold used (same units).

    Over the limit, the threshold grows geometrically by bisection, to
    within 0.1 %, between ``threshold`` and one that keeps a single
    segment; the table of the smallest fitting threshold tried is returned
    (deterministic; not necessarily the largest table that fits, since the
    greedy count is not strictly monotone in the threshold).
    """
    where = "select_gestures"
    flat, flat_w = _flatten_segments(segments, a, b, where, "segments")
    t = checked_number(threshold, name="threshold", where=where)
    scale = _mean_divisor(flat_w) if _checked_measure(measure, where) == "mean" else 1.0
    if flat.shape[0] == 0:
        raise ParameterError(f"{where}: there are no segments")
    if max_entries is None:
        return greedy_spread(flat, t * scale, weights=flat_w), t
    if isinstance(max_entries, bool) or not isinstance(max_entries, (int, np.integer)) \
            or max_entries < 1:
        raise ParameterError(f"{where}: max_entries must be an integer >= 1, got {max_entries!r}")

    spread = GreedySpread(flat, weights=flat_w)

    def select(sum_threshold: float, limit: int | None):
        return spread.run(sum_threshold, limit=limit)

    # Every segment is within this of segment 0 (kept first): one entry.
    upper = 2.0 * float(sq_distances(flat[0], flat, flat_w).max()) + np.finfo(np.float64).tiny
    kept, used = fit_to_max_entries(select, t * scale, max_entries, upper)
    return kept, used / scale


def nearest_gesture(query, table, a: float = 1.0, b: float = 1.0, *,
                    measure: str = "sum") -> tuple[int, float]:
    """Closest entry of ``table`` (M, L, K) to one (L, K) segment by (8-12).

    Returns ``(index, error)``, ties to the lowest index, error in
    ``measure`` units.
    """
    q = checked_array(query, name="query", where="nearest_gesture", ndim=2)
    indices, errors = nearest_gestures(q[None], table, a, b, measure=measure)
    return int(indices[0]), float(errors[0])


def nearest_gestures(queries, table, a: float = 1.0, b: float = 1.0, *,
                     measure: str = "sum") -> tuple[np.ndarray, np.ndarray]:
    """Batched :func:`nearest_gesture`: queries (N, L, K) -> (indices (N,), errors (N,))."""
    where = "nearest_gestures"
    flat_t, flat_w = _flatten_segments(table, a, b, where, "table")
    q = checked_array(queries, name="queries", where=where, ndim=3)
    entry_shape = np.shape(table)[1:]
    if q.shape[1:] != entry_shape:
        raise ParameterError(f"{where}: queries are {q.shape[1:]} segments, "
                             f"table entries {entry_shape}")
    indices, eps = nearest_entries_weighted(q.reshape(q.shape[0], flat_t.shape[1]), flat_t, flat_w)
    if _checked_measure(measure, where) == "mean":
        eps = eps / _mean_divisor(flat_w)
    return indices, eps


def _flatten_segments(segments, a, b, where: str, name: str) -> tuple[np.ndarray, np.ndarray]:
    """(S, L, K) segments as (S, L*K) rows and the window repeated per DOF."""
    s = checked_array(segments, name=name, where=where, ndim=3)
    if s.shape[1] < 1 or s.shape[2] < 1:
        raise ParameterError(f"{where}: {name} must be (S, L >= 1, K >= 1), got {s.shape}")
    window = gesture_window(s.shape[1], a, b)
    return s.reshape(s.shape[0], s.shape[1] * s.shape[2]), np.repeat(window, s.shape[2])


def _flat_weights(weights, shape: tuple[int, int], where: str) -> np.ndarray:
    w = checked_array(weights, name="weights", where=where, ndim=1)
    if w.shape[0] != shape[0]:
        raise ParameterError(f"{where}: weights has {w.shape[0]} values, segments "
                             f"have {shape[0]} samples")
    if (w < 0).any():
        raise ParameterError(f"{where}: weights must be non-negative")
    return np.repeat(w, shape[1])


def _mean_divisor(flat_weights: np.ndarray) -> float:
    """K * sum_n w(n): the sum of the repeated per-value weights."""
    total = float(flat_weights.sum())
    if total <= 0:
        raise ParameterError("gesture measure 'mean': the weights sum to zero")
    return total


def _checked_measure(measure: str, where: str) -> str:
    if measure not in GESTURE_MEASURES:
        raise ParameterError(f"{where}: measure must be one of {GESTURE_MEASURES}, "
                             f"got {measure!r}")
    return measure
