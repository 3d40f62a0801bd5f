"""Posture and gesture tables (clause 8.3). Normative."""

from __future__ import annotations

from array import array
from dataclasses import dataclass

from ..errors import BitstreamError
from ..syntax import dsl
from ..syntax.bits import BitReader
from ..syntax.levels import SAMPLE_MAX
from ..syntax.structures import GESTURE_TABLE_HEADER, POSTURE_TABLE_HEADER, level_limits


@dataclass(frozen=True)
class PostureTable:
    entries: list   # entries[m][j]: DOF j of the group in entry m


@dataclass(frozen=True)
class GestureTable:
    entries: list   # entries[m][t][j]
    length: int


def _table_error(message: str, unit, name: str, element: str) -> BitstreamError:
    return BitstreamError(message, error_class="range", byte_offset=unit.payload_offset, unit=name,
                          element=element)


def check_columns(t: dict, unit, name: str) -> None:
    # 8.3.1 Every value a column can code lies in the sample range
    for j, (column_min, bits) in enumerate(zip(t["column_min"], t["column_bits"])):
        if column_min + (1 << bits) - 1 > SAMPLE_MAX:
            raise _table_error(f"column {j}: column_min + 2^column_bits - 1 exceeds SampleMax",
                               unit, name, "column_bits")


def read_table_rows(reader: BitReader, rows: int, t: dict, trace=None) -> list:
    # 8.3.1 Table sample values: rows of table_num_dofs values, entry_value u(column_bits[j])
    # added to column_min[j]; stored as rows of 32-bit integers.
    # A column of 0 bits holds column_min in every row and occupies no bits (nor trace lines).
    mins = t["column_min"]
    bits = t["column_bits"]
    template = array("i", mins)
    coded_columns = [j for j in range(len(bits)) if bits[j] > 0]
    out = []
    for r in range(rows):
        row = array("i", template)
        for j in coded_columns:
            start = reader.pos
            coded = reader.u(bits[j], "entry_value")
            if trace is not None:
                trace(start, f"row[{r}].entry_value[{j}]", coded)
            row[j] = mins[j] + coded
        out.append(row)
    reader.byte_align()
    return out


def check_table_group(t: dict, seq, unit, name: str):
    # 8.3.2 A table belongs to one group and has exactly that group's DOFs
    g = t["table_group"]
    if g >= len(seq.groups):
        raise _table_error(f"table_group {g} but the sequence has {len(seq.groups)} groups",
                           unit, name, "table_group")
    if t["table_num_dofs"] != len(seq.groups[g].dofs):
        raise _table_error(f"table has {t['table_num_dofs']} DOFs, group {g} has "
                           f"{len(seq.groups[g].dofs)}", unit, name, "table_num_dofs")
    return g


def posture_table(rows: list) -> PostureTable:
    # 8.3.1 Posture table: entry m is row m
    return PostureTable(rows)


def gesture_table(rows: list, t: dict) -> GestureTable:
    # 8.3.1 Gesture table: sample t of entry m is row m * entry_length + t
    length = t["entry_length"]
    return GestureTable([rows[m * length:(m + 1) * length] for m in range(t["num_entries"])], length)


def parse_table(posture: bool, payload: bytes, seq, unit, name: str, trace=None):
    # 8.3.1 A table unit is parsed in three steps: header fields, checks before the entries are read, entries
    reader, values, rows = table_header(posture, payload, seq.level, unit, name, trace)
    g = check_table_group(values, seq, unit, name)
    table_rows = table_rows_of(reader, rows, values, unit, name, trace)
    return g, posture_table(table_rows) if posture else gesture_table(table_rows, values)


def table_header(posture: bool, payload: bytes, level, unit, name: str, trace=None):
    # 8.3.1 The fields before the entries, and the level check of the number of rows, before any entry
    reader = BitReader(payload, unit=name, base_offset=unit.payload_offset)
    values = dsl.parse(POSTURE_TABLE_HEADER if posture else GESTURE_TABLE_HEADER, reader,
                       limits=level_limits(level.level), trace=trace)
    rows = values["num_entries"] * (1 if posture else values["entry_length"])
    if rows * values["table_num_dofs"] > level.MaxTableSamples:
        raise BitstreamError(f"{rows} x {values['table_num_dofs']} table samples exceed MaxTableSamples "
                             f"{level.MaxTableSamples}", error_class="level",
                             byte_offset=unit.payload_offset, unit=name, element="num_entries")
    return reader, values, rows


def table_rows_of(reader: BitReader, rows: int, values: dict, unit, name: str, trace=None) -> list:
    # 8.3.1 The column check, then the rows; nothing may follow them
    check_columns(values, unit, name)
    table_rows = read_table_rows(reader, rows, values, trace)
    if reader.bits_left:
        raise BitstreamError(f"{reader.bits_left // 8} bytes after the end of the table",
                             error_class="syntax", byte_offset=unit.payload_offset, unit=name)
    return table_rows


def parse_dictionary(payload: bytes, level, num_dofs: int, unit) -> GestureTable:
    # 7.3.6 The layout's dictionary: a gesture table of group 0 with every DOF of the layout,
    # parsed as 8.3.1 parses a table, at the stream's level
    reader, values, rows = table_header(False, payload, level, unit, "dictionary")
    if values["table_group"] != 0:
        raise _table_error(f"the dictionary's table_group is {values['table_group']}, not 0", unit,
                           "dictionary", "table_group")
    if values["table_num_dofs"] != num_dofs:
        raise _table_error(f"the dictionary has {values['table_num_dofs']} DOFs, the layout {num_dofs}", unit,
                           "dictionary", "table_num_dofs")
    return gesture_table(table_rows_of(reader, rows, values, unit, "dictionary"), values)


def group_dictionary(dictionary: GestureTable, dofs) -> GestureTable:
    # 7.3.6 A transform group predicts from the dictionary's values of its own DOFs
    if list(dofs) == list(range(len(dictionary.entries[0][0]))):
        return dictionary
    return GestureTable([[array("i", (row[d] for d in dofs)) for row in entry] for entry in dictionary.entries],
                        dictionary.length)
