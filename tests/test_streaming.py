"""Streaming decode (issue 8): StreamDecoder.feed over arbitrary chunks gives
exactly the frames of decode_stream, and a live stream's frames come out
as its units arrive, not at the end.

The coding delay itself is measured by ``tools/streaming_delay.py``.
"""

from __future__ import annotations

import functools

import pytest
from hypothesis import example, given, settings, strategies as st

from mbmc.decoder.decoder import StreamDecoder, decode_stream
from mbmc.encoder.encode import encode
from mbmc.encoder.params import EncoderParams
from mbmc.errors import BitstreamError
from mbmc.motion.builtin import builtin_motion
from mbmc.syntax.structures import UNIT_SEGMENT_DATA
from mbmc.conformance.builders import unit_end
from mbmc.syntax.units import split_units

UNIT_FRAMES = 6
LAG_BITS = 3   # segments of at most 8 frames: a live unit cannot end inside a segment
KINDS = {
    "posture": EncoderParams(mode="posture"),
    "gesture": EncoderParams(mode="gesture"),
    "hybrid": EncoderParams(mode="hybrid"),
    "mixed": EncoderParams(mode="posture", group_modes={"torso": "gesture", "left_arm": "hybrid"}),
    "live": EncoderParams(mode="posture", live=True, unit_frames=UNIT_FRAMES, lag_bits=LAG_BITS),
    "live_gesture": EncoderParams(mode="gesture", live=True, unit_frames=UNIT_FRAMES, lag_bits=LAG_BITS),
    "live_hybrid": EncoderParams(mode="hybrid", live=True, unit_frames=UNIT_FRAMES, lag_bits=LAG_BITS),
    "referenced": EncoderParams(mode="gesture", reference_tables=True),
}


@functools.lru_cache(maxsize=None)
def coded(kind: str, seconds: float = 1.0):
    result = encode(builtin_motion("wave", seconds=seconds), KINDS[kind])
    return result.stream, result.library, decode_stream(result.stream, library=result.library).frames


def feed_in_chunks(stream: bytes, cuts: list[int], library=None) -> list[list[int]]:
    decoder = StreamDecoder(library=library)
    frames, start = [], 0
    for cut in sorted(set(cuts)) + [len(stream)]:
        frames.extend(decoder.feed(stream[start:cut]))
        start = cut
    frames.extend(decoder.finish())
    return frames


@settings(max_examples=30, deadline=None)
@given(st.sampled_from(sorted(KINDS)), st.data())
@example("posture", None)
def test_any_chunking_gives_the_whole_stream_frames(kind, data):
    stream, library, whole = coded(kind)
    if data is None:
        cuts = [len(stream) // 2]
    else:
        cuts = data.draw(st.lists(st.integers(0, len(stream)), max_size=40))
    assert feed_in_chunks(stream, cuts, library) == whole


@pytest.mark.parametrize("kind", ["posture", "live_hybrid"])
def test_one_byte_at_a_time(kind):
    stream, library, whole = coded(kind, 0.3)
    assert feed_in_chunks(stream, list(range(len(stream))), library) == whole


def test_empty_feeds_are_harmless():
    stream, library, whole = coded("hybrid")
    decoder = StreamDecoder(library=library)
    frames = decoder.feed(b"")
    for i in range(0, len(stream), 100):
        frames += decoder.feed(stream[i:i + 100]) + decoder.feed(b"")
    assert frames + decoder.finish() == whole


@pytest.mark.parametrize("kind", ["live", "live_gesture", "live_hybrid"])
def test_live_frames_come_out_before_the_end(kind):
    """A live stream's frames are output as units arrive: after each unit,
    the output covers everything except the coding delay. A unit holds whole
    segments, so it codes up to unit_frames + one segment; posture mode
    waits for one more segment (a key's slope needs the key after it)."""
    stream, library, whole = coded(kind, 2.0)
    decoder = StreamDecoder(library=library)
    units = split_units(stream)
    out, coded_until, worst = 0, 0, 0
    for i, u in enumerate(units):
        end = unit_end(u)
        out += len(decoder.feed(stream[u.offset if i else 0:end]))
        if u.unit_type == UNIT_SEGMENT_DATA:
            coded_until = min(g.next_frame for g in decoder.groups)
            worst = max(worst, coded_until - out)
    assert out == len(whole)
    max_lag = 1 << LAG_BITS
    bound = UNIT_FRAMES + max_lag + (max_lag if kind == "live" else 0)
    assert worst <= bound, worst


def test_a_truncated_stream_is_reported_by_finish_after_its_frames():
    stream, library, whole = coded("live", 2.0)
    decoder = StreamDecoder(library=library)
    segments = [u for u in split_units(stream) if u.unit_type == UNIT_SEGMENT_DATA]
    middle = segments[len(segments) // 2]
    frames = decoder.feed(stream[:middle.payload_offset + len(middle.payload) + 4 + 3])
    assert 0 < len(frames) < len(whole)
    assert frames == whole[:len(frames)]
    with pytest.raises(BitstreamError) as info:
        decoder.finish()
    assert info.value.error_class == "truncated"
