"""Rate-distortion optimised quantisation of a transform block (informative, Annex C.12).

A dead-zone quantiser rounds every coefficient on its own. RDOQ chooses each
level, and each DOF's coefficient count (where its block ends), to minimise
D + lambda R, where D is the squared error and R the bits of the levels.
With the error measured in units of the DOF's step, lambda is one number for
every DOF and qp (``mu``), so the DOFs' qp offsets keep setting how much each
DOF's error matters.

The transform coder prices R with the group's contexts (``rate_model``):
every level inside the count (a zero too), the last level and the count at
the bits the range coder would spend on them now. Without those prices R
is a formula: a level of magnitude m about 2 + 2 log2(m) bits, a zero inside
the count ``ZERO_BITS``, a count c 2 log2(1 + c) bits. Decoding depends on
neither: the levels chosen here are coded and reconstructed like any
others, in the encoder's closed loop.

``mu`` is 0.2, above the high-rate slope of a uniform quantiser (2 ln 2 / 12,
0.12): measured with the priced rates on the CTC's clips (BD-rate of
transform_layout against the anchor, ``tools/ctc_variant.py``), 0.12 gives
-63.6 %, 0.16 -63.9 %, 0.2 and 0.25 -64.05 %.
"""

from __future__ import annotations

import numpy as np

DEFAULT_MU = 0.2     # lambda over step^2 (see above)
ZERO_BITS = 0.6      # a zero level inside the count


def level_bits(m: np.ndarray) -> np.ndarray:
    """Model bits of levels of magnitude m (0 inside the count: ZERO_BITS)."""
    m = np.asarray(m, dtype=np.float64)
    return np.where(m > 0, 2.0 + 2.0 * np.log2(np.maximum(m, 1.0)), ZERO_BITS)


def count_bits(c: np.ndarray) -> np.ndarray:
    return 2.0 * np.log2(1.0 + np.asarray(c, dtype=np.float64))


def rd_levels(x: np.ndarray, mu: float = DEFAULT_MU, rates=None) -> np.ndarray:
    """Levels (N, K) for coefficients ``x`` (N, K) in units of each DOF's step.

    Per coefficient the cheapest of round(|x|), round(|x|) - 1 and 0; then per
    DOF the count whose levels and dropped tail cost least. With ``rates`` (a
    rate_model.BlockRates) every bit is priced by the group's contexts."""
    if rates is not None:
        return _rd_levels_priced(x, mu, rates)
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


def _rd_levels_priced(x: np.ndarray, mu: float, rates) -> np.ndarray:
    """rd_levels with the contexts' prices: a level inside the count (0 included), the
    last level (never 0: the count ends there) and the count itself each at their bits."""
    n = x.shape[0]
    a = np.abs(x)
    hi = np.floor(a + 0.5).astype(np.int64)
    inner = np.stack([hi, np.maximum(hi - 1, 0), np.zeros_like(hi)])                   # (3, N, K)
    inner_cost = (a - inner) ** 2 + mu * rates.levels(inner)
    pick = np.take_along_axis(inner, np.argmin(inner_cost, axis=0)[None], axis=0)[0]
    kept = inner_cost.min(axis=0)
    final = np.stack([np.maximum(hi, 1), np.maximum(hi - 1, 1)])
    final_cost = (a - final) ** 2 + mu * rates.levels(final, last=True)
    last_pick = np.take_along_axis(final, np.argmin(final_cost, axis=0)[None], axis=0)[0]
    last = final_cost.min(axis=0)
    # total[c] = sum_{k<c-1} kept + last[c-1] + sum_{k>=c} a^2 + mu count(c); total[0] = sum a^2 + mu count(0)
    inside = np.concatenate([np.zeros((1, x.shape[1])), np.cumsum(kept, axis=0)])[:n]
    outside = np.concatenate([np.cumsum((a ** 2)[::-1], axis=0)[::-1], np.zeros((1, x.shape[1]))])
    counts = mu * rates.counts(np.repeat(np.arange(n + 1)[:, None], x.shape[1], axis=1))
    total = outside + counts
    total[1:] += inside + last
    count = np.argmin(total, axis=0)
    k = np.arange(n)[:, None]
    levels = np.where(k < count[None] - 1, pick, 0) + np.where(k == count[None] - 1, last_pick, 0)
    return (np.where(x < 0, -1, 1) * levels).astype(np.int64)
