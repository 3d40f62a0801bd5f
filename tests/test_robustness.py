"""Robustness of the decoder on hostile and broken streams (issue 8).

Three parts:

* hardening: hand-built streams whose sizes and counts exceed the level
  must be refused with a BitstreamError of class ``level`` or ``range``
  before anything is allocated or looped over - quickly and in little memory;
* mutated valid streams (bit flips, truncations, dropped, duplicated,
  reordered or spliced units, junk after the signature): the decoder returns
  frames or raises MbmcError, within a time and memory bound;
* regression corpus: every file in ``tests/fuzz_corpus/`` (inputs that once
  broke the contract, saved by ``tools/fuzz.py``) is replayed, and a short
  seeded random-mutation loop runs the fuzzer's mutations without atheris.

The bounds are generous (CPU seconds, tens of MB) so that the tests are
deterministic on a loaded machine: time bounds count the process's CPU
time (ITIMER_PROF), which other jobs on the machine do not inflate, with
margins of about ten times what a decode takes. They catch hangs and
blow-ups, not slowness. Figures come from ``tools/peak_memory.py`` and
``tools/fuzz.py``.
"""

from __future__ import annotations

import contextlib
import functools
import random
import signal
import time
import tracemalloc
import zlib
from pathlib import Path

import numpy as np
import pytest
from hypothesis import example, given, settings, strategies as st

from mbmc.decoder.decoder import StreamDecoder, decode_stream
from mbmc.encoder.encode import encode
from mbmc.encoder.params import EncoderParams
from mbmc.encoder.stream_writer import (GroupLayout, StreamLayout, posture_table_payload,
                                        sequence_header_payload)
from mbmc.errors import BitstreamError, MbmcError
from mbmc.motion.builtin import builtin_motion
from mbmc.syntax import dsl
from mbmc.writer.syntax import write_name, build_syntax
from mbmc.syntax.bits import BitReader
from mbmc.writer.bits import BitWriter
from mbmc.syntax.levels import LEVELS
from mbmc.syntax.structures import (CONSTANT_LIMITS, GESTURE_TABLE, POSTURE_TABLE, SEGMENT_DATA_HEADER,
                                    SEQUENCE_HEADER, STREAM_SIGNATURE, UNIT_END_OF_STREAM,
                                    UNIT_GESTURE_TABLE, UNIT_POSTURE_TABLE, UNIT_SEGMENT_DATA,
                                    UNIT_SEQUENCE_HEADER, level_limits)
from mbmc.syntax.units import split_units
from mbmc.writer.units import build_unit

CORPUS = Path(__file__).parent / "fuzz_corpus"
# CPU seconds (about 10x what tracemalloc-traced decodes take here).
DECODE_SECONDS = 20.0    # one decode of a small (about 1 s) stream
HOSTILE_SECONDS = 30.0   # refusing a hand-built hostile stream
MEMORY_MB = 50


class Overrun(Exception):
    """The decoder ran past its time bound."""


@contextlib.contextmanager
def bounded(seconds: float | None = DECODE_SECONDS, megabytes: float = MEMORY_MB):
    """Fail if the block uses more than ``seconds`` of CPU time (SIGPROF, so
    a hang becomes a test failure; None: no time bound) or its traced peak
    allocation exceeds ``megabytes``."""
    tracemalloc.start()
    try:
        if seconds is None:
            yield
        else:
            with timed(seconds):
                yield
    finally:
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
    assert peak < megabytes * 1e6, f"peak allocation {peak / 1e6:.1f} MB exceeds {megabytes} MB"


@contextlib.contextmanager
def timed(seconds: float = DECODE_SECONDS):
    """Only the time bound of :func:`bounded` (inside an enclosing ``bounded``)."""
    def alarm(signum, frame):
        raise Overrun(f"took more than {seconds} CPU seconds")
    old = signal.signal(signal.SIGPROF, alarm)
    signal.setitimer(signal.ITIMER_PROF, seconds)   # CPU time: a loaded machine does not trip it
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_PROF, 0)
        signal.signal(signal.SIGPROF, old)


def decode_or_error(data: bytes, library=None) -> None:
    """The contract: frames, or an MbmcError (anything else propagates and fails)."""
    with contextlib.suppress(MbmcError):
        decode_stream(data, library=library)


# -- valid small streams -------------------------------------------------------

STREAM_KINDS = {
    "posture": EncoderParams(mode="posture"),
    "gesture": EncoderParams(mode="gesture"),
    "hybrid": EncoderParams(mode="hybrid"),
    "mixed": EncoderParams(mode="posture", group_modes={"torso": "gesture", "left_arm": "hybrid"}),
    "live": EncoderParams(mode="posture", live=True, unit_frames=4),
}


@functools.lru_cache(maxsize=None)
def valid_stream(kind: str, seconds: float = 0.5) -> bytes:
    return encode(builtin_motion("walk", seconds=seconds), STREAM_KINDS[kind]).stream


def reseal(units) -> bytes:
    """A stream of (unit_type, payload) with correct CRCs."""
    return STREAM_SIGNATURE + b"".join(build_unit(t, p) for t, p in units)


# -- hand-built hostile units ------------------------------------------------------

class _Stop(Exception):
    pass


def write_until(syntax, values: dict, stop: str | None = None, *, level: int = 3, pad: int = 64) -> bytes:
    """The payload of ``syntax`` for ``values`` (the shape dsl.parse returns)
    with no legal-range checks, ending after the field ``stop`` or where a
    loop has fewer items than its count says - how a hostile header looks:
    a huge count and nothing behind it. Follows the syntax definitions, so
    it keeps up with changes of field order. Padded with zero bytes."""
    w = BitWriter()
    try:
        _walk(syntax.body, w, [dict(values)], level_limits(level), stop)
    except _Stop:
        pass
    w.byte_align()
    return w.to_bytes() + bytes(pad)


def _walk(body, w: BitWriter, frames: list[dict], limits: dict, stop: str | None) -> None:
    for element in body:
        scope = dsl.Scope(frames, limits)
        if isinstance(element, dsl.Field):
            value = scope[element.name]
            desc = element.descriptor
            if desc is dsl.STRING and isinstance(value, int):
                w.ue(value)                         # a bare string length
            elif desc is dsl.STRING:
                raw = value.encode()
                w.ue(len(raw))
                for b in raw:
                    w.u(8, b)
            elif desc is dsl.NAME:
                write_name(w, value)              # the name code of 4.10.4, spelled in pieces
            elif desc is dsl.UE:
                w.ue(value)
            elif desc is dsl.SE:
                w.se(value)
            elif isinstance(desc, dsl.U):
                w.u(scope.eval(desc.bits), value)
            else:
                for b in value:
                    w.u(8, b)
            if element.name == stop:
                raise _Stop
        elif isinstance(element, dsl.If):
            if scope.eval(element.condition):
                _walk(element.body, w, frames, limits, stop)
        elif isinstance(element, dsl.Loop):
            items = frames[-1].get(element.name, [])
            for i, item in enumerate(items):
                _walk(element.body, w, frames + [{**item, element.index: i}], limits, stop)
            for f in element.body:
                if isinstance(f, dsl.Field):
                    frames[-1][f.name] = [item.get(f.name) for item in items]
            if len(items) < scope.eval(element.count):
                raise _Stop


def assert_refused(stream: bytes, error_class, element: str | None = None) -> BitstreamError:
    classes = (error_class,) if isinstance(error_class, str) else error_class
    with bounded(HOSTILE_SECONDS):
        with pytest.raises(BitstreamError) as info:
            decode_stream(stream)
    err = info.value
    assert err.error_class in classes, str(err)
    assert err.byte_offset is not None and err.unit, str(err)
    if element is not None:
        assert err.element == element, str(err)
    return err


def small_layout(level: int = 3, num_frames: int | None = 10, mode: int = 0, lag_bits: int = 4) -> StreamLayout:
    groups = [GroupLayout("g0", mode, [0, 1], lag_bits, blend_length=2 if mode else 0,
                          coeff_steps=[(4, 4)] * 2 if mode == 2 else [])]
    return StreamLayout(profile=2, level=level, frame_rate_num=30, frame_rate_den=1, num_frames=num_frames,
                        length_unit="cm", dof_names=["a", "b"], dof_kinds=[0, 0], dof_steps=[(1, -2)] * 2,
                        groups=groups)


def small_stream_units(level: int = 3, num_frames: int | None = 10):
    layout = small_layout(level, num_frames)
    return [(UNIT_SEQUENCE_HEADER, sequence_header_payload(layout)),
            (UNIT_POSTURE_TABLE, posture_table_payload(0, np.array([[0, 0], [5, 9]]), level))]


def small_header_values() -> dict:
    payload = small_stream_units()[0][1]
    return dsl.parse(SEQUENCE_HEADER, BitReader(payload), limits=CONSTANT_LIMITS, level_lookup=level_limits)


def segment_unit(group: int, first: int, num_segments: int, payload: bytes, level: int = 3) -> tuple[int, bytes]:
    header = build_syntax(SEGMENT_DATA_HEADER, {"seg_group": group, "first_frame": first,
                                             "random_access": int(first == 0),
                                             "num_segments": num_segments}, limits=level_limits(level))
    return UNIT_SEGMENT_DATA, header.to_bytes() + payload


def _hostile_header(changes: dict, stop: str, group_changes: dict | None = None) -> bytes:
    values = small_header_values()
    values.update(changes)
    if group_changes:
        values["groups"][0].update(group_changes)
    return reseal([(UNIT_SEQUENCE_HEADER, write_until(SEQUENCE_HEADER, values, stop))])


@pytest.mark.parametrize("changes, stop, error_class", [
    ({"num_dofs": 513}, "num_dofs", "level"),
    ({"num_dofs": (1 << 32) - 2}, "num_dofs", "level"),
    ({"num_frames": (1 << 24) + 1}, "num_frames", "level"),
    ({"length_unit": 1 << 31}, "length_unit", "range"),
    ({"num_groups": 33}, "num_groups", "level"),
    ({"skeleton_present": 1, "offset_exponent": -4, "num_joints": 257}, "num_joints", "level"),
    ({"skeleton_present": 1, "offset_exponent": -4, "num_joints": 1 << 31}, "num_joints", "level"),
])
def test_sequence_header_sizes_are_checked_before_use(changes, stop, error_class):
    assert_refused(_hostile_header(changes, stop), error_class, stop)


@pytest.mark.parametrize("group_changes, stop, error_class", [
    ({"group_num_dofs": 1 << 30}, "group_num_dofs", "range"),
    ({"lag_bits": 11}, "lag_bits", "level"),
    ({"group_mode": 2, "lag_bits": 4, "blend_length": 1 << 20}, "blend_length", "level"),
    ({"group_mode": 2, "lag_bits": 4, "blend_length": 2, "num_coeffs": 15}, "num_coeffs", "level"),
])
def test_group_sizes_are_checked_before_use(group_changes, stop, error_class):
    assert_refused(_hostile_header({}, stop, group_changes), error_class, stop)


def table_values(num_dofs: int, entries: int, entry_length: int | None = None, bits: int = 0) -> dict:
    values = {"table_group": 0, "table_num_dofs": num_dofs, "num_entries": entries,
              "columns": [{"column_min": 0, "column_bits": bits}] * num_dofs, "entries": []}
    if entry_length is not None:
        values["entry_length"] = entry_length
    return values


@pytest.mark.parametrize("unit_type, dofs, entries, length, element", [
    (UNIT_POSTURE_TABLE, 2, 4097, None, "num_entries"),
    (UNIT_POSTURE_TABLE, 513, 1, None, "table_num_dofs"),
    (UNIT_POSTURE_TABLE, 2, 1 << 31, None, "num_entries"),
    (UNIT_GESTURE_TABLE, 2, 1025, 8, "num_entries"),
    (UNIT_GESTURE_TABLE, 2, 4, 65, "entry_length"),
    (UNIT_GESTURE_TABLE, 2, 4, 1, "entry_length"),
])
def test_table_sizes_are_checked_before_use(unit_type, dofs, entries, length, element):
    syntax = POSTURE_TABLE if unit_type == UNIT_POSTURE_TABLE else GESTURE_TABLE
    payload = write_until(syntax, table_values(dofs, entries, length), element)
    units = small_stream_units()[:1] + [(unit_type, payload)]
    assert_refused(reseal(units), ("level", "range"), element)


def test_table_samples_beyond_max_table_samples_are_refused():
    # 512 DOFs x 64 samples x 512 entries = 2^24 > MaxTableSamples 2^23
    # (each count alone is legal at level 3): refused before the loop.
    payload = write_until(GESTURE_TABLE, table_values(512, 512, 64), pad=0)
    units = small_stream_units()[:1] + [(UNIT_GESTURE_TABLE, payload)]
    assert_refused(reseal(units), "level", "num_entries")


def zero_bit_gesture_table_stream() -> bytes:
    """256 entries x 64 samples x 512 DOFs = 2^23 samples, every column 0 bits
    wide, for a 512-DOF gesture group: legal at level 3, 400 bytes."""
    layout = StreamLayout(profile=1, level=3, frame_rate_num=30, frame_rate_den=1, num_frames=10,
                          length_unit="cm", dof_names=[f"d{i}" for i in range(512)], dof_kinds=[0] * 512,
                          dof_steps=[(1, -2)] * 512, groups=[GroupLayout("g0", 1, list(range(512)), 4, 2)])
    payload = write_until(GESTURE_TABLE, table_values(512, 256, 64), pad=0)
    return reseal([(UNIT_SEQUENCE_HEADER, sequence_header_payload(layout)), (UNIT_GESTURE_TABLE, payload)])


def test_zero_bit_table_columns_do_not_let_a_tiny_unit_cost_gigabytes():
    """Found in the issue-8 audit: a gesture table with column_bits 0
    declares 2^23 samples (legal at level 3: 256 entries x 64 x 512 DOFs) in
    a 400-byte unit. The generic syntax interpreter built a dict per sample
    and evaluated ``column_bits[j]`` for each one: minutes of CPU and about
    2 GB. Reproducer: fuzz_corpus/decoder/zero_bit_gesture_table.bin.
    (Fixed by the dedicated table reader, mbmc.decoder.tables.read_table_rows.)"""
    stream = (CORPUS / "decoder" / "zero_bit_gesture_table.bin").read_bytes()
    assert stream == zero_bit_gesture_table_stream()
    with bounded(HOSTILE_SECONDS, MEMORY_MB):
        decode_or_error(stream)


def test_unit_size_before_the_sequence_header_is_refused_without_buffering():
    # unit_size 2^24 + 1 (4 code bytes), no payload behind it: refused at once.
    size = (1 << 24) + 1
    code = bytes([(size & 0x7F) | 0x80, ((size >> 7) & 0x7F) | 0x80, ((size >> 14) & 0x7F) | 0x80, size >> 21])
    decoder = StreamDecoder()
    with pytest.raises(BitstreamError) as info:
        decoder.feed(STREAM_SIGNATURE + bytes([UNIT_SEQUENCE_HEADER]) + code)
    assert info.value.error_class == "level" and info.value.element == "unit_size"


@pytest.mark.parametrize("split", [False, True])
def test_unit_size_is_lowered_to_the_level_once_the_header_is_known(split):
    """Found here: whole-stream decoding split every unit of the first feed
    under the 2^24 limit, so a level-1 stream with a 70000-byte unit was
    accepted whole and refused when streamed. (Fixed in the unit layer:
    UnitReader.feed yields units one at a time.)"""
    head = reseal(small_stream_units(level=1))
    big = build_unit(0x55, bytes(LEVELS[1].MaxUnitSize + 1))
    decoder = StreamDecoder()
    with pytest.raises(BitstreamError) as info:
        for chunk in ([head, big] if split else [head + big]):
            decoder.feed(chunk)
    assert info.value.error_class == "level" and info.value.element == "unit_size"
    assert info.value.byte_offset == len(head) + 1


def test_splitting_many_small_units_is_not_quadratic():
    """Found in the issue-8 audit: UnitReader._next_unit copied the whole
    input buffer for every unit, so one feed of n units cost O(n x stream
    size): 40000 units of 36 bytes (1.8 MB) took about 10 s, a 16 MB stream
    of small units many minutes. (Fixed: the reader keeps a start offset and
    copies only each unit's header and payload.)"""
    from mbmc.syntax.units import UnitReader

    def cpu_seconds(units: int) -> float:
        stream = STREAM_SIGNATURE + build_unit(0x20, b"x" * 36) * units
        start = time.process_time()
        assert len(list(UnitReader().feed(stream))) == units
        return time.process_time() - start
    # Four times the units: four times the CPU time if linear, sixteen if
    # quadratic. A ratio of CPU times, measured together, holds on a loaded machine.
    small, large = cpu_seconds(10000), cpu_seconds(40000)
    assert large < 8 * small + 0.5, f"10000 units: {small:.2f} s, 40000 units: {large:.2f} s"


def test_unit_size_code_longer_than_four_bytes_is_refused():
    with pytest.raises(BitstreamError) as info:
        StreamDecoder().feed(STREAM_SIGNATURE + bytes([1, 0x80, 0x80, 0x80, 0x80, 0x01]))
    assert info.value.element == "unit_size"


@pytest.mark.parametrize("changes, element", [
    ({"num_segments": (1 << 16) + 1}, "num_segments"),
    ({"first_frame": 1 << 24}, "first_frame"),
    ({"seg_group": 1 << 31}, "seg_group"),
])
def test_segment_counts_are_checked_before_use(changes, element):
    values = {"seg_group": 0, "first_frame": 0, "random_access": 1, "num_segments": 1, **changes}
    payload = write_until(SEGMENT_DATA_HEADER, values, pad=16)
    assert_refused(reseal(small_stream_units() + [(UNIT_SEGMENT_DATA, payload)]), ("level", "range"), element)


def test_seg_group_beyond_the_groups_is_refused():
    units = small_stream_units() + [segment_unit(5, 0, 1, bytes(8))]
    assert_refused(reseal(units), "range")


def test_lags_past_num_frames_are_refused_before_reconstruction():
    # An all-zero arithmetic payload decodes as lag 1, entry 0 for ever: 4000
    # segments from 32 bytes, far past num_frames = 10. (The check runs once the
    # unit is parsed; 65536 segments take about a second to parse.)
    units = small_stream_units(num_frames=10) + [segment_unit(0, 0, 4000, bytes(32))]
    err = assert_refused(reseal(units), "range")
    assert "past the last frame" in err.message


def test_arithmetic_decoder_overread_is_bounded():
    # More segments than the payload holds: the decoder reads at most
    # MAX_OVERREAD bytes past the end and reports a truncated payload.
    units = small_stream_units(num_frames=None) + [segment_unit(0, 0, 65536, bytes(4))]
    err = assert_refused(reseal(units), "truncated")
    assert err.unit == "segment_data"


def test_exp_golomb_prefix_longer_than_32_bits_is_refused():
    stream = reseal([(UNIT_SEQUENCE_HEADER, bytes([1, 2, 3]) + bytes(8) + b"\x80")])
    assert_refused(stream, "range", "frame_rate_num")


def test_unknown_unit_types_are_skipped():
    units = small_stream_units(num_frames=3) + [(0x55, b"future extension"),
                                                  segment_unit(0, 0, 1, b"\x00" * 8),
                                                  (UNIT_END_OF_STREAM, b"")]
    with bounded():
        try:
            decoded = decode_stream(reseal(units))
        except BitstreamError as err:   # lag decoded from zeros may not reach frame 2
            assert err.unit != "unknown_0x55", str(err)
        else:
            assert len(decoded.frames) == 3


def test_corrupt_unit_is_reported_with_offset_and_unit():
    data = bytearray(valid_stream("posture"))
    units = split_units(bytes(data))
    third = units[2]
    data[third.payload_offset] ^= 0x10
    with pytest.raises(BitstreamError) as info:
        decode_stream(bytes(data))
    assert info.value.error_class == "crc" and info.value.unit == third.name
    assert third.offset <= info.value.byte_offset < third.offset + len(third.payload) + 10


# -- mutated valid streams --------------------------------------------------------

kinds = st.sampled_from(sorted(STREAM_KINDS))
SETTINGS = settings(max_examples=40, deadline=None)


def _payload_units(data: bytes):
    return [(u.unit_type, u.payload) for u in split_units(data)]


@SETTINGS
@given(kinds, st.data())
def test_bit_flips(kind, data):
    stream = bytearray(valid_stream(kind))
    for _ in range(data.draw(st.integers(1, 4))):
        bit = data.draw(st.integers(0, 8 * len(stream) - 1))
        stream[bit // 8] ^= 1 << (bit % 8)
    with bounded():
        decode_or_error(bytes(stream))


@SETTINGS
@given(kinds, st.data())
def test_bit_flips_with_crcs_resealed(kind, data):
    """Flips inside one payload with the CRC recomputed, so the syntax and
    arithmetic-decoding layers see the damage."""
    units = _payload_units(valid_stream(kind))
    i = data.draw(st.integers(0, len(units) - 1))
    t, payload = units[i]
    if payload:
        payload = bytearray(payload)
        for _ in range(data.draw(st.integers(1, 3))):
            bit = data.draw(st.integers(0, 8 * len(payload) - 1))
            payload[bit // 8] ^= 1 << (bit % 8)
        units[i] = (t, bytes(payload))
    with bounded():
        decode_or_error(reseal(units))


@SETTINGS
@given(kinds, st.data())
@example("posture", None)
def test_truncations(kind, data):
    stream = valid_stream(kind)
    cut = len(stream) - 1 if data is None else data.draw(st.integers(0, len(stream) - 1))
    with bounded():
        with pytest.raises(MbmcError):
            decode_stream(stream[:cut])


@SETTINGS
@given(kinds, st.data())
def test_truncated_payloads_resealed(kind, data):
    units = _payload_units(valid_stream(kind))
    i = data.draw(st.integers(0, len(units) - 1))
    t, payload = units[i]
    units[i] = (t, payload[:data.draw(st.integers(0, max(len(payload) - 1, 0)))])
    with bounded():
        decode_or_error(reseal(units))


@SETTINGS
@given(kinds, st.data())
def test_dropped_duplicated_and_reordered_units(kind, data):
    units = _payload_units(valid_stream(kind))
    for _ in range(data.draw(st.integers(1, 3))):
        op = data.draw(st.sampled_from(["drop", "duplicate", "swap"]))
        i = data.draw(st.integers(0, len(units) - 1))
        if op == "drop" and len(units) > 1:
            del units[i]
        elif op == "duplicate":
            units.insert(data.draw(st.integers(0, len(units))), units[i])
        else:
            j = data.draw(st.integers(0, len(units) - 1))
            units[i], units[j] = units[j], units[i]
    with bounded():
        decode_or_error(reseal(units))


@SETTINGS
@given(kinds, kinds, st.data())
def test_spliced_streams(kind_a, kind_b, data):
    """Two streams' units interleaved (a live relay mixing two sources)."""
    a = _payload_units(valid_stream(kind_a))
    b = _payload_units(valid_stream(kind_b))
    takes = data.draw(st.lists(st.booleans(), min_size=len(a) + len(b), max_size=len(a) + len(b)))
    out = []
    for take_a in takes:
        source = a if (take_a and a) or not b else b
        out.append(source.pop(0))
    with bounded():
        decode_or_error(reseal(out))


@SETTINGS
@given(st.binary(max_size=2000))
@example(b"")
@example(b"\x01\x00" + bytes(4))
@example(b"\x01\xff\xff\xff\x07")
def test_random_bytes_after_the_signature(junk):
    with bounded():
        with pytest.raises(MbmcError):
            decode_stream(STREAM_SIGNATURE + junk)


@settings(max_examples=15, deadline=None)
@given(st.binary(max_size=600))
def test_random_payloads_in_every_unit_type(junk):
    """A valid header, then each unit type with random (CRC-correct) payload."""
    head = _payload_units(valid_stream("mixed"))[:1]
    for t in (UNIT_POSTURE_TABLE, UNIT_GESTURE_TABLE, 0x04, UNIT_SEGMENT_DATA, UNIT_END_OF_STREAM):
        with bounded():
            decode_or_error(reseal(head + [(t, junk)]))


# -- regression corpus and a bounded random-mutation pass -------------------------------

def corpus_files(target: str) -> list[Path]:
    d = CORPUS / target
    return sorted(d.iterdir()) if d.is_dir() else []


@pytest.mark.parametrize("path", corpus_files("decoder"), ids=lambda p: p.name)
def test_decoder_corpus(path):
    with bounded(5.0, 200):
        decode_or_error(path.read_bytes())


@pytest.mark.parametrize("path", corpus_files("bvh"), ids=lambda p: p.name)
def test_bvh_corpus(path):
    from mbmc.io.bvh import _decode, parse_bvh_text
    with bounded(5.0, 200):
        with contextlib.suppress(MbmcError):
            parse_bvh_text(_decode(path.read_bytes()), path=path.name)


def _mutate(units, rng: random.Random):
    units = list(units)
    i = rng.randrange(len(units))
    t, payload = units[i]
    op = rng.randrange(6)
    if op <= 2 and payload:
        buf = bytearray(payload)
        for _ in range(rng.randint(1, 4)):
            k = rng.randrange(len(buf))
            buf[k] = rng.choice([buf[k] ^ (1 << rng.randrange(8)), 0, 0xFF, rng.randrange(256)])
        units[i] = (t, bytes(buf))
    elif op == 3:
        units[i] = (t, payload[:rng.randrange(len(payload) + 1)])
    elif op == 4:
        units.insert(rng.randrange(len(units) + 1), units[rng.randrange(len(units))])
    elif len(units) > 1:
        del units[i]
    return units


def test_bounded_random_mutation_pass():
    """Structure-aware mutations as in tools/fuzz.py, fixed seed, no atheris."""
    rng = random.Random(8)
    sources = [_payload_units(valid_stream(k)) for k in sorted(STREAM_KINDS)]
    with bounded(None, MEMORY_MB):       # memory over the whole pass
        for _ in range(200):
            units = rng.choice(sources)
            for _ in range(rng.randint(1, 3)):
                units = _mutate(units, rng)
            with timed():
                decode_or_error(reseal(units))


def test_crc_is_zlib_crc32():
    # The reseal helper above and tools/fuzz.py rely on this (clause 6.1).
    unit = build_unit(0x10, b"abc")
    assert int.from_bytes(unit[-4:], "big") == zlib.crc32(b"abc", zlib.crc32(unit[:2]))
