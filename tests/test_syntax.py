"""Syntax layer: descriptors, declarative structures and the unit layer."""

import zlib

import pytest
from hypothesis import given, settings, strategies as st

from mbmc.errors import BitstreamError
from mbmc.syntax import dsl
from mbmc.writer.syntax import build_syntax
from mbmc.syntax.bits import BitReader
from mbmc.writer.bits import BitWriter
from mbmc.syntax.structures import (ALL_SYNTAX, CONSTANT_LIMITS, POSTURE_TABLE, SEQUENCE_HEADER,
                                    level_limits)
from mbmc.syntax.units import split_units, UnitReader
from mbmc.writer.units import build_unit, join_units

SETTINGS = settings(max_examples=60, deadline=None)


@SETTINGS
@given(st.lists(st.tuples(st.sampled_from(["u", "ue", "se"]), st.integers(0, 2**31)), max_size=40))
def test_descriptors_round_trip(fields):
    w = BitWriter()
    expected = []
    for kind, v in fields:
        if kind == "u":
            n = v.bit_length()
            w.u(n, v)
            expected.append((kind, n, v))
        elif kind == "ue":
            w.ue(v)
            expected.append((kind, None, v))
        else:
            s = v if v % 2 else -v
            w.se(s)
            expected.append((kind, None, s))
    w.byte_align()
    r = BitReader(w.to_bytes())
    for kind, n, v in expected:
        got = r.u(n) if kind == "u" else r.ue() if kind == "ue" else r.se()
        assert got == v
    r.byte_align()
    assert r.bits_left == 0


def test_exp_golomb_known_codes():
    # ue(v): 0 -> 1, 1 -> 010, 2 -> 011, 3 -> 00100 (written by hand)
    w = BitWriter()
    for v in (0, 1, 2, 3):
        w.ue(v)
    w.byte_align()
    assert w.to_bytes() == bytes([0b10100110, 0b01001000])


names = st.text(st.characters(codec="utf-8", exclude_categories=("Cs",)), max_size=8).filter(
    lambda s: len(s.encode()) <= 64)


@st.composite
def sequence_headers(draw):
    level = draw(st.integers(1, 3))
    limits = level_limits(level)
    num_dofs = draw(st.integers(1, 12))
    dofs = [{"dof_name": draw(names), "dof_kind": draw(st.integers(0, 1)),
             "dof_step_mantissa": draw(st.integers(1, 1 << 20)), "dof_step_exponent": draw(st.integers(-12, 6)),
             "dof_qp_delta": draw(st.integers(-64, 64)),
             "dof_default_delta": draw(st.integers(-(1 << 24) + 1, (1 << 24) - 1))}
            for _ in range(num_dofs)]
    order = draw(st.permutations(range(num_dofs)))
    cut = sorted(draw(st.sets(st.integers(1, num_dofs - 1), max_size=min(4, num_dofs - 1)))) if num_dofs > 1 else []
    bounds = [0, *cut, num_dofs]
    groups = []
    for a, b in zip(bounds[:-1], bounds[1:]):
        mode = draw(st.integers(0, 3))
        g = {"group_name": draw(names), "group_mode": mode, "group_num_dofs": b - a,
             "group_dofs_contiguous": 0,
             "group_dofs": [{"group_dof": d} for d in order[a:b]],
             "lag_bits": draw(st.integers(0, min(6, limits["MaxLagBits"])))}
        if mode == 3:
            g["base_qp"] = draw(st.integers(0, 127))
        if mode in (1, 2):
            g["blend_length"] = draw(st.integers(0, limits["MaxBlendLength"]))
        if mode == 2:
            k = draw(st.integers(1, limits["MaxCoeffs"]))
            g["num_coeffs"] = k
            g["coeff_steps"] = [{"rotation_coeff_step": draw(st.integers(1, 1 << 20)),
                                 "translation_coeff_step": draw(st.integers(1, 1 << 20))} for _ in range(k)]
        groups.append(g)
    defaults_present = draw(st.integers(0, 1))
    if not defaults_present:   # the deltas are then not coded (7.3.2: all 0)
        for d in dofs:
            del d["dof_default_delta"]
    h = {"mbmc_version": 1, "profile": 2, "level": level, "dof_defaults_present": defaults_present,
         "frame_rate_num": draw(st.integers(1, 1 << 20)), "frame_rate_den": draw(st.integers(1, 1 << 20)),
         "frame_count_present": draw(st.integers(0, 1)), "length_unit": draw(names),
         "layout_ref_present": 0, "dof_steps_uniform": 0,
         "num_dofs": num_dofs, "dofs": dofs, "num_groups": len(groups), "groups": groups,
         "skeleton_present": 0, "dictionary_present": draw(st.integers(0, 1))}
    if h["dictionary_present"]:
        h["dictionary_hash"] = draw(st.binary(min_size=8, max_size=8))
    if h["frame_count_present"]:
        h["num_frames"] = draw(st.integers(2, limits["MaxFrames"]))
    return h


def _project(got, want):
    """``got`` restricted to the keys ``want`` has (parsing adds loop indices and arrays)."""
    if isinstance(want, dict):
        return {k: _project(got[k], w) for k, w in want.items()}
    if isinstance(want, list):
        assert len(got) == len(want)
        return [_project(g, w) for g, w in zip(got, want)]
    return got


@SETTINGS
@given(sequence_headers())
def test_sequence_header_build_parse_round_trip(h):
    data = build_syntax(SEQUENCE_HEADER, h, limits=CONSTANT_LIMITS, level_lookup=level_limits).to_bytes()
    parsed = dsl.parse(SEQUENCE_HEADER, BitReader(data), limits=CONSTANT_LIMITS, level_lookup=level_limits)
    assert _project(parsed, h) == h


@SETTINGS
@given(st.integers(1, 40), st.integers(1, 6), st.data())
def test_posture_table_round_trip(entries, k, data):
    rows = [[data.draw(st.integers(-(1 << 23), (1 << 23) - 1)) for _ in range(k)] for _ in range(entries)]
    mins = [min(r[j] for r in rows) for j in range(k)]
    t = {"table_group": 0, "table_num_dofs": k, "num_entries": entries,
         "columns": [{"column_min": m, "column_bits": (max(r[j] for r in rows) - m).bit_length()}
                     for j, m in enumerate(mins)],
         "entries": [{"values": [{"entry_value": r[j] - mins[j]} for j in range(k)]} for r in rows]}
    limits = level_limits(3)
    data_bytes = build_syntax(POSTURE_TABLE, t, limits=limits).to_bytes()
    parsed = dsl.parse(POSTURE_TABLE, BitReader(data_bytes), limits=limits)
    got = [[parsed["column_min"][j] + e["entry_value"][j] for j in range(k)] for e in parsed["entries"]]
    assert got == rows


def test_out_of_range_field_names_element_and_offset():
    w = BitWriter()
    w.u(8, 1)
    w.u(8, 7)   # profile 7 does not exist
    w.u(8, 1)
    w.byte_align()
    with pytest.raises(BitstreamError) as info:
        dsl.parse(SEQUENCE_HEADER, BitReader(w.to_bytes(), unit="sequence_header"),
                  limits=CONSTANT_LIMITS, level_lookup=level_limits)
    assert info.value.error_class == "profile"
    assert info.value.element == "profile"
    assert info.value.bit_offset == 8


def test_every_structure_renders_a_table():
    for syntax in ALL_SYNTAX:
        rows = dsl.render_rows(syntax)
        assert rows[0].text.startswith(syntax.name) and rows[-1].text == "}"


@SETTINGS
@given(st.lists(st.tuples(st.integers(0, 255), st.binary(max_size=300)), max_size=6), st.data())
def test_units_split_in_any_chunks(units, data):
    stream = join_units(units)
    whole = [(u.unit_type, u.payload) for u in split_units(stream)]
    assert whole == units
    reader = UnitReader()
    got = []
    pos = 0
    while pos < len(stream):
        n = data.draw(st.integers(1, 50))
        got += [(u.unit_type, u.payload) for u in reader.feed(stream[pos:pos + n])]
        pos += n
    reader.finish()
    assert got == units


def test_unit_crc_is_crc32_of_header_and_payload():
    unit = build_unit(0x10, b"abc")
    assert unit[:2] == bytes([0x10, 3])
    assert int.from_bytes(unit[-4:], "big") == zlib.crc32(bytes([0x10, 3]) + b"abc")


def test_crc_mismatch_is_reported_with_offset():
    stream = bytearray(join_units([(1, b"xyz")]))
    stream[7] ^= 1
    with pytest.raises(BitstreamError) as info:
        split_units(bytes(stream))
    assert info.value.error_class == "crc"
    assert info.value.byte_offset == 9
