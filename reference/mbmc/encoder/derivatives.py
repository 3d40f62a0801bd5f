"""Least-squares polynomial derivative of sampled signals (seed 8.2.2).

The seed estimates the speed of a DOF by fitting "a third order polynomial
through a set of points using a least squares solution" over a seven-sample
window and differentiating that polynomial analytically.  Fitting is linear
in the samples, so the derivative at every position of the window is a fixed
weighted sum of the window's samples: a Savitzky-Golay derivative filter.
We compute those weights once from the normal equations and apply them with
vectorised numpy.

Near the ends of a signal the centred window does not fit, so the first and
last ``window // 2`` samples use the first (last) full window and evaluate
the same fitted polynomial at their own, off-centre position.  Every
estimate is therefore exact for polynomials of degree <= ``order``.

Derivatives are per frame (time unit = one sample); multiply by the frame
rate for per-second values.

Machine independence.  The encoder must give the same bytes everywhere
(DESIGN.md invariant 3), and segment boundaries come from comparisons of
these floats.  So the weights are solved exactly in rational arithmetic and
rounded once to float, and they are applied tap by tap with elementwise
numpy operations (each IEEE-rounded, the same on every CPU) rather than
through BLAS matrix products, whose summation order varies by library.
"""

from __future__ import annotations

from fractions import Fraction
from functools import lru_cache

import numpy as np

from ..errors import ParameterError

DEFAULT_WINDOW = 7
DEFAULT_ORDER = 3


@lru_cache(maxsize=32)
def derivative_weights(window: int = DEFAULT_WINDOW, order: int = DEFAULT_ORDER) -> np.ndarray:
    """(window, window) matrix W: ``W[i] @ y`` is the derivative, at sample i
    of the window, of the least-squares polynomial of degree ``order`` fitted
    to the window's samples ``y``.  Exact rationals, each rounded once to float.
    """
    if window < 1 or order < 0 or order >= window:
        raise ParameterError(f"derivative window {window} must exceed polynomial order {order} "
                             f"(and both be positive)")
    # Positions are centred (t = i - (window-1)/2); with Fractions that is
    # exact, and it keeps the intermediate numbers small.
    t = [Fraction(2 * i - (window - 1), 2) for i in range(window)]
    vander = [[ti ** p for p in range(order + 1)] for ti in t]              # (window, order+1)
    normal = [[sum(row[p] * row[q] for row in vander) for q in range(order + 1)]
              for p in range(order + 1)]
    # Coefficients a = (V^T V)^-1 V^T y: solve for all of V^T's columns at once.
    fit = _solve_exact(normal, [[vander[i][p] for i in range(window)] for p in range(order + 1)])
    # d/dt sum_p a_p t^p = sum_p p a_p t^(p-1), evaluated at every window sample.
    weights = np.array([[float(sum(p * ti ** (p - 1) * fit[p][j] for p in range(1, order + 1)))
                         for j in range(window)] for ti in t], dtype=np.float64)
    weights.setflags(write=False)
    return weights


def _solve_exact(a: list[list[Fraction]], b: list[list[Fraction]]) -> list[list[Fraction]]:
    """A^-1 B by Gauss-Jordan elimination in exact rational arithmetic (A is small, SPD)."""
    n = len(a)
    rows = [list(a[i]) + list(b[i]) for i in range(n)]
    for col in range(n):
        pivot = next(r for r in range(col, n) if rows[r][col] != 0)
        rows[col], rows[pivot] = rows[pivot], rows[col]
        lead = rows[col][col]
        rows[col] = [v / lead for v in rows[col]]
        for r in range(n):
            if r != col and rows[r][col] != 0:
                factor = rows[r][col]
                rows[r] = [v - factor * w for v, w in zip(rows[r], rows[col])]
    return [row[n:] for row in rows]


def apply_taps(y: np.ndarray, taps: np.ndarray) -> np.ndarray:
    """sum_i taps[i] * y[i + n] for every n where the window fits, along axis 0.

    Accumulated in tap order with elementwise operations, so the result does
    not depend on the BLAS or CPU (see the module docstring).
    """
    count = y.shape[0] - taps.shape[0] + 1
    out = taps[0] * y[:count]
    for i in range(1, taps.shape[0]):
        out = out + taps[i] * y[i:i + count]
    return out


def least_squares_derivative(values: np.ndarray, window: int = DEFAULT_WINDOW,
                             order: int = DEFAULT_ORDER) -> np.ndarray:
    """Derivative along axis 0 of ``values`` ((frames,) or (frames, K)), per frame.

    A signal shorter than ``window`` is fitted as a whole with the highest
    order it supports (a single sample has derivative 0).
    """
    if window < 1 or window % 2 == 0:
        raise ParameterError(f"derivative window must be a positive odd number of samples, "
                             f"got {window}")
    y = np.asarray(values, dtype=np.float64)
    squeeze = y.ndim == 1
    if squeeze:
        y = y[:, None]
    if y.ndim != 2:
        raise ParameterError(f"values must be (frames,) or (frames, K), got shape {np.shape(values)}")
    frames = y.shape[0]
    if frames == 0:
        raise ParameterError("cannot differentiate an empty signal")
    out = _derivative_2d(y, window, order)
    return out[:, 0] if squeeze else out


def _derivative_2d(y: np.ndarray, window: int, order: int) -> np.ndarray:
    frames = y.shape[0]
    if frames < window:
        # Too short for the requested window: one fit over everything.
        weights = derivative_weights(frames, min(order, frames - 1))
        return np.stack([apply_taps(y, row)[0] for row in weights])
    weights = derivative_weights(window, order)
    half = window // 2
    out = np.empty_like(y)
    out[half:frames - half] = apply_taps(y, weights[half])          # centred windows
    # Ends: the first / last full window, its polynomial evaluated off-centre.
    for i in range(half):
        out[i] = apply_taps(y[:window], weights[i])[0]
        out[frames - half + i] = apply_taps(y[frames - window:], weights[half + 1 + i])[0]
    return out
