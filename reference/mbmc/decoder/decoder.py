"""The decoding process (clause 8.1): units in stream order. Normative.

:class:`StreamDecoder` accepts bytes in arbitrary chunks and returns each
frame as soon as every group has reconstructed it; :func:`decode_stream`
decodes a whole stream at once. Both give the same samples.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field, replace

from ..errors import BitstreamError
from ..syntax import dsl
from ..syntax.bits import BitReader
from ..syntax.levels import MODE_GESTURE, MODE_HYBRID, MODE_TRANSFORM
from ..syntax.structures import (CONSTANT_LIMITS, END_OF_STREAM, INDEX, LAYOUT, LAYOUT_INLINE,
                                 SEGMENT_DATA_HEADER, SEQUENCE_HEADER_GROUPS, SEQUENCE_HEADER_HEAD,
                                 TABLE_REF, UNIT_END_OF_STREAM, UNIT_GESTURE_TABLE, UNIT_INDEX, UNIT_LAYOUT,
                                 UNIT_POSTURE_TABLE, UNIT_SEGMENT_DATA, UNIT_SEQUENCE_HEADER,
                                 UNIT_TABLE_REF, level_limits)
from ..syntax.units import Unit, UnitReader, unit_name
from ..entropy.range_decoder import RangeDecoder
from .frames import Frames, joined, sample_array
from .index import IndexCheck
from .reconstruct import GroupReconstruction
from .segments import decode_segment_payload
from .sequence import SequenceInfo, sequence_info
from .tables import group_dictionary, parse_dictionary, parse_table


# Not a process of the spec: the reference decoder keeps the last dictionaries it parsed
# (7.3.6), by name, level and DOFs. A dictionary never changes and every stream of a family
# names the same one, so parsing it again (millions of values) would give the same table.
PARSED_DICTIONARIES: dict = {}
KEPT_DICTIONARIES = 4


def remember_dictionary(key: tuple, dictionary) -> None:
    PARSED_DICTIONARIES.pop(key, None)
    PARSED_DICTIONARIES[key] = dictionary
    while len(PARSED_DICTIONARIES) > KEPT_DICTIONARIES:
        PARSED_DICTIONARIES.pop(next(iter(PARSED_DICTIONARIES)))


@dataclass(frozen=True)
class TraceEntry:
    unit_index: int
    unit: str
    bit_offset: int     # absolute bit offset in the stream
    name: str
    value: object

    def line(self) -> str:
        # E.4 One trace line: unit index, unit type name, bit offset, name = value; bytes in hex,
        # a string with its backslashes, line feeds and carriage returns escaped (one line each)
        value = self.value.hex() if isinstance(self.value, bytes) else self.value
        if isinstance(value, str):
            value = value.replace("\\", "\\\\").replace("\n", "\\n").replace("\r", "\\r")
        return f"{self.unit_index:5d} {self.unit:<16} {self.bit_offset:10d}  {self.name} = {value}"


def table_hash(payload: bytes) -> bytes:
    # 8.1.4 A table is named by the SHA-256 of its unit payload
    return hashlib.sha256(payload).digest()


@dataclass
class TableLibrary:
    """Tables a decoder may be given besides the stream (8.1.4), by hash."""
    tables: dict[bytes, tuple[int, bytes]] = field(default_factory=dict)

    def add(self, unit_type: int, payload: bytes) -> bytes:
        digest = table_hash(payload)
        self.tables[digest] = (unit_type, payload)
        return digest


# 8.1.4 The units a table file contributes to a decoder's library
LAYOUT_FIELDS_SEEN = ("num_dofs", "layout_ref_present", "skeleton_present", "num_joints", "end_site_present")
LIBRARY_UNIT_TYPES = (UNIT_POSTURE_TABLE, UNIT_GESTURE_TABLE, UNIT_LAYOUT)


def library_of_bytes(data: bytes, path: str | None = None, library: TableLibrary | None = None) -> TableLibrary:
    """The table and layout units of one table file's bytes, added to ``library``."""
    from ..syntax.units import split_units
    library = library if library is not None else TableLibrary()
    for unit in split_units(data, path=path):
        if unit.unit_type in LIBRARY_UNIT_TYPES:
            library.add(unit.unit_type, unit.payload)
    return library


def load_table_library(paths) -> TableLibrary:
    """The table and layout units of table files (streams of tables, as ``mbmc train`` writes)."""
    from pathlib import Path
    library = TableLibrary()
    for path in paths or []:
        library_of_bytes(Path(path).read_bytes(), str(path), library)
    return library


class StreamDecoder:
    """Decodes a stream from its start; with ``join``, from a random access point:
    the units of each group may then begin with one marked random_access at any
    frame (the header and tables still come first, 8.1.5)."""

    def __init__(self, *, library: TableLibrary | None = None, trace: list | None = None,
                 path: str | None = None, join: bool = False):
        self.join = join
        self.units = UnitReader(path=path)
        self.library = library or TableLibrary()
        self.trace = trace
        self.path = path
        self.seq: SequenceInfo | None = None
        self.groups: list[GroupReconstruction] = []
        self.posture_tables: dict[int, object] = {}
        self.gesture_tables: dict[int, object] = {}
        self.unit_index = 0
        self.frames_out = 0
        self.ended = False
        self.index: IndexCheck | None = None
        self.last_segment: tuple[int, int, bool] | None = None   # seg_group, first_frame, random_access

    # -- input -----------------------------------------------------------
    def feed(self, data: bytes) -> Frames:
        # 8.1 Decoding process: units in stream order, frames out as soon as complete
        batches = []
        for unit in self.units.feed(data):
            self._decode_unit(unit)
            batches.append(self._take_frames())
        return Frames(self.seq.num_dofs if self.seq else 0, joined(batches))

    def finish(self) -> Frames:
        # 8.1.6 The end of the input: a stream ends with end_of_stream
        self.units.finish()
        if not self.ended:
            raise BitstreamError("stream has no end_of_stream unit", error_class="truncated",
                                 path=self.path, byte_offset=self.units.consumed)
        return Frames(self.seq.num_dofs)

    def _decode_unit(self, unit: Unit) -> None:
        # 8.1.1 Unit order: sequence header first, nothing after end_of_stream
        if self.ended:
            raise self._error("unit after end_of_stream", unit, "syntax")
        if self.seq is None and unit.unit_type != UNIT_SEQUENCE_HEADER:
            raise self._error("the first unit is not a sequence_header", unit, "syntax")
        handler = {
            UNIT_SEQUENCE_HEADER: self._sequence_header,
            UNIT_POSTURE_TABLE: self._table,
            UNIT_GESTURE_TABLE: self._table,
            UNIT_TABLE_REF: self._table_ref,
            UNIT_LAYOUT: self._layout_unit,
            UNIT_INDEX: self._index_unit,
            UNIT_SEGMENT_DATA: self._segment_data,
            UNIT_END_OF_STREAM: self._end_of_stream,
        }.get(unit.unit_type)
        if handler is None:
            # 8.1.2 A unit of an unknown type is skipped
            self._trace(unit, unit.offset * 8, "skipped_unit_size", len(unit.payload))
        else:
            handler(unit)
        self._check_index(unit)
        self.unit_index += 1

    def _parse(self, syntax, unit: Unit, payload: bytes | None = None) -> tuple[dict, BitReader]:
        reader = BitReader(unit.payload if payload is None else payload, unit=unit.name,
                           base_offset=unit.payload_offset)
        limits = level_limits(self.seq.level.level) if self.seq else CONSTANT_LIMITS
        values = dsl.parse(syntax, reader, limits=limits, level_lookup=level_limits, trace=self._trace_fn(unit))
        return values, reader

    def _sequence_header(self, unit: Unit) -> None:
        # 8.1.3 Sequence header: its own fields, the layout (inline or named by hash), the groups
        if self.seq is not None:
            raise self._error("a second sequence_header", unit, "syntax")
        reader = BitReader(unit.payload, unit=unit.name, base_offset=unit.payload_offset)
        trace = self._trace_fn(unit)
        values = dsl.parse(SEQUENCE_HEADER_HEAD, reader, limits=CONSTANT_LIMITS, level_lookup=level_limits,
                           trace=trace)
        limits = values.pop("_limits")
        if values["layout_ref_present"]:
            values.update(self._referenced_layout(unit, values["layout_hash"], limits))
        else:
            values.update(dsl.parse(LAYOUT_INLINE, reader, limits=limits, trace=trace))
        # the groups part sees the layout fields its conditions name (6.3.5, 6.3.3)
        limits = {**limits, **{k: values[k] for k in LAYOUT_FIELDS_SEEN if k in values}}
        values.update(dsl.parse(SEQUENCE_HEADER_GROUPS, reader, limits=limits, trace=trace))
        self._expect_end(reader, unit)
        self.seq = sequence_info(values, unit)
        if values["dictionary_present"]:
            self.seq = self._with_dictionary(unit, values["dictionary_hash"], trace)
        self.units.max_unit_size = self.seq.level.MaxUnitSize
        self.groups = [GroupReconstruction(g) for g in self.seq.groups]

    def _table(self, unit: Unit, unit_type: int | None = None, payload: bytes | None = None) -> None:
        # 8.1.4 Table units: parse, check, replace the group's table
        unit_type = unit.unit_type if unit_type is None else unit_type
        posture = unit_type == UNIT_POSTURE_TABLE
        g, table = parse_table(posture, unit.payload if payload is None else payload, self.seq, unit,
                               unit_name(unit_type), self._trace_fn(unit))
        (self.posture_tables if posture else self.gesture_tables)[g] = table

    def _referenced_layout(self, unit: Unit, name: bytes, limits: dict) -> dict:
        # 8.1.3 The one layout unit of the library whose SHA-256 begins with layout_hash
        reader = BitReader(self._named(unit, name, UNIT_LAYOUT, "layout", "layouts"), unit="layout", base_offset=0)
        values = dsl.parse(LAYOUT, reader, limits=limits)
        if reader.bits_left:
            raise self._error("the referenced layout has bytes after its syntax", unit, "syntax")
        del values["_limits"]
        return values

    def _with_dictionary(self, unit: Unit, name: bytes, trace) -> SequenceInfo:
        # 7.3.6 The one gesture_table unit of the library whose SHA-256 begins with dictionary_hash,
        # parsed at the stream's level; each transform group keeps the columns of its DOFs
        payload = self._named(unit, name, UNIT_GESTURE_TABLE, "dictionary", "gesture tables")
        key = (table_hash(payload), self.seq.level.level, self.seq.num_dofs)
        dictionary = PARSED_DICTIONARIES.get(key) or parse_dictionary(payload, self.seq.level, self.seq.num_dofs, unit)
        remember_dictionary(key, dictionary)
        end = (unit.payload_offset + len(unit.payload)) * 8
        if trace is not None:   # E.4: what the segment data's syntax reads of it
            self._trace(unit, end, "dictionary.num_entries", len(dictionary.entries))
            self._trace(unit, end, "dictionary.entry_length", dictionary.length)
        groups = tuple(replace(g, dictionary=group_dictionary(dictionary, g.dofs)) if g.mode == MODE_TRANSFORM
                       else g for g in self.seq.groups)
        return replace(self.seq, groups=groups)

    def _named(self, unit: Unit, name: bytes, unit_type: int, what: str, plural: str) -> bytes:
        # 8.1.3 The one unit of unit_type in the library whose SHA-256 begins with name
        found = [payload for digest, (kind, payload) in self.library.tables.items()
                 if kind == unit_type and digest.startswith(name)]
        if len(found) != 1:
            raise self._error(f"referenced {what} {name.hex()} " + (f"names {len(found)} {plural} of the library"
                              if found else "is not available"), unit, "missing_table")
        return found[0]

    def _layout_unit(self, unit: Unit) -> None:
        # 8.1.3 A layout unit serves table files and libraries; in a stream it is skipped
        self._trace(unit, unit.offset * 8, "skipped_unit_size", len(unit.payload))

    def _table_ref(self, unit: Unit) -> None:
        # 8.1.4 Table references: a table named by the SHA-256 of its payload
        values, reader = self._parse(TABLE_REF, unit)
        self._expect_end(reader, unit)
        found = self.library.tables.get(values["ref_hash"])
        if found is None or found[0] != values["ref_unit_type"]:
            raise self._error(f"referenced table {values['ref_hash'].hex()[:16]}... is not available", unit,
                              "missing_table")
        self._table(unit, found[0], found[1])

    def _index_unit(self, unit: Unit) -> None:
        # 8.1.7 The index: at most one, before the first segment_data unit
        if self.last_segment is not None:
            raise self._error("an index unit after the first segment_data unit", unit, "syntax")
        if self.index is not None:
            raise self._error("a second index unit", unit, "syntax")
        values, reader = self._parse(INDEX, unit)
        self._expect_end(reader, unit)
        self.index = IndexCheck.of(values, len(self.groups))

    def _check_index(self, unit: Unit) -> None:
        # 8.1.7 Each unit against the index, once the unit is decoded; a decoder that
        # starts at a random access point has not seen the units the offsets count
        if self.index is None or self.join:
            return
        segment = self.last_segment if unit.unit_type == UNIT_SEGMENT_DATA else None
        problem = self.index.unit(unit.offset, segment)
        if problem is None and unit.unit_type == UNIT_END_OF_STREAM:
            problem = self.index.end()
        if problem is not None:
            raise self._error(problem, unit, "syntax")

    def _segment_data(self, unit: Unit) -> None:
        # 8.1.5 Segment data
        header, reader = self._parse(SEGMENT_DATA_HEADER, unit)
        g = header["seg_group"]
        if g >= len(self.groups):
            raise self._error(f"seg_group {g} but the sequence has {len(self.groups)} groups", unit, "range")
        group = self.groups[g]
        info = group.group
        rap = header["random_access"] == 1
        first = header["first_frame"]
        self.last_segment = (g, first, rap)
        self._check_continuity(unit, group, first, rap)
        posture = self.posture_tables.get(g)
        gesture = self.gesture_tables.get(g)
        if info.mode not in (MODE_HYBRID, MODE_TRANSFORM) and posture is None:
            raise self._error(f"group {g} has no posture table", unit, "missing_table")
        if info.mode == MODE_GESTURE and gesture is None:
            raise self._error(f"group {g} has no gesture table", unit, "missing_table")
        if rap:
            group.random_access(first)
        start = reader.pos // 8
        dec = RangeDecoder(reader.remaining_bytes(), unit_name=unit.name,
                           base_offset=unit.payload_offset + start)
        last = (self.seq.num_frames if self.seq.num_frames is not None else self.seq.level.MaxFrames) - 1
        posture_entries = len(posture.entries) if posture else 0   # P and G of 9.8.1
        gesture_entries = len(gesture.entries) if gesture else 0
        payload = decode_segment_payload(
            dec, info, num_segments=header["num_segments"], has_initial=rap, posture_entries=posture_entries,
            gesture_entries=gesture_entries, frames_left=last - first, trace=self._trace_fn(unit, start, 8),
            transform_state=group.transform)
        if payload.initial_index is not None:
            group.start(first, list(posture.entries[payload.initial_index]))
        elif payload.initial_values is not None:
            group.start(first, payload.initial_values)
        for segment in payload.segments:
            group.add_segment(segment, posture, gesture)
        self._check_skew(unit)

    def _check_continuity(self, unit: Unit, group, first: int, rap: bool) -> None:
        # 8.1.5 A group's units continue where its previous unit ended (first_frame is the
        # frame of its last sample); its first unit is a random access point at frame 0,
        # or, for a decoder that starts at a random access point, at that point's frame
        g = group.group.index
        if group.next_frame == 0:
            if not rap:
                raise self._error(f"the first unit of group {g} is not a random access point", unit, "syntax")
            if first != 0 and not self.join:
                raise self._error(f"the first unit of group {g} starts at frame {first}, not 0", unit, "syntax")
            if first != 0:
                self._join_at(unit, first)
            return
        if first != group.next_frame - 1:
            raise self._error(f"first_frame {first} does not continue group {g} "
                              f"(expected {group.next_frame - 1})", unit, "syntax")

    def _join_at(self, unit: Unit, first: int) -> None:
        # 8.1.5 Starting at a random access point: every group starts at its frame,
        # and output begins with the frame after it
        if self.frames_out not in (0, first + 1):
            raise self._error(f"groups start at different random access points ({first} and "
                              f"{self.frames_out - 1})", unit, "syntax")
        self.frames_out = first + 1

    def _check_skew(self, unit: Unit) -> None:
        # 8.1.5 No group's coded frames run more than MaxGroupSkew ahead of another's,
        # which bounds the frames a decoder holds before it can output them
        coded = [g.next_frame for g in self.groups if g.next_frame > 0 or not self.join]
        if not coded:
            return
        if max(coded) - min(coded) > self.seq.level.MaxGroupSkew:
            raise self._error(f"group frames differ by {max(coded) - min(coded)}, more than "
                              f"MaxGroupSkew {self.seq.level.MaxGroupSkew}", unit, "level")

    def _end_of_stream(self, unit: Unit) -> None:
        # 8.1.6 End of stream: finish every group; all end at the same frame
        values, reader = self._parse(END_OF_STREAM, unit)
        if reader.bits_left:
            raise self._error("end_of_stream payload is not empty", unit, "syntax")
        ends = set()
        for group in self.groups:
            group.finish()
            ends.add(group.next_frame)
        if len(ends) != 1 or 0 in ends:
            raise self._error(f"groups end at different frames: {sorted(e - 1 for e in ends)}", unit, "syntax")
        frames = ends.pop()
        if self.seq.num_frames is not None and frames != self.seq.num_frames:
            raise self._error(f"groups end at frame {frames - 1}, num_frames is {self.seq.num_frames}", unit,
                              "syntax")
        self.ended = True

    def _take_frames(self):
        # 8.7 A frame is output once every group has reconstructed it (num_groups >= 1);
        # sample j of a group's frame is sample group_dofs[j] of the output frame
        ready = min(g.available_until for g in self.groups) - self.frames_out
        if ready <= 0:
            return sample_array()
        D = self.seq.num_dofs
        self.frames_out += ready
        if len(self.groups) == 1 and self.groups[0].group.dofs == tuple(range(D)):
            return self.groups[0].take(ready)   # one group of every DOF in order: its frames are the output
        frames = sample_array(ready * D)
        for group in self.groups:
            part = group.take(ready)
            K = len(group.group.dofs)
            for j, dof in enumerate(group.group.dofs):
                frames[dof::D] = part[j::K] if K > 1 else part   # (no copy of a one-DOF group)
        return frames

    # -- helpers ---------------------------------------------------------
    def _expect_end(self, reader: BitReader, unit: Unit) -> None:
        if reader.bits_left:
            raise self._error(f"{reader.bits_left // 8} bytes after the end of the syntax", unit, "syntax")

    def _error(self, message: str, unit: Unit, error_class: str) -> BitstreamError:
        return BitstreamError(message, error_class=error_class, path=self.path,
                              byte_offset=unit.offset, unit=unit.name)

    def _trace_fn(self, unit: Unit, byte_start: int = 0, scale: int = 1):
        """A trace callback for positions counted from the payload (bits, or bytes x scale)."""
        if self.trace is None:
            return None
        base = (unit.payload_offset + byte_start) * 8
        return lambda pos, name, value: self._trace(unit, base + scale * pos, name, value)

    def _trace(self, unit: Unit, bit_offset: int, name: str, value) -> None:
        if self.trace is not None:
            self.trace.append(TraceEntry(self.unit_index, unit.name, bit_offset, name, value))


@dataclass
class DecodedStream:
    seq: SequenceInfo
    frames: Frames

    def samples(self):
        # output storage only (numpy); decoding above is integer Python
        from ..io.decoded_sink import as_frame_array
        return as_frame_array(self.frames, self.seq.num_dofs).copy()


def decode_stream(data: bytes, *, library: TableLibrary | None = None, trace: list | None = None,
                  path: str | None = None) -> DecodedStream:
    decoder = StreamDecoder(library=library, trace=trace, path=path)
    frames = decoder.feed(data)
    frames.extend(decoder.finish())
    return DecodedStream(decoder.seq, frames)
