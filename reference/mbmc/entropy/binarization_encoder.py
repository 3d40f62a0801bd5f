"""Binarizations, encode side - informative (clause C.2, mirror of clause 9.7).

Each function codes exactly the bits, with exactly the contexts and in
exactly the order, that the matching ``decode_*`` function of
``binarization`` reads. The encoder keeps its own model instances.
"""

from __future__ import annotations

from ..errors import ParameterError
from .binarization import UVLC_MAX_VALUE, SvlcModel, UvlcModel, check_tree_bits
from .context import Context
from .range_encoder import RangeEncoder


def encode_tree(enc: RangeEncoder, ctxs: list[Context], nbits: int, value: int) -> None:
    # C.2 Binarization, encode side: tree symbol (mirror of decode_tree, 9.7)
    check_tree_bits(nbits, ctxs)
    if not 0 <= value < (1 << nbits):
        raise ParameterError(f"tree symbol {value} does not fit in {nbits} bits")
    m = 1
    for i in range(nbits - 1, -1, -1):
        bit = (value >> i) & 1
        enc.encode_bit(ctxs[m], bit)
        m = 2 * m + bit


def encode_bits(enc: RangeEncoder, nbits: int, value: int) -> None:
    # C.2 Binarization, encode side: nbits bypass bits (mirror of decode_bits, 9.7)
    check_tree_bits(nbits)
    if not 0 <= value < (1 << nbits):
        raise ParameterError(f"value {value} does not fit in {nbits} bits")
    for i in range(nbits - 1, -1, -1):
        enc.encode_bypass((value >> i) & 1)


def encode_uvlc(enc: RangeEncoder, model: UvlcModel, value: int) -> None:
    # C.2 Binarization, encode side: uvlc (mirror of decode_uvlc, 9.7)
    if not 0 <= value <= UVLC_MAX_VALUE:
        raise ParameterError(f"uvlc value {value} is outside 0..{UVLC_MAX_VALUE}")
    k = (value + 1).bit_length() - 1  # value + 1 = 2^k + s with 0 <= s < 2^k
    s = value + 1 - (1 << k)
    for i in range(k):
        enc.encode_bit(model.prefix[i], 1)
    enc.encode_bit(model.prefix[k], 0)
    for i in range(k):
        enc.encode_bit(model.suffix[k][i], (s >> (k - 1 - i)) & 1)


def encode_svlc(enc: RangeEncoder, model: SvlcModel, value: int) -> None:
    # C.2 Binarization, encode side: svlc (mirror of decode_svlc, 9.7)
    if not -UVLC_MAX_VALUE <= value <= UVLC_MAX_VALUE:
        raise ParameterError(f"svlc value {value} is outside -{UVLC_MAX_VALUE}..{UVLC_MAX_VALUE}")
    encode_uvlc(enc, model.magnitude, abs(value))
    if value != 0:
        enc.encode_bypass(1 if value < 0 else 0)


def encode_nonzero_svlc(enc: RangeEncoder, model: SvlcModel, value: int) -> None:
    # C.2 Binarization, encode side: svlc of a non-zero value (mirror of decode_nonzero_svlc, 9.7)
    if value == 0 or not -UVLC_MAX_VALUE - 1 <= value <= UVLC_MAX_VALUE + 1:
        raise ParameterError(f"non-zero svlc value {value} is outside +-1..{UVLC_MAX_VALUE + 1}")
    encode_uvlc(enc, model.magnitude, abs(value) - 1)
    enc.encode_bypass(1 if value < 0 else 0)
