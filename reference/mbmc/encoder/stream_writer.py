"""Writing units (informative mirror of clauses 6 and 9.8).

Builds unit payloads from the encoder's integer decisions with the same
syntax definitions the decoder parses, and the segment payload with the
same binarisations and contexts, in the same order, as
:mod:`mbmc.decoder.segments` reads them.
"""

from __future__ import annotations

import itertools

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from ..decoder.conventions import CeilLog2
from ..decoder.segments import KIND_FALLBACK, KIND_GESTURE, KIND_HYBRID, KIND_POSTURE, KIND_TRANSFORM
from ..decoder.transform import AvailableAfter, CountContext, LevelClass, MagnitudeClass, TransformState
from ..entropy.binarization import SvlcModel, new_tree_contexts
from ..entropy.binarization_encoder import encode_bits, encode_nonzero_svlc, encode_svlc, encode_tree, encode_uvlc
from ..entropy.context import Context
from ..entropy.range_encoder import RangeEncoder
from ..motion.skeleton import Skeleton
from ..writer.syntax import build_syntax
from ..writer.name_spelling import name_bits, spell
from ..errors import ParameterError
from ..syntax.levels import MODE_GESTURE, MODE_HYBRID, MODE_POSTURE, MODE_TRANSFORM, SAMPLE_MAX
from ..syntax.structures import (CHANNEL_TYPES, CONSTANT_LIMITS, GESTURE_TABLE, LAYOUT, MBMC_VERSION,
                                 POSTURE_TABLE, SEGMENT_DATA_HEADER, SEQUENCE_HEADER,
                                 TABLE_REF, level_limits)
from .code_lengths import se_bit, ue_bits


@dataclass
class GroupLayout:
    name: str
    mode: int
    dofs: list[int]
    lag_bits: int
    blend_length: int = 0
    coeff_steps: list[tuple[int, int]] = field(default_factory=list)  # hybrid: (rotation, translation)
    base_qp: int = 0                                                  # transform mode
    dof_kinds: list[int] = field(default_factory=list)                # transform: each DOF's dof_kind (9.9.2)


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
    dof_qp_offsets: list[int] | None = None   # per DOF (7.3.2); None: all 0
    dof_defaults: list[int] | None = None     # per DOF (7.3.2); None: all 0
    layout_hash: bytes | None = None          # set: the layout is referenced, not carried
    layout_joints: tuple | None = None        # the named layout's skeleton (6.3.4 fields), if any
    offset_exponent: int | None = None        # 7.3.4; None: offset_exponent_of(skeleton, dof_steps)
    dictionary_hash: bytes | None = None      # 7.3.6: the name of the layout's dictionary, if it has one

    def coded_offset_exponent(self) -> int:
        """The offset_exponent the header codes the offsets (and offset deltas) at."""
        if self.offset_exponent is not None:
            return self.offset_exponent
        return offset_exponent_of(self.skeleton, self.dof_steps)


class DictionaryShape(NamedTuple):
    """What the writer needs of a layout's dictionary (7.3.6): its entries (len() is their
    number) and their length in frames; the decoder's GestureTable has the same two."""
    entries: object
    length: int

    @staticmethod
    def of(values) -> "DictionaryShape | None":
        """The shape of (M, L, K) dictionary values, or None without a dictionary."""
        return DictionaryShape(values, values.shape[1]) if values is not None else None


@dataclass(frozen=True)
class CodedSegment:
    kind: int
    lag: int
    index: int = 0
    levels: tuple[tuple[int, ...], ...] = ()  # hybrid, transform: quantised coefficients per DOF
    distance: int = 0                         # transform: long-term prediction distance (0: none)
    dictionary: tuple = ()                    # transform: (entry, offset) of a dictionary prediction (9.9.5)


def _build(syntax, values: dict, level: int | None) -> bytes:
    limits = level_limits(level) if level else CONSTANT_LIMITS
    return build_syntax(syntax, values, limits=limits, level_lookup=level_limits).to_bytes()


def _group_values(g: GroupLayout) -> dict:
    gv = {"group_name": g.name, "group_mode": g.mode, "lag_bits": g.lag_bits,
          "group_num_dofs": len(g.dofs)}
    contiguous = g.dofs == list(range(g.dofs[0], g.dofs[0] + len(g.dofs)))
    gv["group_dofs_contiguous"] = int(contiguous)
    if contiguous:
        gv["group_first_dof"] = g.dofs[0]
    else:
        gv["group_dofs"] = [{"group_dof": d} for d in g.dofs]
    if g.mode in (MODE_GESTURE, MODE_HYBRID):
        gv["blend_length"] = g.blend_length
    if g.mode == MODE_HYBRID:
        gv["num_coeffs"] = len(g.coeff_steps)
        gv["coeff_steps"] = [{"rotation_coeff_step": r, "translation_coeff_step": t}
                             for r, t in g.coeff_steps]
    if g.mode == MODE_TRANSFORM:
        gv["base_qp"] = g.base_qp
    return gv


def layout_values(layout: StreamLayout) -> dict:
    """The layout fields (6.3.1): skeleton, DOFs, steps, qp offsets and defaults."""
    n = len(layout.dof_names)
    offsets = layout.dof_qp_offsets or [0] * n
    defaults = layout.dof_defaults or [0] * n
    by_kind = {}
    for kind, step in zip(layout.dof_kinds, layout.dof_steps):
        by_kind.setdefault(kind, set()).add(step)
    uniform = all(len(v) == 1 for v in by_kind.values())
    rest = rest_samples_of(layout.skeleton, layout.dof_steps) if layout.skeleton is not None else [0] * n
    values = {
        "length_unit": layout.length_unit, "num_dofs": n, "dof_steps_uniform": int(uniform),
        "dofs": [{"dof_name": name, "dof_kind": k, "dof_step_mantissa": m, "dof_step_exponent": e,
                  "dof_qp_delta": q, "dof_default_delta": dv - r}
                 for name, k, (m, e), q, dv, r in zip(layout.dof_names, layout.dof_kinds, layout.dof_steps,
                                                      qp_deltas(offsets), defaults, rest)],
        # With a skeleton the DOF names and kinds are those of its channels (7.3.4) and are not coded.
        "skeleton_present": int(layout.skeleton is not None),
        "dictionary_present": int(layout.dictionary_hash is not None),
    }
    if layout.dictionary_hash is not None:
        values["dictionary_hash"] = layout.dictionary_hash
    values["dof_defaults_present"] = int(any(d["dof_default_delta"] for d in values["dofs"]))
    if uniform:
        for kind, prefix in ((0, "rotation"), (1, "translation")):
            m, e = next(iter(by_kind.get(kind, {(1, 0)})))
            values[f"{prefix}_step_mantissa"], values[f"{prefix}_step_exponent"] = m, e
    if layout.skeleton is not None:
        exponent = layout.coded_offset_exponent()
        values["offset_exponent"] = exponent
        values["num_joints"] = layout.skeleton.num_joints
        channels = [len(j.channels) for j in layout.skeleton.joints]
        values["joints"] = coded_joints([joint_values(j, exponent) for j in layout.skeleton.joints],
                                        QpChoice(offsets, [False] * n, channels))
        # the qp offsets are predicted through the joints just coded (7.3.2): code them once
        predictors = _predictors(values["joints"], n)
        for dof, delta in zip(values["dofs"], qp_deltas(offsets, predictors)):
            dof["dof_qp_delta"] = delta
    return values


def layout_payload(layout: StreamLayout) -> bytes:
    """A layout unit's payload (6.3.1): what a stream names by layout_hash."""
    return _build(LAYOUT, layout_values(layout), layout.level)


def sequence_header_payload(layout: StreamLayout) -> bytes:
    groups = [_group_values(g) for g in layout.groups]
    values = {
        "mbmc_version": MBMC_VERSION, "profile": layout.profile, "level": layout.level,
        "frame_rate_num": layout.frame_rate_num, "frame_rate_den": layout.frame_rate_den,
        "frame_count_present": int(layout.num_frames is not None),
        "layout_ref_present": int(layout.layout_hash is not None),
        "num_groups": len(groups), "groups": groups,
        **layout_values(layout),
    }
    if layout.layout_hash is not None:
        values["layout_hash"] = layout.layout_hash
        values.update(offset_delta_values(layout))
    if layout.num_frames is not None:
        values["num_frames"] = layout.num_frames
    return _build(SEQUENCE_HEADER, values, None)


FINEST_OFFSET_EXPONENT, COARSEST_OFFSET_EXPONENT = -4, -3


def offset_exponent_of(skeleton, steps) -> int:
    """offset_exponent (7.3.4): 10^-3 length_unit, or 10^-4 when a position channel's step
    is finer than 10^-3. The samples of position channels then repeat the offsets exactly,
    and the bone lengths are as fine as the root's path; 10^-3 instead of 10^-4 saves 6.6
    bits per offset coordinate (cmu_60_04_salsa: 834 header bits)."""
    channels = [c for joint in skeleton.joints for c in joint.channels]
    finest = min([e for c, (_, e) in zip(channels, steps) if c.endswith("position")], default=0)
    return FINEST_OFFSET_EXPONENT if finest < COARSEST_OFFSET_EXPONENT else COARSEST_OFFSET_EXPONENT


def joint_values(joint, exponent: int) -> dict:
    """A skeleton joint as its syntax fields (6.3.4), offsets in 10^exponent length_unit."""
    def _fixed(v: float) -> int:
        return int(round(v / 10.0 ** exponent))

    values = {"joint_name": joint.name, "joint_parent": joint.parent,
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
                         initial_index: int | None = None, initial_values: list[int] | None = None,
                         random_access: bool | None = None, transform_state: TransformState | None = None,
                         dictionary=None) -> bytes:
    """One segment_data unit. The initial sample (an index, or values; for a transform group
    the quantised levels) is present exactly at a random access point, which by default is
    the group's first unit. A transform group's ``transform_state`` carries its contexts
    from unit to unit and is replaced at a random access point."""
    rap = first_frame == 0 if random_access is None else random_access
    header = _build(SEGMENT_DATA_HEADER, {"seg_group": group_index, "first_frame": first_frame,
                                          "random_access": int(rap), "num_segments": len(segments)}, level)
    enc = RangeEncoder()
    # Models in the order and shape of mbmc.decoder.segments._Models (9.8.1)
    posture_bits, gesture_bits = CeilLog2(posture_entries), CeilLog2(gesture_entries)
    lag_ctx = new_tree_contexts(group.lag_bits)
    posture_ctx = new_tree_contexts(posture_bits)
    gesture_ctx = new_tree_contexts(gesture_bits)
    kind_ctx = Context()
    initial_model = SvlcModel()
    coeff_models = [SvlcModel() for _ in group.coeff_steps]
    if rap and group.mode == MODE_TRANSFORM:
        if transform_state is None:
            raise ParameterError("a transform unit needs the group's TransformState")
        transform_state.__init__(len(group.dofs))  # 9.9.1: fresh at a random access point
        if len(group.dof_kinds) != len(group.dofs):
            raise ParameterError("a transform group's layout needs each DOF's dof_kind (9.9.2)")
        for v, kind in zip(initial_values, group.dof_kinds):
            encode_svlc(enc, transform_state.initial[kind], int(v))
    elif rap:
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
        elif group.mode == MODE_TRANSFORM:
            assert s.kind == KIND_TRANSFORM
            write_transform_segment(enc, transform_state, s, dictionary)
        else:
            assert s.kind == KIND_HYBRID
            for row in s.levels:
                for k, q in enumerate(row):
                    encode_svlc(enc, coeff_models[k], int(q))
    return header + enc.finish()


def write_transform_segment(enc: RangeEncoder, state: TransformState, segment: CodedSegment,
                            dictionary=None) -> None:
    """9.9.3 mirrored: the long-term prediction (9.9.4) or the dictionary's (9.9.5), then the
    levels; the distance must be 0 where the decoder reads no flag (fewer than lag frames since
    the random access point), and a dictionary prediction needs ``dictionary`` (the decoder's
    GestureTable, or any object with its entries and length) with room for the lag."""
    if segment.distance and segment.dictionary:
        raise ParameterError("a transform segment predicted both from its past and from the dictionary")
    if state.available >= segment.lag:
        flag = int(segment.distance > 0)
        enc.encode_bit(state.ltp_flag[state.prev_ltp_flag], flag)
        state.prev_ltp_flag = flag
        if flag:
            encode_svlc(enc, state.ltp_distance, segment.distance - state.prev_distance)
            state.prev_distance = segment.distance
    elif segment.distance:
        raise ParameterError(f"a long-term prediction at {state.available} frames after a random access "
                             f"point, below the lag {segment.lag}")
    if not segment.distance:
        write_dictionary_prediction(enc, state, segment, dictionary)
    write_transform_levels(enc, state, segment.levels)
    state.available = AvailableAfter(state.available, segment.lag)


def write_dictionary_prediction(enc: RangeEncoder, state: TransformState, segment: CodedSegment,
                                dictionary) -> None:
    """9.9.5 mirrored: the flag where the dictionary's entries are longer than the lag, then the
    entry and the frame the prediction starts from."""
    if dictionary is None or dictionary.length <= segment.lag:
        if segment.dictionary:
            raise ParameterError(f"a dictionary prediction of lag {segment.lag} without a dictionary "
                                 f"longer than the lag")
        return
    flag = int(bool(segment.dictionary))
    enc.encode_bit(state.dict_flag[state.prev_dict_flag], flag)
    state.prev_dict_flag = flag
    if flag:
        entry, offset = segment.dictionary
        if not (0 <= entry < len(dictionary.entries) and 0 <= offset <= dictionary.length - segment.lag - 1):
            raise ParameterError(f"dictionary prediction {entry}, {offset} outside the dictionary")
        encode_bits(enc, CeilLog2(len(dictionary.entries)), entry)
        encode_bits(enc, CeilLog2(dictionary.length - segment.lag), offset)


def write_transform_levels(enc: RangeEncoder, state: TransformState, levels) -> None:
    """9.9.3 mirrored: per DOF the count of levels, then the levels, with the shared state;
    a row's last level must not be 0 (the count ends at the last non-zero level)."""
    for j, row in enumerate(levels):
        prev = state.prev_levels[j]
        encode_uvlc(enc, state.count[CountContext(prev, state.moved[j])], len(row))
        state.moved[j] = state.moved[j] or len(row) > 0
        for k, q in enumerate(row):
            l, m = LevelClass(k), MagnitudeClass(prev, k)
            if k < len(row) - 1:
                encode_svlc(enc, state.level[l][m], int(q))
            else:
                encode_nonzero_svlc(enc, state.last[l][m], int(q))
        state.prev_levels[j] = list(row)


def offset_delta_values(layout: StreamLayout) -> dict:
    """6.3.5 The differences of the clip's offsets from those of the layout it names."""
    if not layout.layout_joints or layout.skeleton is None:
        return {}
    deltas, moved = [], False
    exponent = layout.coded_offset_exponent()   # the named layout's: same steps
    for ref, joint in zip(layout.layout_joints, (joint_values(j, exponent) for j in layout.skeleton.joints)):
        names = ("offset", "end_site") if ref["end_site_present"] else ("offset",)
        delta = {f"{n}_delta_{a}": joint[f"{n}_{a}"] - ref[f"{n}_{a}"] for n in names for a in "xyz"}
        moved = moved or any(delta.values())
        deltas.append(delta)
    # the loop reads end_site_present[n] of the named layout, which this header does not carry
    return {"offset_deltas_present": int(moved), "offset_deltas": deltas,
            "end_site_present": [ref["end_site_present"] for ref in layout.layout_joints]}


def qp_deltas(offsets, predictors: list[int] | None = None) -> list[int]:
    """dof_qp_delta per DOF (7.3.2): each qp offset from its predictor's (QpPredictor, -1:
    the previous DOF's, 0 before DOF 0)."""
    predictors = predictors or [-1] * len(offsets)
    return [o - (offsets[p] if p >= 0 else (offsets[i - 1] if i else 0))
            for i, (o, p) in enumerate(zip(offsets, predictors))]


def chosen_qp_offsets(skeleton, steps, ideal, still) -> list[int]:
    """DofQpOffset per DOF as the header codes them: ``ideal``, except that a DOF in ``still``
    takes its predictor's offset, the predictors (the joints' name_base, 7.3.2) chosen for
    names, offsets and qp offsets together (coded_joints)."""
    exponent = offset_exponent_of(skeleton, steps)
    qp = QpChoice(ideal, still, [len(j.channels) for j in skeleton.joints])
    coded_joints([joint_values(j, exponent) for j in skeleton.joints], qp)
    return qp.final


def _predictors(coded: list[dict], num_dofs: int) -> list[int]:
    from ..decoder.sequence import qp_predictors
    joints = [{**j, "channel_type": [c["channel_type"] for c in j["channels"]]} for j in coded]
    return qp_predictors({"num_dofs": num_dofs, "skeleton_present": 1, "joints": joints})


def _splice(base: bytes, name: bytes) -> tuple[int, int, bytes]:
    """(splice_start, splice_delete, splice_insert) of ``name`` from ``base``: keep their
    common prefix and suffix, replace what lies between."""
    prefix = 0
    while prefix < min(len(base), len(name)) and base[prefix] == name[prefix]:
        prefix += 1
    suffix = 0
    while suffix < min(len(base), len(name)) - prefix and base[-1 - suffix] == name[-1 - suffix]:
        suffix += 1
    return prefix, len(base) - prefix - suffix, name[prefix:len(name) - suffix]


def _name_cost(text: str) -> int:
    return name_bits(spell(text))


def coded_joints(joints: list[dict], qp: QpChoice | None = None) -> list[dict]:
    """The joints' syntax (6.3.4) with the compact codings of 7.3.4: each name spliced from
    the earlier name that makes it cheapest (or its own), the parent as steps up the
    previous joint's ancestry, channels as the previous joint's. With ``qp`` the base also
    predicts the joint's qp offsets (QpPredictor, 7.3.2), and their bits count in its choice."""
    out = []
    for n, joint in enumerate(joints):
        coded = dict(joint)
        name = joint["joint_name"].encode("utf-8")
        # the base joint predicts the name, the offsets and the qp offsets: choose it for all
        best = (ue_bits(0) + _name_cost(joint["joint_name"]) + _offset_bits(joint) + _qp_bits(qp, n, None),
                {"name_base": 0})
        for k in range(n):
            start, delete, insert = _splice(joints[k]["joint_name"].encode("utf-8"), name)
            try:   # splice_insert is a name: a splice that cuts a UTF-8 character is not one
                text = insert.decode("utf-8")
            except UnicodeDecodeError:
                continue
            offsets = offsets_from_base(joint, joints[k])
            bits = (ue_bits(k + 1) + ue_bits(start) + ue_bits(delete) + _name_cost(text)
                    + ue_bits(offsets["offset_from_base"]) + _offset_bits({**joint, **offsets}) + _qp_bits(qp, n, k))
            if bits < best[0]:
                best = (bits, {"name_base": k + 1, "splice_start": start, "splice_delete": delete,
                               "splice_insert": text, **offsets})
        coded.update(best[1])
        if qp is not None:
            qp.choose(n, best[1]["name_base"] - 1 if best[1]["name_base"] else None)
        coded["joint_parent_up"] = parent_up(joints, n)
        if n > 0:
            same = joint["channels"] == joints[n - 1]["channels"]
            coded["channels_as_previous"] = int(same)
        out.append(coded)
    return out


class QpChoice:
    """The qp offsets of a skeleton's DOFs as coded_joints decides their predictors joint by
    joint (7.3.2): ``ideal`` per DOF, and a DOF in ``still`` (one that never moves, so it has
    no coefficients and its offset matters only as a predictor) takes its predictor's offset,
    so its dof_qp_delta is 0 and costs one bit. ``final`` grows by one joint's offsets with
    each choice. (On bandai_walk_normal at qp 52 still DOFs copying the previous offset took
    the header from 448 to 427 bytes; moving a moving DOF's offset by 1 to save header bits
    did not pay: 6 header bytes saved, 4 to 71 segment bytes lost.)

    The writer runs coded_joints again with the final offsets and no still DOFs: the base
    chosen here then costs the same, every other base at least as much (a still DOF predicted
    from elsewhere no longer costs 1 bit), so it makes the same choices."""

    def __init__(self, ideal, still, channels: list[int]):
        self.ideal, self.still = list(ideal), list(still)
        self.first = [0, *itertools.accumulate(channels)][:len(channels)]   # first DOF of each joint
        self.channels = channels
        self.final: list[int] = []

    def offsets(self, n: int, base: int | None) -> tuple[list[int], list[int]]:
        """Joint n's offsets and predicted values with the given base (None: its own name)."""
        out, preds = [], []
        for c in range(self.channels[n]):
            i = self.first[n] + c
            if base is not None and c < self.channels[base]:
                predicted = self.final[self.first[base] + c]
            else:
                predicted = out[-1] if out else (self.final[-1] if self.final else 0)
            out.append(predicted if self.still[i] else self.ideal[i])
            preds.append(predicted)
        return out, preds

    def choose(self, n: int, base: int | None) -> None:
        self.final += self.offsets(n, base)[0]


def _qp_bits(qp: QpChoice | None, n: int, base: int | None) -> int:
    if qp is None:
        return 0
    values, predicted = qp.offsets(n, base)
    return sum(se_bit(v - p) for v, p in zip(values, predicted))


def parent_up(joints: list[dict], n: int) -> int:
    """joint_parent_up (7.3.4): the steps from joint n - 1 up its ancestry to joint n's parent."""
    from ..decoder.sequence import ancestry
    chain = ancestry(joints, n - 1)
    parent = joints[n]["joint_parent"]
    if parent >= 0 and parent not in chain:
        raise ParameterError(f"joint {n}'s parent {parent} is not an ancestor of joint {n - 1}: "
                             "the skeleton is not in BVH (depth-first) order")
    return chain.index(parent) if parent >= 0 else len(chain)


def _offset_bits(joint: dict) -> int:
    """The se(v) bits of a joint's coded offset and end site."""
    names = ("offset", "end_site") if joint["end_site_present"] else ("offset",)
    return sum(se_bit(joint[f"{name}_{a}"]) for name in names for a in "xyz")


def offsets_from_base(joint: dict, base: dict) -> dict:
    """offset_from_base and the coded offsets (7.3.4) of a joint whose name is spliced from
    ``base``'s: the prediction (none, the base's offset, or it mirrored in x, y or z) whose
    codes cost fewest bits. On cmu_60_04_salsa the offsets drop from 3703 to about 2040 bits."""
    from ..decoder.sequence import BASE_SIGNS
    names = ("offset", "end_site") if joint["end_site_present"] and base["end_site_present"] else ("offset",)
    best = None
    for p, signs in enumerate(BASE_SIGNS):
        values = {f"{name}_{a}": joint[f"{name}_{a}"] - (s * base[f"{name}_{a}"] if signs else 0)
                  for name in names for a, s in zip("xyz", signs or (0, 0, 0))}
        bits = ue_bits(p) + sum(se_bit(v) for v in values.values())
        if best is None or bits < best[0]:
            best = (bits, {"offset_from_base": p, **values})
    return best[1]


def rest_samples_of(skeleton, steps) -> list[int]:
    """RestSample per DOF (7.3.2) of a skeleton, by the decoder's own rule."""
    from ..decoder.sequence import rest_samples
    exponent = offset_exponent_of(skeleton, steps)
    joints = [{**j, "channel_type": [c["channel_type"] for c in j["channels"]]}
              for j in (joint_values(j, exponent) for j in skeleton.joints)]
    return rest_samples({"num_dofs": len(steps), "skeleton_present": 1, "joints": joints,
                         "offset_exponent": exponent}, list(steps))
