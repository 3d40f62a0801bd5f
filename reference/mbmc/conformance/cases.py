"""Every case of the conformance package: id, kind, what it exercises, recipe.

Three kinds (issue 7): ``encoder`` streams of the built-in motions,
``stress`` streams of the syntax-level generator (:mod:`.stress`), and
``invalid`` streams (:mod:`.invalid`) with the error class a conforming
decoder must report. The expected output of a case is never written here:
the package writer (:mod:`.package`) runs the reference decoder.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..encoder.prepare import ROOT_GROUP


@dataclass(frozen=True)
class Case:
    id: str
    kind: str                 # encoder | stress | invalid
    exercises: tuple[str, ...]
    recipe: dict
    error_class: str | None = None   # invalid cases: the class a decoder must report
    notes: str = field(default="")


# Smaller tables than the encoder's defaults keep the traces (one line per
# table value) and so the package small; enc_gesture_walk keeps the defaults.
SMALL_TABLES = {"max_posture_entries": 48, "max_gesture_entries": 12, "gesture_length": 16}


def _enc(case_id, exercises, motion, seconds, train_on=None, layout_from=None, turn=None, bones=None,
         dictionary_from=None, **params) -> Case:
    if case_id != "enc_gesture_walk":
        params = {**SMALL_TABLES, **params}
    recipe = {"generator": "encoder", "motion": motion, "seconds": seconds, "params": params}
    if train_on:
        recipe["train_on"] = train_on
    if layout_from:
        recipe["layout_from"] = layout_from
    if dictionary_from:
        recipe["dictionary_from"] = dictionary_from   # the layout names a dictionary of these motions
    if turn:
        recipe["turn"] = turn   # a DOF turned steadily (package._turning)
    if bones:
        recipe["bones"] = bones   # every offset scaled: another actor (package._scaled)
    return Case(case_id, "encoder", tuple(exercises), recipe)


ROOT_POSTURE = {ROOT_GROUP: "posture"}

ENCODER_CASES = [
    _enc("enc_posture_walk", ["posture mode", "hybrid root group", "profile 2", "embedded tables"],
         "walk", 4.0, mode="posture"),
    _enc("enc_profile0_wave", ["profile 0", "posture mode in every group"], "wave", 4.0,
         mode="posture", group_modes=ROOT_POSTURE),
    _enc("enc_profile1_gesture_wave", ["profile 1", "gesture mode", "posture root group"], "wave", 4.0,
         mode="gesture", group_modes=ROOT_POSTURE),
    _enc("enc_gesture_walk", ["gesture mode", "gesture fallback segments", "profile 2"], "walk", 4.0,
         mode="gesture"),
    _enc("enc_hybrid_dance", ["hybrid mode", "inverse DCT", "blend window"], "dance", 4.0, mode="hybrid"),
    _enc("enc_mixed_counting", ["mixed per-group modes", "finger groups"], "counting", 4.0,
         mode="gesture", group_modes={"torso": "hybrid", "default": "gesture"}),
    _enc("enc_tables_referenced", ["table_ref units", "tables by SHA-256", "tables trained on other motions"],
         "walk", 3.0, train_on=["wave", "dance"], mode="gesture", reference_tables=True),
    _enc("enc_tables_trained_embedded", ["tables trained on other motions, embedded"], "dance", 3.0,
         train_on=["walk", "counting"], mode="posture"),
    _enc("enc_short_2_frames", ["shortest clip (2 frames)", "single segment"], "walk", 2 / 30,
         mode="posture", group_modes=ROOT_POSTURE),
    _enc("enc_long_walk_60s", ["long clip (60 s, 1800 frames)", "many segment_data units",
                               "posture random access points every 10 s, an index"], "walk", 60.0,
         mode="posture"),
    _enc("enc_live_walk", ["open-ended (live) stream: no frame count", "segment_data every 15 frames"],
         "walk", 4.0, mode="gesture", live=True, unit_frames=15),
    _enc("enc_live_hybrid", ["live hybrid stream"], "dance", 3.0, mode="hybrid", live=True, unit_frames=10),
    _enc("enc_no_skeleton", ["skeleton_present = 0"], "wave", 3.0, mode="hybrid", include_skeleton=False),
    _enc("enc_lag_bits_2", ["lag_bits 2 (short segments)"], "walk", 3.0, mode="posture", lag_bits=2),
    _enc("enc_level_3", ["level 3 declared above the level needed"], "wave", 2.0, mode="posture", level=3),
    _enc("enc_transform_walk", ["transform mode", "per-DOF qp offsets", "random access points every 1 s",
                                "contexts across units"], "walk", 4.0, mode="transform", qp=30, rap_interval=1.0,
         file_unit_frames=40),
    _enc("enc_transform_dance_fine", ["transform mode at fine qp (large levels)", "32-frame blocks"], "dance",
         3.0, mode="transform", qp=6, rap_interval=0),
    _enc("enc_transform_coarse_counting", ["transform mode at coarse qp (mostly zero counts)", "8-frame blocks"], "counting", 3.0, mode="transform",
         qp=70, block=8),
    _enc("enc_transform_layout_ref", ["layout named by hash (layout unit in the table file)",
                                      "uniform DOF steps", "contiguous group"], "wave", 3.0,
         layout_from=["walk", "dance"], mode="transform", qp=36),
    _enc("enc_transform_layout_offsets", ["layout named by hash, the clip's bones 7% longer (offset deltas)",
                                          "end-site deltas", "exact offsets (--skeleton-rd 0)"], "wave", 2.0,
         layout_from=["walk", "dance"], bones=1.07, mode="transform", qp=44, skeleton_rd=0),
    _enc("enc_transform_live", ["live transform stream", "random access every 0.5 s"], "dance", 3.0,
         mode="transform", qp=40, live=True, unit_frames=10, rap_interval=0.5, block=16),
    _enc("enc_transform_dictionary", ["layout naming a dictionary (gesture table in the table file)",
                                      "dictionary prediction beside long-term prediction",
                                      "random access points every 1 s"], "walk", 3.0,
         layout_from=["walk", "dance"], dictionary_from=["walk", "dance"], mode="transform", qp=40,
         rap_interval=1.0),
]
# Angle wrap-around (TurnSamples, 7.3.2) in encoder streams: the root turns by 90 degrees a
# second, so Hips.Yrotation crosses 180 degrees and its values jump by a turn; the posture
# and gesture root groups move table values by whole turns (8.4.1, 8.5.4, 8.5.5).
for _mode in ("posture", "gesture"):
    ENCODER_CASES.append(_enc(f"enc_turning_walk_{_mode}", ["angle wrap-around (TurnSamples) in an encoder stream",
                                                            f"{_mode} root group"],
                              "walk", 4.0, mode=_mode, group_modes={ROOT_GROUP: _mode},
                              turn={"dof": "Hips.Yrotation", "start": 150.0, "degrees_per_second": 90.0}))


def _st(case_id, exercises, **recipe) -> Case:
    recipe.setdefault("seed", sum(map(ord, case_id)))
    return Case(case_id, "stress", tuple(exercises), {"generator": "stress", **recipe})


STRESS_CASES = [
    _st("st_empty_payloads", ["lag_bits 0 (every lag 1)", "1-entry table (0-bit index)",
                              "empty arithmetic-coded payload"],
        profile=0, level=1, num_dofs=3, num_groups=1, lag_bits=0, frames=40, posture_entries=1),
    _st("st_posture_table_max_l1", ["largest posture table at level 1 (256 entries)", "8-bit index"],
        profile=0, level=1, num_dofs=4, num_groups=1, posture_entries="max", frames=200, values="random"),
    _st("st_posture_table_max_l3", ["largest posture table at level 3 (4096 entries)", "12-bit index"],
        profile=0, level=3, num_dofs=2, num_groups=1, posture_entries="max", frames=300, lag_bits=2),
    _st("st_gesture_table_max_l1", ["largest gesture table at level 1 (64 entries x 32 samples)",
                                    "gesture_length MaxGestureLength"],
        profile=1, level=1, num_dofs=2, num_groups=1, modes=[1], gesture_entries="max",
        gesture_length="max", frames=300, lag_bits=6),
    _st("st_gesture_smallest", ["1-entry gesture table, length 2", "1-entry posture table"],
        profile=1, level=1, num_dofs=3, num_groups=1, modes=[1], gesture_entries=1, gesture_length=2,
        posture_entries=1, frames=60),
    _st("st_lag_max_l3", ["lag_bits 10 (MaxLagBits, level 3)", "lag 1024"],
        profile=0, level=3, num_dofs=2, num_groups=1, lag_bits="max", lags="max", frames=3073),
    _st("st_lag_sweep_posture", ["every lag 1..64 in posture mode", "Hermite with unequal lags"],
        profile=0, level=1, num_dofs=2, num_groups=1, lag_bits=6, lags="sweep", frames=2081),
    _st("st_lag_sweep_gesture", ["every lag 1..64 in gesture mode", "time warp of every ratio"],
        profile=1, level=1, num_dofs=2, num_groups=1, modes=[1], lag_bits=6, lags="sweep", frames=2081,
        gesture_length=32),
    _st("st_hybrid_every_size", ["every hybrid transform size N = 2..65", "coefficient counts 2..8",
                                 "MaxCoeffs at level 2"],
        profile=2, level=2, num_dofs=2, num_groups=1, modes=[2], lag_bits=6, lags="sweep", frames=2081,
        num_coeffs="max"),
    _st("st_hybrid_one_coeff", ["num_coeffs 1"],
        profile=2, level=1, num_dofs=3, num_groups=1, modes=[2], num_coeffs=1, frames=120),
    _st("st_hybrid_coeff_extremes", ["coefficients at |q x step| = 2^30", "coeff steps 1 and 2^20",
                                     "initial values at SampleMin/SampleMax", "output clipping"],
        profile=2, level=1, num_dofs=4, num_groups=2, modes=[2], coeffs="max", dof_steps="extreme",
        values="extreme", num_coeffs="max", frames=120),
    _st("st_hybrid_blend_max", ["hybrid blend_length MaxBlendLength (16)"],
        profile=2, level=1, num_dofs=3, num_groups=1, modes=[2], blend="max", lag_bits=5, frames=150),
    _st("st_hybrid_blend_0", ["hybrid blend_length 0", "zero coefficients"],
        profile=2, level=1, num_dofs=3, num_groups=1, modes=[2], blend=0, coeffs="zero", frames=60),
    _st("st_gesture_blend_max", ["gesture blend_length MaxBlendLength (32, level 2)"],
        profile=1, level=2, num_dofs=3, num_groups=1, modes=[1], blend="max", lag_bits=6, frames=200,
        fallback="never"),
    _st("st_gesture_blend_0", ["gesture blend_length 0"],
        profile=1, level=1, num_dofs=3, num_groups=1, modes=[1], blend=0, frames=80),
    _st("st_gesture_all_fallback", ["every gesture segment a posture fallback"],
        profile=1, level=1, num_dofs=3, num_groups=1, modes=[1], fallback="always", frames=80),
    _st("st_clip_posture", ["Hermite overshoot clipped at SampleMin/SampleMax", "24-bit table columns",
                            "DOF steps at their extremes (TurnSamples 0 and not 0)"],
        profile=0, level=1, num_dofs=4, num_groups=2, values="extreme", lag_bits=4, frames=200,
        dof_steps="extreme", seed=7),  # seed 7: a rotation DOF with a step of 10 degrees (exponent 1)
    _st("st_turn_degree_posture", ["DOF steps of 1 degree (exponent 0): TurnSamples 360 (7.3.2)",
                                   "posture table values moved by whole turns (8.4.1)"],
        profile=0, level=1, num_dofs=3, num_groups=1, lag_bits=3, frames=120, dof_steps="degree"),
    _st("st_clip_gesture", ["gesture blend offsets clipped at SampleMin/SampleMax"],
        profile=1, level=1, num_dofs=4, num_groups=1, modes=[1], values="extreme", blend="max", frames=200),
    _st("st_constant_tables", ["column_bits 0 (constant columns)"],
        profile=1, level=1, num_dofs=4, num_groups=2, values="constant", frames=60),
    _st("st_adapt_run_zeros", ["arithmetic coder: long runs of 0 bits (probability near its maximum)"],
        profile=0, level=2, num_dofs=1, num_groups=1, lag_bits=8, lags="min", indices="run0",
        posture_entries=16, frames=4000, units_per_group=1),
    _st("st_adapt_run_ones", ["arithmetic coder: long runs of 1 bits (probability near its minimum)"],
        profile=0, level=1, num_dofs=1, num_groups=1, lag_bits=3, lags="max", indices="runmax",
        posture_entries=16, frames=8001, units_per_group=1),
    _st("st_segments_per_unit_max", ["MaxSegmentsPerUnit segments in one unit (4096, level 1)"],
        profile=0, level=1, num_dofs=1, num_groups=1, lag_bits=0, posture_entries=2, frames=4097,
        units_per_group=1),
    _st("st_frames_max_l1", ["MaxFrames frames (65536, level 1)", "num_frames at its limit"],
        profile=0, level=1, num_dofs=1, num_groups=1, lag_bits=6, lags="max", posture_entries=1,
        frames=65536, units_per_group=1),
    _st("st_dofs_groups_max_l1", ["MaxDofs (64) and MaxGroups (8) at level 1", "every mode"],
        profile=2, level=1, num_dofs="max", num_groups="max", frames=12),
    _st("st_dofs_groups_max_l3", ["MaxDofs (512) and MaxGroups (32) at level 3"],
        profile=2, level=3, num_dofs="max", num_groups="max", frames=4, lag_bits=1,
        posture_entries=2, gesture_entries=1, gesture_length=2),
    _st("st_unknown_units", ["unknown unit types skipped (0x00, 0x05, 0x0f, 0x11, 0x1e, 0x20, 0x7f, 0xff)",
                             "empty unknown payloads"],
        profile=2, level=1, num_dofs=4, num_groups=2, frames=40,
        unknown_units=[[0x00, 0], [0x05, 3], [0x0F, 0], [0x11, 10], [0x1E, 1], [0x20, 0], [0x7F, 300],
                       [0xFF, 0], [0x05, 127]]),
    _st("st_tables_replaced", ["tables replaced mid-stream (new sizes)", "unused table for a hybrid group"],
        profile=2, level=1, num_dofs=6, num_groups=3, modes=[0, 1, 2], units_per_group=4,
        replace_tables=True, table_for_hybrid=True, frames=120),
    _st("st_tables_referenced_replaced", ["table_ref units", "referenced tables replaced mid-stream"],
        profile=1, level=1, num_dofs=4, num_groups=2, modes=[0, 1], units_per_group=3,
        replace_tables=True, reference_tables=True, frames=90),
    _st("st_many_units_interleaved", ["many segment_data units per group, interleaved across groups"],
        profile=2, level=1, num_dofs=6, num_groups=3, modes=[0, 1, 2], units_per_group=25, lag_bits=2,
        frames=160),
    _st("st_skeleton_all_channels", ["skeleton: every channel type, 0..6 channels", "end sites",
                                     "offsets at +-2^31"],
        profile=0, level=1, num_dofs=40, num_groups=3, skeleton="all_channels", frames=30),
    _st("st_header_extremes", ["frame rate 2^20 / 1 or 1 / 2^20", "DOF steps at their limits",
                               "64-byte UTF-8 strings", "open-ended stream"],
        profile=2, level=1, num_dofs=5, header="extreme", dof_steps="extreme", live=True, frames=30),
    _st("st_live_posture", ["open-ended posture stream (delayed last segment)"],
        profile=0, level=1, num_dofs=3, live=True, frames=70, units_per_group=5),
    _st("st_random_access_every_unit", ["every segment_data unit a random access point",
                                        "posture, gesture, hybrid and transform groups at later random access points",
                                        "a group ahead of another at a random access point"],
        profile=2, level=1, num_dofs=8, num_groups=4, modes=[0, 1, 2, 3], units_per_group=6, lag_bits=3,
        frames=120, random_access="every"),
    _st("st_random_access_aligned", ["random access points at frames 0, 30, 60, 90, 120 in every group",
                                     "decoding started at each (expected.joins, E.5), and inside an interval",
                                     "posture, gesture, hybrid and transform groups joined mid-stream",
                                     "an index of four groups' points (8.1.7)"],
        profile=2, level=1, num_dofs=10, num_groups=4, modes=[0, 1, 2, 3], lag_bits=3, frames=130,
        random_access="aligned", rap_every=30, index=True),
    _st("st_random_access_every_frame", ["a random access point at every frame: joins at frames 2, 3 and 4",
                                         "a random access point at frame 1 (the first after frame 0)"],
        profile=2, level=1, num_dofs=4, num_groups=2, modes=[0, 3], lag_bits=0, frames=6,
        random_access="aligned", rap_every=1),
    _st("st_random_access_past_group_skew", ["a random access point at frame 2100, past MaxGroupSkew (2048)",
                                             "joined there: groups not yet started do not count in the skew check"],
        profile=2, level=1, num_dofs=3, num_groups=2, modes=[2, 3], lag_bits=5, lags="max", frames=2200,
        random_access="aligned", rap_every=2100),
]

for _p in (0, 1, 2):
    for _l in (1, 2, 3):
        STRESS_CASES.append(_st(f"st_random_p{_p}_l{_l}", [f"random stream, profile {_p}, level {_l}"],
                                profile=_p, level=_l, seed=100 * _p + _l, values="random",
                                replace_tables=_l == 2, skeleton="random" if _l == 3 else "none"))


def _inv(mutation: str, error_class: str, exercises: str) -> Case:
    return Case(f"inv_{mutation}", "invalid", (exercises,), {"generator": "invalid", "mutation": mutation},
                error_class)


INVALID_CASES = [
    _inv("crc_payload", "crc", "a payload bit flipped (unit_crc mismatch)"),
    _inv("crc_field", "crc", "a unit_crc bit flipped"),
    _inv("crc_unknown_unit", "crc", "CRC mismatch in a unit of unknown type (CRC is checked before skipping)"),
    _inv("truncated_in_unit", "truncated", "stream ends inside a unit's payload"),
    _inv("truncated_in_unit_header", "truncated", "stream ends inside a unit header"),
    _inv("truncated_signature", "truncated", "stream shorter than the signature"),
    _inv("bad_signature", "syntax", "signature is not 'MBMC'"),
    _inv("missing_end_of_stream", "truncated", "no end_of_stream unit"),
    _inv("unit_after_end", "syntax", "a unit after end_of_stream"),
    _inv("end_of_stream_with_crc", "truncated",
         "end_of_stream followed by the 4 bytes of a CRC it does not have (6.1): a unit cut short"),
    _inv("unknown_unit_after_end", "syntax", "an unknown unit after end_of_stream"),
    _inv("first_unit_not_header", "syntax", "first unit is not a sequence_header"),
    _inv("unknown_unit_before_header", "syntax", "an unknown unit before the sequence_header"),
    _inv("second_header", "syntax", "a second sequence_header"),
    _inv("unit_size_over_level_limit", "level", "a CRC-correct unit of MaxUnitSize + 1 bytes after a level 1 header"),
    _inv("unit_size_code_too_long", "syntax", "unit_size code of 5 bytes"),
    _inv("eos_payload_not_empty", "syntax", "end_of_stream with a payload"),
    _inv("unknown_version", "profile", "mbmc_version 2"),
    _inv("unknown_profile", "profile", "profile 3"),
    _inv("unknown_level_0", "level", "level 0"),
    _inv("unknown_level_4", "level", "level 4"),
    _inv("mode_not_in_profile_0", "profile", "gesture group in a profile 0 stream"),
    _inv("mode_not_in_profile_1", "profile", "hybrid group in a profile 1 stream"),
    _inv("transform_in_profile_1", "profile", "group_mode 3 (transform) in profile 1"),
    _inv("transform_coeff_over_2_33", "range", "transform coefficient level one past 2^33 / QStep (9.9.3)"),
    _inv("transform_count_over_size", "range", "coeff_count 5 for a segment of lag 3, whose transform has 4 points (9.9.3)"),
    _inv("transform_coeff_check_after_levels", "truncated",
         "a level past 2^33 / QStep, then the payload ends inside the same DOF's levels: "
         "the 2^33 check follows the DOF's last level (9.9.3)"),
    _inv("transform_ltp_distance_over_available", "range",
         "a long-term prediction distance past the frames coded since the random access point (9.9.4)"),
    _inv("transform_ltp_distance_below_lag", "range", "a long-term prediction distance below the lag (9.9.4)"),
    _inv("transform_ltp_distance_over_max", "range",
         "a long-term prediction distance of MaxLtpDistance + 1 after more frames than that (9.9.4)"),
    _inv("transform_dictionary_entry_over", "range", "dict_entry 3 of a 3-entry dictionary (9.9.5)"),
    _inv("transform_dictionary_offset_over", "range",
         "dict_offset 3 for lag 2 in 5-frame entries: the stretch would end past the entry (9.9.5)"),
    _inv("dictionary_missing", "missing_table", "the layout names a dictionary the table file does not hold (7.3.6)"),
    _inv("dictionary_table_group", "range", "the dictionary is a gesture table of group 1, not 0 (7.3.6)"),
    _inv("dictionary_num_dofs", "range", "the dictionary has 3 DOFs, the layout 2 (7.3.6)"),
    _inv("dictionary_over_level", "level", "a dictionary of MaxGestureEntries + 1 entries at level 1 (7.3.6)"),
    _inv("uvlc_prefix_24_level", "range", "a transform level's uvlc prefix of 24 one bits (9.7), the value behind "
         "it a legal coefficient"),
    _inv("level_num_dofs", "level", "num_dofs = MaxDofs + 1"),
    _inv("level_num_groups", "level", "num_groups = MaxGroups + 1"),
    _inv("level_lag_bits", "level", "lag_bits = MaxLagBits + 1"),
    _inv("hybrid_lag_bits_over_6", "level", "hybrid group with lag_bits 7 (transform size over 65)"),
    _inv("transform_lag_bits_6", "level", "transform group with lag_bits 6 (lags over 32, the largest of B.3)"),
    _inv("level_blend_length", "level", "blend_length = MaxBlendLength + 1"),
    _inv("level_num_coeffs", "level", "num_coeffs = MaxCoeffs + 1"),
    _inv("level_num_frames", "level", "num_frames = MaxFrames + 1"),
    _inv("level_num_joints", "level", "num_joints = MaxJoints + 1"),
    _inv("skeleton_channel_mismatch", "syntax", "a skeleton with one channel for two DOFs"),
    _inv("joint_parent_forward", "range", "joint 0 with joint_parent_up = 1 (no joint precedes it)"),
    _inv("dof_in_two_groups", "range", "a DOF in two groups"),
    _inv("dof_in_no_group", "range", "a DOF in no group (a complete stream otherwise valid)"),
    _inv("group_without_dofs", "range", "group_num_dofs 0"),
    _inv("group_dof_out_of_range", "range", "group_dof = num_dofs"),
    _inv("string_too_long", "range", "a string of 65 bytes"),
    _inv("string_not_utf8", "syntax", "a string that is not UTF-8"),
    _inv("ue_prefix_too_long", "range", "ue(v) with 40 leading zeros"),
    _inv("header_truncated", "truncated", "sequence_header payload cut short (valid CRC)"),
    _inv("header_trailing_bytes", "syntax", "a byte after the sequence_header syntax"),
    _inv("header_trailing_one_bit_zero", "syntax", "trailing_one_bit is 0"),
    _inv("header_trailing_zero_bit_one", "syntax", "a trailing zero bit is 1"),
    _inv("missing_table_ref", "missing_table", "table_ref to a table the decoder is not given"),
    _inv("table_ref_wrong_type", "missing_table", "table_ref naming a posture table as a gesture table"),
    _inv("missing_layout", "missing_table", "a layout named by hash that the decoder is not given"),
    _inv("layout_ref_other_type", "missing_table",
         "a layout hash that names a posture_table unit (the layout's payload under another type)"),
    _inv("table_ref_type_out_of_range", "range", "ref_unit_type 0x10"),
    _inv("missing_posture_table", "missing_table", "posture/gesture group with no posture table"),
    _inv("missing_gesture_table", "missing_table", "gesture group with no gesture table"),
    _inv("table_trailing_bytes", "syntax", "a byte after the end of a posture table's syntax"),
    _inv("table_wrong_dof_count", "range", "a table with a DOF count other than its group's"),
    _inv("table_group_out_of_range", "range", "table_group = num_groups"),
    _inv("table_value_over_sample_max", "range", "column_min + entry_value > SampleMax"),
    _inv("level_posture_entries", "level", "num_entries = MaxPostureEntries + 1"),
    _inv("level_gesture_length", "level", "entry_length = MaxGestureLength + 1"),
    _inv("level_table_samples", "level", "a gesture table over MaxTableSamples (level 2)"),
    _inv("posture_index_out_of_range", "range", "posture_index >= num_entries"),
    _inv("initial_index_out_of_range", "range", "initial_posture_index >= num_entries"),
    _inv("gesture_index_out_of_range", "range", "gesture_index >= num_entries"),
    _inv("seg_group_out_of_range", "range", "seg_group = num_groups"),
    _inv("first_frame_discontinuity", "syntax", "first_frame does not continue the group"),
    _inv("first_unit_first_frame_nonzero", "syntax", "a group's first unit does not start at frame 0"),
    _inv("num_segments_zero", "level", "num_segments 0"),
    _inv("level_segments_per_unit", "level", "num_segments = MaxSegmentsPerUnit + 1"),
    _inv("level_first_frame", "level", "first_frame = MaxFrames"),
    _inv("segments_past_num_frames", "range", "segments past num_frames - 1"),
    _inv("frames_short_of_num_frames", "syntax", "groups end before num_frames"),
    _inv("groups_end_at_different_frames", "syntax", "groups end at different frames"),
    _inv("group_never_started", "syntax", "a group with no segment_data at end_of_stream"),
    _inv("range_decoder_initial_ff", "syntax", "arithmetic-coded payload starting FF FF FF FF"),
    _inv("range_payload_truncated", "truncated", "arithmetic decoder reads more than 4 bytes past the payload"),
    _inv("uvlc_prefix_too_long", "range", "uvlc prefix of 24 one bits"),
    _inv("coefficient_over_2_30", "range", "|coefficient x step| > 2^30"),
    _inv("initial_value_out_of_range", "range", "hybrid initial value SampleMax + 1"),
    _inv("segment_unit_empty", "truncated", "segment_data with an empty payload"),
]



def _describe(changes: dict) -> str:
    """The changes of an edge case, named as the trace names the elements (E.4):
    ``dof_`` keys are of DOF 0, ``group_`` of group 0, ``coeff_`` of its first
    coefficient step, ``joint_`` of joint 0."""
    prefixes = {"dof": "dofs[0].", "group": "groups[0].", "coeff": "groups[0].coeff_steps[0].",
                "joint": "joints[0]."}
    parts = []
    for key, value in changes.items():
        part, _, name = key.partition("_")
        where = prefixes.get(part, "")
        name = name if where else key
        if isinstance(value, list):
            if not value:
                continue   # the emptied loop of a count set to 0
            fields = sorted({k for item in value for k in item})
            for f in fields:
                parts.append(f"{where}{name}[].{f} = {', '.join(repr(item[f]) for item in value)}")
        else:
            parts.append(f"{where}{name} = {value!r}")
    return ", ".join(parts)


def _edge_cases() -> list[Case]:
    """Cases exactly at each level limit and legal bound, and just past it (see invalid.py)."""
    from ..syntax.levels import LEVELS
    from .invalid import HEADER_EDGES, LIMIT_NAMES, SKELETON_EDGES, TABLE_EDGES, UNREACHABLE_LIMITS
    # what a stream exactly at the limit breaks later
    at_class = {"MaxSegmentsPerUnit": ("range", "then its second segment runs past num_frames"),
                "MaxIndexPoints": ("truncated", "then the index payload ends before its first point")}
    out = []
    for limit in LIMIT_NAMES:
        for level, L in LEVELS.items():
            if (limit, level) in UNREACHABLE_LIMITS:
                continue
            value = getattr(L, limit)
            cls, then = at_class.get(limit, ("truncated", "then the stream ends"))
            out.append(_inv(f"limit_{limit}_l{level}_at", cls, f"{limit} = {value} exactly at level {level}, {then}"))
            out.append(_inv(f"limit_{limit}_l{level}_past", "level", f"{limit} + 1 = {value + 1} at level {level}"))
    for name, changes, cls in HEADER_EDGES + SKELETON_EDGES:
        what = _describe(changes)
        then = " (at its bound), then the stream ends" if cls == "truncated" else ""
        out.append(_inv(f"edge_{name}", cls, f"sequence_header {what}{then}"))
    for name, cls in TABLE_EDGES:
        out.append(_inv(f"edge_{name}", cls, name.replace("_", " ").replace(" 0", " = 0").replace(" 1", " = 1")))
    return out


INVALID_CASES += _edge_cases() + [
    _inv("index_num_points_over_level", "level", "an index unit of MaxIndexPoints + 1 points (6.9)"),
    _inv("index_frame_delta_zero", "range", "an index point_frame_delta of 0"),
    _inv("index_offset_delta_zero", "range", "an index point_offset_delta of 0"),
    _inv("index_into_unit", "syntax", "an index point one byte into a unit (8.1.7)"),
    _inv("index_wrong_frame", "syntax", "an index point at a random access point's unit, one frame off"),
    _inv("index_not_random_access", "syntax", "an index point at a segment_data unit that is not a random access point"),
    _inv("index_not_random_access_at_its_frame", "syntax",
         "one group: an index point at a unit that starts at the point's frame, random_access = 0"),
    _inv("index_past_end", "syntax", "an index point past the last unit"),
    _inv("index_after_segment_data", "syntax", "an index unit after the first segment_data unit"),
    _inv("index_second", "syntax", "two index units"),
    _inv("index_group_not_at_point", "syntax",
         "an index point at a random access point of one group whose other group's next unit starts at another frame"),
    _inv("table_column_overflow", "range", "column_min + 2^column_bits - 1 = SampleMax + 1, entries in range"),
    _inv("live_no_segment_data", "syntax", "a live stream: header, then end_of_stream"),
    _inv("posture_group_never_started", "syntax", "a posture group with no segment_data at end_of_stream"),
    _inv("ue_prefix_33_in_num_frames", "range", "ue(v) with exactly 33 leading zeros (num_frames)"),
    _inv("header_truncated_in_ue", "truncated", "sequence_header payload ends inside a ue(v) code"),
    _inv("first_unit_size_over_2_24", "level", "first unit header claims 2^24 + 1 bytes"),
    _inv("first_unit_size_2_24_truncated", "truncated",
         "first unit header claims 2^24 bytes (4-byte unit_size code), the stream ends"),
    _inv("bad_signature_only", "syntax", "a stream of exactly 4 bytes that are not the signature"),
    _inv("string_too_long_truncated", "range",
         "a string count of 65, then the payload ends (the count is checked before the bytes are read)"),
    _inv("overread_5", "truncated",
         "arithmetic decoder reads exactly 5 bytes past the payload (st_overread_exactly_4 without its last byte)"),
    _inv("table_ref_to_stream_table", "missing_table",
         "table_ref to a table carried by a table unit of the same stream (stream tables do not join the library)"),
    _inv("bypass_value_reaches_range", "syntax",
         "a sign bypass bit with R odd and V = R - 1: V reaches R after the subtraction (the check of 9.5)"),
    _inv("table_group_max_groups", "range", "table_group = MaxGroups (outside its legal range; not [level])"),
    _inv("seg_group_max_groups", "range", "seg_group = MaxGroups (outside its legal range; not [level])"),
    _inv("column_bits_25", "range", "column_bits = 25"),
    _inv("column_min_over_sample_max", "range", "column_min = SampleMax + 1"),
    _inv("table_file_crc", "crc", "the table file the stream needs has a unit with a wrong unit_crc"),
    *[_inv(f"offset_delta_{name}", "range", what) for name, what in (
        ("x_over", "offset_delta_x = 2^31"), ("y_under", "offset_delta_y = -2^31 - 1"),
        ("z_over", "offset_delta_z = 2^31"), ("end_site_x_under", "end_site_delta_x = -2^31 - 1"),
        ("end_site_y_over", "end_site_delta_y = 2^31"), ("end_site_z_under", "end_site_delta_z = -2^31 - 1"),
        ("sum_over", "offset_delta_y in range, but the layout's offset_y plus it is 2^31 (7.3.5)"),
        ("sum_under", "an offset_delta in range, but the layout's (negative) offset plus it is -2^31 - 1"),
        ("end_site_sum_out", "an end_site_delta in range, but the layout's end site plus it is just outside "
                             "-2^31 .. 2^31 - 1 (7.3.5)"))],
    _inv("joint_channels_past_dofs", "syntax", "a position channel more than the DOFs (7.3.4), after RestSample"),
    _inv("joint_splice_valid", "truncated", "joint 1 named Hand_R by a splice of Hand_L, channels as joint 0's; "
                                            "then the stream ends"),
    _inv("joint_splice_past_base", "range", "splice_start + splice_delete = 7 > 6 bytes of the base name"),
    _inv("joint_splice_at_base_end", "truncated", "splice_start + splice_delete = 6, the base name's length; "
                                                  "then the stream ends"),
    _inv("joint_splice_too_long", "range", "a spliced name of 65 bytes"),
    _inv("joint_splice_64_bytes", "truncated", "a spliced name of exactly 64 bytes; then the stream ends"),
    _inv("joint_splice_not_utf8", "syntax", "a splice that cuts a two-byte UTF-8 character"),
    _inv("joint_name_base_over", "range", "name_base = n + 1 (a joint naming itself)"),
    _inv("joint_splice_start_over", "range", "splice_start = 65"),
    _inv("joint_offset_from_base_over", "range", "offset_from_base = 5"),
    _inv("joint_offset_from_base_sum_over", "range", "joint 1's x offset predicted as joint 0's 2^31 - 1, plus 1"),
    _inv("joint_offset_from_base_sum_at_max", "truncated",
         "joint 1's x offset predicted as joint 0's 2^31 - 2, plus 1: 2^31 - 1, legal; then the stream ends"),
    _inv("joint_offset_from_base_mirror_at_min", "truncated",
         "joint 1's x offset mirrored from joint 0's 2^31 - 1, minus 1: -2^31, legal; then the stream ends"),
    _inv("joint_splice_delete_over", "range", "splice_delete = 65"),
    _inv("name_pieces_over", "range", "a joint_name of 65 pieces (4.10.4)"),
    _inv("name_64_pieces", "truncated", "a joint_name of 64 pieces, the most a name may have; then the stream ends"),
    _inv("name_64_bytes", "truncated", "a joint_name of 16 words Hips, exactly 64 bytes; then the stream ends"),
    _inv("name_too_long", "range", "a joint_name of 16 words Hips and a literal x: 65 bytes"),
    _inv("name_literal_and_words", "truncated", "a joint_name spelled Hips, literal Xyz, _ and L; "
                                                "then the stream ends"),
    _inv("name_utf8_across_pieces", "truncated", "a joint_name of literal pieces 0xC3 and 0xA9, one UTF-8 "
                                                 "character once joined; then the stream ends"),
    _inv("name_not_utf8", "syntax", "a joint_name of literal 0xC3 then the word Hips: not UTF-8"),
    _inv("name_literal_over", "range", "a joint_name whose literal piece has a string count of 65"),
    _inv("joint_parent_past_root", "range", "joint_parent_up = 2 for joint 2 after a root joint 1 (7.3.4)"),
    _inv("joint_parent_up_root", "truncated", "joint_parent_up = 1 one step past a root: joint 2 is a root; "
                                              "then the stream ends"),
    _inv("table_file_same_payload_other_type", "missing_table",
         "the table file holds the referenced posture table, then a gesture_table unit with the same payload: "
         "the later unit wins, so the posture table_ref finds no posture table"),
]

# Valid streams written by the hand-made builders of invalid.py.
STRESS_CASES.append(Case("st_overread_exactly_4", "stress",
                         ("trailing-zero stripping: the encoder stripped 4 zero bytes and kept a 5th",
                          "arithmetic decoder reads exactly MAX_OVERREAD = 4 bytes past the payload"),
                         {"generator": "invalid", "mutation": "overread_exactly_4"}))
STRESS_CASES.append(Case("st_hybrid_round_edge", "stress",
                         ("inverse-DCT sum of 8191 modulo 2^14: the largest remainder Round2(., 14) rounds down",),
                         {"generator": "invalid", "mutation": "hybrid_round_edge"}))

STRESS_CASES.append(Case("st_transform_round_edge", "stress",
                         ("transform inverse-DCT sum of 2^16 - 1 modulo 2^17: the largest remainder Round2(., 17) "
                          "rounds down",), {"generator": "invalid", "mutation": "transform_round_edge"}))
STRESS_CASES.append(Case("st_transform_coeff_2_33", "stress",
                         ("a transform coefficient of exactly 2^33 (level x QStep), the largest legal",),
                         {"generator": "invalid", "mutation": "transform_coeff_2_33"}))
STRESS_CASES.append(Case("st_transform_coeff_minus_2_33", "stress",
                         ("a transform coefficient of exactly -2^33 (level x QStep), the most negative legal",),
                         {"generator": "invalid", "mutation": "transform_coeff_minus_2_33"}))
STRESS_CASES.append(Case("st_transform_ltp", "stress",
                         ("long-term prediction from the random access point's initial sample, then a distance "
                          "coded as a difference from the previous one (8.8.4, 9.9.4)",),
                         {"generator": "invalid", "mutation": "transform_ltp"}))
STRESS_CASES.append(Case("st_transform_ltp_distance_max", "stress",
                         ("a long-term prediction distance of exactly MaxLtpDistance (8.8.4): the history holds "
                          "MaxLtpDistance + 1 samples",),
                         {"generator": "invalid", "mutation": "transform_ltp_distance_max"}))
for _mutation, _what in (
        ("transform_dictionary", "dictionary prediction (8.8.5, 9.9.5): a stretch of an entry from its first frame "
                                 "and from a later one, then a segment without it; the layout names the dictionary"),
        ("transform_dictionary_groups", "two transform groups, of DOF 1 and of DOF 0: each predicts from the "
                                        "dictionary's column of its own DOF (7.3.6)"),
        ("transform_dictionary_short", "dictionary entries as long as a segment's lag: no dict_flag (9.9.5); a "
                                       "dict_offset of 0 bits for a lag one frame shorter")):
    STRESS_CASES.append(Case(f"st_{_mutation}", "stress", (_what,), {"generator": "invalid", "mutation": _mutation}))
STRESS_CASES.append(Case("st_transform_qp_clipped_127", "stress",
                         ("base_qp 120 with DOF qp offsets +10 and -10: qp clipped to 127, and 110 (8.8.1)",),
                         {"generator": "invalid", "mutation": "transform_qp_clipped_127"}))

for _edge, _what in (("max", "2^31 - 1, the largest"), ("min", "-2^31, the smallest")):
    STRESS_CASES.append(Case(f"st_offset_delta_sum_{_edge}", "stress",
                             (f"a layout offset moved by its delta (7.3.5) to exactly {_what} legal value",),
                             {"generator": "invalid", "mutation": f"offset_delta_sum_{_edge}"}))

for _mutation, _what in (
        ("rest_sample_rounding", "RestSample (7.3.2) of position channels: offset / step rounded halves away "
                                 "from zero, with the offset scaled up for a fine step"),
        ("rest_sample_clipped", "RestSample far outside the sample range: DofDefault clipped to SampleMax and "
                                "SampleMin"),
        ("default_delta_to_max", "RestSample + dof_default_delta exactly SampleMax, and SampleMin - 1 (clipped)"),
        ("rest_sample_offset_exponent", "RestSample (7.3.2) with offset_exponent -1 (7.3.4): the offset scaled up "
                                        "for a fine step, divided for a coarse one"),
        ("offsets_from_base_rest", "offsets predicted from the base joint (7.3.4), each of offset_from_base 1 .. 4, "
                                   "seen through RestSample (7.3.2) of position channels"),
        ("qp_offset_from_base", "a spliced joint's DOF qp offset predicted from its base joint's (7.3.2), "
                                "seen through the initial samples of a transform group")):
    STRESS_CASES.append(Case(f"st_{_mutation}", "stress", (_what,), {"generator": "invalid", "mutation": _mutation}))

# A live stream as a receiver that joins it mid-way has it (8.1.5): the head, then the
# units from a random access point on. Decoded from its start it is invalid (a group's
# first unit is not at frame 0); started at a frame (expected.joins) it gives the frames
# of the whole stream from there on.
INVALID_CASES.append(Case("inv_joined_mid_stream", "invalid",
                          ("a live stream joined at a random access point: head, then the units from frame 50 on",
                           "decoded from its start: a group's first unit at frame 50, not 0",
                           "started at frames 51, 63 and 76 (expected.joins): the frames of the whole stream"),
                          {"generator": "joined", "point": 2,
                           "of": {"seed": 1750, "profile": 2, "level": 1, "num_dofs": 7, "num_groups": 3,
                                  "modes": [0, 2, 3], "live": True, "frames": 100, "random_access": "aligned",
                                  "rap_every": 25}},
                          "syntax"))

# Cases whose required behaviour the reference decoder does not show yet; kept
# out of the package until it is fixed (see conformance/README.md).
PENDING_CASES: list[Case] = []

ALL_CASES = ENCODER_CASES + STRESS_CASES + INVALID_CASES


def case_by_id(case_id: str) -> Case:
    for case in ALL_CASES + PENDING_CASES:
        if case.id == case_id:
            return case
    raise KeyError(case_id)
