"""The syntax structures of unit payloads (clause 6). Normative.

These definitions are the single source of the spec's syntax tables
(``tools/build_spec.py`` renders them with :func:`mbmc.syntax.dsl.render_rows`)
and of both the decoder's parser and the encoder's writer.
"""

from __future__ import annotations

from .dsl import BYTES, NAME, SE, STRING, UE, U, Field, If, Loop, Syntax
from .levels import LEVELS, SAMPLE_MAX, SAMPLE_MIN

STREAM_SIGNATURE = b"MBMC"
MBMC_VERSION = 1
# 8.1.3 A stream names a layout by the first 8 bytes (64 bits) of its SHA-256: every stream
# of a family pays for the name, and 64 bits tell apart the layouts of any library.
LAYOUT_HASH_BYTES = 8

# 6.1 unit_type values
UNIT_SEQUENCE_HEADER = 0x01
UNIT_POSTURE_TABLE = 0x02
UNIT_GESTURE_TABLE = 0x03
UNIT_TABLE_REF = 0x04
UNIT_LAYOUT = 0x05
UNIT_INDEX = 0x06
UNIT_SEGMENT_DATA = 0x10
UNIT_END_OF_STREAM = 0x1F
UNIT_NAMES = {
    UNIT_SEQUENCE_HEADER: "sequence_header",
    UNIT_POSTURE_TABLE: "posture_table",
    UNIT_GESTURE_TABLE: "gesture_table",
    UNIT_TABLE_REF: "table_ref",
    UNIT_LAYOUT: "layout",
    UNIT_INDEX: "index",
    UNIT_SEGMENT_DATA: "segment_data",
    UNIT_END_OF_STREAM: "end_of_stream",
}

# 6.3.4 channel_type values (BVH channel names)
CHANNEL_TYPES = ("Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation")


CONSTANT_LIMITS = {"SampleMin": SAMPLE_MIN, "SampleMax": SAMPLE_MAX}


def level_limits(level: int) -> dict[str, int]:
    """Names usable in syntax expressions once ``level`` is known."""
    return {**CONSTANT_LIMITS, **LEVELS[level].limits()}


def _xyz(prefix: str) -> tuple:
    return tuple(Field(f"{prefix}_{axis}", SE, (-(1 << 31), (1 << 31) - 1)) for axis in "xyz")


# 6.3 The sequence header: the stream's own fields, then the layout (inline, or
# named by hash: 6.3.1), then the groups. The decoder reads the three parts
# with SEQUENCE_HEADER_HEAD, LAYOUT and SEQUENCE_HEADER_GROUPS (8.1.3), which
# together read exactly the bits SEQUENCE_HEADER describes.
_HEAD = (
    Field("mbmc_version", U(8), (1, 1), error_class="profile"),
    Field("profile", U(8), (0, 2), error_class="profile"),
    Field("level", U(8), (1, 3), error_class="level", sets_level=True),
    Field("frame_rate_num", UE, (1, 1 << 20)),
    Field("frame_rate_den", UE, (1, 1 << 20)),
    Field("frame_count_present", U(1)),
    If("frame_count_present", (
        Field("num_frames", UE, (2, "MaxFrames"), error_class="level"),
    )),
    Field("layout_ref_present", U(1)),
    If("layout_ref_present", (
        # 8.1.3 the first LAYOUT_HASH_BYTES bytes of the layout unit's SHA-256
        Field("layout_hash", BYTES(LAYOUT_HASH_BYTES)),
    )),
)

# 6.3.1 The layout: what the samples are (skeleton, DOFs, steps). Stable for a
# skeleton family, so a stream may name it by hash instead of carrying it.
_LAYOUT = (
    Field("length_unit", STRING),
    Field("skeleton_present", U(1)),
    If("skeleton_present", (
        # 7.3.4 the offsets are in units of 10^offset_exponent length_unit
        Field("offset_exponent", SE, (-9, 3)),
        Field("num_joints", UE, (1, "MaxJoints"), error_class="level"),
        Loop("joints", "num_joints", "n", (
            # 7.3.4 a name of its own, or an earlier joint's name with one splice
            Field("name_base", UE, (0, "n")),
            If("name_base == 0", (
                Field("joint_name", NAME),
            )),
            If("name_base != 0", (
                Field("splice_start", UE, (0, 64)),
                Field("splice_delete", UE, (0, 64)),
                Field("splice_insert", NAME),
            )),
            # 7.3.4 the parent, as steps up the ancestry of the previous joint (0: that joint)
            Field("joint_parent_up", UE, (0, "n")),
            If("name_base != 0", (
                # 7.3.4 offsets predicted from the base joint's (a mirrored limb's, most often)
                Field("offset_from_base", UE, (0, 4)),
            )),
            *_xyz("offset"),
            If("n > 0", (
                Field("channels_as_previous", U(1)),
            )),
            If("n == 0 or channels_as_previous == 0", (
                Field("num_channels", U(3), (0, 6)),
                Loop("channels", "num_channels", "c", (
                    Field("channel_type", U(3), (0, 5)),
                )),
            )),
            Field("end_site_present", U(1)),
            If("end_site_present", _xyz("end_site")),
        )),
    )),
    Field("num_dofs", UE, (1, "MaxDofs"), error_class="level"),
    Field("dof_steps_uniform", U(1)),
    If("dof_steps_uniform", (
        Field("rotation_step_mantissa", UE, (1, 1 << 20)),
        Field("rotation_step_exponent", SE, (-12, 6)),
        Field("translation_step_mantissa", UE, (1, 1 << 20)),
        Field("translation_step_exponent", SE, (-12, 6)),
    )),
    Field("dof_defaults_present", U(1)),
    Loop("dofs", "num_dofs", "i", (
        If("skeleton_present == 0", (
            Field("dof_name", NAME),
        )),
        If("skeleton_present == 0", (
            Field("dof_kind", U(1)),   # with a skeleton, the kind of the DOF's channel (7.3.4)
        )),
        If("dof_steps_uniform == 0", (
            Field("dof_step_mantissa", UE, (1, 1 << 20)),
            Field("dof_step_exponent", SE, (-12, 6)),
        )),
        Field("dof_qp_delta", SE, (-64, 64)),   # from the previous DOF's qp offset (7.3.2)
        If("dof_defaults_present", (
            Field("dof_default_delta", SE, ("SampleMin - SampleMax", "SampleMax - SampleMin")),   # from RestSample (7.3.2)
        )),
    )),
    # 7.3.6 The layout's dictionary: a gesture table over every DOF of the layout, named
    # like a layout by the first bytes of its SHA-256, from which transform segments predict
    Field("dictionary_present", U(1)),
    If("dictionary_present", (
        Field("dictionary_hash", BYTES(LAYOUT_HASH_BYTES)),
    )),
)

# 6.3.5 A layout named by hash gives the skeleton of its family; a clip of
# another actor of that family moves every offset a little. The differences
# follow the layout, so the stream decodes to the clip's own skeleton.
_OFFSET_DELTAS = (
    If("layout_ref_present and skeleton_present", (
        Field("offset_deltas_present", U(1)),
        If("offset_deltas_present", (
            Loop("offset_deltas", "num_joints", "n", (
                *_xyz("offset_delta"),
                If("end_site_present[n]", _xyz("end_site_delta")),
            )),
        )),
    )),
)

_GROUPS = _OFFSET_DELTAS + (
    Field("num_groups", UE, (1, "MaxGroups"), error_class="level"),
    Loop("groups", "num_groups", "g", (
        Field("group_name", NAME),
        Field("group_mode", U(2)),   # every value 0..3 is a mode; the profile says which are allowed (7.3.3)
        Field("group_dofs_contiguous", U(1)),
        If("group_dofs_contiguous", (
            Field("group_first_dof", UE, (0, "num_dofs - 1")),
            Field("group_num_dofs", UE, (1, "num_dofs - group_first_dof")),
        )),
        If("group_dofs_contiguous == 0", (
            Field("group_num_dofs", UE, (1, "num_dofs")),
            Loop("group_dofs", "group_num_dofs", "j", (
                Field("group_dof", UE, (0, "num_dofs - 1")),
            )),
        )),
        Field("lag_bits", U(4), (0, "MaxLagBits"), error_class="level"),
        If("group_mode == 1 or group_mode == 2", (
            Field("blend_length", UE, (0, "MaxBlendLength"), error_class="level"),
        )),
        If("group_mode == 2", (
            Field("num_coeffs", U(4), (1, "MaxCoeffs"), error_class="level"),
            Loop("coeff_steps", "num_coeffs", "k", (
                Field("rotation_coeff_step", UE, (1, 1 << 20)),
                Field("translation_coeff_step", UE, (1, 1 << 20)),
            )),
        )),
        If("group_mode == 3", (
            Field("base_qp", U(7)),
        )),
    )),
)

SEQUENCE_HEADER = Syntax("sequence_header", "6.3", _HEAD + (
    If("layout_ref_present == 0", _LAYOUT),
) + _GROUPS)
SEQUENCE_HEADER_HEAD = Syntax("sequence_header", "6.3", _HEAD, byte_aligned_end=False)
SEQUENCE_HEADER_GROUPS = Syntax("sequence_header", "6.3", _GROUPS)
LAYOUT_INLINE = Syntax("layout", "6.3.1", _LAYOUT, byte_aligned_end=False)
LAYOUT = Syntax("layout_unit", "6.3.1", _LAYOUT)

_TABLE_COLUMNS = Loop("columns", "table_num_dofs", "j", (
    Field("column_min", SE, ("SampleMin", "SampleMax")),
    Field("column_bits", U(5), (0, 24)),
))

_POSTURE_TABLE_HEADER = (
    Field("table_group", UE, (0, "MaxGroups - 1")),
    Field("table_num_dofs", UE, (1, "MaxDofs")),
    Field("num_entries", UE, (1, "MaxPostureEntries"), error_class="level"),
    _TABLE_COLUMNS,
)
_POSTURE_TABLE_ENTRIES = Loop("entries", "num_entries", "m", (
    Loop("values", "table_num_dofs", "j", (
        Field("entry_value", U("column_bits[j]")),
    )),
), max_count="MaxTableSamples // table_num_dofs")

_GESTURE_TABLE_HEADER = (
    Field("table_group", UE, (0, "MaxGroups - 1")),
    Field("table_num_dofs", UE, (1, "MaxDofs")),
    Field("num_entries", UE, (1, "MaxGestureEntries"), error_class="level"),
    Field("entry_length", UE, (2, "MaxGestureLength"), error_class="level"),
    _TABLE_COLUMNS,
)
_GESTURE_TABLE_ENTRIES = Loop("entries", "num_entries", "m", (
    Loop("samples", "entry_length", "t", (
        Loop("values", "table_num_dofs", "j", (
            Field("entry_value", U("column_bits[j]")),
        )),
    )),
), max_count="MaxTableSamples // (table_num_dofs * entry_length)")

POSTURE_TABLE = Syntax("posture_table_unit", "6.4", _POSTURE_TABLE_HEADER + (_POSTURE_TABLE_ENTRIES,))
GESTURE_TABLE = Syntax("gesture_table_unit", "6.5", _GESTURE_TABLE_HEADER + (_GESTURE_TABLE_ENTRIES,))

# The decoder parses the fields before the entries with these and the entries
# themselves, the bulk of a table, with mbmc.decoder.tables.read_table_rows
# (8.3.1), which reads exactly the bits the entries loops above describe.
POSTURE_TABLE_HEADER = Syntax("posture_table_unit", "6.4", _POSTURE_TABLE_HEADER, byte_aligned_end=False)
GESTURE_TABLE_HEADER = Syntax("gesture_table_unit", "6.5", _GESTURE_TABLE_HEADER, byte_aligned_end=False)

TABLE_REF = Syntax("table_ref_unit", "6.6", (
    Field("ref_unit_type", U(8), (UNIT_POSTURE_TABLE, UNIT_GESTURE_TABLE)),
    Field("ref_hash", BYTES(32)),
))

SEGMENT_DATA_HEADER = Syntax("segment_data_header", "6.7", (
    Field("seg_group", UE, (0, "MaxGroups - 1")),
    Field("first_frame", UE, (0, "MaxFrames - 1"), error_class="level"),
    Field("random_access", U(1)),
    Field("num_segments", UE, (1, "MaxSegmentsPerUnit"), error_class="level"),
))

# 6.9 The index: the random access points after frame 0, each as its frame and the
# byte offset of its first unit, both from the previous point's (the first from
# frame 0 and from the first segment_data unit's first byte).
INDEX = Syntax("index_unit", "6.9", (
    Field("num_points", UE, (0, "MaxIndexPoints"), error_class="level"),
    Loop("points", "num_points", "i", (
        Field("point_frame_delta", UE, (1, "MaxFrames - 1")),
        Field("point_offset_delta", UE, (1, 1 << 32)),
    )),
))

END_OF_STREAM = Syntax("end_of_stream_unit", "6.8", (), byte_aligned_end=False)

ALL_SYNTAX = (SEQUENCE_HEADER, LAYOUT, POSTURE_TABLE, GESTURE_TABLE, TABLE_REF, SEGMENT_DATA_HEADER, INDEX,
              END_OF_STREAM)
