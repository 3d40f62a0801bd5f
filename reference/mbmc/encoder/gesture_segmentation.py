"""Gesture level segmentation (seed 8.2.2), informative encoder algorithm.

A *gesture* is the motion of one DOF group between two successive (almost)
stationary moments.  The group's scalar speed omega(n) (8-2) is the length
of the vector of its DOF derivatives; its acceleration alpha(n) (8-3) is the
derivative of omega.  A threshold zeta(n) (8-4) is a causal low-pass of the
speed scaled by beta.  Where the speed dips below the threshold (a *window
of interest*), the negative-to-positive zero crossings of alpha are speed
minima and so candidate boundaries; by default each window contributes the
candidate of lowest speed (``candidates_per_window="all"`` keeps them all).

Length control, in the seed's words and ours:

* min_length: a candidate closer than ``min_length`` frames to the previous
  accepted boundary, or to the end of the region being segmented, is
  discarded (greedy, in time order).
* max_length: a segment longer than ``max_length`` is re-segmented on its
  own, with beta raised by ``beta_step``, recursively, until beta would pass
  ``beta_max``; then the recursion unwinds and the segment is kept.
* absolute_max_length (the stream level's limit): any segment still longer
  than this is cut into the fewest equal pieces (lengths differing by at
  most one) that fit.  The seed allows long segments to be "subdivided by
  other means"; the level makes it compulsory.

Guarantees of :func:`gesture_segment` on a clip of ``frames`` samples
(segment length = difference of consecutive boundaries):

1. boundaries are strictly increasing ints, first 0, last ``frames - 1``
   (a one-frame clip gives ``[0]`` and no segments);
2. every length is in ``[1, absolute_max_length]``;
3. **min_length exception rule**: every length is >= ``min_length``, except
   when the whole clip is shorter (``frames - 1 < min_length``), in which
   case the result is the single segment ``[0, frames - 1]``;
4. a length above ``max_length`` only occurs where the recursion reached
   ``beta_max`` without finding an admissible speed minimum (typically a
   hold, or very slow drift); it is still <= ``absolute_max_length``.

Rule 3 holds for the evenly subdivided pieces too because the parameters
require ``2 * min_length <= absolute_max_length + 1``.

The input is one group's DOF values, (frames, K); rotations should be
unwrapped first (``mbmc.motion.signal.unwrap_angles``).  K = 0 is allowed:
a group with no DOFs on this skeleton never moves.  The thresholds are
relative, so a common scale of all DOFs does not matter; but omega adds
the DOFs' speeds as they are, so in a group that mixes translations and
rotations the unit of length sets their relative weight.  Deterministic: plain
numpy arithmetic, no randomness, ties broken towards the earlier frame.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from decimal import Decimal, localcontext
from functools import lru_cache

import numpy as np

from ..errors import ParameterError
from .derivatives import apply_taps, least_squares_derivative

REFERENCE_RATE = 30.0  # frame rate at which the frame-based defaults are stated
FILTER_SHAPES = ("hann", "box")
CANDIDATE_RULES = ("lowest", "all")
_BETA_EPS = 1e-9       # tolerance when counting beta steps up to beta_max


@dataclass(frozen=True)
class GestureSegmentationParams:
    """Encoder options of the gesture segmentation; defaults are for 30 Hz.

    Use :meth:`for_frame_rate` for other rates.
    """

    #: Samples in the least-squares cubic derivative window (odd). The seed's 7.
    window: int = 7
    #: M of (8-4): length in frames of the causal low-pass h(k) of the speed.
    filter_length: int = 15
    #: Shape of h(k): "hann" (smooth) or "box" (moving average); normalised to unit sum.
    filter_shape: str = "hann"
    #: beta of (8-4) at the top level of the recursion.
    beta: float = 1.0
    #: How much beta grows per level when a segment is too long.
    beta_step: float = 0.1
    #: Largest beta tried; beyond it a long segment is kept as it is.
    beta_max: float = 3.0
    #: Which speed minima of one window of interest are candidates: "lowest" (the
    #: one of least speed; fewer, more even segments) or "all" (every minimum in the
    #: window, thinned only by min_length; about 30% more segments on real capture).
    candidates_per_window: str = "lowest"
    #: Shortest segment, in frames.
    min_length: int = 4
    #: Longest segment the recursion aims for, in frames (the seed's one second).
    max_length: int = 30
    #: Stream level limit: no segment is ever longer (long ones are split evenly).
    absolute_max_length: int = 64

    def __post_init__(self) -> None:
        self._check()

    def _check(self) -> None:
        def bad(message: str) -> ParameterError:
            return ParameterError(f"gesture segmentation: {message}")

        ints = ("window", "filter_length", "min_length", "max_length", "absolute_max_length")
        for name in ints:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
                raise bad(f"{name} must be an integer, got {value!r}")
        if self.window < 5 or self.window % 2 == 0:
            raise bad(f"window must be an odd number >= 5 (a cubic needs redundancy), "
                      f"got {self.window}")
        if self.filter_length < 1:
            raise bad(f"filter_length must be >= 1, got {self.filter_length}")
        if self.filter_shape not in FILTER_SHAPES:
            raise bad(f"filter_shape must be one of {FILTER_SHAPES}, got {self.filter_shape!r}")
        if self.candidates_per_window not in CANDIDATE_RULES:
            raise bad(f"candidates_per_window must be one of {CANDIDATE_RULES}, "
                      f"got {self.candidates_per_window!r}")
        for name in ("beta", "beta_step", "beta_max"):
            value = getattr(self, name)
            if not isinstance(value, (int, float, np.floating)) or not np.isfinite(value):
                raise bad(f"{name} must be a finite number, got {value!r}")
        if self.beta <= 0 or self.beta_step <= 0:
            raise bad(f"beta ({self.beta}) and beta_step ({self.beta_step}) must be > 0")
        if self.beta_max < self.beta:
            raise bad(f"beta_max ({self.beta_max}) must be >= beta ({self.beta})")
        if not 1 <= self.min_length <= self.max_length <= self.absolute_max_length:
            raise bad(f"need 1 <= min_length ({self.min_length}) <= max_length "
                      f"({self.max_length}) <= absolute_max_length ({self.absolute_max_length})")
        if 2 * self.min_length > self.absolute_max_length + 1:
            raise bad(f"min_length ({self.min_length}) must be at most "
                      f"(absolute_max_length + 1) / 2 so long segments can be split evenly")

    @property
    def beta_levels(self) -> int:
        """Number of beta values tried: beta, beta + step, ... <= beta_max."""
        return int(np.floor((self.beta_max - self.beta) / self.beta_step + _BETA_EPS)) + 1

    def beta_at(self, level: int) -> float:
        """beta at recursion depth ``level`` (computed, not accumulated, so exact steps)."""
        return self.beta + level * self.beta_step

    def for_frame_rate(self, rate: float) -> GestureSegmentationParams:
        """These parameters, read as 30 Hz values, rescaled to ``rate`` Hz.

        Frame counts (window, filter_length, min_length, max_length) keep
        their duration; the window stays odd and >= 5.  ``absolute_max_length``
        is a level limit in frames and is not scaled, so max_length is capped
        by it (and min_length by the even-split rule).  beta is unitless.
        """
        if not isinstance(rate, (int, float)) or not np.isfinite(rate) or rate <= 0:
            raise ParameterError(f"gesture segmentation: frame rate must be > 0, got {rate!r}")
        scale = rate / REFERENCE_RATE
        half = max(2, int(round((self.window - 1) / 2 * scale)))
        cap = self.absolute_max_length
        max_length = min(cap, max(1, int(round(self.max_length * scale))))
        min_length = min((cap + 1) // 2, max_length, max(1, int(round(self.min_length * scale))))
        return replace(self, window=2 * half + 1,
                       filter_length=max(1, int(round(self.filter_length * scale))),
                       min_length=min_length, max_length=max_length)


def speed_and_acceleration(values: np.ndarray, window: int = 7) -> tuple[np.ndarray, np.ndarray]:
    """omega(n) (8-2) and alpha(n) (8-3) of one group, per frame.

    ``values`` is (frames, K).  Each DOF is differentiated with the
    least-squares cubic over ``window`` samples; omega is the Euclidean norm
    of those derivatives; alpha is omega differentiated the same way (not the
    norm of the DOF accelerations, as the seed stresses).
    """
    theta = _as_group_values(values)
    theta_dot = least_squares_derivative(theta, window)
    # Sum of squares column by column, in DOF order: the same on every machine
    # (einsum / BLAS may reassociate).
    sum_squares = np.zeros(theta.shape[0])
    for j in range(theta_dot.shape[1]):
        sum_squares = sum_squares + theta_dot[:, j] * theta_dot[:, j]
    omega = np.sqrt(sum_squares)
    alpha = least_squares_derivative(omega, window)
    return omega, alpha


def lowpass_kernel(length: int, shape: str = "hann") -> np.ndarray:
    """h(k), k = 0..length-1, of (8-4), normalised to unit sum (a new array)."""
    return _lowpass_kernel(length, shape).copy()


@lru_cache(maxsize=64)
def _lowpass_kernel(length: int, shape: str) -> np.ndarray:
    """The kernel, computed once per (length, shape): every group of every
    clip segmented at one frame rate uses the same taps.

    "hann" is sin^2(pi (k+1) / (length+1)) (the Hann window without its zero
    end points, so every tap counts).  Its taps are computed in 40-digit
    decimal arithmetic and rounded once, so they do not depend on the
    platform's libm.
    """
    if shape == "box":
        return np.full(length, 1.0 / length)
    if shape != "hann":
        raise ParameterError(f"gesture segmentation: unknown filter shape {shape!r}")
    with localcontext() as ctx:
        ctx.prec = 40
        taps = [(1 - _cos_decimal(2 * _PI * (k + 1) / (length + 1))) / 2 for k in range(length)]
        total = sum(taps)
        return np.array([float(tap / total) for tap in taps], dtype=np.float64)


_TAYLOR_STOP = Decimal("1e-45")   # below the 40-digit precision of the sum
_PI = Decimal("3.14159265358979323846264338327950288419716939937510")


def _cos_decimal(x: Decimal) -> Decimal:
    """cos(x) by its Taylor series in the current decimal context (|x| <= 2 pi)."""
    term, total, k = Decimal(1), Decimal(1), 0
    while True:
        k += 2
        term = -term * x * x / (k * (k - 1))
        if abs(term) < _TAYLOR_STOP:
            return total
        total += term


def smoothed_speed(omega: np.ndarray, params: GestureSegmentationParams) -> np.ndarray:
    """sum_k omega(n-k) h(k): the threshold of (8-4) before scaling by beta.

    Causal.  For the first M-1 frames, where omega(n-k) does not exist, the
    sum runs over the taps that do and is divided by their weight, so the
    threshold starts at the speed's level instead of ramping up from zero.
    """
    omega = np.asarray(omega, dtype=np.float64)
    h = _lowpass_kernel(params.filter_length, params.filter_shape)
    frames = omega.shape[0]
    # Zero history before frame 0, then a causal FIR applied tap by tap
    # (np.convolve's inner product is BLAS-dependent).
    padded = np.concatenate((np.zeros(h.shape[0] - 1), omega))
    filtered = apply_taps(padded, h[::-1].copy())
    weight = np.ones(frames)
    head = min(frames, h.shape[0])
    weight[:head] = np.cumsum(h)[:head]
    return filtered / weight


def threshold(omega: np.ndarray, params: GestureSegmentationParams,
              beta: float | None = None) -> np.ndarray:
    """zeta(n) of (8-4): ``beta`` (default ``params.beta``) times the smoothed speed."""
    return (params.beta if beta is None else beta) * smoothed_speed(omega, params)


def gesture_segment(values: np.ndarray,
                    params: GestureSegmentationParams | None = None) -> np.ndarray:
    """Boundary frames of the gesture segmentation of one group's (frames, K) values.

    Returns an int64 array; see the module docstring for the guarantees.
    """
    params = GestureSegmentationParams() if params is None else params
    theta = _as_group_values(values)
    frames = theta.shape[0]
    if frames == 1:
        return np.zeros(1, dtype=np.int64)
    omega, alpha = speed_and_acceleration(theta, params.window)
    state = _Signals(omega, alpha, smoothed_speed(omega, params), params)
    boundaries = state.segment(0, frames - 1, level=0)
    return _subdivide_long(np.asarray(boundaries, dtype=np.int64), params.absolute_max_length)


def normalise_segment(segment_values: np.ndarray, length: int = 30) -> np.ndarray:
    """Time-warp one segment to ``length`` samples by linear interpolation (8.4.2).

    ``segment_values`` is (n + 1, K): the segment including both boundary
    frames.  The result's first and last rows are exactly the boundary
    frames; row i samples the segment at position i * n / (length - 1).
    A single-frame segment is repeated.
    """
    seg = np.asarray(segment_values, dtype=np.float64)
    if seg.ndim != 2 or seg.shape[0] < 1:
        raise ParameterError(f"normalise_segment: need a (n+1, K) array with n >= 0, "
                             f"got shape {np.shape(segment_values)}")
    if isinstance(length, bool) or not isinstance(length, (int, np.integer)) or length < 2:
        raise ParameterError(f"normalise_segment: length must be an integer >= 2, got {length!r}")
    n = seg.shape[0] - 1
    if n == 0:
        return np.repeat(seg, length, axis=0)
    position = np.arange(length) * (n / (length - 1))
    left = np.minimum(np.floor(position).astype(np.int64), n - 1)
    frac = (position - left)[:, None]
    return seg[left] * (1.0 - frac) + seg[left + 1] * frac


# --------------------------------------------------------------------------- internals


def _as_group_values(values: np.ndarray) -> np.ndarray:
    try:
        theta = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"gesture segmentation: values are not numeric ({exc})") from None
    if theta.ndim != 2 or theta.shape[0] < 1:
        raise ParameterError(f"gesture segmentation: values must be (frames >= 1, K), "
                             f"got shape {theta.shape}")
    if not np.all(np.isfinite(theta)):
        frame = int(np.argwhere(~np.isfinite(theta))[0, 0])
        raise ParameterError(f"gesture segmentation: non-finite value at frame {frame}")
    return theta


class _Signals:
    """The beta-independent signals of one group and the recursive segmentation."""

    def __init__(self, omega: np.ndarray, alpha: np.ndarray, smooth: np.ndarray,
                 params: GestureSegmentationParams):
        self.omega = omega
        self.alpha = alpha
        self.smooth = smooth
        self.params = params
        self.levels = params.beta_levels

    def segment(self, start: int, stop: int, level: int) -> list[int]:
        """Boundaries of region [start, stop] (both included) at recursion ``level``."""
        p = self.params
        inner = self.admissible(self.candidates(start, stop, p.beta_at(level)), start, stop)
        bounds = [start, *inner, stop]
        result = [start]
        for left, right in zip(bounds[:-1], bounds[1:]):
            if right - left > p.max_length and level + 1 < self.levels:
                result.extend(self.segment(left, right, level + 1)[1:])
            else:
                result.append(right)
        return result

    def candidates(self, start: int, stop: int, beta: float) -> np.ndarray:
        """Speed minima in the windows of interest strictly inside (start, stop), in time
        order: the lowest of each window, or all of them (``candidates_per_window``)."""
        lo, hi = start + 1, stop          # interior frames lo .. hi-1
        if hi - lo < 1:
            return np.empty(0, dtype=np.int64)
        omega = self.omega
        below = omega[lo:hi] < beta * self.smooth[lo:hi]
        edges = np.diff(np.concatenate(([0], below.astype(np.int8), [0])))
        run_start = np.flatnonzero(edges == 1) + lo       # first frame of each window
        run_stop = np.flatnonzero(edges == -1) + lo       # one past its last frame
        if run_start.size == 0:
            return np.empty(0, dtype=np.int64)
        # alpha crosses from negative to non-negative between n-1 and n.
        n = np.arange(lo, hi)
        crossing = n[(self.alpha[n - 1] < 0) & (self.alpha[n] >= 0)]
        run = np.searchsorted(run_start, crossing, side="right") - 1
        inside = (run >= 0) & (crossing < run_stop[np.maximum(run, 0)])
        crossing, run = crossing[inside], run[inside]
        if crossing.size == 0:
            return np.empty(0, dtype=np.int64)
        # The minimum lies between n-1 and n: take the slower of the two (n-1 on ties),
        # staying inside the region.
        earlier = crossing - 1
        point = np.where((earlier > start) & (omega[earlier] <= omega[crossing]), earlier, crossing)
        if self.params.candidates_per_window == "all":
            return np.unique(point)
        # Lowest speed per window; lexsort keys are last-major: run, then speed, then frame.
        order = np.lexsort((point, omega[point], run))
        first_of_run = np.concatenate(([True], run[order][1:] != run[order][:-1]))
        return np.sort(point[order][first_of_run])

    def admissible(self, candidates: np.ndarray, start: int, stop: int) -> list[int]:
        """Greedy min_length filter: keep a candidate if far enough from the last kept
        boundary and from ``stop``."""
        min_length = self.params.min_length
        kept: list[int] = []
        last = start
        for c in candidates.tolist():
            if c - last >= min_length and stop - c >= min_length:
                kept.append(c)
                last = c
        return kept


def _subdivide_long(boundaries: np.ndarray, cap: int) -> np.ndarray:
    """Split every segment longer than ``cap`` into ceil(length / cap) near-equal pieces."""
    lengths = np.diff(boundaries)
    if lengths.size == 0 or lengths.max() <= cap:
        return boundaries
    out = [boundaries[:1]]
    for left, length in zip(boundaries[:-1].tolist(), lengths.tolist()):
        pieces = -(-length // cap)
        out.append(left + (np.arange(1, pieces + 1) * length) // pieces)
    return np.concatenate(out).astype(np.int64)
