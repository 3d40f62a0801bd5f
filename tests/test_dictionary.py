"""The layout's dictionary (7.3.6, 8.8.5, 9.9.5) on the encoder's side: which motion it
holds, which stretch the search finds, what its syntax costs, and that a stream predicted
from it decodes to the encoder's own reconstruction. The decoder's prediction is derived
by hand in test_transform_mode.py and in the conformance case st_transform_dictionary."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mbmc.decoder.decoder import TableLibrary, decode_stream
from mbmc.decoder.segments import KIND_TRANSFORM
from mbmc.encoder.dictionary import DictionarySearch, dictionary_entries, dictionary_payload, max_entries
from mbmc.encoder.encode import encode
from mbmc.encoder.layout_file import dictionary_array, family_layouts, layout_payload_ref
from mbmc.encoder.params import EncoderParams
from mbmc.encoder.prepare import prepare
from mbmc.encoder.rate_model import RateModel
from mbmc.encoder.stream_writer import CodedSegment, DictionaryShape, write_transform_segment
from mbmc.errors import BitstreamError
from mbmc.motion.builtin import builtin_motion
from test_rate_model import _Spy


def test_max_entries_follows_the_level():
    # level 2: MaxGestureEntries 256, MaxTableSamples 2^21; 64-frame entries of 132 DOFs:
    # 2^21 / (64 x 132) = 248.2 -> 248; of 20 DOFs the entry limit, 256; level 1 (64, 2^18)
    assert max_entries(132) == 248
    assert max_entries(20) == 256
    assert max_entries(132, level=1) == 31


def test_entries_start_at_zero_and_keep_rotations_continuous():
    # one clip of 6 frames and 2 DOFs, a rotation of 0.01 degree steps (a turn is 36000
    # samples) that crosses 180 degrees (17990 -> -17990 is +20 samples, not -35980) and a
    # translation, cut into entries of 3 frames: two entries, each from its own first frame
    clip = prepare(builtin_motion("walk", seconds=0.3))
    turn = 36000
    samples = np.array([[17970, 5], [17980, 6], [17990, 8], [-17990, 9], [-17980, 40], [-17975, 41]])
    clip = _with_samples(clip, samples, kinds=[0, 1])
    entries = dictionary_entries([clip], length=3)
    assert entries.tolist() == [[[0, 0], [10, 1], [20, 3]], [[0, 0], [10, 31], [15, 32]]]
    assert turn == 360 * 100


def test_entries_are_picked_evenly_over_the_clips():
    clip = _with_samples(prepare(builtin_motion("walk", seconds=0.3)),
                         np.arange(40)[:, None] * np.array([[1, 2]]), kinds=[1, 1])
    # 10 entries of 4 frames, 3 wanted: the first, the middle (round(4.5) = 4) and the last
    entries = dictionary_entries([clip], entries=3, length=4)
    assert entries.shape == (3, 4, 2)
    assert entries[:, 1].tolist() == [[1, 2]] * 3     # every entry from its first frame


def test_search_finds_the_stretch_a_block_copies():
    # a block whose motion from its last sample is exactly frames 5 .. 8 of entry 2 from frame 4
    rng = np.random.default_rng(3)
    entries = np.cumsum(rng.integers(-50, 50, (4, 16, 3)), axis=1)
    entries -= entries[:, :1]
    moved = entries[2, 5:9] - entries[2, 4]
    search = DictionarySearch(entries, np.ones(3))
    (source, pred), *_ = search.candidates(moved.astype(np.float64), 4)
    assert source == (2, 4)
    assert np.array_equal(pred, moved)
    # every candidate starts where the entry still holds the lag after it
    assert all(offset <= 16 - 1 - 4 for (_, offset), _ in search.candidates(moved.astype(np.float64), 4, count=8))


@pytest.mark.parametrize("used", [False, True])
def test_dictionary_bits_are_what_the_writer_codes(used):
    # after a history of segments, the price of the dictionary syntax is the -log2 p of
    # dict_flag that the writer codes, plus one bit per bypass bit of entry and offset:
    # 5 entries -> 3 bits, entries of 16 frames and lag 6 -> CeilLog2(10) = 4 bits
    entries = np.zeros((5, 16, 2), dtype=np.int64)
    rate = RateModel(2, entries)
    for source in ((1, 2), (), (4, 0)):
        rate.commit(CodedSegment(KIND_TRANSFORM, 6, levels=((1,), ()), dictionary=source))
    price = rate.dictionary_bits(6, used)
    spy = _Spy(rate.state.dict_flag)       # counts apart the bits coded with the dict_flag contexts
    segment = CodedSegment(KIND_TRANSFORM, 6, levels=((), ()), dictionary=(3, 9) if used else ())
    write_transform_segment(spy, rate.state, segment, DictionaryShape(entries, 16))
    assert spy.prefix_bits > 0
    assert math.isclose(price, spy.prefix_bits + (3 + 4 if used else 0), rel_tol=1e-9)
    # no flag where the entries are not longer than the lag
    assert rate.dictionary_bits(16, True) == 0.0


def _with_samples(clip, samples, kinds):
    from dataclasses import replace
    return replace(clip, samples=np.asarray(samples, dtype=np.int64), kinds=list(kinds),
                   steps=[(1, -2)] * len(kinds))


def _dictionary_layout(motions, length=40):
    clips = [prepare(builtin_motion(m, seconds=6.0)) for m in motions]
    values = dictionary_entries(clips, length=length)
    payload = dictionary_payload(values)
    return layout_payload_ref(family_layouts(clips, dictionary=payload)[0], payload, values)


def test_a_stream_predicted_from_the_dictionary_decodes_to_the_encoders_loop():
    ref = _dictionary_layout(["walk", "dance"])
    result = encode(builtin_motion("walk", seconds=3.0), EncoderParams(mode="transform", qp=40, rap_interval=1.0,
                                                                       layout=ref))
    assert any(s.dictionary for c in result.coded for s in c.segments)
    assert np.array_equal(result.encoder_reconstruction, result.reconstruction)
    # the decoder needs the dictionary: without it in the library the stream is refused
    library = TableLibrary()
    library.add(0x05, ref.payload)
    with pytest.raises(BitstreamError) as info:
        decode_stream(result.stream, library=library)
    assert info.value.error_class == "missing_table"


def test_the_dictionary_parsed_back_is_the_one_written():
    values = dictionary_entries([prepare(builtin_motion("dance", seconds=6.0))], length=40)
    assert np.array_equal(dictionary_array(dictionary_payload(values), values.shape[2]), values)


def test_mbmc_layout_writes_a_dictionary_that_streams_use(tmp_path, capsys):
    import json

    from mbmc.cli import main as cli_main
    from mbmc.io.bvh import write_bvh
    from mbmc.syntax.units import split_units
    paths = []
    for name in ("walk", "dance"):
        paths.append(str(tmp_path / f"{name}.bvh"))
        write_bvh(builtin_motion(name, seconds=6.0), paths[-1])
    family = tmp_path / "family.mbmc"
    assert cli_main.main(["layout", *paths, "-o", str(family), "--json", "--dictionary-entries", "4"]) == 0
    assert json.loads(capsys.readouterr().out)["dictionary_entries"] == 4
    # the header, the layout, then the dictionary: a gesture table of group 0 over every DOF
    assert [u.unit_type for u in split_units(family.read_bytes())] == [0x01, 0x05, 0x03]
    clip, out = tmp_path / "clip.bvh", tmp_path / "clip.mbmc"
    write_bvh(builtin_motion("walk", seconds=3.0), clip)
    assert cli_main.main(["encode", str(clip), "-o", str(out), "--layout", str(family), "--qp", "40"]) == 0
    trace = []
    from mbmc.decoder.decoder import load_table_library
    decode_stream(out.read_bytes(), library=load_table_library([family]), trace=trace)
    assert [e.value for e in trace if e.name == "dictionary.num_entries"] == [4]
    assert cli_main.main(["decode", str(out), "--tables", str(family), "-o", str(tmp_path / "clip.out.bvh")]) == 0
    capsys.readouterr()
    assert cli_main.main(["info", str(out), "--tables", str(family), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["dictionary"].startswith("4 entries of 64 frames")
    # --dictionary-entries 0 writes none; a negative count is a usage error
    assert cli_main.main(["layout", *paths, "-o", str(family), "--dictionary-entries", "0"]) == 0
    assert [u.unit_type for u in split_units(family.read_bytes())] == [0x01, 0x05]
    capsys.readouterr()
    assert cli_main.main(["layout", *paths, "-o", str(family), "--dictionary-entries", "-1"]) != 0
    assert "--dictionary-entries" in capsys.readouterr().err


def test_without_the_search_every_dict_flag_is_0():
    # EncoderParams.dictionary False (mbmc encode --no-dictionary): the layout still names the
    # dictionary, so the decoder reads dict_flag, and every one is 0; the stream still decodes
    # to the encoder's closed loop
    ref = _dictionary_layout(["walk", "dance"])
    result = encode(builtin_motion("walk", seconds=3.0), EncoderParams(mode="transform", qp=40, rap_interval=1.0,
                                                                       layout=ref, dictionary=False))
    trace = []
    decode_stream(result.stream, library=result.library, trace=trace)
    flags = [e.value for e in trace if e.name.endswith("dict_flag")]
    assert flags and not any(flags)
    assert np.array_equal(result.encoder_reconstruction, result.reconstruction)


def test_bench_dictionary_reports_ratios_on_builtin_motions(capsys):
    from conftest import tool_module
    assert tool_module("bench_dictionary").main(["--builtin", "--repeat", "1"]) == 0
    out = capsys.readouterr().out
    assert "encode:" in out and "decode:" in out and out.count("x") >= 2
