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
    reader = BitReader(payload, unit=name, base_offset=unit.payload_offset)
    values = dsl.parse(POSTURE_TABLE_HEADER if posture else GESTURE_TABLE_HEADER, reader,
                       limits=level_limits(seq.level.level), trace=trace)
    rows = values["num_entries"] * (1 if posture else values["entry_length"])
    if rows * values["table_num_dofs"] > seq.level.MaxTableSamples:
        raise BitstreamError(f"{rows} x {values['table_num_dofs']} table samples exceed MaxTableSamples "
                             f"{seq.level.MaxTableSamples}", error_class="level",
                             byte_offset=unit.payload_offset, unit=name, element="num_entries")
    g = check_table_group(values, seq, unit, name)
    check_columns(values, unit, name)
    table_rows = read_table_rows(reader, rows, values, trace)
    if reader.bits_left:
        raise BitstreamError(f"{reader.bits_left // 8} bytes after the end of the table",
                             error_class="syntax", byte_offset=unit.payload_offset, unit=name)
    return g, posture_table(table_rows) if posture else gesture_table(table_rows, values)
