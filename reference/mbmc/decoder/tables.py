"""Posture and gesture tables (clause 8.3). Normative."""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import BitstreamError
from ..syntax.levels import SAMPLE_MAX


@dataclass(frozen=True)
class PostureTable:
    entries: list[list[int]]   # entries[m][j]: DOF j of the group in entry m


@dataclass(frozen=True)
class GestureTable:
    entries: list[list[list[int]]]  # entries[m][t][j]
    length: int


def _value(column_min: int, coded: int, unit, name: str) -> int:
    # 8.3.1 Table sample value: column_min[j] + entry_value
    value = column_min + coded
    if value > SAMPLE_MAX:
        raise BitstreamError(f"table value {value} exceeds SampleMax", error_class="range",
                             byte_offset=unit.payload_offset, unit=name, element="entry_value")
    return value


def check_table_group(t: dict, seq, unit, name: str):
    # 8.3.2 A table belongs to one group and has exactly that group's DOFs
    g = t["table_group"]
    if g >= len(seq.groups):
        raise BitstreamError(f"table_group {g} but the sequence has {len(seq.groups)} groups",
                             error_class="range", byte_offset=unit.payload_offset, unit=name,
                             element="table_group")
    if t["table_num_dofs"] != len(seq.groups[g].dofs):
        raise BitstreamError(f"table has {t['table_num_dofs']} DOFs, group {g} has "
                             f"{len(seq.groups[g].dofs)}", error_class="range",
                             byte_offset=unit.payload_offset, unit=name, element="table_num_dofs")
    return g


def posture_table(t: dict, unit) -> PostureTable:
    # 8.3.1 Posture table entries
    mins = t["column_min"]
    entries = [[_value(mins[j], v, unit, "posture_table") for j, v in enumerate(e["entry_value"])]
               for e in t["entries"]]
    return PostureTable(entries)


def gesture_table(t: dict, unit) -> GestureTable:
    # 8.3.1 Gesture table entries
    mins = t["column_min"]
    entries = [[[_value(mins[j], v, unit, "gesture_table") for j, v in enumerate(s["entry_value"])]
                for s in e["samples"]] for e in t["entries"]]
    return GestureTable(entries, t["entry_length"])
