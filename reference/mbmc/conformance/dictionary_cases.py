"""Hand-built streams of dictionary prediction (7.3.6, 8.8.5, 9.9.5): one valid stream whose
samples are derived by hand, and one invalid stream per rule. Informative.

Every stream has one transform group of two DOFs (defaults 0, qp 0: a level is a sample)
and an inline layout that names a dictionary; the dictionary is a gesture_table unit of
the case's table file. The dictionary of the valid case has two entries of 5 frames:

    entry 0: DOF 0  0  0  0  0  0     DOF 1  0  0  0  0  0
    entry 1: DOF 0  0  4 10 30 31     DOF 1  0 -1 -2 -3 -4
"""

from __future__ import annotations

import numpy as np

from ..decoder.decoder import table_hash
from ..decoder.segments import KIND_TRANSFORM
from ..decoder.transform import TransformState
from ..encoder.stream_writer import CodedSegment, DictionaryShape, GroupLayout, segment_data_payload
from ..syntax.structures import (GESTURE_TABLE, LAYOUT_HASH_BYTES, STREAM_SIGNATURE, UNIT_END_OF_STREAM,
                                 UNIT_GESTURE_TABLE, UNIT_SEGMENT_DATA, UNIT_SEQUENCE_HEADER)
from ..writer.units import build_unit
from .builders import build_payload, header_values, join, sequence_header

ENTRIES = np.array([[[0, 0]] * 5, [[0, 0], [4, -1], [10, -2], [30, -3], [31, -4]]], dtype=np.int64)


def dictionary_payload(entries: np.ndarray = ENTRIES, *, table_group: int = 0, num_dofs: int | None = None,
                       level: int = 1) -> bytes:
    """A gesture_table payload of (M, L, K) entries; table_group and table_num_dofs as given
    (an invalid dictionary names another group, or other DOFs), 0-based columns."""
    m, length, k = entries.shape
    low = entries.reshape(-1, k).min(axis=0)
    bits = [int(v).bit_length() for v in entries.reshape(-1, k).max(axis=0) - low]
    values = {"table_group": table_group, "table_num_dofs": k if num_dofs is None else num_dofs,
              "num_entries": m, "entry_length": length,
              "columns": [{"column_min": int(c), "column_bits": b} for c, b in zip(low, bits)],
              "entries": [{"samples": [{"values": [{"entry_value": int(v - c)} for v, c in zip(sample, low)]}
                                       for sample in entry]} for entry in entries]}
    return build_payload(GESTURE_TABLE, values, level, check=False)


def dictionary_stream(segments, *, payload: bytes | None = None, named: bytes | None = None,
                      shape=None) -> tuple[bytes, bytes]:
    """(stream, table file): the initial sample (100, 0), then one segment per (lag, levels per
    DOF, (entry, offset) or ()), in one unit, the layout naming ``named`` (default: the
    dictionary's own name) and the table file holding ``payload`` (default: ENTRIES)."""
    payload = dictionary_payload() if payload is None else payload
    name = table_hash(payload)[:LAYOUT_HASH_BYTES] if named is None else named
    layout = GroupLayout("g0", 3, [0, 1], 2, 0, [], 0, [0, 0])
    hv = header_values(profile=2, level=1, dof_kinds=[0, 0], dof_steps=[(1, -2)] * 2,
                       groups=[{"name": "g0", "mode": 3, "dofs": [0, 1], "lag_bits": 2, "base_qp": 0}],
                       num_frames=1 + sum(lag for lag, _, _ in segments), qp_offsets=[0, 0], dictionary_hash=name)
    coded = [CodedSegment(KIND_TRANSFORM, lag, 0, levels, 0, source) for lag, levels, source in segments]
    shape = shape or DictionaryShape(ENTRIES, ENTRIES.shape[1])
    data = segment_data_payload(0, layout, 0, 1, coded, 0, 0, initial_values=[100, 0],
                                transform_state=TransformState(2), dictionary=shape)
    stream = join([(UNIT_SEQUENCE_HEADER, sequence_header(hv)), (UNIT_SEGMENT_DATA, data),
                   (UNIT_END_OF_STREAM, b"")])
    return stream, STREAM_SIGNATURE + build_unit(UNIT_GESTURE_TABLE, payload)


def transform_dictionary():
    # valid (8.8.5, 9.9.5): DOF 0 starts at 100 (qp 0: a level is a sample). The first segment,
    # lag 3, follows entry 1 from its frame 1 (4) to frames 2, 3, 4 (10, 30, 31): +6, +26, +27 ->
    # 106, 126, 127; DOF 1 from -1 to -2, -3, -4: -1, -2, -3. The second, lag 1, has no
    # distance T (only 3 frames coded, ltp_flag 0) and follows entry 1 from frame 0 (0) to
    # frame 1 (4): DOF 0 131, DOF 1 -4; with a level 3 on DOF 0, a 4-point DST-VII first basis
    # value 3736 x 24 / 2^17 = 0.68 -> +1: 132. The third, lag 1, has ltp_flag 0 and dict_flag 0:
    # no prediction and no level, the last sample held (132, -4)
    return dictionary_stream([(3, ((), ()), (1, 1)), (1, ((3,), ()), (1, 0)), (1, ((), ()), ())])


def transform_dictionary_short():
    # valid (9.9.5): entries of 4 frames (ENTRIES without their last frame). The first segment,
    # lag 4, is as long as the entries, so no dict_flag is read; its level 3
    # on DOF 0 (4-point DST-VII, 24 x 3736, 7021, 9459, 10757 / 2^17 = 0.68, 1.29, 1.73, 1.97)
    # makes 101, 101, 102, 102. The second, lag 3: ltp_flag 0, then dict_flag 1, entry 1 and an
    # offset of CeilLog2(4 - 3) = 0 bits: DOF 0 follows 0 -> 4, 10, 30: 106, 112, 132; DOF 1
    # follows 0 -> -1, -2, -3
    short = ENTRIES[:, :4]
    return dictionary_stream([(4, ((3,), ()), ()), (3, ((), ()), (1, 0))], payload=dictionary_payload(short),
                             shape=DictionaryShape(short, 4))


def transform_dictionary_groups():
    # valid (7.3.6): two transform groups, group 0 of DOF 1 and group 1 of DOF 0; each predicts
    # from the dictionary's column of its own DOF. Both start at their defaults (0) plus the
    # initial level (DOF 0: 100) and follow entry 1 from frame 1, lag 3: DOF 0 +6, +26, +27 ->
    # 106, 126, 127; DOF 1 -1, -2, -3
    payload = dictionary_payload()
    name = table_hash(payload)[:LAYOUT_HASH_BYTES]
    groups = [{"name": f"g{g}", "mode": 3, "dofs": [d], "lag_bits": 2, "base_qp": 0} for g, d in ((0, 1), (1, 0))]
    hv = header_values(profile=2, level=1, dof_kinds=[0, 0], dof_steps=[(1, -2)] * 2, groups=groups,
                       num_frames=4, qp_offsets=[0, 0], dictionary_hash=name)
    units = [(UNIT_SEQUENCE_HEADER, sequence_header(hv))]
    for g, d in ((0, 1), (1, 0)):
        column = ENTRIES[:, :, [d]]
        layout = GroupLayout(f"g{g}", 3, [d], 2, 0, [], 0, [0])
        coded = [CodedSegment(KIND_TRANSFORM, 3, 0, ((),), 0, (1, 1))]
        units.append((UNIT_SEGMENT_DATA, segment_data_payload(
            g, layout, 0, 1, coded, 0, 0, initial_values=[100 if d == 0 else 0], transform_state=TransformState(1),
            dictionary=DictionaryShape(column, column.shape[1]))))
    units.append((UNIT_END_OF_STREAM, b""))
    return join(units), STREAM_SIGNATURE + build_unit(UNIT_GESTURE_TABLE, payload)


def transform_dictionary_entry_over():
    # invalid [range]: 2 entries take 1 bit; a dictionary of 3 takes 2 bits, and entry 3 is past them
    three = np.concatenate([ENTRIES, ENTRIES[1:]])
    return dictionary_stream([(3, ((), ()), (3, 0))], payload=dictionary_payload(three),
                             shape=DictionaryShape([0] * 4, 5))


def transform_dictionary_offset_over():
    # invalid [range]: lag 2 in entries of 5 frames starts at offsets 0 .. 2 (2 bits); offset 3
    # would read a sixth frame
    return dictionary_stream([(2, ((), ()), (1, 3))], shape=DictionaryShape(ENTRIES, 6))


def dictionary_missing():
    # invalid [missing_table]: the layout names a dictionary the table file does not hold
    stream, _ = dictionary_stream([(3, ((), ()), ())], named=bytes(LAYOUT_HASH_BYTES))
    return stream, dictionary_stream([(3, ((), ()), ())])[1]


def dictionary_table_group():
    # invalid [range]: the dictionary is a gesture table of group 1, not 0 (7.3.6)
    return dictionary_stream([(3, ((), ()), ())], payload=dictionary_payload(table_group=1))


def dictionary_num_dofs():
    # invalid [range]: the dictionary's table_num_dofs is 3; the layout has 2 DOFs (7.3.6)
    wide = np.concatenate([ENTRIES, ENTRIES[:, :, :1]], axis=2)
    return dictionary_stream([(3, ((), ()), ())], payload=dictionary_payload(wide))


def dictionary_over_level():
    # invalid [level]: at level 1 a dictionary holds at most MaxGestureEntries = 64 entries;
    # this one has 65 (of two frames, every column 0 bits)
    return dictionary_stream([(1, ((), ()), ())], payload=dictionary_payload(np.zeros((65, 2, 2), np.int64)))


MUTATIONS = {fn.__name__: fn for fn in (
    transform_dictionary, transform_dictionary_short, transform_dictionary_groups, transform_dictionary_entry_over, transform_dictionary_offset_over, dictionary_missing,
    dictionary_table_group, dictionary_num_dofs, dictionary_over_level)}
