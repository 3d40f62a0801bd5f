"""Random access into a stream (informative use of clause 8.1.5).

A random access point is a frame at which every group has a segment_data
unit marked random_access. To decode from frame t a reader needs the units
before the first segment_data unit (header, tables, layout) and the units
from the last random access point at or before t; a decoder started there
(``StreamDecoder(join=True)``) outputs the frames after the point, equal bit
for bit to those of a decode from the start.
"""

from __future__ import annotations

from dataclasses import dataclass

from .decoder.decoder import StreamDecoder, TableLibrary
from .decoder.frames import Frames
from .errors import ParameterError
from .syntax import dsl
from .syntax.bits import BitReader
from .syntax.levels import LEVELS
from .syntax.structures import SEGMENT_DATA_HEADER, UNIT_SEGMENT_DATA, level_limits
from .syntax.units import split_units


@dataclass(frozen=True)
class AccessPoint:
    frame: int      # the point's frame; decoding from it outputs frame + 1 onward (frame 0: from 0)
    offset: int     # byte offset of its first unit


def access_points(data: bytes) -> list[AccessPoint]:
    """Every random access point of a stream, frame 0 first."""
    by_frame: dict[int, list[tuple[int, int]]] = {}
    for u in split_units(data):
        if u.unit_type != UNIT_SEGMENT_DATA:
            continue
        h = dsl.parse(SEGMENT_DATA_HEADER, BitReader(u.payload), limits=level_limits(max(LEVELS)))
        if h["random_access"]:
            by_frame.setdefault(h["first_frame"], []).append((h["seg_group"], u.offset))
    if not by_frame:
        return []
    groups = len({g for g, _ in by_frame[min(by_frame)]})
    return [AccessPoint(f, min(o for _, o in entries)) for f, entries in sorted(by_frame.items())
            if len({g for g, _ in entries}) == groups]


def header_info(data: bytes, library: TableLibrary | None = None, path: str | None = None):
    """The SequenceInfo of a stream, from the units before its first segment_data unit."""
    decoder = StreamDecoder(library=library, path=path)
    decoder.feed(data[:_head_end(data)])
    return decoder.seq


def joined_stream(data: bytes, point: AccessPoint) -> bytes:
    """What a decoder that joins at ``point`` reads: the units before the first
    segment_data unit (header, tables, layout), then the units from the point on."""
    return data[:_head_end(data)] + data[point.offset:]


def _head_end(data: bytes) -> int:
    return next((u.offset for u in split_units(data) if u.unit_type == UNIT_SEGMENT_DATA), len(data))


def frame_of(text: str, seq) -> int:
    """A time given as seconds (``2.5``) or as ``frame:N``, as a frame index of the stream."""
    from fractions import Fraction
    try:
        if text.startswith("frame:"):
            return int(text[len("frame:"):])
        seconds = Fraction(text)
    except (ValueError, ZeroDivisionError):
        raise ParameterError(f"{text!r} is neither seconds nor frame:N") from None
    return int(round(seconds * seq.frame_rate_num / seq.frame_rate_den))


def decode_from(data: bytes, start_frame: int, *, library: TableLibrary | None = None,
                end_frame: int | None = None) -> tuple[int, Frames]:
    """(first frame, frames) decoded from the last access point that yields start_frame,
    cut to start_frame .. end_frame - 1 (the end of the stream when end_frame is None)."""
    if start_frame < 0 or (end_frame is not None and end_frame <= start_frame):
        raise ParameterError(f"the range starts at frame {start_frame} and ends at {end_frame}")
    points = access_points(data)
    usable = [p for p in points if p.frame == 0 or p.frame < start_frame]
    if not usable:
        raise ParameterError("the stream has no random access point")
    point = usable[-1]
    decoder = StreamDecoder(library=library, join=point.frame > 0)
    frames = decoder.feed(joined_stream(data, point))
    frames.extend(decoder.finish())
    first = point.frame + 1 if point.frame > 0 else 0
    cut_end = len(frames) if end_frame is None else max(0, end_frame - first)
    return start_frame, frames[start_frame - first:cut_end]
