"""Writing units (informative mirror of clauses 6 and 9.8).

Builds unit payloads from the encoder's integer decisions with the same
syntax definitions the decoder parses, and the segment payload with the
same binarisations and contexts, in the same order, as
:mod:`mbmc.decoder.segments` reads them.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..decoder.conventions import CeilLog2
from ..decoder.segments import KIND_FALLBACK, KIND_GESTURE, KIND_HYBRID, KIND_POSTURE
from ..entropy.binarization import SvlcModel, new_tree_contexts
from ..entropy.binarization_encoder import encode_svlc, encode_tree
from ..entropy.context import Context
from ..entropy.range_encoder import RangeEncoder
from ..motion.skeleton import Skeleton
from ..syntax import dsl
from ..errors import ParameterError
from ..syntax.levels import MODE_GESTURE, MODE_HYBRID, MODE_POSTURE, SAMPLE_MAX
from ..syntax.structures import (CHANNEL_TYPES, CONSTANT_LIMITS, GESTURE_TABLE, MBMC_VERSION,
                                 OFFSET_DECIMALS, POSTURE_TABLE, SEGMENT_DATA_HEADER, SEQUENCE_HEADER,
                                 TABLE_REF, level_limits)


@dataclass
class GroupLayout:
    name: str
    mode: int
    dofs: list[int]
    lag_bits: int
    blend_length: int = 0
    coeff_steps: list[tuple[int, int]] = field(default_factory=list)  # hybrid: (rotation, translation)


@dataclass
class StreamLayout:
    profile: int
    level: int
    frame_rate_num: int
    frame_rate_den: int
    num_frames: int | None
    length_unit: str
    dof_names: list[str]
    dof_kinds: list[int]
    dof_steps: list[tuple[int, int]]
    groups: list[GroupLayout]
    skeleton: Skeleton | None = None


@dataclass(frozen=True)
class CodedSegment:
    kind: int
    lag: int
    index: int = 0
    levels: tuple[tuple[int, ...], ...] = ()  # hybrid: quantised coefficients per DOF


def _build(syntax, values: dict, level: int | None) -> bytes:
    limits = level_limits(level) if level else CONSTANT_LIMITS
    return dsl.build(syntax, values, limits=limits, level_lookup=level_limits).to_bytes()


def sequence_header_payload(layout: StreamLayout) -> bytes:
    groups = []
    for g in layout.groups:
        gv = {"group_name": g.name, "group_mode": g.mode, "group_num_dofs": len(g.dofs),
              "group_dofs": [{"group_dof": d} for d in g.dofs], "lag_bits": g.lag_bits}
        if g.mode >= MODE_GESTURE:
            gv["blend_length"] = g.blend_length
        if g.mode == MODE_HYBRID:
            gv["num_coeffs"] = len(g.coeff_steps)
            gv["coeff_steps"] = [{"rotation_coeff_step": r, "translation_coeff_step": t}
                                 for r, t in g.coeff_steps]
        groups.append(gv)
    values = {
        "mbmc_version": MBMC_VERSION, "profile": layout.profile, "level": layout.level,
        "frame_rate_num": layout.frame_rate_num, "frame_rate_den": layout.frame_rate_den,
        "frame_count_present": int(layout.num_frames is not None),
        "length_unit": layout.length_unit, "num_dofs": len(layout.dof_names),
        "dofs": [{"dof_name": n, "dof_kind": k, "dof_step_mantissa": m, "dof_step_exponent": e}
                 for n, k, (m, e) in zip(layout.dof_names, layout.dof_kinds, layout.dof_steps)],
        # With a skeleton the DOF names are those of its channels (7.3.4) and are not coded.
        "num_groups": len(groups), "groups": groups,
        "skeleton_present": int(layout.skeleton is not None),
    }
    if layout.num_frames is not None:
        values["num_frames"] = layout.num_frames
    if layout.skeleton is not None:
        values["num_joints"] = layout.skeleton.num_joints
        values["joints"] = [_joint_values(j) for j in layout.skeleton.joints]
    return _build(SEQUENCE_HEADER, values, None)


def _fixed(v: float) -> int:
    return int(round(v * 10 ** OFFSET_DECIMALS))


def _joint_values(joint) -> dict:
    values = {"joint_name": joint.name, "joint_parent_plus1": joint.parent + 1,
              "num_channels": len(joint.channels),
              "channels": [{"channel_type": CHANNEL_TYPES.index(c)} for c in joint.channels],
              "end_site_present": int(joint.end_site is not None)}
    for axis, v in zip("xyz", joint.offset):
        values[f"offset_{axis}"] = _fixed(v)
    if joint.end_site is not None:
        for axis, v in zip("xyz", joint.end_site):
            values[f"end_site_{axis}"] = _fixed(v)
    return values


def _columns(values: np.ndarray) -> tuple[list[dict], np.ndarray]:
    """Per-DOF minimum and bit width of a table's integer values (last axis = DOF)."""
    flat = values.reshape(-1, values.shape[-1]).astype(np.int64)
    mins = flat.min(axis=0)
    spans = flat.max(axis=0) - mins
    cols = [{"column_min": int(m), "column_bits": int(s).bit_length()} for m, s in zip(mins, spans)]
    for c in cols:  # 7.4: every value a column can code is a sample
        if c["column_min"] + (1 << c["column_bits"]) - 1 > SAMPLE_MAX:
            raise ParameterError("a table column reaches too close to SampleMax; use a larger DOF step")
    return cols, flat - mins


def posture_table_payload(group_index: int, entries: np.ndarray, level: int) -> bytes:
    """entries: (M, K) integers."""
    cols, coded = _columns(entries)
    values = {"table_group": group_index, "table_num_dofs": entries.shape[1], "num_entries": entries.shape[0],
              "columns": cols,
              "entries": [{"values": [{"entry_value": int(v)} for v in row]} for row in coded]}
    return _build(POSTURE_TABLE, values, level)


def gesture_table_payload(group_index: int, entries: np.ndarray, level: int) -> bytes:
    """entries: (M, L, K) integers."""
    m, length, k = entries.shape
    cols, coded = _columns(entries)
    coded = coded.reshape(m, length, k)
    values = {"table_group": group_index, "table_num_dofs": k, "num_entries": m, "entry_length": length,
              "columns": cols,
              "entries": [{"samples": [{"values": [{"entry_value": int(v)} for v in sample]}
                                       for sample in entry]} for entry in coded]}
    return _build(GESTURE_TABLE, values, level)


def table_ref_payload(unit_type: int, digest: bytes) -> bytes:
    return _build(TABLE_REF, {"ref_unit_type": unit_type, "ref_hash": digest}, None)


def segment_data_payload(group_index: int, group: GroupLayout, first_frame: int, level: int,
                         segments: list[CodedSegment], posture_entries: int, gesture_entries: int,
                         initial_index: int | None = None, initial_values: list[int] | None = None) -> bytes:
    header = _build(SEGMENT_DATA_HEADER, {"seg_group": group_index, "first_frame": first_frame,
                                          "num_segments": len(segments)}, level)
    enc = RangeEncoder()
    # Models in the order and shape of mbmc.decoder.segments._Models (9.8.1)
    posture_bits, gesture_bits = CeilLog2(posture_entries), CeilLog2(gesture_entries)
    lag_ctx = new_tree_contexts(group.lag_bits)
    posture_ctx = new_tree_contexts(posture_bits)
    gesture_ctx = new_tree_contexts(gesture_bits)
    kind_ctx = Context()
    initial_model = SvlcModel()
    coeff_models = [SvlcModel() for _ in group.coeff_steps]
    if first_frame == 0:
        if group.mode == MODE_HYBRID:
            for v in initial_values:
                encode_svlc(enc, initial_model, int(v))
        else:
            encode_tree(enc, posture_ctx, posture_bits, initial_index)
    for s in segments:
        encode_tree(enc, lag_ctx, group.lag_bits, s.lag - 1)
        if group.mode == MODE_POSTURE:
            assert s.kind == KIND_POSTURE
            encode_tree(enc, posture_ctx, posture_bits, s.index)
        elif group.mode == MODE_GESTURE:
            assert s.kind in (KIND_GESTURE, KIND_FALLBACK)
            enc.encode_bit(kind_ctx, int(s.kind == KIND_FALLBACK))
            if s.kind == KIND_FALLBACK:
                encode_tree(enc, posture_ctx, posture_bits, s.index)
            else:
                encode_tree(enc, gesture_ctx, gesture_bits, s.index)
        else:
            assert s.kind == KIND_HYBRID
            for row in s.levels:
                for k, q in enumerate(row):
                    encode_svlc(enc, coeff_models[k], int(q))
    return header + enc.finish()
