"""Stream assembly at the syntax level, for stress and invalid streams.

Valid payloads are built with the same declarative syntax the decoder
parses (:func:`mbmc.writer.syntax.build_syntax`, which checks legal ranges) and the
encoder's low-level payload writers; invalid ones with :func:`unchecked`,
a copy of a syntax structure without legal ranges, so a generator can write
a value the encoder refuses.
"""

from __future__ import annotations

import dataclasses
from functools import lru_cache

from ..encoder.stream_writer import parent_up, qp_deltas
from ..syntax import dsl
from ..writer.syntax import build_syntax
from ..syntax.dsl import Field, If, Loop, Syntax
from ..syntax.structures import (CONSTANT_LIMITS, MBMC_VERSION, SEQUENCE_HEADER, STREAM_SIGNATURE,
                                 level_limits)
from ..syntax.units import crc_bytes, split_units
from ..writer.units import build_unit

Units = list[tuple[int, bytes]]


def _strip(body: tuple) -> tuple:
    out = []
    for element in body:
        if isinstance(element, Field):
            out.append(dataclasses.replace(element, legal=None))
        elif isinstance(element, If):
            out.append(If(element.condition, _strip(element.body)))
        elif isinstance(element, Loop):
            out.append(dataclasses.replace(element, body=_strip(element.body)))
        else:  # pragma: no cover - definitions are ours
            out.append(element)
    return tuple(out)


@lru_cache(maxsize=None)
def unchecked(syntax: Syntax) -> Syntax:
    """``syntax`` without legal ranges: builds any value its descriptor can hold."""
    return dataclasses.replace(syntax, body=_strip(syntax.body))


def build_payload(syntax: Syntax, values: dict, level: int | None, *, check: bool = True) -> bytes:
    """A unit payload; ``check=False`` writes out-of-range values (invalid streams)."""
    limits = level_limits(level) if level in (1, 2, 3) else dict(CONSTANT_LIMITS)
    if not check:
        syntax = unchecked(syntax)
        limits = level_limits(3)   # loop bounds are data, not limits, when unchecked
    lookup = level_limits if check else (lambda _level: level_limits(3))
    return build_syntax(syntax, values, limits=limits, level_lookup=lookup).to_bytes()


def header_values(*, profile: int, level: int, dof_kinds: list[int], dof_steps: list[tuple[int, int]],
                  groups: list[dict], num_frames: int | None, frame_rate: tuple[int, int] = (30, 1),
                  dof_names: list[str] | None = None, length_unit: str = "cm",
                  joints: list[dict] | None = None, version: int = MBMC_VERSION,
                  qp_offsets: list[int] | None = None, default_deltas: list[int] | None = None,
                  offset_exponent: int = -4, dictionary_hash: bytes | None = None) -> dict:
    """The value dict of a sequence_header (the shape dsl.parse returns).

    ``groups``: dicts with name, mode, dofs, lag_bits, blend_length, coeff_steps.
    ``joints``: dicts of the skeleton syntax (joint_name, joint_parent,
    offset_x.., channels as channel_type numbers, end_site or None).
    """
    names = dof_names or [f"dof{i}" for i in range(len(dof_kinds))]
    gvals = []
    for g in groups:
        gv = {"group_name": g["name"], "group_mode": g["mode"], "group_num_dofs": len(g["dofs"]),
              "group_dofs_contiguous": int(g.get("contiguous", False)),
              "group_dofs": [{"group_dof": d} for d in g["dofs"]], "lag_bits": g["lag_bits"]}
        if g.get("contiguous"):
            gv["group_first_dof"] = g["dofs"][0]
        if g["mode"] in (1, 2):
            gv["blend_length"] = g.get("blend_length", 0)
        if g["mode"] == 3:
            gv["base_qp"] = g.get("base_qp", 0)
        if g["mode"] == 2:
            steps = g["coeff_steps"]
            gv["num_coeffs"] = len(steps)
            gv["coeff_steps"] = [{"rotation_coeff_step": r, "translation_coeff_step": t} for r, t in steps]
        gvals.append(gv)
    values = {
        "mbmc_version": version, "profile": profile, "level": level,
        "frame_rate_num": frame_rate[0], "frame_rate_den": frame_rate[1],
        "frame_count_present": int(num_frames is not None), "length_unit": length_unit,
        "num_dofs": len(dof_kinds), "layout_ref_present": 0, "dof_steps_uniform": 0,
        "dofs": [{"dof_name": n, "dof_kind": k, "dof_step_mantissa": m, "dof_step_exponent": e,
                  "dof_qp_delta": q, "dof_default_delta": dv}
                 for n, k, (m, e), q, dv in zip(names, dof_kinds, dof_steps,
                                                qp_deltas(qp_offsets or [0] * len(dof_kinds)),
                                                default_deltas or [0] * len(dof_kinds))],
        "num_groups": len(gvals), "groups": gvals,
        "skeleton_present": int(joints is not None),
        "dictionary_present": int(dictionary_hash is not None),
    }
    if dictionary_hash is not None:
        values["dictionary_hash"] = dictionary_hash
    if num_frames is not None:
        values["num_frames"] = num_frames
    if joints is not None:
        values["offset_exponent"] = offset_exponent
        values["num_joints"] = len(joints)
        values["joints"] = [_joint(j) for j in joints]
        for n, joint in enumerate(values["joints"]):
            joint["joint_parent_up"] = parent_up(values["joints"], n)
    values["dof_defaults_present"] = int(any(d["dof_default_delta"] for d in values["dofs"]))
    return values


def _joint(j: dict) -> dict:
    out = {"name_base": 0, "channels_as_previous": 0, "joint_name": j["name"], "joint_parent": j["parent"],
           "num_channels": len(j["channels"]), "channels": [{"channel_type": c} for c in j["channels"]],
           "end_site_present": int(j.get("end_site") is not None)}
    for axis, v in zip("xyz", j["offset"]):
        out[f"offset_{axis}"] = v
    if j.get("end_site") is not None:
        for axis, v in zip("xyz", j["end_site"]):
            out[f"end_site_{axis}"] = v
    return out


def sequence_header(values: dict, *, check: bool = True) -> bytes:
    return build_payload(SEQUENCE_HEADER, values, None, check=check)


def join(units: Units) -> bytes:
    """Signature and units, each with its size and CRC."""
    return STREAM_SIGNATURE + b"".join(build_unit(t, p) for t, p in units)


def units_of(stream: bytes) -> Units:
    return [(u.unit_type, u.payload) for u in split_units(stream)]


def unit_end(u) -> int:
    """Byte offset just past a split unit (its CRC, when it has one: 6.1)."""
    return u.payload_offset + len(u.payload) + crc_bytes(u.unit_type)


def unit_spans(stream: bytes) -> list[tuple[int, int, int]]:
    """(unit_type, first byte, end byte) of every unit of a valid stream."""
    out = []
    for u in split_units(stream):
        out.append((u.unit_type, u.offset, unit_end(u)))
    return out
