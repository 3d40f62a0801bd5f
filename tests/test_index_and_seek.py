"""The index unit (6.9, 7.9, 8.1.7), seeking (mbmc.seek) and decoding a subset of
the groups (mbmc.partial), issue 17.

Evidence from outside the code under test: the index payload's bits are
written out by hand from the ue(v) code of 4.10.2; every seek and subset is
compared with the columns and frames of a full decode; the access points
found through the index are compared with those found by reading every
segment_data header.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from mbmc.conformance.stress import generate
from mbmc.decoder.decoder import decode_stream
from mbmc.encoder.encode import encode
from mbmc.encoder.index_writer import index_payload, with_index
from mbmc.encoder.params import EncoderParams
from mbmc.errors import BitstreamError, ParameterError
from mbmc.io.decoded_sink import as_frame_array
from mbmc.motion.builtin import builtin_motion
from mbmc.partial import GroupSubsetDecoder
from mbmc.seek import SeekCost, access_points, decode_from, has_index, header_info, pose_at, scanned_points
from mbmc.syntax.structures import UNIT_INDEX, UNIT_SEGMENT_DATA
from mbmc.syntax.units import split_units

REPO = Path(__file__).resolve().parents[1]
ALIGNED = {"seed": 5, "profile": 2, "level": 1, "num_dofs": 7, "num_groups": 3, "modes": [0, 2, 3],
           "lag_bits": 3, "frames": 90, "random_access": "aligned", "rap_every": 20}


@pytest.fixture(scope="module")
def walk():
    return encode(builtin_motion("walk", seconds=4.0), EncoderParams(rap_interval=1.0))


def test_index_payload_bits_by_hand():
    # num_points ue(2) = 011; ue(30): 31 = 11111 -> 0000 11111; ue(256): 257 = 100000001 -> 8 zeros + it;
    # ue(30) again; ue(264): 265 = 100001001 -> 8 zeros + it; then trailing bits 1 and zeros to a byte
    bits = "011" + "0000" "11111" + "0" * 8 + "100000001" + "0000" "11111" + "0" * 8 + "100001001"
    bits += "1"
    bits += "0" * (-len(bits) % 8)
    want = int(bits, 2).to_bytes(len(bits) // 8, "big")
    assert index_payload([(30, 256), (60, 520)], 1) == want


def test_the_encoder_writes_an_index_for_files_only(walk):
    names = [u.unit_type for u in split_units(walk.stream)]
    assert names.index(UNIT_INDEX) == names.index(UNIT_SEGMENT_DATA) - 1
    assert has_index(walk.stream)
    live = encode(builtin_motion("walk", seconds=4.0), EncoderParams(rap_interval=1.0, live=True))
    assert not has_index(live.stream)
    plain = encode(builtin_motion("walk", seconds=4.0), EncoderParams(rap_interval=1.0, index=False))
    assert not has_index(plain.stream)
    # the index moves no offset of the units after it, and changes no sample
    assert (decode_stream(plain.stream).samples() == decode_stream(walk.stream).samples()).all()
    assert len(walk.stream) - len(plain.stream) == len(
        [u for u in split_units(walk.stream) if u.unit_type == UNIT_INDEX][0].payload) + 6


def test_the_index_lists_what_the_segment_headers_say(walk):
    points = access_points(walk.stream)
    assert [p.frame for p in points] == [0, 30, 60, 90]
    assert points == scanned_points(split_units(walk.stream))


def test_a_stream_without_random_access_points_after_0_gets_no_index():
    r = encode(builtin_motion("walk", seconds=2.0), EncoderParams(rap_interval=0))
    assert not has_index(r.stream)
    assert with_index(r.stream, r.layout.level) == r.stream


def test_every_start_and_end_gives_the_full_decode_frames(walk):
    whole = decode_stream(walk.stream).samples()
    for start, end in [(0, None), (0, 1), (1, 2), (29, 31), (30, 31), (31, 32), (59, 92), (100, None), (119, 120)]:
        _, frames = decode_from(walk.stream, start, end_frame=end)
        assert (as_frame_array(frames, whole.shape[1]) == whole[start:end]).all(), (start, end)


def test_a_seek_reads_one_interval(walk):
    # start at frame 61: from the point at 60, up to the unit that completes frame 61
    cost = SeekCost()
    decode_from(walk.stream, 61, end_frame=62, cost=cost)
    points = access_points(walk.stream)
    assert cost.point == 60
    assert cost.bytes_read <= points[0].offset + (points[3].offset - points[2].offset)
    assert cost.frames_decoded <= 30


def test_pose_at_mixes_neighbouring_frames_linearly(walk):
    whole = decode_stream(walk.stream).samples().astype(float)
    # 30 Hz: 1.25 s is frame 37.5, the mean of frames 37 and 38
    assert np.allclose(pose_at(walk.stream, 1.25), (whole[37] + whole[38]) / 2)
    assert np.allclose(pose_at(walk.stream, 2.0), whole[60])
    assert np.allclose(pose_at(walk.stream, 119 / 30), whole[119])
    with pytest.raises(ParameterError, match="past"):
        pose_at(walk.stream, 10.0)
    with pytest.raises(ParameterError, match="0 s or later"):
        pose_at(walk.stream, -1.0)


def test_a_subset_of_groups_is_those_columns_of_the_full_decode():
    stream = with_index(generate(ALIGNED).stream, 1)
    whole = decode_stream(stream).samples()
    seq = header_info(stream)
    for names in (["g0"], ["g2"], ["g1", "g2"], [g.name for g in seq.groups]):
        chosen = [i for i, g in enumerate(seq.groups) if g.name in names]
        dofs = sorted(d for i in chosen for d in seq.groups[i].dofs)
        for start in (0, 41, 65):
            _, frames = decode_from(stream, start, groups=names)
            assert (as_frame_array(frames, len(dofs)) == whole[start:, dofs]).all(), (names, start)


def test_a_subset_decoder_decodes_no_other_group_payload():
    stream = generate(ALIGNED).stream
    seq = header_info(stream)
    decoder = GroupSubsetDecoder([1])
    decoder.feed(stream)
    decoder.finish()
    per_group = [0] * len(seq.groups)
    from mbmc.syntax import dsl
    from mbmc.syntax.bits import BitReader
    from mbmc.syntax.structures import SEGMENT_DATA_HEADER, level_limits
    for u in split_units(stream):
        if u.unit_type == UNIT_SEGMENT_DATA:
            per_group[dsl.parse(SEGMENT_DATA_HEADER, BitReader(u.payload), limits=level_limits(1))["seg_group"]] += 1
    assert decoder.decoded_units == per_group[1]
    assert decoder.skipped_units == sum(per_group) - per_group[1]


def test_a_subset_decode_still_checks_the_stream():
    from mbmc.conformance.invalid import MUTATIONS
    with pytest.raises(BitstreamError, match="index point 0"):
        decode_from(MUTATIONS["index_into_unit"](), 0, groups=["g0"])


def test_unknown_group_names_are_one_line_errors():
    stream = generate(ALIGNED).stream
    with pytest.raises(ParameterError, match="no group 'hand'; the stream's groups are g0, g1, g2"):
        decode_from(stream, 0, groups=["hand"])


def test_decode_cli_groups_and_range(tmp_path):
    import subprocess
    import sys
    case = REPO / "bitstreams" / "enc_transform_walk" / "stream.mbmc"
    out = tmp_path / "part.raw"
    proc = subprocess.run([sys.executable, "-m", "mbmc.cli.main", "decode", str(case), "-o", str(out),
                           "--start", "frame:45", "--end", "2.5", "--groups", "body", "--json"],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    whole = decode_stream(case.read_bytes()).samples()
    got = np.frombuffer(out.read_bytes(), dtype="<i4").reshape(-1, whole.shape[1])
    assert (got == whole[45:75]).all()


@pytest.mark.parametrize("mode", ["posture", "gesture", "hybrid"])
def test_every_mode_places_random_access_points(mode):
    # each interval is coded as a clip of its own: a decoder started at a point gives the
    # frames of the full decode
    r = encode(builtin_motion("walk", seconds=3.0), EncoderParams(mode=mode, rap_interval=1.0))
    whole = decode_stream(r.stream).samples()
    points = access_points(r.stream)
    assert [p.frame for p in points] == [0, 30, 60] and has_index(r.stream)
    for p in points[1:]:
        _, frames = decode_from(r.stream, p.frame + 1)
        assert (as_frame_array(frames, whole.shape[1]) == whole[p.frame + 1:]).all()
