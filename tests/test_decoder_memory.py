"""The decoder's memory is bounded by what one unit codes, in compact samples
(issue 15; A.3: 4 bytes a held sample, 8 at the peak of putting a unit's
frames in output order).

Memory is counted by tracemalloc (bytes the interpreter allocates), not by
time, so the checks do not depend on the machine's load.
"""

from __future__ import annotations

import io
import tracemalloc
from array import array

import pytest

from mbmc.conformance.stress import _Generator
from mbmc.decoder.decoder import StreamDecoder, decode_stream
from mbmc.decoder.frames import Frames, joined, sample_array
from mbmc.io.stream_chunks import unit_pieces


def long_stream(frames: int, units: int, num_dofs: int = 1, num_groups: int = 1) -> bytes:
    # A level-3 posture stream of constant samples, every lag the longest (2^10 frames):
    # a few hundred bytes that decode to `frames` frames (the 131-byte stream, shorter).
    recipe = {"seed": 1, "profile": 0, "level": 3, "num_dofs": num_dofs, "num_groups": num_groups,
              "modes": [0] * num_groups, "lag_bits": "max", "lags": "max", "frames": frames,
              "posture_entries": 2, "values": "constant", "indices": "run0", "units_per_group": units}
    return _Generator(recipe).run().stream


def peak_bytes_per_sample(stream: bytes, samples: int) -> float:
    tracemalloc.start()
    try:
        decoder = StreamDecoder()
        out = decoder.feed(stream)
        out.extend(decoder.finish())
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert len(out.samples) == samples
    return peak / samples


def test_one_unit_of_many_frames_costs_about_8_bytes_a_sample():
    # One unit of 120,000 frames of 1 DOF: the group's ready array (4 bytes a sample, with
    # the array's growth margin) is handed to the output without a copy. As Python lists
    # the same output took 200 bytes a sample (tools/peak_memory_decode.py before the arrays).
    frames = 120_000
    assert peak_bytes_per_sample(long_stream(frames, 1), frames) < 10


def test_two_groups_cost_about_8_bytes_a_sample():
    # Two groups of one DOF, one unit each of fewer frames than MaxGroupSkew (32768 at level 3):
    # the frames of each group (2 bytes per output sample each) and the output array (4) are
    # held while the frames are put in output order.
    frames = 32_000
    assert peak_bytes_per_sample(long_stream(frames, 1, num_dofs=2, num_groups=2), 2 * frames) < 10


def test_many_units_hold_one_unit_at_a_time():
    # Fed a unit at a time, the decoder holds one unit's frames, not the stream's.
    frames, units = 200_000, 50
    stream = long_stream(frames, units)
    decoder = StreamDecoder()
    pieces = list(unit_pieces(io.BytesIO(stream)))
    tracemalloc.start()
    try:
        total = 0
        for piece in pieces:
            total += len(decoder.feed(piece))
        decoder.finish()
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert total == frames
    # Holding the whole output, even as int32, would take 4 bytes x frames; one unit's frames
    # at 8 bytes a sample are a 50th of that. Half the whole output leaves room for the
    # decoder's own state and still fails a decoder that keeps the stream's frames.
    assert peak < 4 * frames / 2


def test_compact_output_equals_the_frames():
    stream = long_stream(3000, 3, num_dofs=3, num_groups=2)
    whole = decode_stream(stream)
    assert whole.samples().shape == (3000, 3)
    assert whole.samples().tolist() == whole.frames.rows()


def test_frames_container():
    # Hand-built: 3 frames of 2 samples.
    f = Frames(2, array("i", [1, 2, 3, 4, 5, 6]))
    assert len(f) == 3
    assert f[0] == [1, 2] and f[-1] == [5, 6]
    assert f[1:].rows() == [[3, 4], [5, 6]] and f[5:9].rows() == []
    assert f == [[1, 2], [3, 4], [5, 6]] and [[1, 2], [3, 4], [5, 6]] == f
    assert f + Frames(2, array("i", [7, 8])) == [[1, 2], [3, 4], [5, 6], [7, 8]]
    g = Frames(0)
    g += f
    assert g == f and g.dofs == 2
    with pytest.raises(IndexError):
        f[3]
    with pytest.raises(ValueError):
        f.extend(Frames(3, array("i", [0, 0, 0])))
    assert sample_array(3).tolist() == [0, 0, 0]
    a = array("i", [9])
    assert joined([sample_array(), a, sample_array()]) is a
    assert joined([a, a]).tolist() == [9, 9]
