"""Rate-distortion optimised quantisation of a transform block (informative, Annex C.11).

A dead-zone quantiser rounds every coefficient on its own. RDOQ chooses each
level, and each DOF's coefficient count (where its block ends), to minimise
D + lambda R, where D is the squared error and R the bits of the levels.
With the error measured in units of the DOF's step, lambda is one number for
every DOF and qp (``mu``), so the DOFs' qp offsets keep setting how much each
DOF's error matters.

R is a model, not the range coder: a level of magnitude m costs about
2 + 2 log2(m) bits (its magnitude's Exp-Golomb-like binarisation and its sign
after the adaptive contexts have learned), a zero inside the count about
``ZERO_BITS``, and a count c about 2 log2(1 + c) bits. Decoding does not
depend on the model: the levels chosen here are coded and reconstructed
like any others, in the encoder's closed loop.
"""

from __future__ import annotations

import numpy as np

DEFAULT_MU = 0.12    # lambda over step^2: 2 ln 2 / 12, the high-rate slope of a uniform quantiser
ZERO_BITS = 0.6      # a zero level inside the count


def level_bits(m: np.ndarray) -> np.ndarray:
    """Model bits of levels of magnitude m (0 inside the count: ZERO_BITS)."""
    m = np.asarray(m, dtype=np.float64)
    return np.where(m > 0, 2.0 + 2.0 * np.log2(np.maximum(m, 1.0)), ZERO_BITS)


def count_bits(c: np.ndarray) -> np.ndarray:
    return 2.0 * np.log2(1.0 + np.asarray(c, dtype=np.float64))


def rd_levels(x: np.ndarray, mu: float = DEFAULT_MU) -> np.ndarray:
    """Levels (N, K) for coefficients ``x`` (N, K) in units of each DOF's step.

    Per coefficient the cheapest of round(|x|), round(|x|) - 1 and 0; then per
    DOF the count whose levels and dropped tail cost least."""
    a = np.abs(x)
    hi = np.floor(a + 0.5)
    candidates = np.stack([hi, np.maximum(hi - 1.0, 0.0), np.zeros_like(hi)])      # (3, N, K)
    costs = (a - candidates) ** 2 + mu * level_bits(candidates)
    pick = np.take_along_axis(candidates, np.argmin(costs, axis=0)[None], axis=0)[0]
    kept = (a - pick) ** 2 + mu * level_bits(pick)            # cost of a coefficient inside the count
    dropped = a ** 2                                          # cost of one past it (level 0, no bits)
    n = x.shape[0]
    # total[c] = sum_{k<c} kept + sum_{k>=c} dropped + mu count_bits(c), for c = 0..N
    inside = np.concatenate([np.zeros((1, x.shape[1])), np.cumsum(kept, axis=0)])
    outside = np.concatenate([np.cumsum(dropped[::-1], axis=0)[::-1], np.zeros((1, x.shape[1]))])
    total = inside + outside + mu * count_bits(np.arange(n + 1))[:, None]
    # a count whose last levels are 0 is shortened when the block is written (code_block)
    count = np.argmin(total, axis=0)
    levels = np.where(np.arange(n)[:, None] < count[None, :], pick, 0.0)
    return (np.sign(x) * levels).astype(np.int64)
