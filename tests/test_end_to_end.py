"""Encode then decode the built-in motions in every mode (issues 3, 4, 5)."""

import numpy as np
import pytest

from mbmc.decoder.decoder import StreamDecoder, decode_stream
from mbmc.encoder.encode import encode
from mbmc.encoder.params import EncoderParams
from mbmc.encoder.prepare import prepare
from mbmc.encoder.training import train_tables
from mbmc.errors import SkeletonMismatchError
from mbmc.metrics import evaluate
from mbmc.motion.builtin import builtin_motion
from mbmc.syntax.levels import MODE_GESTURE, MODE_HYBRID, MODE_POSTURE

CASES = {
    "posture": EncoderParams(mode="posture"),
    "gesture": EncoderParams(mode="gesture"),
    "hybrid": EncoderParams(mode="hybrid"),
    "mixed": EncoderParams(mode="gesture", group_modes={"torso": "hybrid", "left_arm": "posture"}),
    "live": EncoderParams(mode="posture", live=True, unit_frames=20),
    "profile0": EncoderParams(mode="posture", group_modes={"root": "posture"}),
}


@pytest.fixture(scope="module")
def motions():
    return {name: builtin_motion(name, seconds=4.0) for name in ("walk", "wave", "dance", "counting")}


@pytest.mark.parametrize("case", sorted(CASES))
@pytest.mark.parametrize("name", ["walk", "wave", "dance", "counting"])
def test_decoder_output_is_the_encoders_reconstruction(motions, name, case):
    result = encode(motions[name], CASES[case])
    decoded = decode_stream(result.stream, library=result.library)
    assert np.array_equal(decoded.samples(), result.reconstruction)
    assert decoded.samples().shape == result.prepared.samples.shape


def test_modes_profiles_and_bounds(motions):
    m = motions["dance"]
    posture = encode(m, CASES["posture"])
    assert {g.mode for g in posture.layout.groups} == {MODE_POSTURE, MODE_HYBRID}
    assert encode(m, CASES["profile0"]).layout.profile == 0
    mixed = encode(m, CASES["mixed"])
    assert {g.mode for g in mixed.layout.groups} == {MODE_POSTURE, MODE_GESTURE, MODE_HYBRID}
    assert mixed.layout.profile == 2
    # Tables trained on the clip itself: quality floors measured for these settings
    # (posture at d = 5; the seed's d = 20 is too coarse for 21-DOF hands).
    for params, floor_db in ((EncoderParams(mode="posture", distance=5), 10.0), (CASES["gesture"], 15.0),
                             (CASES["hybrid"], 15.0)):
        r = encode(m, params)
        case = params.mode
        metrics = evaluate(r)
        assert metrics["vpsnr_db"] > floor_db, (case, metrics)
        assert 8 * r.unit_bytes["segments"] / r.duration < 10_000, case


def test_more_distance_means_fewer_bits(motions):
    m = motions["walk"]
    rates = [encode(m, EncoderParams(mode="posture", distance=d)).unit_bytes["segments"] for d in (5, 20, 80)]
    assert rates[0] > rates[1] > rates[2]


def test_hybrid_quality_trades_bits_for_error(motions):
    m = motions["wave"]
    low, high = (encode(m, EncoderParams(mode="hybrid", quality=q)) for q in (20, 80))
    assert high.unit_bytes["segments"] > low.unit_bytes["segments"]
    assert evaluate(high)["vpsnr_db"] > evaluate(low)["vpsnr_db"]


def test_gesture_fallback_path_is_exercised(motions):
    # Threshold 0: every segment falls back to posture interpolation.
    r = encode(motions["wave"], EncoderParams(mode="gesture", threshold=0.0))
    trace = []
    decode_stream(r.stream, trace=trace)
    flags = [t.value for t in trace if t.name.endswith("fallback_flag")]
    assert flags and all(flags)
    r = encode(motions["wave"], EncoderParams(mode="gesture", threshold=1e9))
    trace = []
    decode_stream(r.stream, trace=trace)
    assert not any(t.value for t in trace if t.name.endswith("fallback_flag"))


def test_encoder_is_deterministic(motions):
    a = encode(motions["counting"], CASES["mixed"]).stream
    b = encode(motions["counting"], CASES["mixed"]).stream
    assert a == b


def test_streaming_decode_byte_by_byte_equals_whole(motions):
    r = encode(motions["walk"], CASES["live"])
    whole = decode_stream(r.stream).frames
    decoder = StreamDecoder()
    frames = []
    for i in range(len(r.stream)):
        frames.extend(decoder.feed(r.stream[i:i + 1]))
    frames.extend(decoder.finish())
    assert frames == whole


def test_trained_tables_and_referenced_tables(motions):
    params = EncoderParams(mode="gesture", reference_tables=True)
    training = [prepare(motions[n]) for n in ("walk", "wave", "counting")]
    modes = [params.mode_of(n) for n in training[0].group_names]
    tables = train_tables(training, params, modes)
    r = encode(motions["dance"], params, tables=tables)
    assert r.unit_bytes.get("tables", 0) < 1000        # references, not tables
    assert np.array_equal(decode_stream(r.stream, library=r.library).samples(), r.reconstruction)


def test_tables_of_another_skeleton_are_refused(motions, tmp_path):
    from mbmc.motion.motion import Motion
    from mbmc.motion.skeleton import Joint, Skeleton
    m = motions["walk"]
    posture = EncoderParams(mode="posture")
    tables = train_tables([prepare(m)], posture, [posture.mode_of(n) for n in prepare(m).group_names])
    joints = [Joint(j.name if i != 3 else "Renamed", j.parent, j.offset, j.channels, j.end_site)
              for i, j in enumerate(m.skeleton.joints)]
    other = Motion(Skeleton(joints), m.frame_rate, m.values, m.length_unit, "other")
    with pytest.raises(SkeletonMismatchError, match="Renamed"):
        encode(other, posture, tables=tables)
