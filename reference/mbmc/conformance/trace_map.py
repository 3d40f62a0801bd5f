"""From a decoded sample back to the syntax elements that produced it.

A case's ``trace.txt`` lists every syntax element (``TraceEntry.line()``).
The group of a DOF comes from the sequence header's
``groups[g].group_dofs[j].group_dof`` elements; the segment covering frame
f of that group is found by accumulating ``segment[s].lag`` over the
group's segment_data units (each unit's group is its ``seg_group``, and it
starts at its ``first_frame``). Frame 0 is the group's initial sample.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

_LINE = re.compile(r"^\s*(\d+) (\S+)\s+(\d+)  (.+?) = (.*)$")
_GROUP_DOF = re.compile(r"^groups\[(\d+)\]\.group_dofs\[\d+\]\.group_dof$")
_SEGMENT = re.compile(r"^segment\[(\d+)\]\.(.+)$")


@dataclass
class TraceLine:
    unit_index: int
    unit: str
    bit_offset: int
    name: str
    value: str


@dataclass
class _Unit:
    index: int
    group: int = -1
    first_frame: int = 0
    initial: list = field(default_factory=list)          # TraceLines of the initial sample
    segments: dict = field(default_factory=dict)         # s -> list of TraceLines


def read_trace(path: Path) -> list[TraceLine]:
    out = []
    for text in Path(path).read_text().splitlines():
        m = _LINE.match(text)
        if m:
            out.append(TraceLine(int(m[1]), m[2], int(m[3]), m[4], m[5]))
    return out


def locate(trace: list[TraceLine], frame: int, dof: int) -> str:
    """Which syntax elements produced sample (frame, dof), in words."""
    group = None
    for t in trace:
        m = _GROUP_DOF.match(t.name)
        if m and int(t.value) == dof:
            group = int(m[1])
    if group is None:
        return f"DOF {dof} is in no group of the trace"
    units = _segment_units(trace)
    mine = [u for u in units if u.group == group]
    if frame == 0:
        for u in mine:
            if u.initial:
                return (f"group {group}, initial sample: unit {u.index} "
                        + ", ".join(f"{t.name} = {t.value} (bit {t.bit_offset})" for t in u.initial))
        return f"group {group}: no initial sample in the trace"
    for u in mine:
        cur = u.first_frame
        for s in sorted(u.segments):
            lines = u.segments[s]
            lag = next((int(t.value) for t in lines if t.name.endswith(".lag")), 0)
            if cur < frame <= cur + lag:
                detail = ", ".join(f"{t.name} = {t.value}" for t in lines if not _is_coeff(t.name))
                coeffs = sum(1 for t in lines if _is_coeff(t.name))
                where = f" at bit {lines[0].bit_offset}" if lines else ""
                return (f"group {group}, unit {u.index} (segment_data{where}), frames {cur + 1}..{cur + lag}: "
                        f"{detail}" + (f", {coeffs} coefficients" if coeffs else "")
                        + (" (a posture segment also depends on the next key)" if "posture_index" in detail
                           and "fallback" not in detail else ""))
            cur += lag
    return f"group {group}: no segment covers frame {frame}"


def _is_coeff(name: str) -> bool:
    return ".coeff[" in name


def _segment_units(trace: list[TraceLine]) -> list[_Unit]:
    units: dict[int, _Unit] = {}
    for t in trace:
        if t.unit != "segment_data":
            continue
        u = units.setdefault(t.unit_index, _Unit(t.unit_index))
        if t.name == "seg_group":
            u.group = int(t.value)
        elif t.name == "first_frame":
            u.first_frame = int(t.value)
        elif t.name.startswith("initial_"):
            u.initial.append(t)
        else:
            m = _SEGMENT.match(t.name)
            if m:
                u.segments.setdefault(int(m[1]), []).append(t)
    return [units[k] for k in sorted(units)]
