"""CLI errors and output safety (issue 8).

* Out-of-range parameters, unknown names and missing files give one line
  ``mbmc: error: ...`` and exit 1 (bad input) or 2 (argparse usage error),
  never a traceback.
* No data loss: an output that fails midway (the disk fills, the user hits
  Ctrl-C) leaves an existing good file as it was and no temporary behind.

Runs ``mbmc.cli.main.main`` in-process with capsys.
"""

from __future__ import annotations

import errno
import functools
import importlib
import pathlib

import pytest

from mbmc.cli import main as cli_main
from mbmc.io.bvh import format_bvh
from mbmc.motion.builtin import builtin_motion


@pytest.fixture(autouse=True)
def importable_subcommands(monkeypatch):
    """Drop subcommands whose module is not there yet (another change in progress)."""
    present = []
    for name in cli_main.SUBCOMMANDS:
        try:
            importlib.import_module(f"mbmc.cli.{name}")
        except ImportError:
            continue
        present.append(name)
    monkeypatch.setattr(cli_main, "SUBCOMMANDS", present)


def run(argv, capsys) -> tuple[int, str, str]:
    try:
        code = cli_main.main([str(a) for a in argv])
    except SystemExit as exc:   # argparse usage errors
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


def assert_one_line_error(code: int, err: str, expected_code: int, words: str = "") -> None:
    assert code == expected_code, err
    assert "Traceback" not in err, err
    lines = [line for line in err.splitlines() if line.startswith("mbmc: error: ")]
    assert len(lines) == 1, err
    assert words.lower() in lines[0].lower(), err
    if expected_code == 1:
        assert err == lines[0] + "\n", err   # nothing but the one line


@functools.lru_cache(maxsize=None)
def clip_text() -> str:
    """Half a second of the built-in walk at 60 Hz, as BVH."""
    return format_bvh(builtin_motion("walk", seconds=0.5, frame_rate=60.0), precision=3)


@pytest.fixture
def clip(tmp_path) -> pathlib.Path:
    path = tmp_path / "walk.bvh"
    path.write_text(clip_text())
    return path


@pytest.mark.parametrize("options, code, words", [
    (["--distance", "-1"], 1, "--distance"),
    (["--distance", "nan"], 1, "--distance"),
    (["--quality", "200"], 1, "--quality"),
    (["--quality", "-0.5"], 1, "--quality"),
    (["--lag-bits", "99"], 1, "lag bits"),
    (["--lag-bits", "0"], 1, "lag bits"),
    (["--frame-rate", "-5"], 1, "--frame-rate"),
    (["--frame-rate", "nan"], 1, "--frame-rate"),
    (["--coefficients", "99"], 1, "--coefficients"),
    (["--blend", "-1"], 1, "--blend"),
    (["--max-entries", "0"], 1, "entries"),
    (["--gesture-entries", "5000"], 1, "entries"),
    (["--live", "--unit-frames", "0"], 1, "--unit-frames"),
    (["--group-modes", "bogus"], 1, "--group-modes"),
    (["--group-modes", "torso=bogus"], 1, "--group-modes"),
    (["--level", "9"], 2, "--level"),
    (["--mode", "fancy"], 2, "--mode"),
    (["--distance", "far"], 2, "--distance"),
    (["--lag-bits", "3.5"], 2, "--lag-bits"),
])
def test_encoder_parameters_out_of_range(clip, tmp_path, capsys, options, code, words):
    out = tmp_path / "out.mbmc"
    got, _, err = run(["encode", clip, "-o", out, *options], capsys)
    assert_one_line_error(got, err, code, words)
    assert not out.exists()


def test_frame_rate_zero_keeps_the_input_rate(clip, tmp_path, capsys):
    code, out, _ = run(["encode", "--help"], capsys)
    assert code == 0 and "0 keeps the input rate" in " ".join(out.split())
    code, out, err = run(["encode", clip, "-o", tmp_path / "out.mbmc", "--frame-rate", "0", "--json"], capsys)
    assert code == 0, err
    import json
    assert json.loads(out)["frame_rate"] == 60.0


def test_level_too_low_for_the_stream(clip, tmp_path, capsys):
    code, _, err = run(["encode", clip, "-o", tmp_path / "o.mbmc", "--level", "1", "--max-entries", "4096"],
                       capsys)
    if code != 0:   # only when the tables do not fit level 1
        assert_one_line_error(code, err, 1, "level")


@pytest.mark.parametrize("argv, code, words", [
    (["encode", "builtin:nosuch", "-o", "{tmp}/o.mbmc"], 1, "nosuch"),
    (["encode", "{tmp}/missing.bvh", "-o", "{tmp}/o.mbmc"], 1, "missing.bvh"),
    (["encode", "{clip}", "-o", "{tmp}/o.mbmc", "--tables", "{tmp}/missing.mbmc"], 1, "missing.mbmc"),
    (["encode", "{clip}"], 2, "--output"),
    (["decode", "{tmp}/missing.mbmc", "-o", "{tmp}/o.exr"], 1, "missing.mbmc"),
    (["decode", "{clip}", "-o", "{tmp}/o.exr"], 1, "signature"),
    (["decode", "{tmp}/x.mbmc", "-o", "{tmp}/o.wav"], 1, "output must end in one of"),
    (["decode", "{tmp}/x.mbmc", "-o", "{tmp}/o"], 1, "output must end in one of"),
    (["frobnicate"], 2, "invalid choice"),
])
def test_bad_names_and_missing_files(clip, tmp_path, capsys, argv, code, words):
    (tmp_path / "x.mbmc").write_bytes(b"MBMC")
    argv = [a.format(tmp=tmp_path, clip=clip) for a in argv]
    got, _, err = run(argv, capsys)
    assert_one_line_error(got, err, code, words)


def test_decode_of_a_corrupt_stream_names_the_place(tmp_path, capsys):
    from mbmc.encoder.encode import encode
    stream = bytearray(encode(builtin_motion("walk", seconds=0.3)).stream)
    stream[len(stream) // 2] ^= 0xFF
    path = tmp_path / "bad.mbmc"
    path.write_bytes(bytes(stream))
    code, _, err = run(["decode", path, "-o", tmp_path / "o.raw"], capsys)
    assert_one_line_error(code, err, 1, "[crc]")
    assert str(path) in err and "byte " in err and "unit " in err


# -- no data loss ------------------------------------------------------------

GOOD = b"a good file from an earlier run\n"


def leftovers(directory: pathlib.Path, name: str) -> list[str]:
    """Temporaries of atomic_path are named .<name>.XXXX<suffix>."""
    return [p.name for p in directory.iterdir() if p.name.startswith(f".{name}.")]


def failing_after(real, fail_with: BaseException):
    """A writer that writes half of what it was given, then fails."""
    def write(self, data, *args, **kwargs):
        real(self, data[:len(data) // 2], *args, **kwargs)
        raise fail_with
    return write


@pytest.mark.parametrize("failure, code", [
    (OSError(errno.ENOSPC, "No space left on device"), 1),
    (KeyboardInterrupt(), 130),
])
def test_failed_encode_keeps_the_old_stream(clip, tmp_path, capsys, monkeypatch, failure, code):
    out = tmp_path / "out.mbmc"
    out.write_bytes(GOOD)
    monkeypatch.setattr(pathlib.Path, "write_bytes", failing_after(pathlib.Path.write_bytes, failure))
    got, _, err = run(["encode", clip, "-o", out], capsys)
    monkeypatch.undo()
    assert got == code, err
    assert "Traceback" not in err
    assert out.read_bytes() == GOOD
    assert leftovers(tmp_path, out.name) == []


@pytest.fixture
def stream_file(tmp_path) -> pathlib.Path:
    from mbmc.encoder.encode import encode
    path = tmp_path / "in.mbmc"
    path.write_bytes(encode(builtin_motion("walk", seconds=0.3)).stream)
    return path


class _HalfWritingFile:
    """An open file whose first write stores half its data, then fails (disk full)."""

    def __init__(self, f):
        self.f = f

    def write(self, data):
        self.f.write(data[:len(data) // 2])
        raise OSError(errno.ENOSPC, "No space left on device")

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return self.f.__exit__(*exc)


def _fail_raw_writes(monkeypatch):
    # Raw output is written a batch of frames at a time to an open file (mbmc.io.decoded_sink).
    import mbmc.io.decoded_sink as sink
    monkeypatch.setattr(sink, "open", lambda path, mode: _HalfWritingFile(open(path, mode)), raising=False)


def _fail_text_writes(monkeypatch):
    monkeypatch.setattr(pathlib.Path, "write_text", failing_after(
        pathlib.Path.write_text, OSError(errno.ENOSPC, "No space left on device")))


@pytest.mark.parametrize("suffix, fail_writes", [(".raw", _fail_raw_writes), (".bvh", _fail_text_writes)])
def test_failed_decode_keeps_the_old_output(stream_file, tmp_path, capsys, monkeypatch, suffix, fail_writes):
    out = tmp_path / f"out{suffix}"
    out.write_bytes(GOOD)
    fail_writes(monkeypatch)
    got, _, err = run(["decode", stream_file, "-o", out], capsys)
    monkeypatch.undo()
    assert_one_line_error(got, err, 1, "space")
    assert out.read_bytes() == GOOD
    assert leftovers(tmp_path, out.name) == []


def test_failed_exr_write_keeps_the_old_output(stream_file, tmp_path, capsys, monkeypatch):
    import mbmc.io.exr as exr

    class HalfWrittenFile:
        def __init__(self, header, channels):
            pass

        def write(self, filename):
            pathlib.Path(filename).write_bytes(b"\x76\x2f\x31\x01 partial")
            raise RuntimeError("disk full")

    monkeypatch.setattr(exr.OpenEXR, "File", HalfWrittenFile)
    out = tmp_path / "out.exr"
    out.write_bytes(GOOD)
    got, _, err = run(["decode", stream_file, "-o", out], capsys)
    assert_one_line_error(got, err, 1, "disk full")
    assert out.read_bytes() == GOOD
    assert leftovers(tmp_path, out.name) == []


def test_decode_error_leaves_no_output(tmp_path, capsys):
    """A stream that fails to decode writes nothing at all (frames go to a
    temporary file as they are decoded; it is removed on the error)."""
    bad = tmp_path / "bad.mbmc"
    bad.write_bytes(b"MBMC\x01\x02")
    out = tmp_path / "o.raw"
    code, _, err = run(["decode", bad, "-o", out], capsys)
    assert_one_line_error(code, err, 1, "truncated")
    assert not out.exists() and leftovers(tmp_path, out.name) == []
