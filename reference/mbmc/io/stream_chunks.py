"""Reading a stream file in pieces that never cross a unit boundary.

:class:`mbmc.decoder.decoder.StreamDecoder` returns, from each ``feed``,
the frames of every unit the fed bytes complete. A unit of a few bytes can
complete millions of frames, so feeding fixed-size chunks would hand the
output of all the units in a chunk over at once. Fed these pieces instead,
the decoder completes at most one unit per call, and memory is bounded by
the largest unit's output.

The pieces follow the unit framing of clause 6.2 (``unit_type`` u(8),
``unit_size`` as 1-4 bytes of 7 bits, least significant first, the top bit
set on all but the last; the payload; a 4-byte CRC, none in end_of_stream) without checking it:
the decoder checks everything. A unit header is one piece, so the decoder
sees (and refuses) a size beyond the level before any payload is read; a
payload is read at most ``max_piece`` bytes at a time. Where the framing
does not parse, the rest of the file follows in plain chunks and the
decoder reports the error.
"""

from __future__ import annotations

from typing import BinaryIO, Iterator

from ..syntax.structures import STREAM_SIGNATURE
from ..syntax.units import crc_bytes

MAX_PIECE_BYTES = 1 << 16
_SIZE_CODE_BYTES = 4


def unit_pieces(f: BinaryIO, max_piece: int = MAX_PIECE_BYTES, *, signature: bool = True) -> Iterator[bytes]:
    if signature and (first := f.read(len(STREAM_SIGNATURE))):
        yield first
    while head := f.read(1):
        size, code = _size_code(f)
        yield head + code
        if size is None:   # not a unit header: let the decoder say why
            break
        yield from _pieces(f, size + crc_bytes(head[0]), max_piece)
    while chunk := f.read(max_piece):
        yield chunk


def _size_code(f: BinaryIO) -> tuple[int | None, bytes]:
    """(unit_size, its code bytes); None if the code is cut short or too long."""
    code, size = b"", 0
    while len(code) < _SIZE_CODE_BYTES:
        byte = f.read(1)
        if not byte:
            return None, code
        size |= (byte[0] & 0x7F) << (7 * len(code))
        code += byte
        if byte[0] < 0x80:
            return size, code
    return None, code


def _pieces(f: BinaryIO, count: int, max_piece: int) -> Iterator[bytes]:
    while count > 0:
        piece = f.read(min(count, max_piece))
        if not piece:
            return
        yield piece
        count -= len(piece)
