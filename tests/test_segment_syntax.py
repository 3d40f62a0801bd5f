"""The segment_data syntax tables (9.8.2, 9.9.3) against every conformance case's trace.

``mbmc.syntax.segment_syntax`` is the one definition the spec's tables are
rendered from. The reference decoder's traces (E.4) are its reading order,
and the encoder cases are the writer's output, so walking each trace's
segment_data units through the definition holds decoder, writer and table
to one text: every traced element must be the next element the table
names, with its indices, and a unit that decodes must end where the table
ends. The walk here is written from the table's meaning alone (conditions and
loop counts evaluated over the header's and earlier elements' values); it
does not call the decoder.
"""

from __future__ import annotations

import dataclasses
import json
import re
from pathlib import Path

import pytest

from mbmc.syntax import segment_syntax as ss
from mbmc.syntax.structures import SEGMENT_DATA_HEADER

PACKAGE = Path(__file__).resolve().parents[1] / "bitstreams"
CASES = sorted(p.parent for p in PACKAGE.glob("*/trace.txt"))
LINE = re.compile(r"^\s*(\d+) (\S+)\s+(\d+)\s+(\S+) = (.*)$")
HEADER_FIELDS = {f.name for f in SEGMENT_DATA_HEADER.body}
GROUP_FIELD = re.compile(r"^groups\[(\d+)\]\.(group_mode|group_num_dofs|num_coeffs)$")


class Ended(Exception):
    """The trace of the unit ended before the table did (a unit that fails)."""


MAX_LTP_DISTANCE = 256   # 9.9.4, as the text gives it
DICTIONARY_FIELDS = {"dictionary.num_entries": "DictionaryEntries", "dictionary.entry_length": "DictionaryLength"}


@dataclasses.dataclass
class Walk:
    lines: list[tuple[str, int]]
    env: dict
    available: int = 0       # 9.9.4 AvailableFrames of the group: frames coded since its random access point
    pos: int = 0

    def body(self, body, prefix: str) -> None:
        for element in body:
            if isinstance(element, ss.Coded):
                self.element(element, prefix)
            elif isinstance(element, ss.Call):
                self.env["AvailableFrames"] = self.available
                self.body(ss.structure(element.name).body, prefix)
                if element.name == "segment" and self.env["group_mode"] == 3:
                    self.available = min(self.available + self.env["lag_minus1"] + 1, MAX_LTP_DISTANCE)
            elif isinstance(element, ss.For):
                for i in range(self.eval(element.count)):
                    self.env[element.index] = i
                    self.body(element.body, f"{prefix}{element.name}[{i}]." if element.name else prefix)
            elif isinstance(element, ss.Choice):
                for condition, branch in element.branches:
                    if condition is None or self.eval(condition):
                        self.body(branch, prefix)
                        break
            else:
                raise TypeError(element)

    def eval(self, expr: str):
        return eval(expr, {"__builtins__": {}, "Min": min}, self.env)  # noqa: S307 - the table's text

    def element(self, coded: ss.Coded, prefix: str) -> None:
        base, *indices = re.findall(r"\w+", coded.name)
        at = [self.env[i] for i in indices]
        traced, added = coded.traced or (base, 0)
        expected = prefix + traced + "".join(f"[{i}]" for i in at)
        if self.pos == len(self.lines):
            raise Ended(expected)
        name, value = self.lines[self.pos]
        assert name == expected, f"trace line {self.pos} of the unit is {name}, the table's next element {expected}"
        self.pos += 1
        value -= added
        if not at:
            self.env[base] = value
            return
        slot = self.env.setdefault(base, {})
        for i in at[:-1]:
            slot = slot.setdefault(i, {})
        slot[at[-1]] = value


def trace_units(case: Path):
    """(unit index, unit type name, [(name, value)]) in stream order."""
    units: dict[int, tuple[str, list]] = {}
    text = (case / "trace.txt").read_text(encoding="utf-8")
    for line in text.removesuffix("\n").split("\n") if text else ():
        m = LINE.match(line)
        assert m, f"{case.name}: unparsed trace line {line!r}"
        value = m.group(5)
        units.setdefault(int(m.group(1)), (m.group(2), []))[1].append(
            (m.group(4), int(value) if re.fullmatch(r"-?\d+", value) else value))
    return [(u, kind, lines) for u, (kind, lines) in sorted(units.items())]


def walk_case(case: Path, syntax=ss.SEGMENT_DATA) -> tuple[int, int]:
    """Walk every segment_data unit of the case; (units walked to their end, units ended early)."""
    groups: dict[int, dict] = {}
    dictionary = {"DictionaryEntries": 0, "DictionaryLength": 0}   # 9.9.5: 0 without a dictionary
    available: dict[int, int] = {}
    complete = early = 0
    for unit, kind, lines in trace_units(case):
        if kind == "sequence_header":
            for name, value in lines:
                if m := GROUP_FIELD.match(name):
                    groups.setdefault(int(m.group(1)), {})[m.group(2)] = value
                if name in DICTIONARY_FIELDS:   # E.4: the layout's dictionary, traced after the header
                    dictionary[DICTIONARY_FIELDS[name]] = value
            continue
        if kind != "segment_data":
            continue
        header = {name: value for name, value in lines if name in HEADER_FIELDS}
        if len(header) < len(HEADER_FIELDS):
            continue                       # the unit's header failed: nothing arithmetic-coded was read
        body = [line for line in lines if line[0] not in HEADER_FIELDS]
        if header["seg_group"] not in groups:   # no such group: the unit fails after its header (8.1.5)
            assert not body, f"{case.name} unit {unit}: elements of a group the header does not have"
            continue
        g = header["seg_group"]
        walk = Walk(body, {**groups[g], **header, **dictionary}, 0 if header["random_access"] else available.get(g, 0))
        try:
            walk.body(syntax.body, "")
        except Ended:
            early += 1
            continue
        available[g] = walk.available
        assert walk.pos == len(body), f"{case.name} unit {unit}: trace goes on after the table ends: {body[walk.pos]}"
        complete += 1
    return complete, early


@pytest.mark.parametrize("case", CASES, ids=lambda p: p.name)
def test_every_segment_data_unit_follows_the_table(case):
    complete, early = walk_case(case)
    expected = json.loads((case / "case.json").read_text())["expected"]
    if expected.get("result") != "error":
        assert early == 0, f"{case.name} decodes, yet {early} of its units end before the table does"
    assert early <= 1, "a trace ends at the first error, so at most one unit is cut short"


def test_the_package_exercises_every_branch_of_the_tables():
    seen = set()
    for case in CASES:
        for _, kind, lines in trace_units(case):
            if kind == "segment_data":
                seen |= {re.sub(r"\[\d+\]", "", name).removeprefix("segment.") for name, _ in lines}
    names = {re.sub(r"\[\w+\]", "", c.name) for c in _coded(ss.SEGMENT_SYNTAX)}
    names = {"lag" if n == "lag_minus1" else n for n in names}
    assert names <= seen, f"no case traces {sorted(names - seen)}"


def _coded(structures):
    def walk(body):
        for element in body:
            if isinstance(element, ss.Coded):
                yield element
            elif isinstance(element, ss.For):
                yield from walk(element.body)
            elif isinstance(element, ss.Choice):
                for _, branch in element.branches:
                    yield from walk(branch)
    for syntax in structures:
        yield from walk(syntax.body)


def test_a_table_that_differs_from_the_decoder_is_caught(monkeypatch):
    # the check can fail: the segment( ) table with the meaning of gesture mode's fallback_flag
    # inverted, and with the hybrid coefficients' loops swapped, each meets a case it contradicts
    segment = ss.SEGMENT
    condition, (flag, choice) = segment.body[1].branches[1]
    (_, posture), (_, gesture) = choice.branches
    inverted = ss.Choice((("fallback_flag == 0", posture), (None, gesture)))
    no_flag = dataclasses.replace(segment, body=(segment.body[0], ss.Choice(
        (segment.body[1].branches[0], (condition, (flag, inverted)), *segment.body[1].branches[2:]))))
    hybrid = segment.body[1].branches[-1][1][0]
    swapped_loops = ss.For("k", "Min( num_coeffs, lag_minus1 + 2 )", (ss.For("j", "group_num_dofs", hybrid.body[0].body),))
    swapped = dataclasses.replace(segment, body=(segment.body[0], ss.Choice(
        (*segment.body[1].branches[:-1], (None, (swapped_loops,))))))
    for wrong, case in ((no_flag, "enc_gesture_walk"), (swapped, "enc_hybrid_dance")):
        monkeypatch.setattr(ss, "SEGMENT_SYNTAX", (ss.SEGMENT_DATA, wrong, ss.TRANSFORM_PREDICTION,
                                                   ss.DICTIONARY_PREDICTION, ss.TRANSFORM_COEFFS))
        with pytest.raises(AssertionError, match="the table's next element"):
            walk_case(PACKAGE / case)
