"""Arithmetic coding (clause 9): probability model, range decoder, binarizations.

This package namespace exports only the normative decode side, so that
importing it from the decoder never loads encoder code. The informative
encoder lives in ``mbmc.entropy.range_encoder`` and
``mbmc.entropy.binarization_encoder``; import those modules explicitly.
"""

from .binarization import (
    TREE_MAX_BITS,
    UVLC_MAX_PREFIX,
    UVLC_MAX_VALUE,
    SvlcModel,
    UvlcModel,
    decode_nonzero_svlc,
    decode_svlc,
    decode_tree,
    decode_uvlc,
    new_tree_contexts,
)
from .context import (
    ADAPT_LIMIT,
    COUNT_MAX,
    PROB_BITS,
    PROB_MIN,
    PROB_ONE,
    Context,
    adapt,
    new_contexts,
)
from .range_decoder import MAX_OVERREAD, RangeDecoder

__all__ = [
    "ADAPT_LIMIT", "COUNT_MAX", "MAX_OVERREAD", "PROB_BITS", "PROB_MIN", "PROB_ONE",
    "TREE_MAX_BITS", "UVLC_MAX_PREFIX", "UVLC_MAX_VALUE",
    "Context", "RangeDecoder", "SvlcModel", "UvlcModel",
    "adapt", "decode_nonzero_svlc", "decode_svlc", "decode_tree", "decode_uvlc", "new_contexts", "new_tree_contexts",
]
