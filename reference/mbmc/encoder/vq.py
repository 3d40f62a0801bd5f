"""Vector quantisation for the posture and gesture tables (informative, 8.4).

Both tables of the seed are codebooks of vectors: a posture entry is the
flattened x, y, z positions of a group's joints (8.4.1), a gesture entry a
time-normalised segment flattened to L*K values (8.4.2). This module holds
what the two share:

* the one *canonical* distance, a (weighted) sum of squared differences,
  :func:`sq_distances`; every keep/discard or nearest-entry decision is
  taken on this value, so results do not depend on BLAS, chunk sizes or
  the number of threads (invariant 3, deterministic encoder);
* :func:`nearest_entries` / :func:`nearest_entries_weighted`: exact argmin,
  ties to the lowest index (8.4.3, 8.4.4);
* :func:`greedy_spread`: the seed's greedy O(N^2) codebook pass, exact but
  vectorised;
* :func:`fit_to_max_entries`: raise a threshold by bisection until a
  codebook fits a size limit.

Speed comes from screening with the expansion |x|^2 + |y|^2 - 2 x.y (one
matrix product per chunk) together with a rigorous bound on its rounding
error. A pair whose screened value is clearly on one side of the threshold
is decided by it; only pairs inside the error band are recomputed with the
canonical formula. The decisions are therefore exactly those of the naive
loop that calls :func:`sq_distances` on every pair.
"""

from __future__ import annotations

from typing import Callable

import numpy as np
from threadpoolctl import threadpool_limits

from ..errors import ParameterError

__all__ = [
    "checked_array",
    "checked_number",
    "sq_distances",
    "nearest_entries",
    "nearest_entries_weighted",
    "greedy_spread",
    "GreedySpread",
    "fit_to_max_entries",
]

# Upper bound on the elements of one screening matrix (float64): 2^21 * 8 B
# = 16 MiB, a handful of which exist at once. Keeps memory flat whatever N.
_SCREEN_ELEMENTS = 1 << 21
# Candidate rows screened together by the greedy pass. The in-chunk scan
# costs chunk^2, the screen against the kept rows chunk x kept; 512 was the
# best of 256..2048 on 54,000 frames here.
_MIN_CHUNK, _MAX_CHUNK = 64, 512
# Upper bound on the elements gathered at once for exact recomputation.
_GATHER_ELEMENTS = 1 << 21
_EPS = np.finfo(np.float64).eps


def checked_array(value, *, name: str, where: str, ndim: int) -> np.ndarray:
    """``value`` as a finite float64 array of ``ndim`` dimensions, or a
    ParameterError naming the function (``where``) and the argument."""
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"{where}: {name} is not a numeric array ({exc})") from None
    if array.ndim != ndim:
        raise ParameterError(f"{where}: {name} must have {ndim} dimensions, "
                             f"got shape {array.shape}")
    if not np.isfinite(array).all():
        raise ParameterError(f"{where}: {name} contains NaN or infinite values")
    return np.ascontiguousarray(array)


def checked_number(value, *, name: str, where: str, positive: bool = False) -> float:
    """``value`` as a finite float that is >= 0 (> 0 when ``positive``), or a
    ParameterError naming the function and the argument."""
    try:
        number = float("nan") if isinstance(value, bool) else float(value)
    except (TypeError, ValueError):
        number = float("nan")
    if not np.isfinite(number) or number < 0 or (positive and number == 0):
        bound = "> 0" if positive else ">= 0"
        raise ParameterError(f"{where}: {name} must be a finite number {bound}, got {value!r}")
    return number


def _checked_weights(weights, dim: int, where: str) -> np.ndarray | None:
    if weights is None:
        return None
    w = checked_array(weights, name="weights", where=where, ndim=1)
    if w.shape[0] != dim:
        raise ParameterError(f"{where}: weights has {w.shape[0]} values, vectors have {dim}")
    if (w < 0).any():
        raise ParameterError(f"{where}: weights must be non-negative")
    return w


def sq_distances(x: np.ndarray, table: np.ndarray, weights: np.ndarray | None = None) -> np.ndarray:
    """The canonical distance: sum_j w_j (x_j - t_j)^2 for every row t.

    ``x`` is (D,) or (R, D) matched row by row with ``table`` (R, D). The
    reduction runs along the last, contiguous axis, so one pair gives the
    same bits whatever else is in the batch.
    """
    diff = np.subtract(table, x)
    np.multiply(diff, diff, out=diff)
    if weights is not None:
        np.multiply(diff, weights, out=diff)
    return diff.sum(axis=-1)


class _Screen:
    """Vectors prepared for screening: moved by ``origin``, scaled by sqrt(w),
    with their squared norms.

    For a pair, |approx - canonical| <= factor (|x|^2 + |y|^2), norms taken
    after the move, where approx is the expansion computed here. Moving to
    an origin near the data (the mean) keeps the norms, and so the band,
    small when the data sits far from zero (world positions, large root
    offsets). The terms of the bound: the expansion's rounding, below about
    (2 D + 4) eps (|x|^2 + |y|^2); the canonical sum's, below D eps times its
    value, which is at most 2 (|x|^2 + |y|^2); the move's, below
    4 eps (|x|^2 + |y|^2). The factor (8 D + 64) eps leaves a margin of two
    on top, which also covers sqrt(w) and the norms' own rounding.
    """

    def __init__(self, vectors: np.ndarray, weights: np.ndarray | None, origin: np.ndarray):
        moved = vectors - origin
        scaled = moved if weights is None else moved * np.sqrt(weights)
        self.norms = np.einsum("ij,ij->i", scaled, scaled)
        # [x, |x|^2, 1] . [-2 y, 1, |y|^2] = |x|^2 + |y|^2 - 2 x.y: the whole
        # expansion is one matrix product, with no full-size additions after it.
        ones = np.ones((vectors.shape[0], 1))
        self.left = np.hstack([scaled, self.norms[:, None], ones])
        self.right = np.hstack([-2.0 * scaled, ones, self.norms[:, None]])
        self.factor = (8 * vectors.shape[1] + 64) * _EPS

    def approx(self, rows: np.ndarray, other: "_Screen", cols) -> tuple[np.ndarray, float]:
        """Screened distances for rows x cols, and one error bound for all of
        them, from the largest norms: looser than a bound per pair, but the
        band stays far narrower than any useful threshold and no per-pair
        bound matrix has to be built."""
        value = self.left[rows] @ other.right[cols].T
        na, nb = self.norms[rows], other.norms[cols]
        largest = (na.max() if na.shape[0] else 0.0) + (nb.max() if nb.shape[0] else 0.0)
        return value, float(largest * self.factor + np.finfo(np.float64).tiny)


def _exact_pairs(a: np.ndarray, ai: np.ndarray, b: np.ndarray, bi: np.ndarray,
                 weights: np.ndarray | None) -> np.ndarray:
    """Canonical distances of the pairs (a[ai[k]], b[bi[k]]), in pieces."""
    out = np.empty(ai.shape[0], dtype=np.float64)
    step = max(1, _GATHER_ELEMENTS // max(1, a.shape[1]))
    for start in range(0, ai.shape[0], step):
        sl = slice(start, start + step)
        out[sl] = sq_distances(a[ai[sl]], b[bi[sl]], weights)
    return out


def nearest_entries(query_positions, table_positions) -> tuple[np.ndarray, np.ndarray]:
    """Nearest table row (L2) of every query row (8.4.3).

    Returns ``(indices, distances)``: int64 (N,) and float64 (N,) Euclidean
    distances (square root of the canonical squared distance). Ties go to
    the lowest index.
    """
    indices, sq = _nearest("nearest_entries", query_positions, table_positions, None)
    return indices, np.sqrt(sq)


def nearest_entries_weighted(queries, table, weights) -> tuple[np.ndarray, np.ndarray]:
    """Nearest table row under sum_j w_j (q_j - t_j)^2, ties to the lowest
    index. Returns ``(indices, weighted squared distances)``; used for the
    gesture table with w = the window of (8-13) repeated over the DOFs."""
    return _nearest("nearest_entries_weighted", queries, table, weights)


def _nearest(where: str, queries, table, weights) -> tuple[np.ndarray, np.ndarray]:
    q = checked_array(queries, name="queries", where=where, ndim=2)
    t = checked_array(table, name="table", where=where, ndim=2)
    if t.shape[0] == 0:
        raise ParameterError(f"{where}: the table is empty")
    if q.shape[1] != t.shape[1]:
        raise ParameterError(f"{where}: queries have {q.shape[1]} values per row, "
                             f"table rows have {t.shape[1]}")
    w = _checked_weights(weights, t.shape[1], where)
    origin = t.mean(axis=0)
    qs, ts = _Screen(q, w, origin), _Screen(t, w, origin)
    indices = np.empty(q.shape[0], dtype=np.int64)
    dists = np.empty(q.shape[0], dtype=np.float64)
    all_cols = np.arange(t.shape[0])
    rows_per_chunk = max(1, _SCREEN_ELEMENTS // t.shape[0])
    for start in range(0, q.shape[0], rows_per_chunk):
        rows = np.arange(start, min(start + rows_per_chunk, q.shape[0]))
        value, bound = qs.approx(rows, ts, all_cols)
        # The true minimum is at most min(value) + bound; only entries whose
        # lower bound, value - bound, reaches it can be the argmin.
        ri, ci = np.nonzero(value <= value.min(axis=1)[:, None] + 2.0 * bound)
        exact = _exact_pairs(q, rows[ri], t, ci, w)
        # Per row: smallest exact distance, then lowest index.
        order = np.lexsort((ci, exact, ri))
        first = np.ones(order.shape[0], dtype=bool)
        first[1:] = ri[order[1:]] != ri[order[:-1]]
        pick = order[first]
        indices[rows[ri[pick]]] = ci[pick]
        dists[rows[ri[pick]]] = exact[pick]
    return indices, dists


def greedy_spread(vectors, threshold: float, *, weights=None, limit: int | None = None,
                  chunk: int | None = None) -> np.ndarray | None:
    """The seed's greedy codebook pass (8.4.1, 8.4.2), exact and vectorised.

    Scan the rows in order; keep a row when its canonical distance
    (:func:`sq_distances`, so squared units) to every row kept so far is
    ``>= threshold``. Returns the kept row indices (increasing, row 0 always
    kept when there is one), or None as soon as more than ``limit`` would
    be kept (so a bisection can give up on a threshold early). ``chunk``
    overrides the number of candidate rows screened at once (tests use it
    to cross chunk boundaries with little data).
    """
    return GreedySpread(vectors, weights=weights).run(threshold, limit=limit, chunk=chunk)


class GreedySpread:
    """The vectors of :func:`greedy_spread`, checked and prepared for
    screening once, for any number of passes (a bisection over thresholds
    runs a dozen on the same rows; preparing them is a full copy each)."""

    def __init__(self, vectors, *, weights=None):
        where = "greedy_spread"
        self.x = checked_array(vectors, name="vectors", where=where, ndim=2)
        self.w = _checked_weights(weights, self.x.shape[1], where)
        self.screen = _Screen(self.x, self.w, self.x.mean(axis=0) if self.x.shape[0] else 0.0)

    def run(self, threshold: float, *, limit: int | None = None,
            chunk: int | None = None) -> np.ndarray | None:
        t = checked_number(threshold, name="threshold", where="greedy_spread")
        # A pass is thousands of small matrix products (a chunk against the
        # kept rows); BLAS threads only add overhead to those, and on a busy
        # machine they made passes 4x slower (tools/bench_training.py). The
        # decisions do not depend on BLAS (see the module text), only the time.
        with threadpool_limits(limits=1, user_api="blas"):
            return _Spread(self, t, limit, chunk).run()


class _Spread:
    """State of one greedy pass: the kept rows so far and the chunk loop."""

    def __init__(self, prepared: GreedySpread, threshold, limit, chunk):
        self.x, self.w, self.screen = prepared.x, prepared.w, prepared.screen
        self.t, self.limit, self.chunk = threshold, limit, chunk
        self.kept = np.empty(self.x.shape[0], dtype=np.int64)
        self.count = 0

    def run(self) -> np.ndarray | None:
        start, n = 0, self.x.shape[0]
        while start < n:
            size = self.chunk or int(np.clip(_SCREEN_ELEMENTS // max(self.count, 1),
                                             _MIN_CHUNK, _MAX_CHUNK))
            rows = np.arange(start, min(start + size, n))
            survivors = rows[self._far_from_kept(rows)]
            self._scan_in_order(survivors)
            if self.limit is not None and self.count > self.limit:
                return None
            start = rows[-1] + 1
        return self.kept[:self.count].copy()

    def _far_from_kept(self, rows: np.ndarray) -> np.ndarray:
        """Mask of the rows at distance >= t from every row kept before this chunk."""
        if self.count == 0:
            return np.ones(rows.shape[0], dtype=bool)
        kept = self.kept[:self.count]
        value, bound = self.screen.approx(rows, self.screen, kept)
        # Decide rows on their nearest kept row first: one pass over the
        # matrix. Only rows whose minimum falls in the error band need more.
        nearest = value.min(axis=1)
        alive = nearest >= self.t - bound
        unsure = np.nonzero(alive & (nearest < self.t + bound))[0]
        if unsure.shape[0]:
            ri, ci = np.nonzero(value[unsure] < self.t + bound)
            exact = _exact_pairs(self.x, rows[unsure[ri]], self.x, kept[ci], self.w)
            alive[unsure[ri[exact < self.t]]] = False
        return alive

    def _scan_in_order(self, rows: np.ndarray) -> None:
        """The sequential part: each survivor against survivors kept before it."""
        if rows.shape[0] == 0:
            return
        value, bound = self.screen.approx(rows, self.screen, rows)
        earlier = np.tri(rows.shape[0], k=-1, dtype=bool)
        sure_close = (value < self.t - bound) & earlier
        maybe_close = (value < self.t + bound) & earlier & ~sure_close
        # A row near no earlier survivor is kept whatever happens before it.
        # A kept row rejects at once every later row surely close to it, so
        # the loop visits only rows still undecided, in order.
        keep = ~(sure_close | maybe_close).any(axis=1)
        rejected = sure_close[:, keep].any(axis=1)
        for i in np.nonzero(~keep & ~rejected)[0]:
            if rejected[i]:
                continue
            check = np.nonzero(maybe_close[i, :i] & keep[:i])[0]
            if check.shape[0] and (sq_distances(self.x[rows[i]], self.x[rows[check]], self.w)
                                   < self.t).any():
                rejected[i] = True
                continue
            keep[i] = True
            rejected |= sure_close[:, i]
        new = rows[keep]
        self.kept[self.count:self.count + new.shape[0]] = new
        self.count += new.shape[0]


def fit_to_max_entries(select: Callable[[float, int | None], np.ndarray | None],
                       threshold: float, max_entries: int, upper: float,
                       *, rel_tol: float = 1e-3) -> tuple[np.ndarray, float]:
    """Smallest threshold (to ``rel_tol``) >= ``threshold`` whose codebook
    has at most ``max_entries`` entries, found by bisection.

    ``select(t, limit)`` runs a greedy pass and returns the kept indices, or
    None when more than ``limit`` would be kept. ``upper`` must be a
    threshold known to keep a single entry. The greedy count is not strictly
    monotone in the threshold, so the result is *a* fitting threshold near
    the boundary, not necessarily the largest fitting codebook; it is
    deterministic because the sequence of trials depends only on the inputs.
    Returns ``(indices, threshold used)``.
    """
    kept = select(threshold, max_entries)
    if kept is not None:
        return kept, threshold
    lo, hi = threshold, upper
    best = select(hi, max_entries)
    if best is None:
        raise ParameterError(f"fit_to_max_entries: no threshold up to {upper} fits "
                             f"{max_entries} entries")
    if lo <= 0.0:
        # Geometric steps need a positive lower end; anything far below
        # the upper end will do, since it is only a starting bracket.
        lo = hi * 2.0 ** -40
        kept = select(lo, max_entries)
        if kept is not None:
            return kept, lo
    for _ in range(64):
        if hi <= lo * (1.0 + rel_tol):
            break
        mid = float(np.sqrt(lo * hi))  # thresholds span decades: bisect in log
        if not lo < mid < hi:
            break
        kept = select(mid, max_entries)
        if kept is None:
            lo = mid
        else:
            hi, best = mid, kept
    return best, hi
