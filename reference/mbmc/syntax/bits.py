"""Bit-level reading of header fields (clause 4.10 descriptors); the writer is mbmc.writer.bits.

Bits are read most significant first within each byte. The reader never
allocates from a field value and raises :class:`BitstreamError` with the bit
offset when it runs past the end of its buffer.
"""

from __future__ import annotations

from ..errors import BitstreamError

# Longest Exp-Golomb prefix accepted: 32 leading zero bits, so values up to 2^33 - 2.
UE_MAX_LEADING_ZEROS = 32


class BitReader:
    def __init__(self, data: bytes, *, unit: str = "", base_offset: int = 0):
        self.data = data
        self.pos = 0  # bit position within data
        self.unit = unit
        self.base_offset = base_offset

    @property
    def bits_left(self) -> int:
        return 8 * len(self.data) - self.pos

    def error(self, message: str, element: str | None = None, error_class: str = "syntax") -> BitstreamError:
        return BitstreamError(message, error_class=error_class, byte_offset=self.base_offset + self.pos // 8,
                              bit_offset=self.pos, unit=self.unit, element=element)

    def read_bit(self, element: str | None = None) -> int:
        # 4.10.1 f(1)
        if self.pos >= 8 * len(self.data):
            raise self.error("read past the end of the unit payload", element, "truncated")
        byte = self.data[self.pos >> 3]
        bit = (byte >> (7 - (self.pos & 7))) & 1
        self.pos += 1
        return bit

    def u(self, n: int, element: str | None = None) -> int:
        # 4.10.1 u(n): unsigned n-bit integer, most significant bit first
        if n > self.bits_left:
            raise self.error(f"u({n}) needs {n} bits, {self.bits_left} left", element, "truncated")
        if n == 0:
            return 0
        end = self.pos + n
        first, last = self.pos >> 3, (end + 7) >> 3
        chunk = int.from_bytes(self.data[first:last], "big")
        self.pos = end
        return (chunk >> (8 * last - end)) & ((1 << n) - 1)

    def ue(self, element: str | None = None) -> int:
        # 4.10.2 ue(v): Exp-Golomb code of order 0
        leading_zeros = 0
        while self.read_bit(element) == 0:
            leading_zeros += 1
            if leading_zeros > UE_MAX_LEADING_ZEROS:
                raise self.error("ue(v) prefix longer than 32 bits", element, "range")
        return (1 << leading_zeros) - 1 + self.u(leading_zeros, element)

    def se(self, element: str | None = None) -> int:
        # 4.10.3 se(v): signed Exp-Golomb, 1 -> 1, 2 -> -1, 3 -> 2, ...
        k = self.ue(element)
        return (k + 1) >> 1 if k & 1 else -(k >> 1)

    def byte_align(self, element: str = "trailing_bits") -> None:
        # 4.10.5 trailing bits: a one bit, then zero bits up to a byte boundary
        if self.read_bit(element) != 1:
            raise self.error("trailing_one_bit is not 1", element)
        while self.pos & 7:
            if self.read_bit(element) != 0:
                raise self.error("trailing zero bit is not 0", element)

    def remaining_bytes(self) -> bytes:
        assert self.pos % 8 == 0
        return self.data[self.pos // 8:]
