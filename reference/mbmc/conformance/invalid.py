"""Invalid streams: each breaks exactly one rule of the specification.

Every mutation starts from a small valid stream (a stress recipe, so the
starting point is itself reproducible) or writes the offending unit with
the unchecked syntax of :mod:`.builders`, and returns the stream bytes and
the table file (if any) the decoder is given. The error class a conforming
decoder must report is declared with the case (:mod:`.cases`); the package
writer checks that the reference decoder reports exactly that class.
"""

from __future__ import annotations

import functools

import numpy as np

from ..decoder.decoder import TableLibrary, table_hash
from ..decoder.segments import KIND_HYBRID, KIND_POSTURE, KIND_GESTURE
from ..encoder.stream_writer import (CodedSegment, GroupLayout, gesture_table_payload, posture_table_payload,
                                     segment_data_payload, table_ref_payload)
from ..entropy.binarization import SvlcModel
from ..entropy.range_encoder import RangeEncoder
from ..writer.bits import BitWriter
from ..syntax.levels import LEVELS, SAMPLE_MAX, SAMPLE_MIN
from ..syntax.name_words import NAME_WORDS
from ..syntax.structures import (GESTURE_TABLE, POSTURE_TABLE, SEGMENT_DATA_HEADER, STREAM_SIGNATURE,
                                 UNIT_END_OF_STREAM, UNIT_GESTURE_TABLE, UNIT_POSTURE_TABLE, UNIT_SEGMENT_DATA,
                                 UNIT_LAYOUT, UNIT_SEQUENCE_HEADER, UNIT_TABLE_REF)
from ..writer.units import build_unit
from .builders import build_payload, header_values, join, sequence_header, units_of
from .stress import generate

# The starting point of most mutations: one group of each mode, small tables.
BASE = {"seed": 1, "profile": 2, "level": 1, "num_dofs": 6, "num_groups": 3, "modes": [0, 1, 2],
        "lag_bits": 3, "frames": 24, "units_per_group": 2, "values": "small", "interleave": "group",
        "posture_entries": 4, "gesture_entries": 3, "gesture_length": 4, "blend": 2, "num_coeffs": 2}

P_GROUP = GroupLayout("g0", 0, [0, 1], 2)                 # a posture group of two DOFs
H_GROUP = GroupLayout("g0", 2, [0, 1], 2, 0, [(4, 4), (4, 4)])


def _base(**changes) -> list[tuple[int, bytes]]:
    return units_of(generate({**BASE, **changes}).stream)


def _header(level=1, mode=0, lag_bits=2, num_frames=5, profile=None, dofs=2, **group) -> dict:
    g = {"name": "g0", "mode": mode, "dofs": list(range(dofs)), "lag_bits": lag_bits,
         "blend_length": group.get("blend_length", 0), "coeff_steps": group.get("coeff_steps", [(4, 4), (4, 4)])}
    return header_values(profile=2 if profile is None else profile, level=level, dof_kinds=[0] * dofs,
                         dof_steps=[(1, -2)] * dofs, groups=[g], num_frames=num_frames)


def _posture_stream(segments, initial=0, entries=3, num_frames=None, header=None) -> bytes:
    table = np.arange(entries * 2).reshape(entries, 2) * 10
    frames = 1 + sum(s.lag for s in segments)
    hv = header or _header(num_frames=num_frames or frames)
    return join([(UNIT_SEQUENCE_HEADER, sequence_header(hv, check=False)),
                 (UNIT_POSTURE_TABLE, posture_table_payload(0, table, 1)),
                 (UNIT_SEGMENT_DATA, segment_data_payload(0, P_GROUP, 0, 1, segments, entries, 0,
                                                          initial_index=initial)),
                 (UNIT_END_OF_STREAM, b"")])


def _replace(units, index, unit_type, payload):
    units = list(units)
    units[index] = (unit_type, payload)
    return units


def _find(units, unit_type, nth=0) -> int:
    found = [i for i, (t, _) in enumerate(units) if t == unit_type]
    return found[nth]


def _header_with(**changes) -> bytes:
    """The base stream with header fields changed (unchecked)."""
    units = _base()
    hv = _base_header_values()
    hv.update(changes)
    return join(_replace(units, 0, UNIT_SEQUENCE_HEADER, sequence_header(hv, check=False)))


def _base_header_values() -> dict:
    from ..decoder.decoder import StreamDecoder
    dec = StreamDecoder()
    dec.feed(join(_base()[:1]))
    hv = {k: v for k, v in dec.seq.header.items() if not k.startswith("_")}
    return hv


def _flip(data: bytes, offset: int, mask: int = 0x01) -> bytes:
    b = bytearray(data)
    b[offset] ^= mask
    return bytes(b)


# -- the unit layer -------------------------------------------------------------

def crc_payload():
    s = join(_base())
    spans = _unit_offsets(s)
    start, end = spans[_find(_base(), UNIT_SEGMENT_DATA)]
    return _flip(s, start + 3)


def crc_field():
    s = join(_base())
    start, end = _unit_offsets(s)[0]
    return _flip(s, end - 1)


def crc_unknown_unit():
    units = _base()
    units.insert(1, (0x05, b"\x01\x02\x03"))
    s = join(units)
    start, end = _unit_offsets(s)[1]
    return _flip(s, end - 2)


def _unit_offsets(stream: bytes) -> list[tuple[int, int]]:
    from .builders import unit_spans
    return [(start, end) for _, start, end in unit_spans(stream)]


def truncated_in_unit():
    s = join(_base())
    start, end = _unit_offsets(s)[-2]
    return s[:(start + end) // 2]


def truncated_in_unit_header():
    s = join(_base())
    start, _ = _unit_offsets(s)[-1]
    return s[:start + 1]


def truncated_signature():
    return STREAM_SIGNATURE[:3]


def bad_signature():
    return b"MBMX" + join(_base())[4:]


def missing_end_of_stream():
    return join(_base()[:-1])


def unit_after_end():
    return join(_base() + [(UNIT_END_OF_STREAM, b"")])


def end_of_stream_with_crc():
    # the end_of_stream unit followed by the CRC it would have if it had one (6.1: it has
    # none): the four bytes 8C 83 1C 61 start a unit of type 0x8C whose size code 83 1C
    # (3 + 28 * 128 = 3587 bytes) runs past the end of the stream: [truncated]
    from ..syntax.units import unit_crc
    return join(_base()) + unit_crc(bytes([UNIT_END_OF_STREAM, 0]), b"").to_bytes(4, "big")


def unknown_unit_after_end():
    return join(_base() + [(0x05, b"")])


def first_unit_not_header():
    units = _base()
    return join([units[1], units[0]] + units[2:])


def unknown_unit_before_header():
    return join([(0x05, b"\x00")] + _base())


def second_header():
    units = _base()
    return join(units[:2] + [units[0]] + units[2:])


def unit_size_over_level_limit():
    # A whole, CRC-correct unit of unknown type one byte over level 1's MaxUnitSize
    units = _base()
    return join(units[:1] + [(0x05, bytes(LEVELS[1].MaxUnitSize + 1))] + units[1:])


def unit_size_code_too_long():
    return join(_base()[:1]) + bytes([0x05, 0x80, 0x80, 0x80, 0x80, 0x00]) + b"\x00" * 8


def eos_payload_not_empty():
    return join(_base()[:-1] + [(UNIT_END_OF_STREAM, b"\x80")])


# -- sequence header ------------------------------------------------------------

def unknown_version():
    return _header_with(mbmc_version=2)


def unknown_profile():
    return _header_with(profile=3)


def unknown_level_0():
    return _header_with(level=0)


def unknown_level_4():
    return _header_with(level=4)


def mode_not_in_profile_0():
    return _header_with(profile=0)


def mode_not_in_profile_1():
    return _header_with(profile=1)


def transform_in_profile_1():
    hv = _base_header_values()
    hv["profile"] = 1
    hv["groups"][0]["group_mode"] = 3
    hv["groups"][0]["base_qp"] = 0
    units = _base()
    return join(_replace(units, 0, UNIT_SEQUENCE_HEADER, sequence_header(hv, check=False)))


def _group_change(g: int, **changes) -> bytes:
    hv = _base_header_values()
    hv["groups"][g].update(changes)
    units = _base()
    return join(_replace(units, 0, UNIT_SEQUENCE_HEADER, sequence_header(hv, check=False)))


def level_num_dofs():
    n = LEVELS[1].MaxDofs + 1
    hv = header_values(profile=0, level=1, dof_kinds=[0] * n, dof_steps=[(1, 0)] * n,
                       groups=[{"name": "g", "mode": 0, "dofs": list(range(n)), "lag_bits": 1}], num_frames=2)
    return join([(UNIT_SEQUENCE_HEADER, sequence_header(hv, check=False))])


def level_num_groups():
    n = LEVELS[1].MaxGroups + 1
    hv = header_values(profile=0, level=1, dof_kinds=[0] * n, dof_steps=[(1, 0)] * n,
                       groups=[{"name": f"g{i}", "mode": 0, "dofs": [i], "lag_bits": 1} for i in range(n)],
                       num_frames=2)
    return join([(UNIT_SEQUENCE_HEADER, sequence_header(hv, check=False))])


def level_lag_bits():
    return _group_change(0, lag_bits=LEVELS[1].MaxLagBits + 1)


def hybrid_lag_bits_over_6():
    hv = _header(level=2, mode=2, lag_bits=7)
    return join([(UNIT_SEQUENCE_HEADER, sequence_header(hv, check=False))])


def transform_lag_bits_6():
    # a transform group with lag_bits 6 (lags up to 64, past the largest transform of B.3): [level]
    hv = _header(level=2, mode=3, lag_bits=6)
    return join([(UNIT_SEQUENCE_HEADER, sequence_header(hv, check=False))])


def level_blend_length():
    return _group_change(1, blend_length=LEVELS[1].MaxBlendLength + 1)


def level_num_coeffs():
    n = LEVELS[1].MaxCoeffs + 1
    return _group_change(2, num_coeffs=n, coeff_steps=[{"rotation_coeff_step": 1, "translation_coeff_step": 1}] * n)


def level_num_frames():
    return _header_with(num_frames=LEVELS[1].MaxFrames + 1)


def level_num_joints():
    n = LEVELS[1].MaxJoints + 1
    joints = [{"name": f"j{i}", "parent": i - 1, "offset": [0, 0, 0], "channels": [3] if i < 2 else []}
              for i in range(n)]
    hv = header_values(profile=0, level=1, dof_kinds=[0, 0], dof_steps=[(1, 0)] * 2,
                       groups=[{"name": "g", "mode": 0, "dofs": [0, 1], "lag_bits": 1}], num_frames=2,
                       joints=joints)
    return join([(UNIT_SEQUENCE_HEADER, sequence_header(hv, check=False))])


def skeleton_channel_mismatch():
    # 7.3.4 one channel for two DOFs (the channels give the DOFs' kinds, so only the count can differ)
    joints = [{"name": "j0", "parent": -1, "offset": [0, 0, 0], "channels": [3]}]
    hv = header_values(profile=0, level=1, dof_kinds=[0, 0], dof_steps=[(1, 0)] * 2,
                       groups=[{"name": "g", "mode": 0, "dofs": [0, 1], "lag_bits": 1}], num_frames=2,
                       joints=joints)
    return join([(UNIT_SEQUENCE_HEADER, sequence_header(hv, check=False))])


def joint_parent_forward():
    # joint 0's joint_parent_up must be 0 (no parent): 1 is outside 0..n [range]
    joints = [{"name": "j0", "parent": -1, "offset": [0, 0, 0], "channels": [3, 4]}]
    hv = header_values(profile=0, level=1, dof_kinds=[0, 0], dof_steps=[(1, 0)] * 2,
                       groups=[{"name": "g", "mode": 0, "dofs": [0, 1], "lag_bits": 1}], num_frames=2,
                       joints=joints)
    hv["joints"][0]["joint_parent_up"] = 1
    return join([(UNIT_SEQUENCE_HEADER, sequence_header(hv, check=False))])


def _three_roots_header(up: int) -> bytes:
    # joints 0 and 1 are roots, so joint 1's chain is itself alone; joint 2 has joint_parent_up = up
    joints = [{"name": f"j{i}", "parent": -1, "offset": [0, 0, 0], "channels": [3]} for i in range(3)]
    hv = header_values(profile=0, level=1, dof_kinds=[0] * 3, dof_steps=[(1, 0)] * 3,
                       groups=[{"name": "g", "mode": 0, "dofs": [0, 1, 2], "lag_bits": 1}], num_frames=2,
                       joints=joints)
    hv["joints"][2]["joint_parent_up"] = up
    return join([(UNIT_SEQUENCE_HEADER, sequence_header(hv, check=False))])


def joint_parent_past_root():
    # 7.3.4 joint_parent_up = 2 is within 0..n but two steps past joint 1, a root [range]
    return _three_roots_header(2)


def joint_parent_up_root():
    # 7.3.4 joint_parent_up = 1, one step past joint 1's chain: joint 2 is a root too (valid, then ends)
    return _three_roots_header(1)


def dof_in_two_groups():
    hv = _base_header_values()
    hv["groups"][1]["group_dofs"][0]["group_dof"] = hv["groups"][0]["group_dofs"][0]["group_dof"]
    return join(_replace(_base(), 0, UNIT_SEQUENCE_HEADER, sequence_header(hv, check=False)))


def dof_in_no_group():
    # A complete, otherwise valid stream (tables, segment data, end_of_stream) whose
    # header has a third DOF that no group lists: only 8.1.3's "every DOF in one
    # group" rule is broken, so a decoder without it would decode the stream.
    hv = header_values(profile=0, level=1, dof_kinds=[0] * 3, dof_steps=[(1, -2)] * 3,
                       groups=[{"name": "g0", "mode": 0, "dofs": [0, 1], "lag_bits": 2}], num_frames=4)
    return _posture_stream([CodedSegment(KIND_POSTURE, 3, 1)], header=hv)


def group_without_dofs():
    hv = header_values(profile=0, level=1, dof_kinds=[0], dof_steps=[(1, 0)],
                       groups=[{"name": "a", "mode": 0, "dofs": [0], "lag_bits": 1},
                               {"name": "b", "mode": 0, "dofs": [], "lag_bits": 1}], num_frames=2)
    return join([(UNIT_SEQUENCE_HEADER, sequence_header(hv, check=False))])


def group_dof_out_of_range():
    hv = _base_header_values()
    hv["groups"][0]["group_dofs"][0]["group_dof"] = hv["num_dofs"]
    return join(_replace(_base(), 0, UNIT_SEQUENCE_HEADER, sequence_header(hv, check=False)))


def _header_prefix() -> BitWriter:
    w = BitWriter()
    for v in (1, 2, 1):
        w.u(8, v)
    w.ue(30)
    w.ue(1)
    w.u(1, 0)   # frame_count_present
    w.u(1, 0)   # layout_ref_present: the layout, starting with length_unit, follows
    return w


def _prefix_unit(w: BitWriter) -> bytes:
    w.byte_align()
    return join([(UNIT_SEQUENCE_HEADER, w.to_bytes())])


def string_too_long():
    w = _header_prefix()
    w.ue(65)
    for _ in range(65):
        w.u(8, 0x41)
    return _prefix_unit(w)


def string_not_utf8():
    w = _header_prefix()
    w.ue(2)
    w.u(8, 0xC3)
    w.u(8, 0x28)
    return _prefix_unit(w)


def ue_prefix_too_long():
    w = BitWriter()
    for v in (1, 2, 1):
        w.u(8, v)
    for _ in range(40):
        w.u(1, 0)
    w.u(1, 1)
    return _prefix_unit(w)


def header_truncated():
    units = _base()
    return join(_replace(units, 0, UNIT_SEQUENCE_HEADER, units[0][1][:-3]))


def header_trailing_bytes():
    units = _base()
    return join(_replace(units, 0, UNIT_SEQUENCE_HEADER, units[0][1] + b"\x00"))


def header_trailing_one_bit_zero():
    units = _base()
    p = bytearray(units[0][1])
    p[-1] &= p[-1] - 1        # clear the lowest set bit: the trailing one bit
    return join(_replace(units, 0, UNIT_SEQUENCE_HEADER, bytes(p)))


def header_trailing_zero_bit_one():
    units = _base()
    p = bytearray(units[0][1])
    if p[-1] & 1:   # no zero bit follows the trailing one bit: move it by 2 bits with a
        hv = _base_header_values()   # first dof_default_delta of 1 (se(1) is 3 bits, se(0) 1 bit)
        hv["dof_default_delta"] = [1, *hv["dof_default_delta"][1:]]
        hv["dofs"] = [{**hv["dofs"][0], "dof_default_delta": 1}, *hv["dofs"][1:]]
        p = bytearray(sequence_header(hv, check=False))
    if p[-1] & 1:
        raise AssertionError("base header ends with its trailing one bit in bit 0")
    p[-1] |= 1
    return join(_replace(units, 0, UNIT_SEQUENCE_HEADER, bytes(p)))


# -- tables -----------------------------------------------------------------------

def missing_table_ref():
    return generate({**BASE, "reference_tables": True}).stream


def table_ref_wrong_type():
    g = generate({**BASE, "reference_tables": True})
    units = units_of(g.stream)
    i = _find(units, UNIT_TABLE_REF)
    digest = units[i][1][1:33]
    units[i] = (UNIT_TABLE_REF, table_ref_payload(UNIT_GESTURE_TABLE, digest))
    return join(units), g.tables


def table_ref_type_out_of_range():
    units = _base(reference_tables=True)
    i = _find(units, UNIT_TABLE_REF)
    p = bytes([UNIT_SEGMENT_DATA]) + units[i][1][1:]
    return join(_replace(units, i, UNIT_TABLE_REF, p))


def missing_posture_table():
    units = _base()
    return join([u for u in units if u[0] != UNIT_POSTURE_TABLE])


def missing_gesture_table():
    units = _base()
    return join([u for u in units if u[0] != UNIT_GESTURE_TABLE])


def table_trailing_bytes():
    units = _base()
    i = _find(units, UNIT_POSTURE_TABLE)
    return join(_replace(units, i, UNIT_POSTURE_TABLE, units[i][1] + b"\x00"))


def table_wrong_dof_count():
    units = _base()
    i = _find(units, UNIT_POSTURE_TABLE)
    dofs = len(_base_header_values()["groups"][0]["group_dofs"])
    table = np.zeros((4, dofs + 1), dtype=np.int64)
    return join(_replace(units, i, UNIT_POSTURE_TABLE, posture_table_payload(0, table, 1)))


def table_group_out_of_range():
    units = _base()
    i = _find(units, UNIT_POSTURE_TABLE)
    dofs = len(_base_header_values()["groups"][0]["group_dofs"])
    table = np.zeros((4, dofs), dtype=np.int64)
    return join(_replace(units, i, UNIT_POSTURE_TABLE, posture_table_payload(3, table, 1)))


def table_value_over_sample_max():
    units = _base()
    i = _find(units, UNIT_POSTURE_TABLE)
    dofs = len(_base_header_values()["groups"][0]["group_dofs"])
    values = {"table_group": 0, "table_num_dofs": dofs, "num_entries": 1,
              "columns": [{"column_min": SAMPLE_MAX, "column_bits": 1}] * dofs,
              "entries": [{"values": [{"entry_value": 1}] * dofs}]}
    return join(_replace(units, i, UNIT_POSTURE_TABLE, build_payload(POSTURE_TABLE, values, 1, check=False)))


def level_posture_entries():
    n = LEVELS[1].MaxPostureEntries + 1
    units = _base()
    i = _find(units, UNIT_POSTURE_TABLE)
    return join(_replace(units, i, UNIT_POSTURE_TABLE,
                         build_payload(POSTURE_TABLE, _table_values(2, n, 1), 1, check=False)))


def level_gesture_length():
    length = LEVELS[1].MaxGestureLength + 1
    units = _base()
    i = _find(units, UNIT_GESTURE_TABLE)
    return join(_replace(units, i, UNIT_GESTURE_TABLE,
                         build_payload(GESTURE_TABLE, _table_values(2, 1, length, group=1), 1, check=False)))


def _table_values(dofs, entries, length, group=0) -> dict:
    values = {"table_group": group, "table_num_dofs": dofs, "num_entries": entries,
              "columns": [{"column_min": 0, "column_bits": 0}] * dofs}
    row = [{"entry_value": 0}] * dofs
    if length == 1:
        values["entries"] = [{"values": row}] * entries
    else:
        values["entry_length"] = length
        values["entries"] = [{"samples": [{"values": row}] * length}] * entries
    return values


def level_table_samples():
    # Only a gesture table can exceed MaxTableSamples within the other limits (level 2:
    # 171 x 64 x 192 > 2^21); the loop bound is checked before any entry is read.
    L = LEVELS[2]
    dofs = L.MaxDofs
    w = BitWriter()
    for v in (0, dofs, L.MaxGestureEntries, L.MaxGestureLength):
        w.ue(v)
    for _ in range(dofs):
        w.se(0)
        w.u(5, 0)
    w.byte_align()
    hv = header_values(profile=1, level=2, dof_kinds=[0] * dofs, dof_steps=[(1, 0)] * dofs,
                       groups=[{"name": "g", "mode": 1, "dofs": list(range(dofs)), "lag_bits": 1}], num_frames=2)
    return join([(UNIT_SEQUENCE_HEADER, sequence_header(hv)), (UNIT_GESTURE_TABLE, w.to_bytes())])


# -- segment data ---------------------------------------------------------------

def posture_index_out_of_range():
    return _posture_stream([CodedSegment(KIND_POSTURE, 2, 1), CodedSegment(KIND_POSTURE, 1, 3)])


def initial_index_out_of_range():
    return _posture_stream([CodedSegment(KIND_POSTURE, 2, 1)], initial=3)


def gesture_index_out_of_range():
    group = GroupLayout("g0", 1, [0, 1], 2, 1)
    hv = _header(mode=1, num_frames=4, profile=1)
    table = np.zeros((3, 2), dtype=np.int64)
    gtable = np.zeros((3, 4, 2), dtype=np.int64)
    seg = [CodedSegment(KIND_GESTURE, 3, 3)]
    return join([(UNIT_SEQUENCE_HEADER, sequence_header(hv)),
                 (UNIT_POSTURE_TABLE, posture_table_payload(0, table, 1)),
                 (UNIT_GESTURE_TABLE, gesture_table_payload(0, gtable, 1)),
                 (UNIT_SEGMENT_DATA, segment_data_payload(0, group, 0, 1, seg, 3, 3, initial_index=0)),
                 (UNIT_END_OF_STREAM, b"")])


def seg_group_out_of_range():
    units = _base()
    i = _find(units, UNIT_SEGMENT_DATA)
    p = units[i][1]
    header = build_payload(SEGMENT_DATA_HEADER, {"seg_group": 3, "first_frame": 0, "random_access": 1, "num_segments": 1}, 1)
    return join(_replace(units, i, UNIT_SEGMENT_DATA, header + p[len(header):]))


def _segment_header_change(nth: int, **changes) -> bytes:
    """Rewrite the segment_data header of the nth segment_data unit (its payload is re-coded)."""
    units = _base()
    i = _find(units, UNIT_SEGMENT_DATA, nth)
    from ..syntax.bits import BitReader
    from ..syntax import dsl
    from ..syntax.structures import level_limits
    reader = BitReader(units[i][1])
    old = dsl.parse(SEGMENT_DATA_HEADER, reader, limits=level_limits(1))
    values = {k: old[k] for k in ("seg_group", "first_frame", "random_access", "num_segments")}
    values.update(changes)
    header = build_payload(SEGMENT_DATA_HEADER, values, 1, check=False)
    return join(_replace(units, i, UNIT_SEGMENT_DATA, header + reader.remaining_bytes()))


def first_frame_discontinuity():
    units = _base()
    from ..syntax.bits import BitReader
    from ..syntax import dsl
    from ..syntax.structures import level_limits
    i = _find(units, UNIT_SEGMENT_DATA, 1)
    old = dsl.parse(SEGMENT_DATA_HEADER, BitReader(units[i][1]), limits=level_limits(1))
    return _segment_header_change(1, first_frame=old["first_frame"] + 1)


def first_unit_first_frame_nonzero():
    return _segment_header_change(0, first_frame=1)


def num_segments_zero():
    return _segment_header_change(0, num_segments=0)


def level_segments_per_unit():
    return _segment_header_change(0, num_segments=LEVELS[1].MaxSegmentsPerUnit + 1)


def level_first_frame():
    return _segment_header_change(0, first_frame=LEVELS[1].MaxFrames)


def segments_past_num_frames():
    return _header_with(num_frames=BASE["frames"] - 1)


def frames_short_of_num_frames():
    return _header_with(num_frames=BASE["frames"] + 1)


def groups_end_at_different_frames():
    hv = _header(num_frames=None, lag_bits=2)
    hv2 = header_values(profile=0, level=1, dof_kinds=[0] * 4, dof_steps=[(1, 0)] * 4,
                        groups=[{"name": "a", "mode": 0, "dofs": [0, 1], "lag_bits": 2},
                                {"name": "b", "mode": 0, "dofs": [2, 3], "lag_bits": 2}], num_frames=None)
    del hv
    table = np.arange(6).reshape(3, 2)
    b = GroupLayout("b", 0, [2, 3], 2)
    return join([(UNIT_SEQUENCE_HEADER, sequence_header(hv2)),
                 (UNIT_POSTURE_TABLE, posture_table_payload(0, table, 1)),
                 (UNIT_POSTURE_TABLE, posture_table_payload(1, table, 1)),
                 (UNIT_SEGMENT_DATA, segment_data_payload(0, P_GROUP, 0, 1, [CodedSegment(0, 3, 1)], 3, 0,
                                                          initial_index=0)),
                 (UNIT_SEGMENT_DATA, segment_data_payload(1, b, 0, 1, [CodedSegment(0, 2, 1)], 3, 0,
                                                          initial_index=0)),
                 (UNIT_END_OF_STREAM, b"")])


def group_never_started():
    units = _base()
    last = _find(units, UNIT_SEGMENT_DATA, 4)
    hv = _base_header_values()
    hv["frame_count_present"] = 0
    units = _replace(units, 0, UNIT_SEQUENCE_HEADER, sequence_header(hv, check=False))
    return join([u for i, u in enumerate(units) if not (u[0] == UNIT_SEGMENT_DATA and i >= last - 1)])


def range_decoder_initial_ff():
    units = _base()
    i = _find(units, UNIT_SEGMENT_DATA)
    header = build_payload(SEGMENT_DATA_HEADER, {"seg_group": 0, "first_frame": 0, "random_access": 1, "num_segments": 1}, 1)
    return join(_replace(units, i, UNIT_SEGMENT_DATA, header + b"\xff" * 6))


def range_payload_truncated():
    segs = [CodedSegment(KIND_POSTURE, 1 + (7 * k) % 4, (5 * k) % 4) for k in range(200)]
    table = np.arange(8).reshape(4, 2)
    hv = _header(num_frames=None)
    payload = segment_data_payload(0, P_GROUP, 0, 1, segs, 4, 0, initial_index=0)
    return join([(UNIT_SEQUENCE_HEADER, sequence_header(hv)),
                 (UNIT_POSTURE_TABLE, posture_table_payload(0, table, 1)),
                 (UNIT_SEGMENT_DATA, payload[:len(payload) // 2]),
                 (UNIT_END_OF_STREAM, b"")])


def _hybrid_stream(raw_segment_bits) -> bytes:
    """A hybrid stream whose segment payload is written bit by bit by ``raw_segment_bits(enc)``."""
    hv = _header(mode=2, num_frames=None)
    header = build_payload(SEGMENT_DATA_HEADER, {"seg_group": 0, "first_frame": 0, "random_access": 1, "num_segments": 1}, 1)
    enc = RangeEncoder()
    raw_segment_bits(enc)
    return join([(UNIT_SEQUENCE_HEADER, sequence_header(hv)),
                 (UNIT_SEGMENT_DATA, header + enc.finish()),
                 (UNIT_END_OF_STREAM, b"")])


def uvlc_prefix_too_long():
    def bits(enc):
        model = SvlcModel()
        for k in range(24):
            enc.encode_bit(model.magnitude.prefix[k], 1)
        for _ in range(64):
            enc.encode_bypass(0)
    return _hybrid_stream(bits)


def coefficient_over_2_30():
    group = GroupLayout("g0", 2, [0, 1], 2, 0, [(1 << 20, 1 << 20)])
    hv = _header(mode=2, level=1, coeff_steps=[(1 << 20, 1 << 20)])
    seg = [CodedSegment(KIND_HYBRID, 4, levels=((1025,), (0,)))]
    return join([(UNIT_SEQUENCE_HEADER, sequence_header(hv)),
                 (UNIT_SEGMENT_DATA, segment_data_payload(0, group, 0, 1, seg, 0, 0, initial_values=[0, 0])),
                 (UNIT_END_OF_STREAM, b"")])


def initial_value_out_of_range():
    seg = [CodedSegment(KIND_HYBRID, 4, levels=((0, 0), (0, 0)))]
    hv = _header(mode=2)
    return join([(UNIT_SEQUENCE_HEADER, sequence_header(hv)),
                 (UNIT_SEGMENT_DATA, segment_data_payload(0, H_GROUP, 0, 1, seg, 0, 0,
                                                          initial_values=[SAMPLE_MAX + 1, 0])),
                 (UNIT_END_OF_STREAM, b"")])


def segment_unit_empty():
    units = _base()
    i = _find(units, UNIT_SEGMENT_DATA)
    return join(_replace(units, i, UNIT_SEGMENT_DATA, b""))


MUTATIONS = {name: fn for name, fn in globals().items()
             if callable(fn) and not name.startswith("_") and fn.__module__ == __name__
             and name not in ("generate", "join", "units_of", "build_payload", "header_values",
                              "sequence_header", "build_unit", "table_hash")}


def build_invalid(mutation: str) -> tuple[bytes, bytes | None]:
    """(stream, table file or None) of an invalid case."""
    out = MUTATIONS[mutation]()
    if isinstance(out, tuple):
        return out
    if mutation == "table_ref_type_out_of_range":
        return out, generate({**BASE, "reference_tables": True}).tables
    return out, None


__all__ = ["MUTATIONS", "build_invalid", "BASE", "TableLibrary", "KIND_GESTURE", "build_unit", "table_hash",
           "UNIT_SEQUENCE_HEADER"]


# -- edges: a value exactly at a limit or legal bound, and one just past it ------------
#
# A mutation-testing run (conformance/mutation.md) showed that a decoder with a
# level limit or a legal-range bound moved by one passes every case unless some
# case sits exactly on that edge and another just past it. A stream at a limit
# that the package can afford only in part (MaxFrames, MaxUnitSize,
# MaxTableSamples, MaxSegmentsPerUnit, ...) is written up to the element at the
# limit and then breaks a later rule with another error class (most often: it
# just ends, [truncated]); a decoder whose limit is one lower reports [level]
# there instead. Its partner one past the limit reports [level] (or the
# element's class), where a decoder whose limit is one higher reports the later
# class. Every table here has 0-bit columns, so a table of 2^23 samples is a few
# hundred bytes.

LIMIT_NAMES = ("MaxDofs", "MaxGroups", "MaxPostureEntries", "MaxGestureEntries", "MaxGestureLength",
               "MaxLagBits", "MaxFrames", "MaxUnitSize", "MaxSegmentsPerUnit", "MaxCoeffs", "MaxBlendLength",
               "MaxTableSamples", "MaxJoints", "MaxGroupSkew", "MaxIndexPoints")

# Level 1's MaxTableSamples (2^18) exceeds the largest table its other limits allow
# (64 gesture entries x 32 samples x 64 DOFs = 2^17): no stream can reach it.
UNREACHABLE_LIMITS = {("MaxTableSamples", 1)}


def _plain_header(level: int, profile: int = 0, dofs: int = 1, mode: int = 0, lag_bits: int = 1,
                  num_frames: int | None = 2, groups: list | None = None, joints: list | None = None,
                  **group) -> bytes:
    """A header-only unit payload: ``dofs`` rotation DOFs in one group (or ``groups``)."""
    g = {"name": "g", "mode": mode, "dofs": list(range(dofs)), "lag_bits": lag_bits, **group}
    hv = header_values(profile=profile, level=level, dof_kinds=[0] * dofs, dof_steps=[(1, 0)] * dofs,
                       groups=groups or [g], num_frames=num_frames, joints=joints)
    return sequence_header(hv, check=False)


def _zero_bit_table(group: int, dofs: int, entries: int, length: int | None = None) -> bytes:
    """A table payload whose columns are all 0 bits wide: its entries take no bits."""
    w = BitWriter()
    w.ue(group)
    w.ue(dofs)
    w.ue(entries)
    if length is not None:
        w.ue(length)
    for _ in range(dofs):
        w.se(0)
        w.u(5, 0)
    w.byte_align()
    return w.to_bytes()


def _leb128(n: int) -> bytes:
    out = bytearray()
    while True:
        b = n & 0x7F
        n >>= 7
        out.append(b | (0x80 if n else 0))
        if not n:
            return bytes(out)


def _limit_stream(limit: str, level: int, past: bool) -> bytes:
    """A stream with ``limit`` of ``level`` exactly reached (past=False) or exceeded by one."""
    L = LEVELS[level]
    v = getattr(L, limit) + int(past)
    head = (UNIT_SEQUENCE_HEADER, _plain_header(level))
    if limit == "MaxDofs":
        return join([(UNIT_SEQUENCE_HEADER, _plain_header(level, dofs=v))])
    if limit == "MaxGroups":
        groups = [{"name": f"g{i}", "mode": 0, "dofs": [i], "lag_bits": 1} for i in range(v)]
        return join([(UNIT_SEQUENCE_HEADER, _plain_header(level, dofs=v, groups=groups))])
    if limit == "MaxLagBits":
        return join([(UNIT_SEQUENCE_HEADER, _plain_header(level, lag_bits=v))])
    if limit == "MaxFrames":
        return join([(UNIT_SEQUENCE_HEADER, _plain_header(level, num_frames=v))])
    if limit == "MaxCoeffs":
        return join([(UNIT_SEQUENCE_HEADER, _plain_header(level, profile=2, mode=2, lag_bits=2,
                                                          coeff_steps=[(1, 1)] * v))])
    if limit == "MaxBlendLength":
        return join([(UNIT_SEQUENCE_HEADER, _plain_header(level, profile=1, mode=1, blend_length=v))])
    if limit == "MaxJoints":
        joints = [{"name": f"j{i}", "parent": i - 1, "offset": [0, 0, 0], "channels": [3] if i == 0 else []}
                  for i in range(v)]
        return join([(UNIT_SEQUENCE_HEADER, _plain_header(level, joints=joints))])
    if limit == "MaxPostureEntries":
        return join([head, (UNIT_POSTURE_TABLE, _zero_bit_table(0, 1, v))])
    if limit == "MaxGestureEntries":
        return join([(UNIT_SEQUENCE_HEADER, _plain_header(level, profile=1, mode=1)),
                     (UNIT_GESTURE_TABLE, _zero_bit_table(0, 1, v, 2))])
    if limit == "MaxGestureLength":
        return join([(UNIT_SEQUENCE_HEADER, _plain_header(level, profile=1, mode=1)),
                     (UNIT_GESTURE_TABLE, _zero_bit_table(0, 1, 1, v))])
    if limit == "MaxTableSamples":
        # entries x entry_length x dofs = MaxTableSamples (past: one entry more, or one DOF more),
        # each factor within its own limit
        length = L.MaxGestureLength
        dofs = 1 << (L.MaxDofs.bit_length() - 1)          # powers of two: the product is exact
        entries = L.MaxTableSamples // (dofs * length)
        if past:   # one more entry if the level allows it, else one more DOF
            entries, dofs = (entries + 1, dofs) if entries < L.MaxGestureEntries else (entries, dofs + 1)
        samples = entries * dofs * length
        if entries > L.MaxGestureEntries or (samples <= L.MaxTableSamples if past else samples != L.MaxTableSamples):
            raise AssertionError(f"MaxTableSamples cannot be reached at level {level}")
        return join([(UNIT_SEQUENCE_HEADER, _plain_header(level, profile=1, mode=1, dofs=dofs)),
                     (UNIT_GESTURE_TABLE, _zero_bit_table(0, dofs, entries, length))])
    if limit == "MaxSegmentsPerUnit":
        # num_segments at the limit in a 2-frame stream: the second segment runs past num_frames
        header = build_payload(SEGMENT_DATA_HEADER, {"seg_group": 0, "first_frame": 0, "random_access": 1, "num_segments": v},
                               level, check=False)
        return join([(UNIT_SEQUENCE_HEADER, _plain_header(level, lag_bits=0)),
                     (UNIT_POSTURE_TABLE, _zero_bit_table(0, 1, 1)),
                     (UNIT_SEGMENT_DATA, header + bytes(4))])
    if limit == "MaxUnitSize":
        # an unknown unit announcing exactly MaxUnitSize bytes (+1), then the stream ends
        return join([head]) + bytes([0x05]) + _leb128(v) + bytes(8)
    if limit == "MaxIndexPoints":
        # an index unit announcing exactly MaxIndexPoints points (+1) whose payload then
        # ends, zero bits to its last byte: the first point is truncated
        from ..syntax.structures import UNIT_INDEX
        w = BitWriter()
        w.ue(v)
        w.u(-len(w.bits) % 8, 0)
        return join([head, (UNIT_INDEX, w.to_bytes())])
    if limit == "MaxGroupSkew":
        # group 0 codes frames up to next_frame = 1 + sum(lags) = MaxGroupSkew (+1) while
        # group 1 has not started (next_frame 0); the live stream then ends
        lag_bits = L.MaxLagBits
        groups = [{"name": f"g{i}", "mode": 0, "dofs": [i], "lag_bits": lag_bits} for i in range(2)]
        left, lags = v - 1, []
        while left:
            lags.append(min(left, 1 << lag_bits))
            left -= lags[-1]
        segs = [CodedSegment(KIND_POSTURE, lag, 0) for lag in lags]
        layout = GroupLayout("g0", 0, [0], lag_bits)
        table = np.zeros((1, 1), dtype=np.int64)
        return join([(UNIT_SEQUENCE_HEADER, _plain_header(level, dofs=2, groups=groups, num_frames=None)),
                     (UNIT_POSTURE_TABLE, posture_table_payload(0, table, level)),
                     (UNIT_POSTURE_TABLE, posture_table_payload(1, table, level)),
                     (UNIT_SEGMENT_DATA, segment_data_payload(0, layout, 0, level, segs, 1, 0,
                                                              initial_index=0))])
    raise KeyError(limit)


def _edge_header(skeleton: bool = False, **changes) -> bytes:
    """A header-only stream (level 1) with top-level, dof, group, coeff or joint fields changed.

    Keys: a header field name, or ``dof_<field>``, ``group_<field>``, ``coeff_<field>``,
    ``joint_<field>`` for the first DOF, group, coeff_steps entry or joint.
    """
    joints = [{"name": "j0", "parent": -1, "offset": [0, 0, 0], "channels": [3, 4]}] if skeleton else None
    hv = header_values(profile=2, level=1, dof_kinds=[0, 0], dof_steps=[(1, 0)] * 2,
                       groups=[{"name": "g", "mode": 2, "dofs": [0, 1], "lag_bits": 1, "blend_length": 0,
                                "coeff_steps": [(1, 1)]}], num_frames=2, joints=joints)
    for key, value in changes.items():
        if key in hv:   # a top-level field whose name starts like a prefix (dof_steps_uniform)
            hv[key] = value
            continue
        part, _, name = key.partition("_")
        target = {"dof": lambda: hv["dofs"][0], "group": lambda: hv["groups"][0],
                  "coeff": lambda: hv["groups"][0]["coeff_steps"][0],
                  "joint": lambda: hv["joints"][0]}.get(part)
        if target is None:
            hv[key] = value
        else:
            target()[name] = value
    return join([(UNIT_SEQUENCE_HEADER, sequence_header(hv, check=False))])


# (case name, header changes, error class): a bound exactly (then the stream ends:
# [truncated]) or one past it.
HEADER_EDGES = [
    ("version_0", {"mbmc_version": 0}, "profile"),
    ("frame_rate_num_0", {"frame_rate_num": 0}, "range"),
    ("frame_rate_num_2_20", {"frame_rate_num": 1 << 20}, "truncated"),
    ("frame_rate_num_over", {"frame_rate_num": (1 << 20) + 1}, "range"),
    ("frame_rate_den_0", {"frame_rate_den": 0}, "range"),
    ("frame_rate_den_2_20", {"frame_rate_den": 1 << 20}, "truncated"),
    ("frame_rate_den_over", {"frame_rate_den": (1 << 20) + 1}, "range"),
    ("num_frames_1", {"num_frames": 1}, "level"),
    ("dof_step_mantissa_0", {"dof_dof_step_mantissa": 0}, "range"),
    ("dof_step_mantissa_2_20", {"dof_dof_step_mantissa": 1 << 20}, "truncated"),
    ("dof_step_mantissa_over", {"dof_dof_step_mantissa": (1 << 20) + 1}, "range"),
    ("dof_step_exponent_min", {"dof_dof_step_exponent": -12}, "truncated"),
    ("dof_step_exponent_under", {"dof_dof_step_exponent": -13}, "range"),
    ("dof_step_exponent_max", {"dof_dof_step_exponent": 6}, "truncated"),
    ("dof_step_exponent_over", {"dof_dof_step_exponent": 7}, "range"),
    ("rotation_coeff_step_0", {"coeff_rotation_coeff_step": 0}, "range"),
    ("rotation_coeff_step_2_20", {"coeff_rotation_coeff_step": 1 << 20}, "truncated"),
    ("rotation_coeff_step_over", {"coeff_rotation_coeff_step": (1 << 20) + 1}, "range"),
    ("translation_coeff_step_0", {"coeff_translation_coeff_step": 0}, "range"),
    ("translation_coeff_step_2_20", {"coeff_translation_coeff_step": 1 << 20}, "truncated"),
    ("translation_coeff_step_over", {"coeff_translation_coeff_step": (1 << 20) + 1}, "range"),
    ("num_coeffs_0", {"group_num_coeffs": 0, "group_coeff_steps": []}, "level"),
    ("num_dofs_0", {"num_dofs": 0, "dofs": []}, "level"),
    ("num_groups_0", {"num_groups": 0, "groups": []}, "level"),
    ("dof_qp_delta_under", {"dof_dof_qp_delta": -65}, "range"),
    ("dof_qp_delta_over", {"dof_dof_qp_delta": 65}, "range"),
    ("dof_default_delta_over", {"dof_defaults_present": 1, "dof_dof_default_delta": SAMPLE_MAX - SAMPLE_MIN + 1},
     "range"),
    ("dof_default_delta_under", {"dof_defaults_present": 1, "dof_dof_default_delta": SAMPLE_MIN - SAMPLE_MAX - 1},
     "range"),
    ("rotation_step_mantissa_0", {"dof_steps_uniform": 1, "rotation_step_mantissa": 0, "rotation_step_exponent": 0,
                                  "translation_step_mantissa": 1, "translation_step_exponent": 0}, "range"),
    ("rotation_step_exponent_over", {"dof_steps_uniform": 1, "rotation_step_mantissa": 1, "rotation_step_exponent": 7,
                                     "translation_step_mantissa": 1, "translation_step_exponent": 0}, "range"),
    ("translation_step_mantissa_over", {"dof_steps_uniform": 1, "rotation_step_mantissa": 1,
                                        "rotation_step_exponent": 0, "translation_step_mantissa": (1 << 20) + 1,
                                        "translation_step_exponent": 0}, "range"),
    ("translation_step_exponent_under", {"dof_steps_uniform": 1, "rotation_step_mantissa": 1,
                                         "rotation_step_exponent": 0, "translation_step_mantissa": 1,
                                         "translation_step_exponent": -13}, "range"),
    ("group_first_dof_over", {"group_group_dofs_contiguous": 1, "group_group_first_dof": 2}, "range"),
    ("group_contiguous_num_dofs_over", {"group_group_dofs_contiguous": 1, "group_group_first_dof": 1,
                                        "group_group_num_dofs": 2}, "range"),
    ("dof_name_empty", {"dof_dof_name": ""}, "syntax"),
    ("dof_name_line_feed", {"dof_dof_name": "a\nb"}, "syntax"),
]
SKELETON_EDGES = [
    ("num_joints_0", {"num_joints": 0, "joints": []}, "level"),
    ("offset_exponent_min", {"offset_exponent": -9}, "truncated"),
    ("offset_exponent_under", {"offset_exponent": -10}, "range"),
    ("offset_exponent_max", {"offset_exponent": 3}, "truncated"),
    ("offset_exponent_over", {"offset_exponent": 4}, "range"),
    ("offset_min", {"joint_offset_x": -(1 << 31), "joint_offset_z": -(1 << 31)}, "truncated"),
    ("offset_under", {"joint_offset_x": -(1 << 31) - 1}, "range"),
    ("offset_max", {"joint_offset_y": (1 << 31) - 1}, "truncated"),
    ("offset_over", {"joint_offset_y": 1 << 31}, "range"),
    ("end_site_over", {"joint_end_site_present": 1, "joint_end_site_x": 0, "joint_end_site_y": 0,
                       "joint_end_site_z": 1 << 31}, "range"),
    ("end_site_x_under", {"joint_end_site_present": 1, "joint_end_site_x": -(1 << 31) - 1, "joint_end_site_y": 0,
                          "joint_end_site_z": 0}, "range"),
    ("end_site_y_over", {"joint_end_site_present": 1, "joint_end_site_x": 0, "joint_end_site_y": 1 << 31,
                         "joint_end_site_z": 0}, "range"),
    ("offset_z_over", {"joint_offset_z": 1 << 31}, "range"),
    ("num_channels_7", {"joint_num_channels": 7, "joint_channels": [{"channel_type": 3}] * 7}, "range"),
    ("channel_type_6", {"joint_channels": [{"channel_type": 3}, {"channel_type": 6}]}, "range"),
    # 7.3.2: the derived DOF names joint_name.channel must hold no line feed ...
    ("joint_name_line_feed", {"joint_joint_name": "a\nb"}, "syntax"),
    # ... but may start with an empty joint_name (".Xrotation" is not empty)
    ("joint_name_empty", {"joint_joint_name": ""}, "truncated"),
]


def _table_edge(kind: str) -> bytes:
    if kind == "posture_table_num_dofs_0":   # num_entries 0 too: past table_num_dofs, [level]
        return join([(UNIT_SEQUENCE_HEADER, _plain_header(1)), (UNIT_POSTURE_TABLE, _zero_bit_table(0, 0, 0))])
    if kind == "gesture_table_num_dofs_0":
        return join([(UNIT_SEQUENCE_HEADER, _plain_header(1, profile=1, mode=1)),
                     (UNIT_GESTURE_TABLE, _zero_bit_table(0, 0, 0, 2))])
    if kind == "posture_num_entries_0":
        return join([(UNIT_SEQUENCE_HEADER, _plain_header(1)), (UNIT_POSTURE_TABLE, _zero_bit_table(0, 1, 0))])
    if kind == "gesture_num_entries_0":
        return join([(UNIT_SEQUENCE_HEADER, _plain_header(1, profile=1, mode=1)),
                     (UNIT_GESTURE_TABLE, _zero_bit_table(0, 1, 0, 2))])
    if kind == "gesture_entry_length_1":
        return join([(UNIT_SEQUENCE_HEADER, _plain_header(1, profile=1, mode=1)),
                     (UNIT_GESTURE_TABLE, _zero_bit_table(0, 1, 1, 1))])
    raise KeyError(kind)


TABLE_EDGES = [("posture_table_num_dofs_0", "range"), ("gesture_table_num_dofs_0", "range"),
               ("posture_num_entries_0", "level"), ("gesture_num_entries_0", "level"),
               ("gesture_entry_length_1", "level")]


# -- other single-rule cases proposed by the mutation run ------------------------------

def table_column_overflow():
    # column_min in range, but column_min + 2^column_bits - 1 = SampleMax + 1; the entries
    # themselves are small enough, so only the column check (8.3.1) rejects the table
    units = _base()
    i = _find(units, UNIT_POSTURE_TABLE)
    dofs = len(_base_header_values()["groups"][0]["group_dofs"])
    values = {"table_group": 0, "table_num_dofs": dofs, "num_entries": 4,
              "columns": [{"column_min": SAMPLE_MAX - 6, "column_bits": 3}] + [{"column_min": 0,
                                                                                 "column_bits": 0}] * (dofs - 1),
              "entries": [{"values": [{"entry_value": k}] + [{"entry_value": 0}] * (dofs - 1)} for k in range(4)]}
    return join(_replace(units, i, UNIT_POSTURE_TABLE, build_payload(POSTURE_TABLE, values, 1, check=False)))


def live_no_segment_data():
    hv = _header(num_frames=None)
    return join([(UNIT_SEQUENCE_HEADER, sequence_header(hv)), (UNIT_END_OF_STREAM, b"")])


def posture_group_never_started():
    # like group_never_started, but the unstarted group is the posture group (group 0)
    units = _base()
    hv = _base_header_values()
    if hv["groups"][0]["group_mode"] != 0:
        raise AssertionError("BASE group 0 is not a posture group")
    hv["frame_count_present"] = 0
    units = _replace(units, 0, UNIT_SEQUENCE_HEADER, sequence_header(hv, check=False))
    from ..syntax.bits import BitReader
    keep = [u for u in units if not (u[0] == UNIT_SEGMENT_DATA and BitReader(u[1]).ue("seg_group") == 0)]
    return join(keep)


def ue_prefix_33_in_num_frames():
    # a ue(v) with 33 leading zeros (one more than 9.2 allows) where num_frames is read: a
    # decoder that allowed it would read a value over MaxFrames instead ([level])
    w = BitWriter()
    for v in (1, 2, 1):
        w.u(8, v)
    w.ue(30)
    w.ue(1)
    w.u(1, 1)
    for _ in range(33):
        w.u(1, 0)
    w.u(1, 1)
    for _ in range(33):
        w.u(1, 0)
    return _prefix_unit(w)


def header_truncated_in_ue():
    # the sequence_header payload ends inside the ue(v) code of frame_rate_num
    return join([(UNIT_SEQUENCE_HEADER, bytes([1, 2, 1, 0x00]))])


def first_unit_size_over_2_24():
    return STREAM_SIGNATURE + bytes([UNIT_SEQUENCE_HEADER]) + _leb128((1 << 24) + 1) + bytes(8)


def first_unit_size_2_24_truncated():
    return STREAM_SIGNATURE + bytes([UNIT_SEQUENCE_HEADER]) + _leb128(1 << 24) + bytes(8)


def _register_edges() -> dict:
    from functools import partial
    out = {}
    for limit in LIMIT_NAMES:
        for level in LEVELS:
            if (limit, level) in UNREACHABLE_LIMITS:
                continue
            for past in (False, True):
                out[f"limit_{limit}_l{level}_{'past' if past else 'at'}"] = partial(_limit_stream, limit, level, past)
    for name, changes, _ in HEADER_EDGES:
        out[f"edge_{name}"] = partial(_edge_header, **changes)
    for name, changes, _ in SKELETON_EDGES:
        out[f"edge_{name}"] = partial(_edge_header, True, **changes)
    for name, _ in TABLE_EDGES:
        out[f"edge_{name}"] = partial(_table_edge, name)
    return out


MUTATIONS.update(_register_edges())
MUTATIONS.update({fn.__name__: fn for fn in (table_column_overflow, live_no_segment_data,
                                             posture_group_never_started, ue_prefix_33_in_num_frames,
                                             header_truncated_in_ue, first_unit_size_over_2_24,
                                             first_unit_size_2_24_truncated)})


# -- cases that settle questions of the text (issue 14) ---------------------------------

def bad_signature_only():
    # exactly four bytes, not the signature: the signature is compared as soon as four
    # bytes are there ([syntax]), not only when a unit follows ([truncated])
    return b"MBMX"


def string_too_long_truncated():
    # a string count of 65 and then the payload ends: the count is checked before the
    # bytes are read, so [range] (4.10.4), not [truncated]
    w = _header_prefix()
    w.ue(65)
    for _ in range(3):
        w.u(8, 0x41)
    return _prefix_unit(w)


def _zero_run_payloads() -> tuple[int, bytes]:
    """(n, payload): the fewest posture keys of index 0 (lag_bits 0, a 2-entry table)
    whose arithmetic-coded payload, as the encoder writes it, is not empty. All its
    bits are 0, so the encoder's output is zero bytes, of which it strips at most
    MAX_OVERREAD (C.2): the payload is the one zero byte it had to keep."""
    layout = GroupLayout("g0", 0, [0], 0)

    def payload(n: int) -> tuple[bytes, bytes]:
        full = segment_data_payload(0, layout, 0, 1, [CodedSegment(KIND_POSTURE, 1, 0)] * n, 2, 0,
                                    initial_index=0)
        header = build_payload(SEGMENT_DATA_HEADER, {"seg_group": 0, "first_frame": 0, "random_access": 1, "num_segments": n}, 1)
        return full, full[len(header):]

    lo, hi = 1, LEVELS[1].MaxSegmentsPerUnit    # the coded part only grows with n: bisect
    if not payload(hi)[1]:
        raise AssertionError(f"{hi} zero bits still code as an empty payload")
    while lo < hi:
        mid = (lo + hi) // 2
        lo, hi = (lo, mid) if payload(mid)[1] else (mid + 1, hi)
    full, coded = payload(lo)
    if coded != b"\x00":
        raise AssertionError(f"a run of 0 bits coded as {coded.hex()}, not one zero byte")
    return lo, full


def _zero_run_stream(payload: bytes, n: int) -> bytes:
    header = header_values(profile=0, level=1, dof_kinds=[0], dof_steps=[(1, -2)],
                           groups=[{"name": "g0", "mode": 0, "dofs": [0], "lag_bits": 0}], num_frames=n + 1)
    table = np.array([[0], [100]], dtype=np.int64)
    return join([(UNIT_SEQUENCE_HEADER, sequence_header(header)),
                 (UNIT_POSTURE_TABLE, posture_table_payload(0, table, 1)),
                 (UNIT_SEGMENT_DATA, payload), (UNIT_END_OF_STREAM, b"")])


def overread_exactly_4():
    # valid: the encoder stripped four trailing zero bytes and kept a fifth; the decoder
    # reads the kept byte and exactly MAX_OVERREAD = 4 bytes past the end (9.3, C.2)
    n, payload = _zero_run_payloads()
    return _zero_run_stream(payload, n)


def overread_5():
    # the same stream with the kept zero byte removed too: every value read is the same
    # (a read past the end is 0), but the last read is the 5th past the end: [truncated]
    n, payload = _zero_run_payloads()
    return _zero_run_stream(payload[:-1], n)


def table_ref_to_stream_table():
    # a table_ref naming a table that an earlier table unit of the same stream carried;
    # tables of the stream do not join the library (8.1.4): [missing_table]
    g = generate({**BASE, "reference_tables": True})
    units = units_of(g.stream)
    i = _find(units, UNIT_TABLE_REF)
    ref_type, digest = units[i][1][0], units[i][1][1:33]
    from ..syntax.units import split_units
    payload = next(u.payload for u in split_units(g.tables) if table_hash(u.payload) == digest)
    units.insert(i, (ref_type, payload))
    return join(units)


def table_file_crc():
    # the table file a stream needs has a unit whose CRC does not match: the table file
    # is split like a stream (8.1.4), so [crc], reported before the stream is decoded
    g = generate({**BASE, "reference_tables": True})
    return g.stream, _flip(g.tables, len(g.tables) - 1)


def table_file_same_payload_other_type():
    # the table file holds the referenced posture table, then a gesture_table unit with
    # the same payload (so the same SHA-256 name): the later one is the library's, and the
    # posture table_ref finds a gesture table: [missing_table] (8.1.4)
    g = generate({**BASE, "reference_tables": True})
    units = units_of(g.stream)
    i = _find(units, UNIT_TABLE_REF)
    digest = units[i][1][1:33]
    from ..syntax.units import split_units
    payload = next(u.payload for u in split_units(g.tables) if table_hash(u.payload) == digest)
    if units[i][1][0] != UNIT_POSTURE_TABLE:
        raise AssertionError("the first table_ref of the base stream is not a posture table")
    return g.stream, g.tables + build_unit(UNIT_GESTURE_TABLE, payload)


MUTATIONS.update({fn.__name__: fn for fn in (bad_signature_only, string_too_long_truncated, overread_exactly_4,
                                             overread_5, table_ref_to_stream_table, table_file_crc,
                                             table_file_same_payload_other_type)})


def _hybrid_stream_of(coded_payload: bytes, num_segments: int, lag: int, first_unit_header: bytes) -> bytes:
    hv = _header(mode=2, lag_bits=2, num_frames=1 + num_segments * lag, profile=2,
                 coeff_steps=[(4, 4), (4, 4)])
    return join([(UNIT_SEQUENCE_HEADER, sequence_header(hv)),
                 (UNIT_SEGMENT_DATA, first_unit_header + coded_payload), (UNIT_END_OF_STREAM, b"")])


def bypass_value_reaches_range():
    # A hybrid payload whose bytes are the largest number that still decodes the same
    # bits up to a coefficient's sign bit at a moment when R is odd. There V = R - 1, the
    # top of the interval, and the bypass bit's 1 half leaves V - (R >> 1) = R >> 1: the
    # V < R check of 9.5 fails ([syntax]). Any smaller V passes it, so the check is the
    # only thing that rejects the stream.
    from ..decoder.decoder import StreamDecoder
    from ..decoder.segments import decode_segment_payload
    from ..entropy.range_decoder import RangeDecoder
    from ..errors import BitstreamError

    class Recorder(RangeDecoder):
        """Records every decision and, at each bypass bit, R before it is halved."""
        def __init__(self, payload, stop_at=None):
            self.decisions, self.bypass_ranges, self.stop_at = [], [], stop_at
            super().__init__(payload)

        def decode_bit(self, ctx):
            bit = super().decode_bit(ctx)
            self.decisions.append(bit)
            return bit

        def decode_bypass(self):
            if self.stop_at is not None and len(self.bypass_ranges) == self.stop_at:
                raise StopIteration
            self.bypass_ranges.append(self.R)
            bit = super().decode_bypass()
            self.decisions.append(bit)
            return bit

    lag, num_segments = 3, 4
    hv = _header(mode=2, lag_bits=2, num_frames=1 + num_segments * lag, profile=2, coeff_steps=[(4, 4), (4, 4)])
    head = StreamDecoder()
    head.feed(join([(UNIT_SEQUENCE_HEADER, sequence_header(hv))]))
    info = head.seq.groups[0]
    header = build_payload(SEGMENT_DATA_HEADER, {"seg_group": 0, "first_frame": 0, "random_access": 1, "num_segments": num_segments}, 1)

    def run(payload, stop_at=None):
        dec = Recorder(payload, stop_at)
        try:
            decode_segment_payload(dec, info, num_segments, True, 0, 0, num_segments * lag, None)
        except (StopIteration, BitstreamError):
            pass
        return dec

    rng = np.random.default_rng(14)
    for _ in range(200):
        segs = [CodedSegment(KIND_HYBRID, lag, 0, tuple(tuple(int(v) for v in rng.integers(-9, 10, 2))
                                                         for _ in range(2))) for _ in range(num_segments)]
        full = segment_data_payload(0, H_GROUP, 0, 1, segs, 0, 0, initial_values=[5, -5])
        coded = full[len(header):]
        ref = run(coded)
        odd = [n for n, r in enumerate(ref.bypass_ranges) if r & 1]
        if not odd:
            continue
        target = odd[0]
        want = run(coded, target).decisions      # the decisions before that bypass bit
        # The payloads that decode these decisions are an interval of numbers, and a
        # number below (above) it decodes a 0 (1) where the interval's numbers decode a 1
        # (0) at the first difference: bisect for the interval's largest number.
        length = len(coded) + 8

        def too_big(n: int) -> bool:
            got = run(n.to_bytes(length, "big"), target).decisions[:len(want)]
            for a, b in zip(got, want):
                if a != b:
                    return a > b
            return False

        lo, hi = int.from_bytes(coded + bytes(8), "big"), (1 << (8 * length)) - 1
        while lo < hi:
            mid = (lo + hi + 1) // 2
            lo, hi = (lo, mid - 1) if too_big(mid) else (mid, hi)
        candidate = lo.to_bytes(length, "big").rstrip(b"\x00")
        if run(candidate, target).decisions != want:
            raise AssertionError("bisection lost the decisions before the bypass bit")
        return _hybrid_stream_of(candidate, num_segments, lag, header)
    raise AssertionError("no hybrid payload with an odd range at a sign bit")


MUTATIONS[bypass_value_reaches_range.__name__] = bypass_value_reaches_range


# -- every element with a legal range has a case that breaks it (tests/test_conformance_evidence.py)

def _posture_table_with(**changes) -> bytes:
    units = _base()
    i = _find(units, UNIT_POSTURE_TABLE)
    dofs = len(_base_header_values()["groups"][0]["group_dofs"])
    values = _table_values(dofs, 1, 1)
    values["columns"] = [dict(c) for c in values["columns"]]
    for key, value in changes.items():
        if key.startswith("column_"):
            values["columns"][0][key] = value
        else:
            values[key] = value
    return join(_replace(units, i, UNIT_POSTURE_TABLE, build_payload(POSTURE_TABLE, values, 1, check=False)))


def table_group_max_groups():
    # table_group = MaxGroups: outside its legal range 0 .. MaxGroups - 1, [range] like
    # table_group = num_groups (8.1: the class is the table's, not that of a level limit)
    return _posture_table_with(table_group=LEVELS[1].MaxGroups)


def seg_group_max_groups():
    return _segment_header_change(0, seg_group=LEVELS[1].MaxGroups)


def column_bits_25():
    return _posture_table_with(column_bits=25)


def column_min_over_sample_max():
    return _posture_table_with(column_min=SAMPLE_MAX + 1)


MUTATIONS.update({fn.__name__: fn for fn in (table_group_max_groups, seg_group_max_groups, column_bits_25,
                                             column_min_over_sample_max)})


def hybrid_round_edge():
    # valid: a hybrid segment whose inverse-DCT sum at frame offset 1 is 8191 modulo 2^14,
    # the largest remainder that Round2(., 14) still rounds down (8.6.2): a decoder whose
    # sum starts at 1, or that rounds a half the other way, is one sample off there
    from ..decoder.constant_tables import DCT_BASIS
    basis = DCT_BASIS[2][0][1]                        # N = lag + 1 = 2, k = 0, i = 1
    q = (8191 * pow(basis, -1, 1 << 14)) % (1 << 14)  # q * basis = 8191 (mod 2^14); basis is odd
    layout = GroupLayout("g0", 2, [0, 1], 2, 0, [(1, 1)])
    hv = _header(mode=2, lag_bits=2, num_frames=2, profile=2, coeff_steps=[(1, 1)])
    seg = CodedSegment(KIND_HYBRID, 1, 0, ((q,), (-q,)))
    return join([(UNIT_SEQUENCE_HEADER, sequence_header(hv)),
                 (UNIT_SEGMENT_DATA, segment_data_payload(0, layout, 0, 1, [seg], 0, 0, initial_values=[5, -5])),
                 (UNIT_END_OF_STREAM, b"")])


MUTATIONS[hybrid_round_edge.__name__] = hybrid_round_edge


def _transform_stream(levels: tuple, qp: int, initial=(0, 0), lag: int = 3, qp_offsets=(0, 0)) -> bytes:
    """One transform group of 2 DOFs (defaults 0): an initial sample and one segment of
    ``lag`` frames whose coefficient levels per DOF are ``levels``."""
    from ..decoder.segments import KIND_TRANSFORM
    from ..decoder.transform import TransformState
    layout = GroupLayout("g0", 3, [0, 1], 2, 0, [], qp, [0, 0])
    hv = header_values(profile=2, level=1, dof_kinds=[0, 0], dof_steps=[(1, -2)] * 2,
                       groups=[{"name": "g0", "mode": 3, "dofs": [0, 1], "lag_bits": 2, "base_qp": qp}],
                       num_frames=lag + 1, qp_offsets=list(qp_offsets))
    seg = CodedSegment(KIND_TRANSFORM, lag, 0, levels)
    payload = segment_data_payload(0, layout, 0, 1, [seg], 0, 0, initial_values=list(initial),
                                   transform_state=TransformState(2))
    return join([(UNIT_SEQUENCE_HEADER, sequence_header(hv)), (UNIT_SEGMENT_DATA, payload),
                 (UNIT_END_OF_STREAM, b"")])


def transform_round_edge():
    # valid: at qp 1 (QStep 9) one AC level whose sum at frame 0 is 2^16 - 1 modulo 2^17, the
    # largest remainder Round2(., 17) still rounds down (8.8.3): a decoder whose sum starts at 1
    # is one sample off
    from ..decoder.constant_tables import TRANSFORM_BASIS
    basis = TRANSFORM_BASIS[4][1][0]                             # N = 4, k = 1, i = 0 (odd)
    level = (65535 * pow(9 * basis, -1, 1 << 17)) % (1 << 17)
    return _transform_stream(((0, level), (0, -level)), qp=1)


def transform_coeff_2_33():
    # valid: |level x QStep| = 2^33 exactly, the largest a transform coefficient may be (9.9.3)
    return _transform_stream(((1 << 21,), ()), qp=72)   # QStep(72) = 2^12


def transform_coeff_over_2_33():
    # invalid [range]: one level more than 2^33 / QStep (9.9.3)
    return _transform_stream((((1 << 21) + 1,), ()), qp=72)


def transform_count_over_size():
    # invalid [range]: a segment of lag 3 (4-point transform) whose DOF 0 has coeff_count 5 (9.9.3)
    return _transform_stream(((1, 1, 1, 1, 1), ()), qp=8)


def transform_coeff_check_after_levels():
    # invalid [truncated]: DOF 0's first level is over 2^33 / QStep and the payload ends before
    # its other levels are decoded. 9.9.3 checks a DOF's coefficients once all its levels are
    # decoded, so the truncation is reported; a decoder that checks each coefficient as soon as
    # it is decoded reports [range]. The cut is the longest payload that still gives the first
    # level whole (traced) and then runs more than 4 bytes past its end.
    from ..decoder.decoder import decode_stream
    from ..errors import BitstreamError
    first = (1 << 21) + 1
    units = units_of(_transform_stream(((first, 1 << 22, 1 << 22, 1 << 22), ()), qp=72))
    i = _find(units, UNIT_SEGMENT_DATA)
    for cut in range(len(units[i][1]) - 1, 0, -1):
        stream = join(_replace(units, i, UNIT_SEGMENT_DATA, units[i][1][:cut]))
        trace = []
        try:
            decode_stream(stream, trace=trace)
        except BitstreamError as exc:
            level = [t.value for t in trace if t.name == "segment[0].coeff_level[0][0]"]
            if exc.error_class == "truncated" and level == [first]:
                return stream
    raise AssertionError("no cut of the payload truncates after the first level")


def transform_coeff_minus_2_33():
    # valid: a level of exactly -2^33 / QStep, the most negative a transform coefficient may be (9.9.3)
    return _transform_stream(((-(1 << 21),), ()), qp=72)


def transform_qp_clipped_127():
    # valid: base_qp 120 plus a qp offset of 10 is clipped to qp 127 (8.8.1), QStep 15 x 2^15:
    # a decoder that clips elsewhere, or not at all, scales the level 1 by another step
    return _transform_stream(((1,), (1,)), qp=120, qp_offsets=(10, -10))


def uvlc_prefix_24_level():
    # invalid [range]: the last level of a transform DOF (9.9.3) coded with a uvlc prefix of 24 one
    # bits (9.7); the bits after it give the magnitude 2^24 at qp 0 to a decoder that allows a
    # longer prefix, and 2^27 would be a legal coefficient, so only the prefix limit rejects it
    from ..encoder import stream_writer
    from ..entropy.context import Context

    def long_prefix(enc, model, value):
        for k in range(24):
            enc.encode_bit(model.magnitude.prefix[k], 1)
        for _ in range(25):                  # a 25th prefix bit 0 and 24 suffix bits 0, fresh contexts
            enc.encode_bit(Context(), 0)
        enc.encode_bypass(0)
    plain = stream_writer.encode_nonzero_svlc
    stream_writer.encode_nonzero_svlc = long_prefix
    try:
        return _transform_stream(((1,), ()), qp=0)
    finally:
        stream_writer.encode_nonzero_svlc = plain


def _ltp_stream(segments, qp: int = 0, initial=(100, 0), lag_bits: int = 2) -> bytes:
    """One transform group of 2 DOFs (defaults 0): the initial levels, then one segment per
    (lag, levels per DOF, distance T), in one unit."""
    from ..decoder.segments import KIND_TRANSFORM
    from ..decoder.transform import TransformState
    layout = GroupLayout("g0", 3, [0, 1], lag_bits, 0, [], qp, [0, 0])
    hv = header_values(profile=2, level=1, dof_kinds=[0, 0], dof_steps=[(1, -2)] * 2,
                       groups=[{"name": "g0", "mode": 3, "dofs": [0, 1], "lag_bits": lag_bits, "base_qp": qp}],
                       num_frames=1 + sum(lag for lag, _, _ in segments), qp_offsets=[0, 0])
    coded = [CodedSegment(KIND_TRANSFORM, lag, 0, levels, distance) for lag, levels, distance in segments]
    payload = segment_data_payload(0, layout, 0, 1, coded, 0, 0, initial_values=list(initial),
                                   transform_state=TransformState(2))
    return join([(UNIT_SEQUENCE_HEADER, sequence_header(hv)), (UNIT_SEGMENT_DATA, payload),
                 (UNIT_END_OF_STREAM, b"")])


def transform_ltp():
    # valid (8.8.4, 9.9.4): DOF 0 starts at 100 (qp 0: a level is a sample) and its first segment,
    # lag 3, level 3, makes 101, 101, 102 (tests/test_transform_mode.py derives them). The next,
    # lag 2, copies T = 3 frames back (every frame coded so far: its base is the initial sample):
    # +1, +1 -> 103, 103; the third, T = 2 (a difference of -1 from the previous T): from frame 3
    # (102) to frames 4, 5 (103, 103) -> 104, 104. DOF 1 stays at 0
    return _ltp_stream([(3, ((3,), ()), 0), (2, ((), ()), 3), (2, ((), ()), 2)])


def transform_ltp_distance_over_available():
    # invalid [range]: after a first segment of lag 3, T = 4 reaches before the random access point (9.9.4)
    return _ltp_stream([(3, ((3,), ()), 0), (2, ((), ()), 4)])


def transform_ltp_distance_below_lag():
    # invalid [range]: T = 1 for a segment of lag 2 would read its own first frame (9.9.4)
    return _ltp_stream([(3, ((3,), ()), 0), (2, ((), ()), 1)])


def _ltp_long(distance: int) -> bytes:
    # nine segments of 32 frames, each with its own levels (so that every frame differs), then one
    # of lag 32 predicted from ``distance`` frames back
    blocks = [(32, ((1 + i % 3, -1), (i % 2 + 1,)), 0) for i in range(9)]
    return _ltp_stream(blocks + [(32, ((), ()), distance)], qp=16, lag_bits=5)


def transform_ltp_distance_max():
    # valid: after 288 frames T = 256 = MaxLtpDistance, the farthest back (8.8.4): a decoder
    # that keeps only 256 samples has lost frame f - 256
    return _ltp_long(256)


def transform_ltp_distance_over_max():
    # invalid [range]: after 288 frames T = 257, within the frames coded but past MaxLtpDistance:
    # AvailableFrames is at most 256 (9.9.4)
    return _ltp_long(257)


MUTATIONS.update({fn.__name__: fn for fn in (transform_round_edge, transform_coeff_2_33, transform_coeff_over_2_33,
                                             transform_coeff_check_after_levels, transform_count_over_size,
                                             transform_coeff_minus_2_33, transform_qp_clipped_127,
                                             uvlc_prefix_24_level, transform_ltp,
                                             transform_ltp_distance_over_available, transform_ltp_distance_below_lag,
                                             transform_ltp_distance_max, transform_ltp_distance_over_max)})


# -- 6.3.5 offset deltas (a layout named by hash, another actor's bones) -------------------

@functools.lru_cache(maxsize=1)
def _offsets_case():
    """(built case, its units, its parsed header values) of enc_transform_layout_offsets, built
    once for all the offset-delta cases (callers copy what they change)."""
    from .cases import ENCODER_CASES
    from .package import build_case, library_of
    from ..decoder.decoder import StreamDecoder
    built = build_case(next(c for c in ENCODER_CASES if c.id == "enc_transform_layout_offsets"))
    units = units_of(built.stream)
    dec = StreamDecoder(library=library_of(built.tables))
    dec.feed(join(units[:1]))
    return built, units, {k: v for k, v in dec.seq.header.items() if not k.startswith("_")}


def _offsets_stream(joint: int, field: str, value=None, to=None):
    """enc_transform_layout_offsets with one delta of ``joint`` set to ``value``, or to the
    value that moves the layout's offset (or end site) to ``to``: (stream, table file)."""
    built, units, hv = _offsets_case()
    hv = dict(hv)
    delta = dict(hv["offset_deltas"][joint])
    if to is not None:
        base = hv["joints"][joint][field.replace("_delta", "")]
        value = to - base
    delta[field] = value
    hv["offset_deltas"] = [delta if n == joint else d for n, d in enumerate(hv["offset_deltas"])]
    return join(_replace(units, 0, UNIT_SEQUENCE_HEADER, sequence_header(hv, check=False))), built.tables


def missing_layout():
    # enc_transform_layout_offsets without its table file: the layout its sequence header
    # names by hash is not available: [missing_table] (8.1.3)
    return join(_offsets_case()[1])


def layout_ref_other_type():
    # the table file holds the referenced layout's payload only as a posture_table unit (the
    # same SHA-256 name, another unit type): the layout is not available: [missing_table] (8.1.3)
    built, units, _ = _offsets_case()
    payload = next(p for t, p in units_of(built.tables) if t == UNIT_LAYOUT)
    return join(units), STREAM_SIGNATURE + build_unit(UNIT_POSTURE_TABLE, payload)


def _end_site_joint() -> int:
    return next(n for n, j in enumerate(_offsets_case()[2]["joints"]) if j["end_site_present"])


def offset_delta_x_over():
    return _offsets_stream(0, "offset_delta_x", 1 << 31)


def offset_delta_y_under():
    return _offsets_stream(1, "offset_delta_y", -(1 << 31) - 1)


def offset_delta_z_over():
    return _offsets_stream(2, "offset_delta_z", 1 << 31)


def offset_delta_end_site_x_under():
    return _offsets_stream(_end_site_joint(), "end_site_delta_x", -(1 << 31) - 1)


def offset_delta_end_site_y_over():
    return _offsets_stream(_end_site_joint(), "end_site_delta_y", 1 << 31)


def offset_delta_end_site_z_under():
    return _offsets_stream(_end_site_joint(), "end_site_delta_z", -(1 << 31) - 1)


def offset_delta_sum_over():
    return _offsets_stream(1, "offset_delta_y", to=1 << 31)


def offset_delta_end_site_sum_out():
    # the first end site with a non-zero coordinate moved just past the range on its side
    joint, axis, value = next((n, a, j[f"end_site_{a}"]) for n, j in enumerate(_offsets_case()[2]["joints"])
                              if j["end_site_present"] for a in "xyz" if j[f"end_site_{a}"])
    return _offsets_stream(joint, f"end_site_delta_{axis}", to=(1 << 31) if value > 0 else -(1 << 31) - 1)


def offset_delta_sum_under():
    # the first negative offset coordinate moved to -2^31 - 1 by a delta in range
    joint, axis = next((n, a) for n, j in enumerate(_offsets_case()[2]["joints"]) for a in "xyz"
                       if j[f"offset_{a}"] < 0)
    return _offsets_stream(joint, f"offset_delta_{axis}", to=-(1 << 31) - 1)


def offset_delta_sum_max():
    # valid: joint 1's offset_y moved to exactly 2^31 - 1 (the largest legal, 7.3.5)
    return _offsets_stream(1, "offset_delta_y", to=(1 << 31) - 1)


def offset_delta_sum_min():
    # valid: the root's offset_x (0 in the layout) moved to exactly -2^31 (the smallest legal)
    return _offsets_stream(0, "offset_delta_x", to=-(1 << 31))


MUTATIONS.update({fn.__name__: fn for fn in (
    offset_delta_sum_max, offset_delta_sum_min, offset_delta_sum_under, offset_delta_x_over, offset_delta_y_under, offset_delta_z_over, offset_delta_end_site_x_under,
    offset_delta_end_site_y_over, offset_delta_end_site_z_under, offset_delta_sum_over,
    offset_delta_end_site_sum_out, missing_layout, layout_ref_other_type)})


# -- 7.3.4 spliced joint names and channels as the previous joint's ----------------------

def _two_joint_header(first: str = "Hand_L", base_offset=(0, 0, 0), **second) -> bytes:
    """Header-only stream: joint 0 ``first`` (Xrotation, offset ``base_offset``), joint 1 named
    by a splice of it and with its channels as joint 0's, with ``second``'s fields changed
    (unchecked)."""
    joints = [{"name": first, "parent": -1, "offset": list(base_offset), "channels": [3]},
              {"name": "", "parent": 0, "offset": [0, 0, 0], "channels": []}]
    hv = header_values(profile=0, level=1, dof_kinds=[0, 0], dof_steps=[(1, 0)] * 2,
                       groups=[{"name": "g", "mode": 0, "dofs": [0, 1], "lag_bits": 1}], num_frames=2, joints=joints)
    hv["joints"][1].update({"name_base": 1, "splice_start": 5, "splice_delete": 1, "splice_insert": "R",
                            "channels_as_previous": 1, "offset_from_base": 0, **second})
    return join([(UNIT_SEQUENCE_HEADER, sequence_header(hv, check=False))])


def joint_splice_valid():
    # valid: "Hand_R" from "Hand_L", channels as the previous joint's; then the stream ends
    return _two_joint_header()


def joint_splice_past_base():
    # splice_start + splice_delete = 7 > the 6 bytes of "Hand_L": [range]
    return _two_joint_header(splice_start=5, splice_delete=2)


def joint_splice_at_base_end():
    # splice_start + splice_delete = 6, exactly the base's length ("Hand_" + "R"): valid, then ends
    return _two_joint_header(splice_start=6, splice_delete=0, splice_insert="R")


def joint_splice_too_long():
    # "Hand_" + 60 bytes = 65 bytes after the splice: [range]
    return _two_joint_header(splice_start=5, splice_delete=1, splice_insert="x" * 60)


def joint_splice_64_bytes():
    # "Hand_" + 59 bytes = 64 bytes exactly: valid, then the stream ends
    return _two_joint_header(splice_start=5, splice_delete=1, splice_insert="x" * 59)


def joint_splice_not_utf8():
    # deleting the second byte of a two-byte UTF-8 character leaves invalid UTF-8: [syntax]
    return _two_joint_header("Hand_\u00e9", splice_start=6, splice_delete=1, splice_insert="")


def joint_name_base_over():
    # joint 1 names joint 1 (name_base = 2 > n = 1): [range]
    return _two_joint_header(name_base=2)


def joint_splice_start_over():
    return _two_joint_header(splice_start=65)


def joint_splice_delete_over():
    return _two_joint_header(splice_delete=65)


# -- 4.10.4 names spelled in pieces (words of Table B.5 and literal strings) ---------------

def _named_joint_header(pieces: tuple) -> bytes:
    """Header-only stream: one joint, one rotation channel, its joint_name spelled ``pieces``
    (int: a word index, bytes: a literal piece); the stream then ends."""
    joints = [{"name": pieces, "parent": -1, "offset": [0, 0, 0], "channels": [3]}]
    hv = header_values(profile=0, level=1, dof_kinds=[0], dof_steps=[(1, 0)],
                       groups=[{"name": "g", "mode": 0, "dofs": [0], "lag_bits": 1}], num_frames=2,
                       joints=joints)
    return join([(UNIT_SEQUENCE_HEADER, sequence_header(hv, check=False))])


_HIPS = NAME_WORDS.index("Hips")


def name_pieces_over():
    # 65 pieces (the count is checked before any piece): [range]
    return _named_joint_header((0,) * 65)


def name_64_bytes():
    # valid: 16 words "Hips", exactly 64 bytes; then the stream ends
    return _named_joint_header((_HIPS,) * 16)


def name_64_pieces():
    # valid: 64 pieces, the most a name may have (each the word "_"); then the stream ends
    return _named_joint_header((0,) * 64)


def name_too_long():
    # 16 words "Hips" and a literal "x": 65 bytes [range]
    return _named_joint_header((_HIPS,) * 16 + (b"x",))


def name_literal_and_words():
    # valid: "Hips", the literal "Xyz", "_", "L": the name "HipsXyz_L"; then the stream ends
    return _named_joint_header((_HIPS, b"Xyz", NAME_WORDS.index("_"), NAME_WORDS.index("L")))


def name_utf8_across_pieces():
    # valid: literal pieces 0xC3 and 0xA9 are one UTF-8 character (U+00E9) once joined; then ends
    return _named_joint_header((b"\xc3", b"\xa9"))


def name_not_utf8():
    # literal 0xC3, then the word "Hips": 0xC3 0x48 is not UTF-8 [syntax]
    return _named_joint_header((b"\xc3", _HIPS))


def name_literal_over():
    # a literal piece whose string count is 65: [range] (4.10.4, as for any string)
    return _named_joint_header((b"x" * 65,))


MUTATIONS.update({fn.__name__: fn for fn in (
    name_pieces_over, name_64_pieces, name_64_bytes, name_too_long, name_literal_and_words, name_utf8_across_pieces,
    name_not_utf8, name_literal_over, joint_parent_past_root, joint_parent_up_root)})


def _mirrored_header(base_x: int, offset_from_base: int, x: int) -> bytes:
    """Header-only stream: joint 1 (Hand_R) predicted from joint 0 (Hand_L, offset (base_x,
    7, -3)) by ``offset_from_base``, with coded offset (x, 0, 0)."""
    return _two_joint_header(offset_from_base=offset_from_base, offset_x=x, offset_y=0, offset_z=0,
                             base_offset=(base_x, 7, -3))


def joint_offset_from_base_over():
    # offset_from_base = 5, past the four predictions: [range]
    return _mirrored_header(100, 5, 0)


def joint_offset_from_base_sum_over():
    # the base's x offset 2^31 - 1 as it is (offset_from_base 1) plus 1: outside offset_x's range [range]
    return _mirrored_header((1 << 31) - 1, 1, 1)


def joint_offset_from_base_sum_at_max():
    # the base's x offset 2^31 - 2 as it is plus 1: exactly 2^31 - 1, legal; then the stream ends
    return _mirrored_header((1 << 31) - 2, 1, 1)


def joint_offset_from_base_mirror_at_min():
    # mirrored in x (offset_from_base 2): -(2^31 - 1) - 1 = -2^31, the least legal offset; then the stream ends
    return _mirrored_header((1 << 31) - 1, 2, -1)


def _still_transform_stream(hv: dict, kinds: list[int], initial_levels: list[int]) -> bytes:
    """The header ``hv``, then one segment_data unit of its transform group g0 (every DOF,
    lag_bits 2, base_qp 8): the initial levels and one segment of lag 1 with no
    coefficients (2 frames, both the initial sample); then end_of_stream."""
    from ..decoder.segments import KIND_TRANSFORM
    from ..decoder.transform import TransformState
    n = len(kinds)
    layout = GroupLayout("g0", 3, list(range(n)), 2, 0, [], 8, kinds)
    seg = CodedSegment(KIND_TRANSFORM, 1, 0, ((),) * n)
    payload = segment_data_payload(0, layout, 0, 1, [seg], 0, 0, initial_values=initial_levels,
                                   transform_state=TransformState(n))
    return join([(UNIT_SEQUENCE_HEADER, sequence_header(hv)), (UNIT_SEGMENT_DATA, payload),
                 (UNIT_END_OF_STREAM, b"")])


def offsets_from_base_rest():
    # valid: joint 0 Hand_L at (100, 200, 300) x 10^-4 cm with channels X/Y/Zposition in steps of
    # 10^-4 cm (RestSample = offset), and Hand_1 .. Hand_4 spliced from it with offset_from_base
    # 1 .. 4 and coded offsets (1, 2, 3): predicted (101, 202, 303), (-99, 202, 303),
    # (101, -198, 303), (101, 202, -297); the decoded samples are those RestSamples (levels 0).
    # Hand_4 has an end site and Hand_L none, so Hand_4's end site is as coded (not predicted)
    joints = [{"name": "Hand_L", "parent": -1, "offset": [100, 200, 300], "channels": [0, 1, 2]}]
    joints += [{"name": "", "parent": 0, "offset": [1, 2, 3], "channels": [0, 1, 2]} for _ in range(4)]
    joints[4]["end_site"] = [10, 20, 30]
    hv = header_values(profile=2, level=1, dof_kinds=[1] * 15, dof_steps=[(1, -4)] * 15,
                       groups=[{"name": "g0", "mode": 3, "dofs": list(range(15)), "lag_bits": 2, "base_qp": 8}],
                       num_frames=2, joints=joints)
    for p, joint in enumerate(hv["joints"][1:], 1):
        joint.update({"name_base": 1, "splice_start": 5, "splice_delete": 1, "splice_insert": str(p),
                      "channels_as_previous": 1, "offset_from_base": p})
    return _still_transform_stream(hv, [1] * 15, [0] * 15)


def qp_offset_from_base():
    # valid: Hand_L, Arm and Hand_R (spliced from Hand_L), one Xrotation channel each, in a
    # transform group of base_qp 8. dof_qp_delta 8, 8, 0: DofQpOffset 8, 16 and, predicted
    # from Hand_L's channel 0 (7.3.2), 8 (16 if predicted from the previous DOF). qps 16, 24,
    # 16; initial levels 1: Round2(1 x QStep, 3) with QStep(16) = 8 << 2 = 32 and QStep(24) =
    # 8 << 3 = 64 gives samples 4, 8, 4 on both frames (levels 0)
    joints = [{"name": "Hand_L", "parent": -1, "offset": [0, 0, 0], "channels": [3]},
              {"name": "Arm", "parent": 0, "offset": [0, 0, 0], "channels": [3]},
              {"name": "", "parent": 1, "offset": [0, 0, 0], "channels": [3]}]
    hv = header_values(profile=2, level=1, dof_kinds=[0] * 3, dof_steps=[(1, -2)] * 3,
                       groups=[{"name": "g0", "mode": 3, "dofs": [0, 1, 2], "lag_bits": 2, "base_qp": 8}],
                       num_frames=2, joints=joints)
    hv["joints"][2].update({"name_base": 1, "splice_start": 5, "splice_delete": 1, "splice_insert": "R",
                            "channels_as_previous": 1, "offset_from_base": 0})
    for dof, delta in zip(hv["dofs"], (8, 8, 0)):
        dof["dof_qp_delta"] = delta
    return _still_transform_stream(hv, [0, 0, 0], [1, 1, 1])


MUTATIONS.update({fn.__name__: fn for fn in (
    qp_offset_from_base, joint_offset_from_base_over, joint_offset_from_base_sum_over, joint_offset_from_base_sum_at_max,
    joint_offset_from_base_mirror_at_min, offsets_from_base_rest)})


MUTATIONS.update({fn.__name__: fn for fn in (
    joint_splice_valid, joint_splice_past_base, joint_splice_at_base_end, joint_splice_too_long,
    joint_splice_64_bytes, joint_splice_not_utf8, joint_name_base_over, joint_splice_start_over,
    joint_splice_delete_over)})


# -- 7.3.2 RestSample and DofDefault -----------------------------------------------------

def _rest_stream(offset: tuple[int, int, int], steps, deltas=(0, 0), exponent: int = -4) -> bytes:
    """Valid: one joint with channels Xposition, Xrotation, Yposition and ``offset`` (10^exponent cm),
    one transform group whose initial sample is its DofDefaults (levels 0), 2 frames; the
    rotation between the positions makes DOF order and channel order both matter."""
    joints = [{"name": "root", "parent": -1, "offset": list(offset), "channels": [0, 3, 1]}]
    steps = [steps[0], (1, -2), steps[1]]
    hv = header_values(profile=2, level=1, dof_kinds=[1, 0, 1], dof_steps=steps,
                       groups=[{"name": "g0", "mode": 3, "dofs": [0, 1, 2], "lag_bits": 2, "base_qp": 8}],
                       num_frames=2, joints=joints, default_deltas=[deltas[0], 0, deltas[1]],
                       offset_exponent=exponent)
    return _still_transform_stream(hv, [1, 0, 1], [0, 0, 0])


def rest_sample_rounding():
    # offsets 1.235 cm in steps of 0.01 cm: 123.5 -> 124 (halves away from zero); -1.235 cm in
    # steps of 3 x 10^-6 cm: -411666.67 -> -411667 (the offset scaled up, 10^(-4 - exponent))
    return _rest_stream((12350, -12350, 0), [(1, -2), (3, -6)])


def rest_sample_clipped():
    # offsets of +-(2^31 - 1) x 10^-4 cm in steps of 10^-12 cm are far outside the sample
    # range: the defaults are clipped to SampleMax and SampleMin (7.3.2)
    return _rest_stream(((1 << 31) - 1, -(1 << 31) + 1, 0), [(1, -12), (1, -12)])


def rest_sample_offset_exponent():
    # offset_exponent -1 (7.3.4): offsets 1235 and -1235 x 10^-1 cm; in steps of 10^-3 cm the
    # first is 1235 x 10^(-1 + 3) = 123500; in steps of 7 cm the second is RoundDiv(-1235, 7 x 10^1)
    # = -17.64 -> -18
    return _rest_stream((1235, -1235, 0), [(1, -3), (7, 0)], exponent=-1)


def default_delta_to_max():
    # RestSample 124 plus a delta reaching exactly SampleMax, and -124 plus one reaching SampleMin - 1
    return _rest_stream((12350, -12350, 0), [(1, -2), (1, -2)], (SAMPLE_MAX - 124, SAMPLE_MIN + 124 - 1))


MUTATIONS.update({fn.__name__: fn for fn in (rest_sample_rounding, rest_sample_clipped, default_delta_to_max,
                                             rest_sample_offset_exponent)})


def joint_channels_past_dofs():
    # the skeleton has a position channel more than the DOF list has DOFs: [syntax] (7.3.4),
    # found before RestSample (7.3.2) reads the DOFs' steps
    joints = [{"name": "root", "parent": -1, "offset": [10000, 0, 0], "channels": [3, 0]}]
    hv = header_values(profile=0, level=1, dof_kinds=[0], dof_steps=[(1, -2)],
                       groups=[{"name": "g", "mode": 0, "dofs": [0], "lag_bits": 1}], num_frames=2, joints=joints)
    return join([(UNIT_SEQUENCE_HEADER, sequence_header(hv, check=False))])


MUTATIONS[joint_channels_past_dofs.__name__] = joint_channels_past_dofs


# -- the index unit (6.9, 8.1.7) -------------------------------------------------------
#
# An aligned stream (random access points at frames 0, 20, 40) with the index the
# encoder writes, then one thing about the index made wrong.

INDEXED = {"seed": 17, "profile": 2, "level": 1, "num_dofs": 5, "num_groups": 2, "modes": [0, 3],
           "lag_bits": 3, "frames": 60, "values": "small", "posture_entries": 4,
           "random_access": "aligned", "rap_every": 20}


def _indexed() -> tuple[list, int, list[tuple[int, int]]]:
    """(units, index of the index unit, its points) of the indexed base stream."""
    from ..encoder.index_writer import with_index
    from ..seek import index_points
    from ..syntax.structures import UNIT_INDEX
    units = units_of(with_index(generate(INDEXED).stream, 1))
    i = _find(units, UNIT_INDEX)
    return units, i, index_points(units[i][1])


def _with_points(points: list[tuple[int, int]]) -> bytes:
    from ..encoder.index_writer import index_payload
    return _with_raw_index(index_payload(points, 1))


def _raw_index(rows: list[tuple[int, int]], count: int | None = None) -> bytes:
    """An index payload written element by element, ranges unchecked."""
    w = BitWriter()
    w.ue(len(rows) if count is None else count)
    for frame_delta, offset_delta in rows:
        w.ue(frame_delta)
        w.ue(offset_delta)
    w.byte_align()
    return w.to_bytes()


def _with_raw_index(payload: bytes) -> bytes:
    from ..syntax.structures import UNIT_INDEX
    units, i, _ = _indexed()
    return join(_replace(units, i, UNIT_INDEX, payload))


def index_num_points_over_level():
    return _with_raw_index(_raw_index([], LEVELS[1].MaxIndexPoints + 1))


def index_frame_delta_zero():
    return _with_raw_index(_raw_index([(0, 100)]))


def index_offset_delta_zero():
    return _with_raw_index(_raw_index([(20, 0)]))


def index_into_unit():
    _, _, points = _indexed()
    (f, o), rest = points[0], points[1:]
    return _with_points([(f, o + 1)] + rest)


def index_wrong_frame():
    _, _, points = _indexed()
    (f, o), rest = points[0], points[1:]
    return _with_points([(f + 1, o)] + rest)


def index_not_random_access():
    # the point names the segment_data unit right after the first one: not a random access point
    units, i, points = _indexed()
    second = len(build_unit(*units[i + 1]))     # the second segment_data unit, from the first
    return _with_points([(points[0][0], second)] + points[1:])


def _segment_headers(recipe: dict):
    """(units, [(unit number, stream offset, segment_data header)]) of a stress stream."""
    from ..syntax.bits import BitReader
    from ..syntax import dsl
    from ..syntax.structures import UNIT_SEGMENT_DATA, level_limits
    units = units_of(generate(recipe).stream)
    out, pos = [], len(STREAM_SIGNATURE)
    for k, (t, p) in enumerate(units):
        if t == UNIT_SEGMENT_DATA:
            out.append((k, pos, dsl.parse(SEGMENT_DATA_HEADER, BitReader(p), limits=level_limits(1))))
        pos += len(build_unit(t, p))
    return units, out


def _indexed_at(units, seg, point: tuple[int, int]) -> bytes:
    """The stream with an index of one point (frame, stream offset) before its first segment_data unit."""
    from ..encoder.index_writer import index_payload
    from ..syntax.structures import UNIT_INDEX
    first, base = seg[0][0], seg[0][1]
    return join(units[:first] + [(UNIT_INDEX, index_payload([(point[0], point[1] - base)], 1))] + units[first:])


def index_not_random_access_at_its_frame():
    # one group, so nothing else but random_access is wrong with the point
    units, seg = _segment_headers({"seed": 3, "profile": 2, "level": 1, "num_dofs": 3, "num_groups": 1,
                                   "modes": [3], "lag_bits": 3, "frames": 60, "units_per_group": 3})
    _, offset, h = seg[1]                        # the group's second unit: random_access 0
    assert h["random_access"] == 0 and h["first_frame"] > 0
    return _indexed_at(units, seg, (h["first_frame"], offset))


def index_past_end():
    _, _, points = _indexed()
    f, o = points[-1]
    return _with_points(points + [(f + 5, o + 100000)])


def index_after_segment_data():
    from ..syntax.structures import UNIT_INDEX
    units, i, _ = _indexed()
    index = units.pop(i)
    units.insert(i + 1, index)                   # after the first segment_data unit
    return join(units)


def index_second():
    units, i, _ = _indexed()
    units.insert(i, units[i])
    return join(units)


def index_group_not_at_point():
    # Every unit is a random access point, but the groups' units start at different frames:
    # a point listed at a unit of group 0 finds group 1's next unit at another frame.
    units, seg = _segment_headers({**INDEXED, "random_access": "every", "units_per_group": 4,
                                   "interleave": "random"})
    for n, (_, offset, h) in enumerate(seg):
        later = [h2 for _, _, h2 in seg[n + 1:] if h2["seg_group"] != h["seg_group"]]
        if h["first_frame"] > 0 and later and later[0]["first_frame"] != h["first_frame"]:
            return _indexed_at(units, seg, (h["first_frame"], offset))
    raise AssertionError("no unit of one group is followed by another group's at another frame")


MUTATIONS.update({fn.__name__: fn for fn in (
    index_num_points_over_level, index_frame_delta_zero, index_offset_delta_zero, index_into_unit,
    index_wrong_frame, index_not_random_access, index_not_random_access_at_its_frame, index_past_end, index_after_segment_data, index_second,
    index_group_not_at_point)})


# Dictionary prediction (7.3.6, 8.8.5, 9.9.5): its hand-built streams live in their own module
from .dictionary_cases import MUTATIONS as _DICTIONARY_MUTATIONS  # noqa: E402 - after MUTATIONS exists

MUTATIONS.update(_DICTIONARY_MUTATIONS)
