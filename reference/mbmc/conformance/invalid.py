"""Invalid streams: each breaks exactly one rule of the specification.

Every mutation starts from a small valid stream (a stress recipe, so the
starting point is itself reproducible) or writes the offending unit with
the unchecked syntax of :mod:`.builders`, and returns the stream bytes and
the table file (if any) the decoder is given. The error class a conforming
decoder must report is declared with the case (:mod:`.cases`); the package
writer checks that the reference decoder reports exactly that class.
"""

from __future__ import annotations

import numpy as np

from ..decoder.decoder import TableLibrary, table_hash
from ..decoder.segments import KIND_HYBRID, KIND_POSTURE, KIND_GESTURE
from ..encoder.stream_writer import (CodedSegment, GroupLayout, gesture_table_payload, posture_table_payload,
                                     segment_data_payload, table_ref_payload)
from ..entropy.binarization import SvlcModel
from ..entropy.range_encoder import RangeEncoder
from ..syntax.bits import BitWriter
from ..syntax.levels import LEVELS, SAMPLE_MAX
from ..syntax.structures import (GESTURE_TABLE, POSTURE_TABLE, SEGMENT_DATA_HEADER, STREAM_SIGNATURE,
                                 UNIT_END_OF_STREAM, UNIT_GESTURE_TABLE, UNIT_POSTURE_TABLE, UNIT_SEGMENT_DATA,
                                 UNIT_SEQUENCE_HEADER, UNIT_TABLE_REF)
from ..syntax.units import build_unit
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
    from ..syntax.units import split_units
    return [(u.offset, u.payload_offset + len(u.payload) + 4) for u in split_units(stream)]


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


def group_mode_3():
    hv = _base_header_values()
    hv["groups"][0]["group_mode"] = 3
    hv["groups"][0]["blend_length"] = 0
    hv["groups"][0]["num_coeffs"] = 1
    hv["groups"][0]["coeff_steps"] = [{"rotation_coeff_step": 1, "translation_coeff_step": 1}]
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
    joints = [{"name": "j0", "parent": -1, "offset": [0, 0, 0], "channels": [0, 3]}]   # position, rotation
    hv = header_values(profile=0, level=1, dof_kinds=[0, 0], dof_steps=[(1, 0)] * 2,
                       groups=[{"name": "g", "mode": 0, "dofs": [0, 1], "lag_bits": 1}], num_frames=2,
                       joints=joints)
    return join([(UNIT_SEQUENCE_HEADER, sequence_header(hv, check=False))])


def joint_parent_forward():
    joints = [{"name": "j0", "parent": 0, "offset": [0, 0, 0], "channels": [3, 4]}]
    hv = header_values(profile=0, level=1, dof_kinds=[0, 0], dof_steps=[(1, 0)] * 2,
                       groups=[{"name": "g", "mode": 0, "dofs": [0, 1], "lag_bits": 1}], num_frames=2,
                       joints=joints)
    return join([(UNIT_SEQUENCE_HEADER, sequence_header(hv, check=False))])


def dof_in_two_groups():
    hv = _base_header_values()
    hv["groups"][1]["group_dofs"][0]["group_dof"] = hv["groups"][0]["group_dofs"][0]["group_dof"]
    return join(_replace(_base(), 0, UNIT_SEQUENCE_HEADER, sequence_header(hv, check=False)))


def dof_in_no_group():
    hv = _base_header_values()
    g = max(hv["groups"], key=lambda gv: len(gv["group_dofs"]))
    g["group_dofs"] = g["group_dofs"][:-1]
    g["group_num_dofs"] -= 1
    return join(_replace(_base(), 0, UNIT_SEQUENCE_HEADER, sequence_header(hv, check=False)))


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
    w.u(1, 0)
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
    header = build_payload(SEGMENT_DATA_HEADER, {"seg_group": 3, "first_frame": 0, "num_segments": 1}, 1)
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
    values = {k: old[k] for k in ("seg_group", "first_frame", "num_segments")}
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
    header = build_payload(SEGMENT_DATA_HEADER, {"seg_group": 0, "first_frame": 0, "num_segments": 1}, 1)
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
    header = build_payload(SEGMENT_DATA_HEADER, {"seg_group": 0, "first_frame": 0, "num_segments": 1}, 1)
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
            enc.encode_bit(model.sign, 0)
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
