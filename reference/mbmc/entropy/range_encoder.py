"""Arithmetic (range) encoder - informative (clause C.2).

An LZMA-style range encoder with carry propagation. ``low`` is the bottom of
the current interval; it may reach 2^32 (33 bits) when an addition carries.
Bytes whose value may still change by a carry are held back: ``cache`` is the
oldest held byte and ``cache_size`` counts it together with the 0xFF bytes
behind it (a carry turns ``cache`` into ``cache + 1`` and every 0xFF into
0x00, and cannot travel further because ``cache`` is below 0xFF or is the
first byte).

The interval arithmetic is the mirror image of clauses 9.4 and 9.5, and the
probability model is the same ``adapt`` function, so the decoder reproduces
every R the encoder had and reads exactly as many bytes as the encoder
shifted out.

Payload length. Let S be the number of renormalisation shifts while encoding.
Each shift_low call accounts for one byte, and the first byte (the initial
cache) is always 0 because the coded number is below the initial
low + range = 0xFFFFFFFF. finish() shifts five times, emitting every byte of
low; dropping the leading 0 leaves S + 4 bytes, which is exactly what the
decoder reads (4 at initialisation and one per shift, clause 9.6). Stripping
k trailing zero bytes therefore makes the decoder read exactly k bytes past
the end (they read as 0, so the value is unchanged). finish() strips at most
MAX_OVERREAD = 4 bytes, so a decoder that reads the symbols the encoder wrote
never overreads by more than 4 bytes.

Flush value. Any number in the final interval [low, low + range) decodes to the same
symbols, so finish() first moves low to the one with the most trailing zero bytes: a
multiple of 2^32 when the interval holds one, else a multiple of 2^24, which it always
holds because range >= 2^24. The last three or four of the S + 4 bytes are then zero and
stripped, so the payload is S + 1 or S bytes long; emitting low as it stands left as many
zero bytes as it happened to end with, often none.
"""

from __future__ import annotations

from ..errors import ParameterError
from .context import PROB_BITS, Context, adapt
from .range_decoder import MASK32, MAX_OVERREAD, RANGE_TOP

FLUSH_SHIFTS = 5  # shift_low calls in finish(): the four bytes of low and the held bytes


class RangeEncoder:
    """Encodes context-coded and bypass bits into one payload; call finish() once."""

    def __init__(self) -> None:
        # C.2 Encoder state
        self.low = 0
        self.range = MASK32
        self.cache = 0
        self.cache_size = 1
        self.output = bytearray()
        self.finished = False

    def encode_bit(self, ctx: Context, bit: int) -> None:
        # C.2 Encoding a context-coded bit (mirror of 9.4)
        self._check_bit(bit)
        bound = (self.range >> PROB_BITS) * ctx.p
        if bit == 0:
            self.range = bound
        else:
            self.low = self.low + bound
            self.range = self.range - bound
        adapt(ctx, bit)
        self._renormalise()

    def encode_bypass(self, bit: int) -> None:
        # C.2 Encoding a bypass bit (mirror of 9.5)
        self._check_bit(bit)
        self.range = self.range >> 1
        if bit:
            self.low = self.low + self.range
        self._renormalise()

    def finish(self) -> bytes:
        # C.2 Flushing: emit the flush value, drop the leading 0, strip at most 4 trailing zeros
        if self.finished:
            raise ParameterError("RangeEncoder.finish() called twice")
        self.finished = True
        self.low = self._flush_value()
        for _ in range(FLUSH_SHIFTS):
            self._shift_low()
        assert self.output[0] == 0, "range encoder: the first output byte must be 0"
        payload = self.output[1:]
        stripped = 0
        while payload and payload[-1] == 0 and stripped < MAX_OVERREAD:
            del payload[-1]
            stripped += 1
        return bytes(payload)

    def _flush_value(self) -> int:
        # C.2 Flushing: the number in [low, low + range) with the most trailing zero bytes
        for zero_bits in (32, 24):
            mask = (1 << zero_bits) - 1
            value = (self.low + mask) & ~mask
            if value < self.low + self.range:
                return value
        raise AssertionError("range encoder: range below 2^24 at the flush")

    def _renormalise(self) -> None:
        # C.2 Renormalisation (mirror of 9.6)
        while self.range < RANGE_TOP:
            self.range = (self.range << 8) & MASK32
            self._shift_low()

    def _shift_low(self) -> None:
        # C.2 Shifting out the top byte of low, with carry propagation
        if self.low < 0xFF000000 or self.low >= (1 << 32):
            # The held bytes can no longer change: emit them with the carry.
            carry = self.low >> 32
            self.output.append((self.cache + carry) & 0xFF)
            for _ in range(self.cache_size - 1):
                self.output.append((0xFF + carry) & 0xFF)
            self.cache_size = 0
            self.cache = (self.low >> 24) & 0xFF
        # Otherwise the top byte is 0xFF and a later carry may still reach it:
        # hold it back behind the cache.
        self.cache_size = self.cache_size + 1
        self.low = (self.low << 8) & MASK32

    def _check_bit(self, bit: int) -> None:
        # C.2 Encoder argument check (not part of the coding process)
        if self.finished:
            raise ParameterError("RangeEncoder used after finish()")
        if bit not in (0, 1):
            raise ParameterError(f"a coded bit must be 0 or 1, got {bit!r}")
