"""Raised-cosine window (clause 8.5.1). Normative."""

from .constant_tables import RCOS, WINDOW_BITS, WINDOW_STEPS
from .conventions import Round2

WINDOW_ONE = 1 << WINDOW_BITS


def window_weight(k: int, length: int) -> int:
    # 8.5.1 Raised-cosine window weight W(k, L), 0 <= k <= L, L >= 1
    # The seed's w(t) = (1 + cos(pi t)) / 2 at t = k / L (eq. 8-9), in units
    # of 2^-15: the table RCOS, linearly interpolated between its 257 points.
    x = (k << 16) // length          # t in units of 2^-16, 0 .. 65536
    i = x >> 8                       # table index 0 .. 256
    f = x & 255                      # fraction in units of 2^-8
    if i >= WINDOW_STEPS:
        return RCOS[WINDOW_STEPS]
    return RCOS[i] + Round2((RCOS[i + 1] - RCOS[i]) * f, 8)


def mix(a: int, b: int, weight: int) -> int:
    # 8.5.2 Window mixing: weight * a + (1 - weight) * b, weight in units of 2^-15
    return b + Round2((a - b) * weight, WINDOW_BITS)
