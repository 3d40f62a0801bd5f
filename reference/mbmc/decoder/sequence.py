"""Sequence header semantics (clause 7.3). Normative."""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import BitstreamError
from ..syntax.levels import LEVELS, MODE_HYBRID, MODE_TRANSFORM, PROFILES, SAMPLE_MAX, SAMPLE_MIN, Level
from ..syntax.structures import CHANNEL_TYPES
from .conventions import Clip3, RoundDiv
from .transform import dof_qp

MAX_HYBRID_LAG_BITS = 6  # 7.3.3: a hybrid segment's transform size lag + 1 is at most 65
MAX_TRANSFORM_LAG_BITS = 5  # 7.3.3: a transform segment's lag is at most 32


@dataclass(frozen=True)
class GroupInfo:
    index: int
    name: str
    mode: int
    dofs: tuple[int, ...]
    lag_bits: int
    blend_length: int
    num_coeffs: int
    coeff_steps: tuple[tuple[int, int], ...]  # (rotation step, translation step) per coefficient
    dof_kinds: tuple[int, ...]  # dof_kind of each of the group's DOFs
    turns: tuple[int, ...]      # TurnSamples of each of the group's DOFs (7.3.2)
    qps: tuple[int, ...] = ()       # transform mode: each DOF's qp (8.8.1)
    defaults: tuple[int, ...] = ()  # transform mode: each DOF's DofDefault (7.3.2)
    dictionary: object = None       # transform mode: the layout's dictionary on the group's DOFs (7.3.6)


@dataclass(frozen=True)
class SequenceInfo:
    profile: int
    level: Level
    frame_rate_num: int
    frame_rate_den: int
    num_frames: int | None          # None: open-ended (live) stream
    length_unit: str
    dof_names: tuple[str, ...]
    dof_kinds: tuple[int, ...]      # 0 rotation (degrees), 1 translation (length_unit)
    dof_steps: tuple[tuple[int, int], ...]  # (mantissa, exponent): step = mantissa * 10^exponent
    groups: tuple[GroupInfo, ...]
    skeleton: dict | None           # the parsed skeleton syntax, when present
    header: dict                    # every parsed element, for tools

    @property
    def num_dofs(self) -> int:
        return len(self.dof_names)


def _fail(message: str, unit, element: str, error_class: str = "syntax") -> BitstreamError:
    return BitstreamError(message, error_class=error_class, byte_offset=unit.payload_offset if unit else None,
                          unit="sequence_header", element=element)


def sequence_info(h: dict, unit) -> SequenceInfo:
    # 7.3 Sequence header semantics: the constraints the syntax table cannot express
    h = layout_semantics(h, unit)
    level = LEVELS[h["level"]]
    allowed_modes = PROFILES[h["profile"]][1]
    owner = [-1] * h["num_dofs"]
    steps = dof_steps(h)
    # the per-DOF values of 7.3.2, derived once for every group
    h = {**h, "DofQpOffset": dof_qp_offsets(h), "DofDefault": dof_defaults(h, steps)}
    groups = [_group_info(g, gh, h, steps, allowed_modes, owner, unit) for g, gh in enumerate(h["groups"])]
    for i, name in enumerate(_dof_names(h)):
        if not name or "\n" in name:
            raise _fail(f"DOF {i} has an empty name or one with a line feed", unit, "dof_name")
    if -1 in owner:
        raise _fail(f"DOF {owner.index(-1)} is in no group", unit, "group_dof", "range")
    skeleton = skeleton_joints(h, unit) if h["skeleton_present"] else None
    return SequenceInfo(
        profile=h["profile"], level=level,
        frame_rate_num=h["frame_rate_num"], frame_rate_den=h["frame_rate_den"],
        num_frames=h["num_frames"] if h["frame_count_present"] else None,
        length_unit=h["length_unit"],
        dof_names=tuple(_dof_names(h)), dof_kinds=tuple(h["dof_kind"]),
        dof_steps=tuple(steps),
        groups=tuple(groups), skeleton=skeleton, header=h)


def layout_semantics(h: dict, unit) -> dict:
    # 7.3.2 What the layout implies: the joints' names, parents, channels and offsets, and
    # with a skeleton each DOF's kind (7.3.4); without dof_defaults_present, deltas of 0
    if h["skeleton_present"]:
        h = {**h, "joints": named_joints(h["joints"], unit)}
        h = {**h, "dof_kind": skeleton_dof_kinds(h, unit)}
    if not h["dof_defaults_present"]:
        h = {**h, "dof_default_delta": [0] * h["num_dofs"]}
    return h


def turn_samples(kind: int, mantissa: int, exponent: int) -> int:
    # 7.3.2 TurnSamples: the samples in 360 degrees of a rotation DOF whose step divides
    # a turn exactly (360 x 10^-exponent / mantissa); 0 for every other DOF (no wrapping)
    if kind != 0 or exponent > 0:
        return 0
    degrees = 360 * 10 ** (-exponent)
    if degrees % mantissa != 0:
        return 0
    return degrees // mantissa


def dof_steps(h: dict) -> list[tuple[int, int]]:
    # 7.3.2 Each DOF's step (mantissa, exponent): its own, or its kind's when the steps are uniform
    if not h["dof_steps_uniform"]:
        return list(zip(h["dof_step_mantissa"], h["dof_step_exponent"]))
    by_kind = ((h["rotation_step_mantissa"], h["rotation_step_exponent"]),
               (h["translation_step_mantissa"], h["translation_step_exponent"]))
    return [by_kind[kind] for kind in h["dof_kind"]]


def qp_predictors(h: dict) -> list[int]:
    # 7.3.2 QpPredictor[i]: DOF i that is channel c of a joint spliced from a base joint
    # (name_base != 0) with more than c channels is predicted by the base's channel c;
    # every other DOF by the previous DOF (-1). Mirrored limbs share their qp offsets.
    predictors = [-1] * h["num_dofs"]
    if not h["skeleton_present"]:
        return predictors
    first, i = [], 0
    for joint in h["joints"]:
        first.append(i)
        i += len(joint["channel_type"])
    for n, joint in enumerate(h["joints"]):
        if joint["name_base"]:
            base = joint["name_base"] - 1
            for c in range(min(len(joint["channel_type"]), len(h["joints"][base]["channel_type"]))):
                predictors[first[n] + c] = first[base] + c
    return predictors


def dof_qp_offsets(h: dict) -> list[int]:
    # 7.3.2 DofQpOffset[i] = its predictor + dof_qp_delta[i]: DofQpOffset[QpPredictor[i]], or
    # the previous DOF's (0 before DOF 0); a joint's three rotations mostly share an offset
    offsets = []
    for delta, p in zip(h["dof_qp_delta"], qp_predictors(h)):
        predicted = offsets[p] if p >= 0 else (offsets[-1] if offsets else 0)
        offsets.append(predicted + delta)
    return offsets


def rest_samples(h: dict, steps) -> list[int]:
    # 7.3.2 RestSample[i]: for DOF i that is the Xposition, Yposition or Zposition channel
    # of a joint, that joint's offset along the axis in the DOF's steps, rounded to nearest
    # (offsets are in 10^offset_exponent length_unit, a step is mantissa x 10^exponent); 0 otherwise
    rest = [0] * h["num_dofs"]
    if not h["skeleton_present"]:
        return rest
    i, e_offset = 0, h["offset_exponent"]
    for joint in h["joints"]:
        for channel in joint["channel_type"]:
            if channel < 3:   # the position channels (6.3.4); their count is num_dofs (7.3.4)
                mantissa, exponent = steps[i]
                offset = joint["offset_" + "xyz"[channel]]
                rest[i] = RoundDiv(offset * 10 ** max(0, e_offset - exponent),
                                   mantissa * 10 ** max(0, exponent - e_offset))
            i += 1
    return rest


def dof_defaults(h: dict, steps) -> list[int]:
    # 7.3.2 DofDefault[i] = Clip3(SampleMin, SampleMax, RestSample[i] + dof_default_delta[i])
    rest = rest_samples(h, steps)
    return [Clip3(SAMPLE_MIN, SAMPLE_MAX, r + d) for r, d in zip(rest, h["dof_default_delta"])]


def group_dofs(gh: dict) -> list[int]:
    # 7.3.3 A group's DOFs: a contiguous run from group_first_dof, or listed one by one
    if gh["group_dofs_contiguous"]:
        return list(range(gh["group_first_dof"], gh["group_first_dof"] + gh["group_num_dofs"]))
    return list(gh["group_dof"])


def _group_info(g: int, gh: dict, h: dict, steps, allowed_modes, owner: list[int], unit) -> GroupInfo:
    # 7.3.3 One group: its mode is allowed by the profile, a hybrid group's lag_bits is at
    # most 6 and a transform group's at most 5, and no DOF is in two groups (owner[d]
    # records the group of DOF d)
    mode = gh["group_mode"]
    if mode not in allowed_modes:
        raise _fail(f"group {g} uses mode {mode}, not allowed in profile {h['profile']}",
                    unit, "group_mode", "profile")
    for limit, m, name in ((MAX_HYBRID_LAG_BITS, MODE_HYBRID, "hybrid"),
                           (MAX_TRANSFORM_LAG_BITS, MODE_TRANSFORM, "transform")):
        if mode == m and gh["lag_bits"] > limit:
            raise _fail(f"{name} group {g} has lag_bits {gh['lag_bits']} > {limit}", unit, "lag_bits", "level")
    dofs = group_dofs(gh)
    for d in dofs:
        if owner[d] != -1:
            raise _fail(f"DOF {d} is in groups {owner[d]} and {g}", unit, "group_dof", "range")
        owner[d] = g
    coeff_steps = tuple((c["rotation_coeff_step"], c["translation_coeff_step"]) for c in gh.get("coeff_steps", []))
    qps = tuple(dof_qp(gh["base_qp"], h["DofQpOffset"][d]) for d in dofs) if mode == MODE_TRANSFORM else ()
    return GroupInfo(g, gh["group_name"], mode, tuple(dofs),
                     gh["lag_bits"], gh.get("blend_length", 0), gh.get("num_coeffs", 0), coeff_steps,
                     tuple(h["dof_kind"][d] for d in dofs),
                     tuple(turn_samples(h["dof_kind"][d], *steps[d]) for d in dofs),
                     qps, tuple(h["DofDefault"][d] for d in dofs))


def _dof_names(h: dict) -> list[str]:
    # 7.3.4 With a skeleton, DOF i is named joint_name.channel of the i-th channel in joint order
    if not h["skeleton_present"]:
        return h["dof_name"]
    return [f"{joint['joint_name']}.{CHANNEL_TYPES[c]}" for joint in h["joints"] for c in joint["channel_type"]]


def skeleton_dof_kinds(h: dict, unit) -> list[int]:
    # 7.3.4 With a skeleton, the channels in joint order are the DOFs in order, and each
    # DOF's dof_kind is its channel's (Table 5): the channel count must be num_dofs
    kinds = [0 if CHANNEL_TYPES[c].endswith("rotation") else 1
             for joint in h["joints"] for c in joint["channel_type"]]
    if len(kinds) != h["num_dofs"]:
        raise _fail(f"the skeleton has {len(kinds)} channels for {h['num_dofs']} DOFs", unit, "num_dofs")
    return kinds


OFFSET_MIN, OFFSET_MAX = -(1 << 31), (1 << 31) - 1   # 6.3.4: the legal range of offset_x


def skeleton_joints(h: dict, unit) -> list[dict]:
    # 7.3.5 The skeleton: the layout's joints, each offset and end site moved by its delta
    # when offset_deltas_present is 1; a moved value outside the range of offset_x is an error
    if not h.get("offset_deltas_present"):
        return h["joints"]
    joints = []
    for n, (joint, delta) in enumerate(zip(h["joints"], h["offset_deltas"])):
        moved = dict(joint)
        for name in ("offset", "end_site") if joint["end_site_present"] else ("offset",):
            for axis in "xyz":
                value = joint[f"{name}_{axis}"] + delta[f"{name}_delta_{axis}"]
                if not OFFSET_MIN <= value <= OFFSET_MAX:
                    raise _fail(f"joint {n}: {name}_{axis} plus its delta is {value}, outside "
                                f"{OFFSET_MIN}..{OFFSET_MAX}", unit, f"{name}_delta_{axis}", "range")
                moved[f"{name}_{axis}"] = value
        joints.append(moved)
    return joints


MAX_NAME_BYTES = 64   # 4.10.4: the longest string
# 7.3.4 OffsetFromBase: the sign of each axis of the base joint's offset that predicts
# a joint's (none, the same, x mirrored, y mirrored, z mirrored)
BASE_SIGNS = (None, (1, 1, 1), (-1, 1, 1), (1, -1, 1), (1, 1, -1))


def named_joints(joints: list[dict], unit) -> list[dict]:
    # 7.3.4 Each joint's name: its own joint_name, or the name of joint name_base - 1 with
    # splice_delete bytes at splice_start replaced by splice_insert; its channels: its
    # own, or the previous joint's when channels_as_previous is 1; and its offsets, predicted
    # from the base joint's when offset_from_base is not 0
    out = []
    for n, joint in enumerate(joints):
        named = dict(joint)
        if joint["name_base"]:
            base = out[joint["name_base"] - 1]["joint_name"].encode("utf-8")
            start, delete = joint["splice_start"], joint["splice_delete"]
            if start + delete > len(base):
                raise _fail(f"joint {n}: splice_start + splice_delete = {start + delete} exceeds the "
                            f"{len(base)} bytes of its base name", unit, "splice_delete", "range")
            name = base[:start] + joint["splice_insert"].encode("utf-8") + base[start + delete:]
            if len(name) > MAX_NAME_BYTES:
                raise _fail(f"joint {n}: the spliced name has {len(name)} bytes, more than {MAX_NAME_BYTES}",
                            unit, "splice_insert", "range")
            try:
                named["joint_name"] = name.decode("utf-8")
            except UnicodeDecodeError:
                raise _fail(f"joint {n}: the spliced name is not valid UTF-8", unit, "splice_insert") from None
        named["joint_parent"] = joint_parent(out, n, joint["joint_parent_up"], unit)
        if joint.get("channels_as_previous"):   # present from joint 1 on (6.3.4)
            named["channel_type"] = list(out[n - 1]["channel_type"])
        if joint.get("offset_from_base"):        # present when name_base != 0 (6.3.4)
            predict_offsets(named, out[joint["name_base"] - 1], n, unit)
        out.append(named)
    return out


def joint_parent(out: list[dict], n: int, up: int, unit) -> int:
    # 7.3.4 JointParent[n]: the joint joint_parent_up steps up the chain from joint n - 1
    # through its ancestors (0: joint n - 1 itself); one step past the chain's root, -1 (no
    # parent). In BVH order a joint's parent is the previous joint, or after an end site one
    # of its ancestors, so the value is mostly 0 or small.
    chain = ancestry(out, n - 1)
    if up > len(chain):
        raise _fail(f"joint {n}: joint_parent_up = {up} goes past the root of joint {n - 1}'s chain "
                    f"({len(chain)} ancestors with itself)", unit, "joint_parent_up", "range")
    return chain[up] if up < len(chain) else -1


def ancestry(joints: list[dict], j: int) -> list[int]:
    # 7.3.4 The chain of joint j: j, its parent, that joint's parent, ... (empty for j = -1)
    chain = []
    while j >= 0:
        chain.append(j)
        j = joints[j]["joint_parent"]
    return chain


def predict_offsets(joint: dict, base: dict, n: int, unit) -> None:
    # 7.3.4 A predicted joint's offset: the coded values plus the base joint's, each axis
    # signed by BASE_SIGNS[offset_from_base]; its end site likewise from the base's end
    # site, when both have one. A sum outside the range of offset_x is an error.
    signs = BASE_SIGNS[joint["offset_from_base"]]
    names = ("offset", "end_site") if joint["end_site_present"] and base["end_site_present"] else ("offset",)
    for name in names:
        for axis, sign in zip("xyz", signs):
            value = joint[f"{name}_{axis}"] + sign * base[f"{name}_{axis}"]
            if not OFFSET_MIN <= value <= OFFSET_MAX:
                raise _fail(f"joint {n}: {name}_{axis} plus its prediction is {value}, outside "
                            f"{OFFSET_MIN}..{OFFSET_MAX}", unit, f"{name}_{axis}", "range")
            joint[f"{name}_{axis}"] = value
