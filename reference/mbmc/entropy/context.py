"""Adaptive binary probability model (clause 9.2), shared by decoder and encoder.

A context estimates the probability that the next bit coded with it is 0.
Encoder and decoder adapt their own copies with this one function after every
bit, so both sides always hold the same state; that is what keeps them in step.

The adaptation divisor ``d = n + 2`` grows with the number of bits seen, so a
fresh context learns like a counting estimator (after a few bits its
probability is roughly the observed frequency) and then settles into a
1/ADAPT_LIMIT exponential window that follows slow changes in the statistics.

Analysis (checked exhaustively by ``tests/test_range_coder.py``): from the
fresh state (p, n) = (16384, 0) only 52,532 pairs are reachable, and every one has
63 <= p <= 32705, so the clip to [PROB_MIN, PROB_ONE - PROB_MIN] never changes
a value. It is kept because it is what guarantees, independently of that
analysis, that both sub-intervals of clause 9.4 are non-empty; from the
trained states of the transform contexts (9.9.1, Table B.4) it can act.
"""

from __future__ import annotations

from ..syntax.arith import Clip3

PROB_BITS = 15
PROB_ONE = 1 << PROB_BITS  # 32768: probability 1.0
PROB_MIN = 32  # smallest probability a context may hold, in units of 2^-15
ADAPT_LIMIT = 64  # largest adaptation divisor: the steady-state window
COUNT_MAX = ADAPT_LIMIT - 2  # n stops here, so that d = n + 2 <= ADAPT_LIMIT
PROB_INIT = PROB_ONE // 2  # a fresh context assumes 0 and 1 equally likely


class Context:
    """State of one adaptive binary context.

    ``p``: probability that the next bit is 0, in units of 2^-15.
    ``n``: number of bits coded with this context, saturating at COUNT_MAX.
    """

    __slots__ = ("p", "n")

    def __init__(self) -> None:
        # 9.2 Probability model: initial state of a context
        self.p = PROB_INIT
        self.n = 0

    def __repr__(self) -> str:
        # 9.2 Probability model: context state as shown in traces and test failures
        return f"Context(p={self.p}, n={self.n})"


def adapt(ctx: Context, bit: int) -> None:
    # 9.2 Probability model: adaptation after coding one bit
    d = ctx.n + 2  # 2 <= d <= ADAPT_LIMIT
    if bit == 0:
        p = ctx.p + (PROB_ONE - ctx.p) // d
    else:
        p = ctx.p - ctx.p // d
    ctx.p = Clip3(PROB_MIN, PROB_ONE - PROB_MIN, p)
    if ctx.n < COUNT_MAX:
        ctx.n = ctx.n + 1


def new_contexts(count: int) -> list[Context]:
    # 9.2 Probability model: a set of contexts, each in the initial state
    return [Context() for _ in range(count)]
