"""Binarizations: integers as sequences of coded bits (clause 9.7) - normative decode side.

* tree: an nbits-bit unsigned symbol, most significant bit first, each bit
  coded with the context of the node reached so far (one context per node of
  a binary tree, so the whole symbol distribution is learnt, not just each
  bit's marginal).
* uvlc: adaptive Exp-Golomb for unsigned integers with no fixed range; the
  prefix bit at each length, and each suffix bit position of each length,
  have their own context.
* bits: an nbits-bit unsigned symbol of bypass bits, most significant bit
  first: a value with no distribution worth learning (where in a table a
  prediction starts).
* svlc: a uvlc magnitude followed, when non-zero, by a sign bit coded as a
  bypass (equiprobable) bit: measured signs of hybrid coefficients are
  negative in 50.1 - 50.6 % of cases, so a context would only add noise.

The models (sets of contexts) are defined here and used by both sides: the
encoder (``binarization_encoder``) keeps its own instances, adapted in
exactly the same order.
"""

from __future__ import annotations

from ..errors import ParameterError
from .context import Context, new_contexts
from .range_decoder import RangeDecoder

TREE_MAX_BITS = 16  # largest nbits of a tree symbol
UVLC_MAX_PREFIX = 24  # a uvlc prefix of this many 1 bits is an error
UVLC_MAX_VALUE = (1 << UVLC_MAX_PREFIX) - 2  # largest codable uvlc value: prefix 23, suffix all ones


def new_tree_contexts(nbits: int) -> list[Context]:
    # 9.7 Binarization: contexts of a tree symbol, one per node (index 0 unused)
    check_tree_bits(nbits)
    return new_contexts(1 << nbits)


class UvlcModel:
    """Contexts of one uvlc element: ``prefix[k]`` and ``suffix[k][i]``, i < k (a prefix of
    k one bits is followed by k suffix bits)."""

    def __init__(self) -> None:
        # 9.7 Binarization: uvlc contexts in their initial state, suffix[k] with k contexts
        self.prefix = new_contexts(UVLC_MAX_PREFIX)
        self.suffix = SuffixContexts()


class SuffixContexts:
    """suffix[k], k < UVLC_MAX_PREFIX: k contexts in their initial state, made when first
    read. A random access point makes a transform group's 88 models afresh, and most
    prefix lengths never occur: making all of them (some 27,000 contexts) took longer
    than decoding a random access interval. Which contexts exist changes no decoded bit."""

    def __init__(self) -> None:
        self._rows: list[list[Context] | None] = [None] * UVLC_MAX_PREFIX

    def __getitem__(self, k: int) -> list[Context]:
        row = self._rows[k]
        if row is None:
            row = self._rows[k] = new_contexts(k)
        return row

    def __iter__(self):
        return (self[k] for k in range(UVLC_MAX_PREFIX))


class SvlcModel:
    """Contexts of one svlc element: those of its uvlc magnitude (the sign is a bypass bit)."""

    def __init__(self) -> None:
        # 9.7 Binarization: svlc contexts in their initial state
        self.magnitude = UvlcModel()


def decode_tree(dec: RangeDecoder, ctxs: list[Context], nbits: int) -> int:
    # 9.7 Binarization: tree symbol of nbits bits, most significant bit first
    check_tree_bits(nbits, ctxs)
    m = 1
    for _ in range(nbits):
        m = 2 * m + dec.decode_bit(ctxs[m])
    return m - (1 << nbits)


def decode_bits(dec: RangeDecoder, nbits: int) -> int:
    # 9.7 Binarization: nbits bypass bits, most significant bit first
    check_tree_bits(nbits)
    value = 0
    for _ in range(nbits):
        value = 2 * value + dec.decode_bypass()
    return value


def decode_uvlc(dec: RangeDecoder, model: UvlcModel) -> int:
    # 9.7 Binarization: uvlc, adaptive Exp-Golomb code of an unsigned integer
    k = 0
    while dec.decode_bit(model.prefix[k]) == 1:
        k = k + 1
        if k == UVLC_MAX_PREFIX:
            raise dec.error(f"uvlc prefix too long: {UVLC_MAX_PREFIX} one bits", "range")
    s = 0
    for i in range(k):
        s = 2 * s + dec.decode_bit(model.suffix[k][i])
    return (1 << k) - 1 + s


def decode_svlc(dec: RangeDecoder, model: SvlcModel) -> int:
    # 9.7 Binarization: svlc, uvlc magnitude then, if non-zero, a bypass sign bit (1 = negative)
    m = decode_uvlc(dec, model.magnitude)
    if m == 0:
        return 0
    sign = dec.decode_bypass()
    return -m if sign else m


def decode_nonzero_svlc(dec: RangeDecoder, model: SvlcModel) -> int:
    # 9.7 Binarization: svlc of a value that cannot be 0, its magnitude minus one as a uvlc, then the sign
    m = decode_uvlc(dec, model.magnitude) + 1
    sign = dec.decode_bypass()
    return -m if sign else m


def check_tree_bits(nbits: int, ctxs: list[Context] | None = None) -> None:
    # 9.7 Binarization: tree arguments (a caller error, not a stream error)
    if not 0 <= nbits <= TREE_MAX_BITS:
        raise ParameterError(f"tree symbol width must be 0..{TREE_MAX_BITS} bits, got {nbits}")
    if ctxs is not None and len(ctxs) < (1 << nbits):
        raise ParameterError(f"a {nbits}-bit tree symbol needs {1 << nbits} contexts, got {len(ctxs)}")
