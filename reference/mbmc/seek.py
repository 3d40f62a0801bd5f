"""Random access into a stream (informative use of clause 8.1.5).

A random access point is a frame at which every group has a segment_data
unit marked random_access. To decode from frame t a reader needs the units
before the first segment_data unit (header, tables, layout) and the units
from the last random access point at or before t; a decoder started there
(``StreamDecoder(join=True)``) outputs the frames after the point, equal bit
for bit to those of a decode from the start.
"""

from __future__ import annotations

import io
import pickle
from dataclasses import dataclass

from .decoder.decoder import StreamDecoder, TableLibrary
from .decoder.frames import Frames
from .errors import ParameterError
from .syntax import dsl
from .syntax.bits import BitReader
from .syntax.levels import LEVELS
from .syntax.structures import INDEX, SEGMENT_DATA_HEADER, UNIT_INDEX, UNIT_SEGMENT_DATA, level_limits
from .syntax.units import UnitReader, split_units
from .io.stream_chunks import unit_pieces


@dataclass(frozen=True)
class AccessPoint:
    frame: int      # the point's frame; decoding from it outputs frame + 1 onward (frame 0: from 0)
    offset: int     # byte offset of its first unit


def access_points(data: bytes, head: list | None = None) -> list[AccessPoint]:
    """Every random access point of a stream, frame 0 first: from its index unit (6.9)
    when it has one, reading only the units up to the first segment_data unit (the
    decoder checks the index against the stream, 8.1.7); else by reading every
    segment_data unit's header. ``head``: head_units(data), when the caller has it."""
    head = head_units(data) if head is None else head
    first = next((u.offset for u in head if u.unit_type == UNIT_SEGMENT_DATA), None)
    index = next((u for u in head if u.unit_type == UNIT_INDEX), None)
    if index is not None and first is not None:
        return [AccessPoint(0, first)] + [AccessPoint(f, first + o) for f, o in index_points(index.payload)]
    return scanned_points(split_units(data))


def head_units(data: bytes) -> list:
    """The units up to and with the first segment_data unit (all of them if there is none)."""
    out = []
    for unit in UnitReader().feed(data):
        out.append(unit)
        if unit.unit_type == UNIT_SEGMENT_DATA:
            break
    return out


def has_index(data: bytes) -> bool:
    """Whether the stream has an index unit before its first segment_data unit."""
    return any(u.unit_type == UNIT_INDEX for u in head_units(data))


def index_points(payload: bytes) -> list[tuple[int, int]]:
    """(frame, offset from the first segment_data unit) of each point an index unit lists."""
    from .decoder.index import IndexCheck
    values = dsl.parse(INDEX, BitReader(payload), limits=level_limits(max(LEVELS)))
    return IndexCheck.of(values, 0).points


def scanned_points(units) -> list[AccessPoint]:
    """The random access points found by reading every segment_data unit's header."""
    by_frame: dict[int, list[tuple[int, int]]] = {}
    for u in units:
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


def _head_end(data: bytes, head: list | None = None) -> int:
    head = head_units(data) if head is None else head
    return next((u.offset for u in head if u.unit_type == UNIT_SEGMENT_DATA), len(data))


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


@dataclass
class SeekCost:
    """What a decode from a random access point read and reconstructed (for tools)."""
    point: int = 0           # the frame of the random access point it started at
    bytes_read: int = 0      # of the stream: the head, then the units from the point
    frames_decoded: int = 0  # frames the decoder output (from the point on)


class Seeker:
    """Decoding one stream from any frame, again and again (a game engine sampling an
    animation, a player's scrubber): the random access points are read once, and the
    decoder's state after the head (header, tables, index; groups not yet started) is
    kept and copied for each seek instead of being decoded again."""

    def __init__(self, data: bytes, library: TableLibrary | None = None):
        self.data = data
        self.library = library
        head = head_units(data)     # read once for the points, the head's end and the header
        self.points = access_points(data, head)
        if not self.points:
            raise ParameterError("the stream has no random access point")
        self.head_end = _head_end(data, head)
        self.seq = header_info(data[:self.head_end], library)
        self._heads: dict[tuple, bytes] = {}

    def _decoder(self, join: bool, groups: list[str] | None) -> StreamDecoder:
        """A decoder that has read the head, for a start at a point (join) or at frame 0."""
        key = (join, tuple(groups) if groups else None)
        if key not in self._heads:
            if groups is None:
                decoder = StreamDecoder(library=self.library, join=join)
            else:
                from .partial import GroupSubsetDecoder, group_numbers
                decoder = GroupSubsetDecoder(group_numbers(self.seq, groups), library=self.library, join=join)
            decoder.feed(self.data[:self.head_end])
            self._heads[key] = pickle.dumps(decoder)
        return pickle.loads(self._heads[key])

    def frames(self, start_frame: int, end_frame: int | None = None, *, groups: list[str] | None = None,
               cost: SeekCost | None = None) -> Frames:
        """Frames start_frame .. end_frame - 1 (to the end when end_frame is None), decoded
        from the last random access point before start_frame (frame 0 when start_frame
        is 0), stopping at the first unit that completes end_frame - 1. With ``groups``,
        only those groups are reconstructed (mbmc.partial) and the frames hold their
        DOFs, in DOF order."""
        if start_frame < 0 or (end_frame is not None and end_frame <= start_frame):
            raise ParameterError(f"the range starts at frame {start_frame} and ends at {end_frame}")
        point = [p for p in self.points if p.frame == 0 or p.frame < start_frame][-1]
        decoder = self._decoder(point.frame > 0, groups)
        first = point.frame + 1 if point.frame > 0 else 0
        want = None if end_frame is None else end_frame - first
        out, read = Frames(decoder.output_dofs if groups else self.seq.num_dofs), self.head_end
        for piece in unit_pieces(io.BytesIO(self.data[point.offset:]), signature=False):
            out.extend(decoder.feed(piece))
            read += len(piece)
            if want is not None and len(out) >= want:
                break
        else:
            out.extend(decoder.finish())
        if cost is not None:
            cost.point, cost.bytes_read, cost.frames_decoded = point.frame, read, len(out)
        if start_frame - first >= len(out):
            raise ParameterError(f"frame {start_frame} is past the stream's last frame {first + len(out) - 1}")
        return out[start_frame - first:want]

    def pose_at(self, seconds: float, *, groups: list[str] | None = None) -> list[float]:
        """The pose at time ``seconds`` as floats, one per DOF (of ``groups``, when given):
        frames f = floor(t * rate) and f + 1 mixed linearly, (1 - a) x[f] + a x[f + 1] with
        a = t * rate - f, and the last frame's samples at the last frame (within 2^-20 frame). Samples are in DOF
        steps (7.3.2); a rotation is mixed as a number, not through its wrap at 360 degrees.
        Decodes at most the random access interval before frame f + 1."""
        from fractions import Fraction
        if not seconds >= 0:
            raise ParameterError(f"the time must be 0 s or later, not {seconds!r}")
        position = Fraction(seconds) * self.seq.frame_rate_num / self.seq.frame_rate_den
        f = int(position)
        try:
            frames = self.frames(f, f + 2, groups=groups)
        except ParameterError:
            raise ParameterError(f"{seconds} s is past the stream's end") from None
        if len(frames) == 1 and position - f > Fraction(1, 1 << 20):   # (float seconds of the last frame)
            raise ParameterError(f"{seconds} s is past the stream's last frame")
        a = float(position - f)
        x0 = frames[0]
        x1 = frames[1] if len(frames) > 1 else x0
        return [(1 - a) * p + a * q for p, q in zip(x0, x1)]


def decode_from(data: bytes, start_frame: int, *, library: TableLibrary | None = None,
                end_frame: int | None = None, groups: list[str] | None = None,
                cost: SeekCost | None = None) -> tuple[int, Frames]:
    """(start_frame, frames start_frame .. end_frame - 1): one seek (Seeker.frames)."""
    return start_frame, Seeker(data, library).frames(start_frame, end_frame, groups=groups, cost=cost)


def pose_at(data: bytes, seconds: float, *, library: TableLibrary | None = None,
            groups: list[str] | None = None) -> list[float]:
    """The pose at ``seconds`` (Seeker.pose_at)."""
    return Seeker(data, library).pose_at(seconds, groups=groups)
