"""Transform mode (spec 8.8, 9.9), random access points (8.1.5) and layouts by hash (8.1.3).

Evidence from outside the decoder: values derived by hand from the spec's
equations, the encoder's own closed-loop reconstruction (computed with numpy
integer arithmetic, not by the decoder), and a decoder started at a random
access point against one started at frame 0.
"""

from __future__ import annotations

import numpy as np
import pytest

from mbmc.decoder.decoder import StreamDecoder, TableLibrary, decode_stream
from mbmc.decoder.tables import GestureTable
from mbmc.decoder.transform import (CountClass, CountContext, LevelClass, QStep, TransformSize, dictionary_prediction,
                                    ltp_prediction, segment_prediction, transform_dof, transform_segment)
from mbmc.syntax.levels import SAMPLE_MAX
from mbmc.encoder.encode import encode
from mbmc.encoder.layout_file import family_layout, layout_file_bytes, read_layout
from mbmc.encoder.params import EncoderParams
from mbmc.encoder.prepare import prepare
from mbmc.errors import BitstreamError
from mbmc.metrics import joint_errors_cm
from mbmc.motion.builtin import builtin_motion
from mbmc.syntax.steps import step_value
from mbmc.syntax.units import split_units


def test_qstep_doubles_every_8_qp_hand_values():
    # (8 + qp mod 8) * 2^(qp div 8), eq. qstep: 8 = one sample
    assert [QStep(q) for q in (0, 1, 7, 8, 13, 16, 127)] == [8, 9, 15, 16, 26, 32, 15 << 15]


def test_transform_size_and_context_classes_follow_the_listed_values():
    assert [TransformSize(r) for r in (1, 4, 5, 8, 9, 16, 17, 32)] == [4, 4, 8, 8, 16, 16, 32, 32]
    # 9.9.1: 0; 1; 2..3; 4..7; above
    assert [CountClass(c) for c in (0, 1, 2, 3, 4, 7, 8, 32)] == [0, 1, 2, 2, 3, 3, 4, 4]
    # 9.9.1 count[c]: 5 with no previous segment; 6 when still since the random access point
    # (every segment had count 0: the previous one too); else the previous count's class
    assert [CountContext(None, False), CountContext(None, True), CountContext([], False), CountContext([], True),
            CountContext([3], True), CountContext([1, 0, 2], True)] == [5, 5, 6, 0, 1, 2]
    # 9.9.1: k for k < 4, then 4..5 -> 4, 6..7 -> 5, 8..11 -> 6, 12..15 -> 7, 16..23 -> 8, 24..31 -> 9
    expected = [0, 1, 2, 3, 4, 4, 5, 5, 6, 6, 6, 6, 7, 7, 7, 7] + [8] * 8 + [9] * 8
    assert [LevelClass(k) for k in range(32)] == expected


def test_first_basis_function_hand_derived():
    # N = 4, DST-VII (B.3): 2^14 sqrt(4/9) sin(pi (i + 1) / 9) = 3735.8, 7021.4, 9459.0, 10756.7
    # -> 3736, 7021, 9459, 10757. Level 3 at qp 0: c = 24 (2^-3 samples); 24 x those / 2^17 =
    # 0.68, 1.29, 1.73, 1.97, Round2 -> 1, 1, 2, 2: the block leaves p gently, as a
    # residual predicted from p does.
    assert transform_dof(100, (24,), 3, [0] * 3) == [101, 101, 102]
    # -0.68, -1.29, -1.73, -1.97 -> -1, -1, -2, -2
    assert transform_dof(100, (-24,), 4, [0] * 4) == [99, 99, 98, 98]
    # k = 1: 2^14 sqrt(4/9) sin(3 pi (i + 1) / 9) = 9459.0, 9459.0, 0, -9459.0; 16 x 9459 / 2^17
    # = 1.15 -> 1, and exactly p where the basis is 0
    assert transform_dof(100, (0, 16), 4, [0] * 4) == [101, 101, 100, 99]


def test_long_term_prediction_hand_derived():
    # 8.8.4: frames a .. f of one DOF are 10, 20, 40, 70, 75 (f = 4, last sample 75). With T = 3
    # and lag 2 the segment follows the motion from frame f - 3 = 1 (20) to frames 2 and 3 (40,
    # 70): +20, +50 from the last sample, 95 and 125; a level adds its basis on top (the case
    # above: +1, +1).
    history = [[10], [20], [40], [70], [75]]
    assert ltp_prediction(history, 3, 2, 1) == [[20, 50]]
    def segment(coeffs, distance):
        return transform_segment([75], coeffs, 2, segment_prediction(history, None, (distance,) if distance else (),
                                                                     2, 1))
    assert segment(((),), 3) == [[95], [125]]
    assert segment(((24,),), 3) == [[96], [126]]
    # T = 2, lag 2: from frame 2 (40) to frames 3 and 4 (70, 75): +30, +35
    assert segment(((),), 2) == [[105], [110]]
    # T = 0 is no prediction: the last sample held
    assert segment(((),), 0) == [[75], [75]]
    # the sum is clipped to the sample range as every sample is (8.8.3)
    assert transform_dof(SAMPLE_MAX - 1, (), 2, [5, -3]) == [SAMPLE_MAX, SAMPLE_MAX - 4]


def test_dictionary_prediction_hand_derived():
    # 8.8.5: entry 1 of a dictionary of two 5-frame entries holds, for one DOF, 0, 4, 10, 30, 31.
    # From offset 1 with lag 3 the segment follows the motion from the entry's frame 1 (4) to
    # frames 2, 3 and 4 (10, 30, 31): +6, +26, +27 from the last sample 100.
    dictionary = GestureTable([[[0]] * 5, [[0], [4], [10], [30], [31]]], 5)
    assert dictionary_prediction(dictionary, 1, 1, 3, 1) == [[6, 26, 27]]
    pred = segment_prediction([[100]], dictionary, (1, 1), 3, 1)
    assert transform_segment([100], ((),), 3, pred) == [[106], [126], [127]]
    # from offset 0 with lag 4 (the longest lag an entry of 5 frames serves): +4, +10, +30, +31
    assert segment_prediction([[100]], dictionary, (1, 0), 4, 1) == [[4, 10, 30, 31]]
    # two DOFs: each follows its own column
    two = GestureTable([[[0, 100], [1, 90], [3, 95]]], 3)
    assert dictionary_prediction(two, 0, 0, 2, 2) == [[1, 3], [-10, -5]]


@pytest.mark.parametrize("name", ["walk", "dance"])
def test_decoder_equals_the_encoders_closed_loop(name):
    result = encode(builtin_motion(name), EncoderParams(mode="transform", qp=36, rap_interval=1.0))
    assert result.encoder_reconstruction is not None
    assert np.array_equal(result.encoder_reconstruction, result.reconstruction)


def _joint_rms(result, motion):
    values = result.reconstruction * np.array([step_value(s) for s in result.prepared.steps])
    ref = prepare(motion).motion  # 30 Hz built-in motion: the same instants
    return joint_errors_cm(ref.skeleton, ref.values, values)[0]


def test_qp_moves_rate_and_error_monotonically():
    motion = builtin_motion("walk")
    points = []
    for qp in (16, 28, 40, 52, 64):
        r = encode(motion, EncoderParams(mode="transform", qp=qp, rap_interval=0))
        points.append((len(r.stream), _joint_rms(r, motion)))
    sizes, errors = zip(*points)
    assert all(a > b for a, b in zip(sizes, sizes[1:])), sizes
    assert all(a < b for a, b in zip(errors, errors[1:])), errors


def _rap_offsets(stream: bytes) -> list[tuple[int, int]]:
    """(first_frame, byte offset) of every random-access segment_data unit after frame 0."""
    from mbmc.syntax import dsl
    from mbmc.syntax.bits import BitReader
    from mbmc.syntax.structures import SEGMENT_DATA_HEADER, UNIT_SEGMENT_DATA, level_limits
    out = []
    for u in split_units(stream):
        if u.unit_type == UNIT_SEGMENT_DATA:
            h = dsl.parse(SEGMENT_DATA_HEADER, BitReader(u.payload), limits=level_limits(3))
            if h["random_access"] and h["first_frame"] > 0:
                out.append((h["first_frame"], u.offset))
    return out


def test_decoding_from_a_random_access_point_equals_the_full_decode():
    result = encode(builtin_motion("dance"), EncoderParams(mode="transform", qp=30, rap_interval=1.0))
    full = decode_stream(result.stream).samples()
    points = _rap_offsets(result.stream)
    assert len(points) >= 3
    header_end = next(u for u in split_units(result.stream) if u.unit_type == 0x10).offset
    for frame, offset in points:
        decoder = StreamDecoder(join=True)
        frames = decoder.feed(result.stream[:header_end] + result.stream[offset:])
        frames.extend(decoder.finish())
        assert np.array_equal(np.array(frames), full[frame + 1:]), frame


def test_a_stream_cut_at_a_random_access_point_is_refused_without_join():
    result = encode(builtin_motion("walk"), EncoderParams(mode="transform", qp=30, rap_interval=1.0))
    frame, offset = _rap_offsets(result.stream)[0]
    header_end = next(u for u in split_units(result.stream) if u.unit_type == 0x10).offset
    with pytest.raises(BitstreamError) as info:
        decode_stream(result.stream[:header_end] + result.stream[offset:])
    assert info.value.error_class == "syntax"


def test_layout_by_reference_shrinks_the_header_and_needs_its_file(tmp_path):
    walk, dance = builtin_motion("walk"), builtin_motion("dance")
    path = tmp_path / "layout.mbmc"
    path.write_bytes(layout_file_bytes(family_layout([prepare(dance)])))
    inline = encode(walk, EncoderParams(mode="transform", qp=30))
    params = EncoderParams(mode="transform", qp=30, layout=read_layout([path]))
    named = encode(walk, params)
    assert named.unit_bytes["headers"] < inline.unit_bytes["headers"] // 4
    with pytest.raises(BitstreamError) as info:
        decode_stream(named.stream)
    assert info.value.error_class == "missing_table"
    from mbmc.decoder.decoder import load_table_library
    decoded = decode_stream(named.stream, library=load_table_library([path])).samples()
    assert np.array_equal(decoded, named.reconstruction)
    # The layout file is itself a valid stream prefix: header and layout unit
    assert [u.unit_type for u in split_units(path.read_bytes())] == [0x01, 0x05]


def test_a_named_layout_decodes_to_the_clips_own_bones(tmp_path):
    # 7.3.5: another actor of the family (every offset 7% longer) codes offset deltas, and
    # the decoded skeleton is the input's, to the 10^-4 units the header carries
    from dataclasses import replace
    from mbmc.decoder.decoder import load_table_library
    from mbmc.io.decoded import skeleton_of
    path = tmp_path / "layout.mbmc"
    path.write_bytes(layout_file_bytes(family_layout([prepare(builtin_motion("dance"))])))
    walk = builtin_motion("walk")
    joints = [replace(j, offset=tuple(round(1.07 * v, 4) for v in j.offset),
                      end_site=None if j.end_site is None else tuple(round(1.07 * v, 4) for v in j.end_site))
              for j in walk.skeleton.joints]
    walk.skeleton = type(walk.skeleton)(joints)
    named = encode(walk, EncoderParams(mode="transform", qp=30, layout=read_layout([path])))
    seq = decode_stream(named.stream, library=load_table_library([path])).seq
    assert seq.header["offset_deltas_present"] == 1
    decoded = skeleton_of(seq)
    for mine, theirs in zip(joints, decoded.joints):
        assert np.allclose(mine.offset, theirs.offset, atol=5e-5)
        assert (mine.end_site is None) == (theirs.end_site is None)
        if mine.end_site is not None:
            assert np.allclose(mine.end_site, theirs.end_site, atol=5e-5)
    # the clip of the layout's own actor codes no deltas
    same = encode(builtin_motion("walk"), EncoderParams(mode="transform", qp=30, layout=read_layout([path])))
    assert decode_stream(same.stream, library=load_table_library([path])).seq.header["offset_deltas_present"] == 0


def test_a_layout_of_another_skeleton_is_refused(tmp_path):
    from mbmc.errors import ParameterError
    path = tmp_path / "layout.mbmc"
    motion = builtin_motion("walk")
    prepared = prepare(motion)
    layout = family_layout([prepared])
    import copy
    layout.skeleton = copy.deepcopy(layout.skeleton)
    layout.skeleton.joints[-1].name = "another_joint"   # DOF names follow the skeleton (7.3.4)
    path.write_bytes(layout_file_bytes(layout))
    with pytest.raises(ParameterError):
        encode(motion, EncoderParams(mode="transform", layout=read_layout([path])))


def test_seeking_decodes_one_interval_and_matches_the_full_decode():
    from mbmc.seek import access_points, decode_from
    result = encode(builtin_motion("walk"), EncoderParams(mode="transform", qp=30, rap_interval=1.0))
    full = decode_stream(result.stream).samples()
    points = access_points(result.stream)
    assert [p.frame for p in points][:3] == [0, 30, 60]    # 1 s at 30 Hz
    for start in (0, 1, 29, 30, 31, 45, 100):
        first, frames = decode_from(result.stream, start, end_frame=start + 10)
        assert np.array_equal(np.array(frames), full[start:start + 10]), start


def test_rdoq_levels_hand_derived():
    # mu = 0.12: a coefficient of 0.55 steps costs 0.45^2 + 0.12 * 2 = 0.4425 as level 1 and
    # 0.55^2 = 0.3025 dropped, so RDOQ drops it where rounding keeps it; 3.0 stays 3
    # (0 + 0.12 * (2 + 2 log2 3) against 9); 2.6 becomes 3 (0.16 + 0.62 < 0.36 + 0.48), and a
    # count of 1 is cheaper than 2 for [3.0, 0.55] (dropping 0.55 costs 0.3025 vs 0.4425 + count)
    from mbmc.encoder.rdoq import rd_levels
    x = np.array([[3.0, -2.6, 0.55], [0.55, 0.0, 0.0]])
    assert rd_levels(x, 0.12).tolist() == [[3, -3, 0], [0, 0, 0]]
    assert rd_levels(x, 0.0).tolist() == [[3, -3, 1], [1, 0, 0]]   # mu 0: plain rounding


def test_rest_sample_and_default_hand_derived():
    # 7.3.2: offset 12350 x 10^-4 cm in steps of 10^-2 cm is 123.5 steps -> 124 (halves away
    # from zero); -12350 x 10^-4 cm in steps of 3 x 10^-6 cm is -411666.7 -> -411667; with
    # dof_default_delta 5 and -5 the defaults are 129 and -411672
    from mbmc.decoder.sequence import dof_defaults, rest_samples
    h = {"num_dofs": 3, "skeleton_present": 1, "dof_default_delta": [5, -5, 7], "offset_exponent": -4,
         "joints": [{"channel_type": [0, 1, 5], "offset_x": 12350, "offset_y": -12350, "offset_z": 99}]}
    steps = [(1, -2), (3, -6), (1, -2)]
    assert rest_samples(h, steps) == [124, -411667, 0]          # a rotation's rest sample is 0
    assert dof_defaults(h, steps) == [129, -411672, 7]
    h["dof_default_delta"] = [(1 << 23) - 1, 0, 0]                 # clipped to SampleMax = 2^23 - 1
    assert dof_defaults(h, steps)[0] == (1 << 23) - 1
    # offset_exponent -1 (7.3.4): 1235 x 10^-1 cm = 123.5 cm is 123500 steps of 10^-3 cm, and
    # -123.5 cm in steps of 7 cm is -17.64 -> -18 (the conformance case st_rest_sample_offset_exponent)
    h = {"num_dofs": 2, "skeleton_present": 1, "offset_exponent": -1,
         "joints": [{"channel_type": [0, 1], "offset_x": 1235, "offset_y": -1235, "offset_z": 0}]}
    assert rest_samples(h, [(1, -3), (7, 0)]) == [123500, -18]


def test_inline_defaults_are_rest_samples_plus_their_deltas():
    # each default is RestSample plus its dof_default_delta (7.3.2); a position channel's
    # RestSample is its joint's offset over the step (float arithmetic here)
    walk = builtin_motion("walk")
    result = encode(walk, EncoderParams(mode="transform", qp=40))
    seq = decode_stream(result.stream).seq
    deltas = seq.header["dof_default_delta"]
    i = 0
    for joint in walk.skeleton.joints:
        for channel in joint.channels:
            rest = 0
            if channel.endswith("position"):
                rest = round(joint.offset["XYZ".index(channel[0])] / step_value(seq.dof_steps[i]))
            assert seq.groups[0].defaults[i] == rest + deltas[i], (joint.name, channel)
            i += 1


def test_se_bits_and_rap_defaults_hand_derived():
    # se(v) codes 0, 1, -1, 2, 4, 1000 in 1, 3, 3, 5, 7, 21 bits (codeNum 0, 1, 2, 3, 7, 1999)
    from mbmc.encoder.dof_weights import rap_defaults, se_bits
    assert list(se_bits([0, 1, -1, 2, 4, 1000])) == [1, 3, 3, 5, 7, 21]
    # step 1 sample (qstep8 = 8), rest 0, poses 1000, 1004, 996: default 0 costs 1 + 3 x 21 = 64
    # bits; 1000 costs 21 + 1 + 7 + 7 = 36; 992 (median rounded to 16) 21 + 9 + 9 + 7 = 46
    x = np.array([[1000], [1004], [996]])
    assert rap_defaults(x, [0], np.array([8])) == [1000]
    # one pose: 0 and 1000 both cost 22 bits, and a tie keeps RestSample
    assert rap_defaults(x[:1], [0], np.array([8])) == [0]


def test_names_that_differ_inside_a_utf8_character_round_trip():
    # "Hé" and "Hè" share the byte 0xC3 of their last character: a splice there would cut it,
    # so the encoder must choose another splice or the name itself (7.3.4)
    from dataclasses import replace
    walk = builtin_motion("walk")
    joints = list(walk.skeleton.joints)
    joints[1] = replace(joints[1], name="H\u00e9")
    joints[2] = replace(joints[2], name="H\u00e8")
    walk.skeleton = type(walk.skeleton)(joints)
    seq = decode_stream(encode(walk, EncoderParams(mode="transform", qp=40)).stream).seq
    assert [j["joint_name"] for j in seq.skeleton[1:3]] == ["H\u00e9", "H\u00e8"]


def test_still_dofs_take_their_predictors_offset_hand_derived():
    # a DOF that never moves copies its predictor's offset: one joint of 3 channels, [4, 9, 4]
    # with the middle one still, codes deltas 4, 0, 0 (7 + 1 + 1 bits) instead of 4, 5, -5
    from mbmc.encoder.stream_writer import QpChoice
    qp = QpChoice([4, 9, 4], [False, True, False], [3])
    qp.choose(0, None)
    assert qp.final == [4, 4, 4]
    # joints of 1, 1 and 2 channels, the third spliced from the first (7.3.2 QpPredictor): its
    # channel 0 takes joint 0's offset 4, its channel 1 (joint 0 has none) the previous DOF's
    qp = QpChoice([4, 7, 9, 5], [False, False, True, True], [1, 1, 2])
    for n, base in enumerate((None, None, 0)):
        qp.choose(n, base)
    assert qp.final == [4, 7, 4, 4]


def test_the_splice_base_counts_the_qp_offsets_it_predicts():
    # two joints with the same channels whose names splice equally well from each other: the
    # base that also predicts the moving DOFs' qp offsets exactly (deltas 0, 1 bit each) wins
    from mbmc.encoder.stream_writer import QpChoice, _qp_bits
    qp = QpChoice([10, 20, 30, 10, 20, 30], [False] * 6, [3, 3])
    qp.choose(0, None)
    # own name: 10 - 30 = -20, then 10, 10 (se bits 11, 9, 9); from joint 0: 0, 0, 0 (1 bit each)
    assert _qp_bits(qp, 1, None) == 11 + 9 + 9 and _qp_bits(qp, 1, 0) == 3


def test_a_layout_name_must_pick_out_one_layout_of_the_library(tmp_path):
    # 8.1.3: layout_hash is the first 8 bytes of the layout's SHA-256; the library's layout
    # units whose names begin with it are looked for, other unit types are not considered
    from mbmc.decoder.decoder import load_table_library
    from mbmc.syntax.structures import LAYOUT_HASH_BYTES, UNIT_LAYOUT, UNIT_POSTURE_TABLE
    path = tmp_path / "layout.mbmc"
    path.write_bytes(layout_file_bytes(family_layout([prepare(builtin_motion("dance"))])))
    ref = read_layout([path])
    named = encode(builtin_motion("walk"), EncoderParams(mode="transform", qp=30, layout=ref))
    assert LAYOUT_HASH_BYTES == 8
    seq = decode_stream(named.stream, library=load_table_library([path])).seq
    assert seq.header["layout_hash"] == ref.digest[:8]
    # a forged second entry whose name shares the 8 bytes: of another type it is ignored ...
    library = load_table_library([path])
    twin = ref.digest[:8] + bytes(24)
    library.tables[twin] = (UNIT_POSTURE_TABLE, b"\x00")
    assert np.array_equal(decode_stream(named.stream, library=library).samples(), named.reconstruction)
    # ... as a layout the name no longer picks out one
    library.tables[twin] = (UNIT_LAYOUT, ref.payload)
    with pytest.raises(BitstreamError) as info:
        decode_stream(named.stream, library=library)
    assert info.value.error_class == "missing_table" and "names 2 layouts" in str(info.value)


def test_long_term_prediction_case_decodes_as_derived():
    # the package's st_transform_ltp (conformance.invalid.transform_ltp) against the frames
    # derived by hand in its comment and in test_long_term_prediction_hand_derived
    from mbmc.conformance.invalid import transform_ltp
    from mbmc.decoder.decoder import decode_stream
    samples = decode_stream(transform_ltp()).samples()
    assert samples[:, 0].tolist() == [100, 101, 101, 102, 103, 103, 104, 104]
    assert samples[:, 1].tolist() == [0] * 8


def test_the_encoder_predicts_a_periodic_motion_and_the_decoder_follows():
    # a sine of period 24 frames: after the first period every block can copy the one before,
    # so long-term prediction is chosen, costs fewer bytes at the same qp, and the decoder's
    # output equals the encoder's closed loop
    from mbmc.motion.motion import Motion
    base = builtin_motion("walk")
    frames = 240
    t = np.arange(frames)[:, None]
    values = np.repeat(base.values[:1], frames, axis=0).copy()
    values[:, 3:] += 30.0 * np.sin(2 * np.pi * t / 24 + np.arange(values.shape[1] - 3)[None] * 0.3)
    motion = Motion(base.skeleton, base.frame_rate, values, base.length_unit)
    on = encode(motion, EncoderParams(mode="transform", qp=30, frame_rate=None, rap_interval=0))
    off = encode(motion, EncoderParams(mode="transform", qp=30, frame_rate=None, rap_interval=0, ltp=False))
    assert np.array_equal(on.encoder_reconstruction, on.reconstruction)
    predicted = [s.distance for c in on.coded for s in c.segments if s.distance]
    assert predicted and all(d % 24 == 0 for d in predicted)
    assert len(on.stream) < 0.8 * len(off.stream)
