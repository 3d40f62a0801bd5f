"""The unit layer (clause 6.1, decoding in 8.1). Normative.

A stream is the 4-byte signature ``MBMC`` followed by units::

    unit( ) {
        unit_type     u8
        unit_size     leb128   (payload bytes, at most 4 code bytes)
        payload       unit_size bytes
        if (unit_type != 0x1F)
            unit_crc  u32 big-endian: CRC-32 (ISO-HDLC, as zlib.crc32) of
                      unit_type, the unit_size code bytes and the payload
    }

The end_of_stream unit (0x1F) has no CRC: its type is fixed and its size must
be 0, so its CRC could only be the constant 0x8C831C61 and would detect nothing
the syntax does not (7.1).

The layer is declared with construct; the payload syntax is bit level
(:mod:`mbmc.syntax.structures`).
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass
from typing import Iterator

import construct as cs

from ..errors import BitstreamError
from .structures import STREAM_SIGNATURE, UNIT_END_OF_STREAM, UNIT_NAMES

MAX_SIZE_CODE_BYTES = 4
# Before the sequence header fixes the level, unit sizes are bounded by the
# largest level's MaxUnitSize.
ABSOLUTE_MAX_UNIT_SIZE = 1 << 24

UnitHeader = cs.Struct(
    "unit_type" / cs.Int8ub,
    "unit_size" / cs.VarInt,
)

UnitLayout = cs.Struct(
    "unit_type" / cs.Int8ub,
    "unit_size" / cs.Rebuild(cs.VarInt, cs.len_(cs.this.payload)),
    "payload" / cs.Bytes(cs.this.unit_size),
    "unit_crc" / cs.If(cs.this.unit_type != UNIT_END_OF_STREAM, cs.Int32ub),
)


@dataclass(frozen=True)
class Unit:
    unit_type: int
    payload: bytes
    offset: int          # byte offset of the unit's first byte in the stream
    payload_offset: int  # byte offset of its payload

    @property
    def name(self) -> str:
        return unit_name(self.unit_type)


def unit_name(unit_type: int) -> str:
    return UNIT_NAMES.get(unit_type, f"unknown_0x{unit_type:02x}")


def crc_bytes(unit_type: int) -> int:
    # 6.1 Bytes of unit_crc: 4, none in an end_of_stream unit
    return 0 if unit_type == UNIT_END_OF_STREAM else 4


def unit_crc(header: bytes, payload: bytes) -> int:
    # 8.1 The CRC that unit_crc must equal (7.1): CRC-32/ISO-HDLC of unit_type, the unit_size code and the payload
    return zlib.crc32(payload, zlib.crc32(header)) & 0xFFFFFFFF


def _read_header(data: bytes, pos: int, stream_offset: int = 0,
                 path: str | None = None) -> tuple[int, int, int] | None:
    """(unit_type, unit_size, header length) or None when more bytes are needed;
    ``stream_offset`` is the stream offset of ``data[0]``, for errors."""
    # 8.1 Splitting the stream into units: unit_type, then unit_size in at most 4 LEB128 bytes
    if pos >= len(data):
        return None
    for n in range(1, MAX_SIZE_CODE_BYTES + 1):
        if pos + n >= len(data):
            return None
        if data[pos + n] < 0x80:
            header = UnitHeader.parse(data[pos:pos + 1 + n])
            return header.unit_type, header.unit_size, 1 + n
    raise BitstreamError(f"unit_size code is longer than {MAX_SIZE_CODE_BYTES} bytes",
                         error_class="syntax", byte_offset=stream_offset + pos + 1, path=path,
                         unit=unit_name(data[pos]), element="unit_size")


class UnitReader:
    """Splits a stream into units; accepts bytes in arbitrary chunks.

    ``feed`` returns the units completed by the new bytes. ``max_unit_size``
    may be lowered once the sequence header has fixed the level.
    """

    def __init__(self, *, path: str | None = None):
        self.buffer = bytearray()
        self.start = 0              # buffer[start:] is not yet split into units
        self.consumed = 0           # stream offset of buffer[start]
        self.signature_seen = False
        self.max_unit_size = ABSOLUTE_MAX_UNIT_SIZE
        self.path = path

    def feed(self, data: bytes) -> Iterator[Unit]:
        """Add ``data``; yield the units it completes, one at a time, so that
        each unit is decoded (and may lower ``max_unit_size``) before the next
        is split off: errors come in stream order however the input is chunked."""
        # 6.2 Stream: the signature, then units
        if self.start:  # drop what earlier units used, once per feed (not per unit)
            del self.buffer[:self.start]
            self.start = 0
        self.buffer.extend(data)
        return self._units()

    def _units(self) -> Iterator[Unit]:
        if not self.signature_seen:
            if len(self.buffer) < len(STREAM_SIGNATURE):
                return
            if bytes(self.buffer[:len(STREAM_SIGNATURE)]) != STREAM_SIGNATURE:
                raise BitstreamError("stream does not start with the signature 'MBMC'",
                                     error_class="syntax", path=self.path, byte_offset=0,
                                     element="signature")
            self._drop(4)
            self.signature_seen = True
        while True:
            unit = self._next_unit()
            if unit is None:
                return
            yield unit

    def _drop(self, n: int) -> None:
        self.start += n
        self.consumed += n

    def _next_unit(self) -> Unit | None:
        # 8.1 Splitting the stream into units: header, size limit, payload, CRC check
        base = self.start
        head = _read_header(bytes(self.buffer[base:base + 2 + MAX_SIZE_CODE_BYTES]), 0, self.consumed, self.path)
        if head is None:
            return None
        unit_type, size, head_len = head
        offset = self.consumed
        if size > self.max_unit_size:
            raise BitstreamError(f"unit_size {size} exceeds the limit {self.max_unit_size}",
                                 error_class="level", path=self.path, byte_offset=offset + 1,
                                 unit=unit_name(unit_type), element="unit_size")
        crc_len = crc_bytes(unit_type)
        total = head_len + size + crc_len
        if len(self.buffer) - base < total:
            return None
        header = bytes(self.buffer[base:base + head_len])
        payload = bytes(self.buffer[base + head_len:base + head_len + size])
        stored = int.from_bytes(self.buffer[base + head_len + size:base + total], "big")
        if crc_len and stored != unit_crc(header, payload):
            raise BitstreamError(f"unit_crc mismatch (stored 0x{stored:08x})", error_class="crc",
                                 path=self.path, byte_offset=offset + head_len + size,
                                 unit=unit_name(unit_type), element="unit_crc")
        self._drop(total)
        return Unit(unit_type, payload, offset, offset + head_len)

    def finish(self) -> None:
        """Call at the end of the input: leftover bytes are a truncated unit."""
        # 8.1 Splitting the stream into units: the stream ends at a unit boundary
        if not self.signature_seen:
            raise BitstreamError("stream is shorter than its signature", error_class="truncated",
                                 path=self.path, byte_offset=self.consumed)
        left = len(self.buffer) - self.start
        if left:
            name = unit_name(self.buffer[self.start])
            raise BitstreamError(f"stream ends inside a unit ({left} bytes left over)",
                                 error_class="truncated", path=self.path, byte_offset=self.consumed,
                                 unit=name)


def split_units(data: bytes, *, path: str | None = None) -> list[Unit]:
    reader = UnitReader(path=path)
    units = list(reader.feed(data))
    reader.finish()
    return units
