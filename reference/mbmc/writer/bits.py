"""The bit writer of the 4.10 descriptors (informative): u(n), ue(v), se(v) and the
byte alignment of trailing_bits, most significant bit first, as mbmc.syntax.bits reads them."""

from __future__ import annotations


class BitWriter:

    def __init__(self) -> None:
        self.bits: list[int] = []

    @property
    def pos(self) -> int:
        return len(self.bits)

    def u(self, n: int, value: int) -> None:
        if value < 0 or value >> n:
            raise ValueError(f"value {value} does not fit u({n})")
        self.bits.extend((value >> (n - 1 - i)) & 1 for i in range(n))

    def ue(self, value: int) -> None:
        if value < 0:
            raise ValueError(f"ue(v) value {value} is negative")
        code = value + 1
        length = code.bit_length()
        self.bits.extend([0] * (length - 1))
        self.u(length, code)

    def se(self, value: int) -> None:
        self.ue(2 * value - 1 if value > 0 else -2 * value)

    def byte_align(self) -> None:
        self.bits.append(1)
        while len(self.bits) % 8:
            self.bits.append(0)

    def to_bytes(self) -> bytes:
        if len(self.bits) % 8:
            raise ValueError("bit writer is not byte aligned")
        out = bytearray()
        for i in range(0, len(self.bits), 8):
            byte = 0
            for b in self.bits[i:i + 8]:
                byte = (byte << 1) | b
            out.append(byte)
        return bytes(out)
