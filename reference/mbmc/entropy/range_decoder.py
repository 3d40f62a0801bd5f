"""Arithmetic (range) decoder of clause 9 - normative.

The state is two unsigned 32-bit integers: the range R and the value V, the
offset of the coded number from the bottom of the current interval. Every
operation below is written as it would be in C with ``uint32_t``: the masks
with 0xFFFFFFFF are the places where C would wrap.

Decoder requirement V < R (clauses 9.3 and 9.5). A stream made by a
conforming encoder always has V < R. Analysis for arbitrary bytes:

* after initialisation R = 0xFFFFFFFF and V <= 0xFFFFFFFF, so V >= R happens
  exactly when the first four bytes are FF FF FF FF;
* decode_bit (9.4) keeps V < R: the 0 branch has V < bound = new R, the 1
  branch has V - bound < R - bound; both sub-intervals are non-empty because
  R >= 2^24 and PROB_MIN <= p <= PROB_ONE - PROB_MIN;
* renormalisation (9.6) keeps V < R: V <= R - 1 gives
  (V << 8) | byte <= (R << 8) - 1, and no mask is needed because R < 2^24;
* decode_bypass (9.5) does NOT keep it when R is odd: the 1 half is
  [R >> 1, R), one value wider than the new range R >> 1, so V = R - 1 leaves
  V == R. The encoder never produces that value.

Once V >= R the decoder outputs only 1 bits and, after a renormalisation,
V wraps. So a decoder shall check V < R after initialisation and after the
subtraction in decode_bypass, and report a corrupt stream (error class
"syntax") when it fails; no other check is needed. (LZMA's reference decoder
makes the same two checks.)
"""

from __future__ import annotations

from ..errors import BitstreamError
from .context import PROB_BITS, Context, adapt

MASK32 = 0xFFFFFFFF
RANGE_TOP = 1 << 24  # renormalise while R is below this
INIT_BYTES = 4  # bytes read into V by the initialisation
MAX_OVERREAD = 4  # bytes a decoder may read past the end of its payload


class RangeDecoder:
    """Decodes context-coded and bypass bits from one arithmetic-coded payload.

    ``unit_name`` and ``base_offset`` (absolute offset of the payload's first
    byte in the stream) are used only to say where an error happened.
    """

    def __init__(self, payload: bytes, *, unit_name: str = "", base_offset: int = 0):
        # 9.3 Decoder state and initialisation
        self.payload = bytes(payload)
        self.unit_name = unit_name
        self.base_offset = base_offset
        self.pos = 0  # bytes read so far, including those read past the end
        self.R = MASK32
        self.V = 0
        for _ in range(INIT_BYTES):
            self.V = (self.V << 8) | self.read_byte()
        if self.V >= self.R:
            raise self.error("arithmetic decoder initial value V = 0xFFFFFFFF is not below "
                             "the range: the payload starts with FF FF FF FF", "syntax")

    @property
    def position(self) -> int:
        # 9.3 Decoder state: bytes read so far (the position shown in traces)
        return self.pos

    @property
    def bytes_consumed(self) -> int:
        # 9.3 Decoder state: bytes of the payload itself read so far
        return min(self.pos, len(self.payload))

    @property
    def overread(self) -> int:
        # 9.3 Decoder state: bytes read past the end of the payload (each read as 0)
        return self.pos - self.bytes_consumed

    def read_byte(self) -> int:
        # 9.3 Byte reading: a read at or past the end returns 0 and counts as an overread
        if self.pos < len(self.payload):
            byte = self.payload[self.pos]
        else:
            byte = 0
            if self.pos - len(self.payload) + 1 > MAX_OVERREAD:
                raise self.error(f"arithmetic-coded payload is truncated: more than {MAX_OVERREAD} bytes "
                                 f"read past its end ({len(self.payload)} bytes)", "truncated",
                                 byte_offset=self.base_offset + len(self.payload))
        self.pos = self.pos + 1
        return byte

    def decode_bit(self, ctx: Context) -> int:
        # 9.4 Decoding a context-coded bit
        bound = (self.R >> PROB_BITS) * ctx.p
        if self.V < bound:
            bit = 0
            self.R = bound
        else:
            bit = 1
            self.V = self.V - bound
            self.R = self.R - bound
        adapt(ctx, bit)
        self.renormalise()
        return bit

    def decode_bypass(self) -> int:
        # 9.5 Decoding a bypass (equiprobable) bit
        self.R = self.R >> 1
        if self.V >= self.R:
            bit = 1
            self.V = self.V - self.R
            if self.V >= self.R:  # decoder requirement V < R, see the module docstring
                raise self.error("arithmetic decoder value V reached the range R in a bypass "
                                 "bit: the payload is corrupt", "syntax")
        else:
            bit = 0
        self.renormalise()
        return bit

    def renormalise(self) -> None:
        # 9.6 Renormalisation: keep R >= 2^24, shifting in one payload byte per step
        while self.R < RANGE_TOP:
            self.R = (self.R << 8) & MASK32
            self.V = ((self.V << 8) | self.read_byte()) & MASK32

    def error(self, message: str, error_class: str, *, byte_offset: int | None = None) -> BitstreamError:
        # 9.3 Decoder state: where an error is reported (not part of the decoding process)
        if byte_offset is None:
            byte_offset = self.base_offset + self.bytes_consumed
        return BitstreamError(message, error_class=error_class, byte_offset=byte_offset,
                              unit=self.unit_name or None)
