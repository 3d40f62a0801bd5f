"""Bits of the header's Exp-Golomb codes (informative): what the encoder's header choices
cost (name splices, offset predictions, qp offsets, DOF defaults), and a stand-in for the
arithmetic-coded cost of initial levels."""

from __future__ import annotations

import numpy as np


def ue_bits(v: int) -> int:
    """Bits of ue(v) (4.10.2): 2 floor(log2(v + 1)) + 1."""
    return 2 * (v + 1).bit_length() - 1


def se_bit(v: int) -> int:
    """Bits of one se(v) code (4.10.3), without numpy: for the header's few values at a time."""
    return ue_bits(2 * v - 1 if v > 0 else -2 * v)


def se_bits(v) -> np.ndarray:
    """Bits of se(v) (4.10.3), elementwise: the ue(v) of codeNum 2v - 1 (v > 0) or -2v."""
    v = np.asarray(v, dtype=np.int64)
    k = np.where(v > 0, 2 * v - 1, -2 * v)
    return 2 * np.floor(np.log2(k + 1)).astype(np.int64) + 1
