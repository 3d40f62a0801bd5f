"""Inputs that used to end in a traceback, an endless read or gigabytes of
memory (issue 15): each now gives one ``mbmc: error:`` line and exit 1,
in bounded memory, before any long work starts.

Runs ``mbmc.cli.main.main`` in-process with capsys; memory bounds are
tracemalloc peaks (allocation counts, not time).
"""

from __future__ import annotations

import tracemalloc
import warnings
from pathlib import Path

import pytest

from mbmc.cli import main as cli_main
from mbmc.io import bvh
from mbmc.syntax.units import split_units
from mbmc.writer.units import build_unit

TINY_HIERARCHY = ("HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n"
                  "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
                  "\tJOINT Chest\n\t{\n\t\tOFFSET {chest} \n\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n"
                  "\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 3 0\n\t\t}\n\t}\n}\n")


def run(argv, capsys) -> tuple[int, str, str]:
    code = cli_main.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def assert_one_line_error(code: int, err: str, *words: str) -> str:
    assert code == 1, err
    assert err.count("\n") == 1 and err.startswith("mbmc: error: "), err
    for w in words:
        assert w.lower() in err.lower(), err
    return err


def tiny_bvh(path: Path, *, frames: int = 20, frame_time: str = "0.0333333", chest: str = "0 10 0",
             value=lambda f, d: (f * (d + 1)) % 50) -> Path:
    text = TINY_HIERARCHY.replace("{chest}", chest) + f"MOTION\nFrames: {frames}\nFrame Time: {frame_time}\n"
    text += "".join(" ".join(str(value(f, d)) for d in range(9)) + "\n" for f in range(frames))
    path.write_text(text)
    return path


def chain_bvh(path: Path, depth: int) -> Path:
    """``depth`` joints, each the only child of the one before."""
    lines = ["HIERARCHY"]
    for i in range(depth):
        lines += [f"{'ROOT' if i == 0 else 'JOINT'} j{i}", "{", "OFFSET 0 1 0", "CHANNELS 1 Zrotation"]
    lines += ["}"] * depth + ["MOTION", "Frames: 2", "Frame Time: 0.04"] + [" ".join(["1"] * depth)] * 2
    path.write_text("\n".join(lines) + "\n")
    return path


def wide_bvh(path: Path, joints: int, channels: int = 3) -> Path:
    """A root with ``joints - 1`` children."""
    chan = " ".join(["Zrotation", "Xrotation", "Yrotation"][:channels])
    lines = ["HIERARCHY", "ROOT r", "{", "OFFSET 0 0 0", "CHANNELS 3 Zrotation Xrotation Yrotation"]
    for i in range(1, joints):
        lines += [f"JOINT j{i}", "{", "OFFSET 0 1 0", f"CHANNELS {channels} {chan}".rstrip(), "}"]
    dofs = 3 + channels * (joints - 1)
    lines += ["}", "MOTION", "Frames: 40", "Frame Time: 0.04"]
    lines += [" ".join(str((f + d) % 7) for d in range(dofs)) for f in range(40)]
    path.write_text("\n".join(lines) + "\n")
    return path


# -- tracebacks that became one-line errors ---------------------------------------------

def test_memory_error_is_one_line(monkeypatch, capsys, tmp_path):
    import mbmc.cli.info as info

    def exhausted(args):
        raise MemoryError()
    monkeypatch.setattr(info, "run", exhausted)
    code, _, err = run(["info", tiny_bvh(tmp_path / "c.bvh")], capsys)
    assert_one_line_error(code, err, "out of memory")


@pytest.mark.parametrize("depth", [1000, 10000])
def test_deeply_nested_bvh_is_refused_with_its_line(tmp_path, capsys, depth):
    code, _, err = run(["info", chain_bvh(tmp_path / "deep.bvh", depth)], capsys)
    assert_one_line_error(code, err, "deep.bvh:line", f"nested more than {bvh.MAX_JOINT_DEPTH} deep")


def test_the_deepest_allowed_chain_is_read(tmp_path):
    motion = bvh.read_bvh(chain_bvh(tmp_path / "deep.bvh", bvh.MAX_JOINT_DEPTH))
    assert motion.skeleton.num_joints == bvh.MAX_JOINT_DEPTH == 256


@pytest.mark.parametrize("frame_time", ["1e-300", "1e300", "1e-7", "3601"])
def test_frame_time_out_of_range_is_refused(tmp_path, capsys, frame_time):
    code, _, err = run(["encode", tiny_bvh(tmp_path / "c.bvh", frame_time=frame_time), "-o", tmp_path / "o.mbmc"],
                       capsys)
    assert_one_line_error(code, err, "c.bvh:line 18", "Frame Time must be a positive number of seconds")


@pytest.mark.parametrize("rate", ["1e-300", "1e308", "0.0009", "2e6"])
def test_frame_rate_option_out_of_range_is_refused(tmp_path, capsys, rate):
    code, _, err = run(["encode", tiny_bvh(tmp_path / "c.bvh"), "-o", tmp_path / "o.mbmc", "--frame-rate", rate],
                       capsys)
    assert_one_line_error(code, err, "--frame-rate", "the rates a stream can hold")
    assert not (tmp_path / "o.mbmc").exists()


def test_clip_that_resamples_to_one_frame_is_refused(tmp_path, capsys):
    clip = tiny_bvh(tmp_path / "c.bvh", frames=3, frame_time="0.01")   # 20 ms at 100 Hz
    code, _, err = run(["encode", clip, "-o", tmp_path / "o.mbmc"], capsys)
    assert_one_line_error(code, err, "3 frames at 100 Hz become 1 at 30 Hz", "at least 2")


@pytest.mark.parametrize("chest", ["1e308 0 0", "0 -214749 0"])
def test_offset_a_stream_cannot_hold_is_refused(tmp_path, capsys, chest):
    code, _, err = run(["encode", tiny_bvh(tmp_path / "c.bvh", chest=chest), "-o", tmp_path / "o.mbmc"], capsys)
    assert_one_line_error(code, err, "joint 'Chest': OFFSET", "largest offset a stream can hold")


def test_largest_offset_a_stream_holds_is_coded(tmp_path, capsys):
    code, _, err = run(["encode", tiny_bvh(tmp_path / "c.bvh", chest="0 -214748 0"), "-o", tmp_path / "o.mbmc"],
                       capsys)
    assert code == 0, err


@pytest.mark.parametrize("value", ["1e308", "-1e308", "1.5e9"])
@pytest.mark.parametrize("dof", [0, 4])   # a translation and a rotation
def test_huge_values_are_refused_without_numpy_warnings(tmp_path, capsys, value, dof):
    clip = tiny_bvh(tmp_path / "c.bvh", value=lambda f, d: value if d == dof and f % 2 else "0")
    with warnings.catch_warnings():
        warnings.simplefilter("error")   # a RuntimeWarning would now be a traceback
        code, _, err = run(["encode", clip, "-o", tmp_path / "o.mbmc"], capsys)
    assert_one_line_error(code, err, f"value {float(value):g}", "cannot be coded")


# -- errors name the file ----------------------------------------------------------------

def resealed(stream: bytes, index: int, payload: bytes) -> bytes:
    units = [(u.unit_type, u.payload) for u in split_units(stream)]
    units[index] = (units[index][0], payload)
    return stream[:4] + b"".join(build_unit(t, p) for t, p in units)


@pytest.fixture(scope="module")
def walk_stream() -> bytes:
    from mbmc.encoder.encode import encode
    from mbmc.motion.builtin import builtin_motion
    return encode(builtin_motion("walk", seconds=0.3)).stream


@pytest.mark.parametrize("command", ["decode", "trace"])
def test_errors_inside_a_payload_name_the_file(tmp_path, capsys, walk_stream, command):
    header = split_units(walk_stream)[0].payload
    bad = tmp_path / "bad.mbmc"
    bad.write_bytes(resealed(walk_stream, 0, header[:3]))   # the bit reader runs out inside the header
    argv = [command, bad] + (["-o", tmp_path / "o.raw"] if command == "decode" else [])
    code, _, err = run(argv, capsys)
    assert code == 1 and f"mbmc: error: {bad}, byte " in err and "[truncated]" in err, err


def test_errors_inside_a_table_file_name_it(tmp_path, capsys):
    good = tmp_path / "t.mbmc"
    code, _, err = run(["train", "builtin:walk", "-o", good], capsys)
    assert code == 0, err
    data = good.read_bytes()
    header = split_units(data)[0].payload
    bad = tmp_path / "bad_tables.mbmc"
    bad.write_bytes(resealed(data, 0, header[:3]))
    code, _, err = run(["encode", "builtin:walk", "-o", tmp_path / "o.mbmc", "--tables", bad], capsys)
    assert_one_line_error(code, err, f"{bad}, byte")


# -- input size --------------------------------------------------------------------------

@pytest.mark.parametrize("path", ["/dev/null", "."])
def test_non_regular_files_are_refused_before_reading(capsys, path):
    code, _, err = run(["info", path], capsys)
    assert_one_line_error(code, err, "not a regular file")


def test_bvh_input_size_limit(tmp_path, capsys, monkeypatch):
    clip = tiny_bvh(tmp_path / "c.bvh")
    monkeypatch.setattr(bvh, "MAX_BVH_BYTES", clip.stat().st_size - 1)
    code, _, err = run(["info", clip], capsys)
    assert_one_line_error(code, err, f"{clip.stat().st_size} bytes is more than")


def test_hierarchy_without_motion_is_not_buffered_endlessly(tmp_path, monkeypatch):
    monkeypatch.setattr(bvh, "MAX_HIERARCHY_CHARS", 1000)
    path = tmp_path / "junk.bvh"
    path.write_text("HIERARCHY\n" + "junk\n" * 1000)
    with pytest.raises(bvh.BvhError, match="no MOTION line in the first 1000 characters"):
        bvh.read_bvh(path)


@pytest.mark.parametrize("command", ["encode", "train"])
def test_skeleton_beyond_every_level_is_refused_before_training(tmp_path, capsys, monkeypatch, command):
    import mbmc.encoder.encode as encode_module
    import mbmc.encoder.training as training

    def no_training(*args, **kwargs):
        raise AssertionError("training started on a skeleton no level allows")
    monkeypatch.setattr(training, "train_tables", no_training)
    monkeypatch.setattr(encode_module, "train_tables", no_training)
    clip = wide_bvh(tmp_path / "wide.bvh", 10000)
    code, _, err = run([command, clip, "-o", tmp_path / "o.mbmc"], capsys)
    assert_one_line_error(code, err, "30000 DOFs", "MaxDofs of level 3")


def test_joints_beyond_every_level_are_refused_unless_the_skeleton_is_left_out(tmp_path, capsys):
    clip = wide_bvh(tmp_path / "wide.bvh", 300, channels=0)   # 300 joints, 3 DOFs
    code, _, err = run(["encode", clip, "-o", tmp_path / "o.mbmc"], capsys)
    assert_one_line_error(code, err, "300 joints", "MaxJoints of level 3", "--no-skeleton")
    code, _, err = run(["encode", clip, "-o", tmp_path / "o.mbmc", "--no-skeleton", "--mode", "hybrid"], capsys)
    assert code == 0, err


def test_bvh_parse_peak_memory_is_within_three_times_the_file(tmp_path):
    from mbmc.motion.builtin import builtin_motion
    path = tmp_path / "long.bvh"
    bvh.write_bvh(builtin_motion("walk", seconds=240), path)
    size = path.stat().st_size
    assert size > 5e6
    tracemalloc.start()
    try:
        motion = bvh.read_bvh(path)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak <= 3 * size, f"peak {peak / size:.2f} x the file size"


# -- decode output memory ----------------------------------------------------------------------

FRAMES = 30_000


@pytest.fixture(scope="module")
def long_stream(tmp_path_factory) -> Path:
    from mbmc.conformance.stress import generate
    recipe = {"seed": 4, "profile": 0, "level": 3, "num_dofs": 1, "num_groups": 1, "modes": [0],
              "lag_bits": "max", "lags": "max", "frames": FRAMES, "posture_entries": 2,
              "values": "random", "indices": "random", "units_per_group": 32}
    path = tmp_path_factory.mktemp("long") / "long.mbmc"
    path.write_bytes(generate(recipe).stream)
    return path


@pytest.mark.parametrize("suffix", [".raw", ".exr"])
def test_decode_memory_is_bounded_by_a_unit_not_the_stream(tmp_path, long_stream, suffix):
    from mbmc.cli.decode import decode_file
    from mbmc.decoder.decoder import TableLibrary, decode_stream
    from mbmc.io.exr import read_samples_exr
    from mbmc.io.raw import raw_md5, read_raw
    out = tmp_path / f"o{suffix}"
    tracemalloc.start()
    try:
        _, sink = decode_file(str(long_stream), str(out), TableLibrary())
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    # Whole-stream decoding keeps ~100 bytes a sample (3 MB here); a unit holds ~1000 frames.
    limit = 1e6 if suffix == ".raw" else 1e6 + 4 * FRAMES * 2.5   # an EXR needs the table: int32, grown
    assert peak < limit, f"peak {peak / 1e6:.1f} MB"
    want = decode_stream(long_stream.read_bytes()).samples()
    got = read_raw(out, 1) if suffix == ".raw" else read_samples_exr(out).samples
    assert sink.frames == len(want) == FRAMES and raw_md5(got) == raw_md5(want) == sink.samples_md5()


def test_unit_pieces_never_cross_a_unit_boundary(walk_stream):
    import io
    from mbmc.io.stream_chunks import unit_pieces
    ends = {u.offset + len(build_unit(u.unit_type, u.payload)) for u in split_units(walk_stream)}
    pieces = list(unit_pieces(io.BytesIO(walk_stream), max_piece=7))
    assert b"".join(pieces) == walk_stream
    position, boundaries = 0, set()
    for p in pieces:
        assert len(p) <= 7 or position == 0
        position += len(p)
        boundaries.add(position)
    assert ends <= boundaries


@pytest.mark.parametrize("tail", [b"\x01", b"\x01\x80", b"\x01\x80\x80\x80\x80\x01junk", b"\x02\x05abc"])
def test_unit_pieces_pass_broken_framing_on_whole(tail):
    import io
    from mbmc.io.stream_chunks import unit_pieces
    data = b"MBMC" + build_unit(1, b"xyz") + tail
    assert b"".join(unit_pieces(io.BytesIO(data))) == data



def test_exr_output_beyond_its_sample_limit_is_refused_while_decoding(tmp_path, long_stream, monkeypatch):
    import mbmc.io.decoded_sink as sink
    from mbmc.cli.decode import decode_file
    from mbmc.decoder.decoder import TableLibrary
    from mbmc.errors import ParameterError
    monkeypatch.setattr(sink, "MAX_SAMPLES", 5000)   # the stream decodes to 30000
    with pytest.raises(ParameterError, match="more than 5000 samples"):
        decode_file(str(long_stream), str(tmp_path / "o.exr"), TableLibrary())
    assert list(tmp_path.iterdir()) == []
