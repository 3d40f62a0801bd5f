"""Hostile and broken BVH input (issue 8): every failure is a BvhError that
names the line, found quickly, and ``mbmc encode`` turns motions too short
to code into a one-line error.

tests/test_bvh.py covers the reader's accepted dialects; this file is about
what it must refuse.
"""

from __future__ import annotations

import functools

import pytest
from hypothesis import example, given, settings, strategies as st

from mbmc.cli.main import main
from mbmc.errors import BvhError
from mbmc.io.bvh import format_bvh, parse_bvh_text, read_bvh
from mbmc.motion.builtin import builtin_motion
from mbmc.motion.motion import Motion

SMALL = """HIERARCHY
ROOT Hips
{
\tOFFSET 0 0 0
\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
\tJOINT Leg
\t{
\t\tOFFSET 0 -10 0
\t\tCHANNELS 3 Zrotation Xrotation Yrotation
\t\tEnd Site
\t\t{
\t\t\tOFFSET 0 -5 0
\t\t}
\t}
}
MOTION
Frames: 3
Frame Time: 0.0333333
0 90 0 1 2 3 4 5 6
0.5 90 0 1 2 3 4 5 6
1 90 0 1 2 3 4 5 6
"""
LINES = SMALL.splitlines()
FIRST_FRAME_LINE = LINES.index("Frame Time: 0.0333333") + 2   # 1-based


def with_line(text: str, line: int, new: str) -> str:
    lines = text.splitlines()
    lines[line - 1] = new
    return "\n".join(lines) + "\n"


def refused(text: str, line: int | None = None, words: str = "") -> BvhError:
    with pytest.raises(BvhError) as info:
        parse_bvh_text(text, path="clip.bvh")
    err = info.value
    assert err.line is not None, str(err)
    if line is not None:
        assert err.line == line, str(err)
    assert words.lower() in str(err).lower(), str(err)
    assert str(err).startswith(f"clip.bvh:line {err.line}"), str(err)
    return err


def test_the_base_file_is_valid():
    assert parse_bvh_text(SMALL).num_frames == 3


@pytest.mark.parametrize("token", ["nan", "NaN", "inf", "-inf", "Infinity", "1e999", "-1e400", "1_000",
                                   "0x10", "--1", "1.2.3", ""])
def test_non_finite_or_malformed_values_name_their_line(token):
    line = FIRST_FRAME_LINE + 1
    values = LINES[line - 1].split()
    values[4] = token
    text = with_line(SMALL, line, " ".join(values))
    if token == "":
        refused(text, line, "values")   # one value short
    else:
        refused(text, line)


@pytest.mark.parametrize("token", ["nan", "inf", "1e999"])
def test_non_finite_offsets_and_frame_time(token):
    refused(with_line(SMALL, 8, f"\t\tOFFSET 0 {token} 0"), 8, "OFFSET")
    refused(with_line(SMALL, FIRST_FRAME_LINE - 1, f"Frame Time: {token}"), FIRST_FRAME_LINE - 1)


@pytest.mark.parametrize("line, new, words", [
    (5, "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation", "count says 6"),
    (5, "\tCHANNELS 2 Xposition Yposition Zposition", "count says 2"),
    (5, "\tCHANNELS 9 Xposition Yposition Zposition Zrotation Xrotation Yrotation a b c", "more than 6"),
    (5, "\tCHANNELS -1", "channel count"),
    (5, "\tCHANNELS \u00b3 Xposition Yposition Zposition", "channel count"),  # found by the fuzzer
    (9, "\t\tCHANNELS 3 Zrotation Xrotation Wrotation", "unknown channel"),
    (9, "\t\tCHANNELS 3 Zrotation Zrotation Yrotation", "twice"),
])
def test_channel_declarations_that_disagree(line, new, words):
    refused(with_line(SMALL, line, new), line, words)


def test_frame_lines_that_disagree_with_the_hierarchy():
    # The hierarchy declares 9 channels; a frame line with 8 or 10 is refused there.
    line = FIRST_FRAME_LINE + 2
    refused(with_line(SMALL, line, "1 90 0 1 2 3 4 5"), line, "8 values, expected 9")
    refused(with_line(SMALL, line, "1 90 0 1 2 3 4 5 6 7"), line, "10 values, expected 9")
    # Dropping a channel from the hierarchy makes every frame line too long.
    text = with_line(SMALL, 9, "\t\tCHANNELS 2 Zrotation Xrotation")
    refused(text, FIRST_FRAME_LINE, "9 values, expected 8")


@pytest.mark.parametrize("frames", ["999999999999", "1" + "0" * 100, "4"])
def test_absurd_frame_counts_are_refused_without_allocating(frames):
    import tracemalloc
    line = FIRST_FRAME_LINE - 2
    tracemalloc.start()
    try:
        refused(with_line(SMALL, line, f"Frames: {frames}"), line, "truncated")
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 1e6, f"{peak} bytes allocated for a 3-frame file"


@pytest.mark.parametrize("frames", ["-3", "3.5", "\u00b2", "three", ""])
def test_malformed_frame_counts(frames):
    line = FIRST_FRAME_LINE - 2
    refused(with_line(SMALL, line, f"Frames: {frames}"), line)


def test_more_frame_lines_than_declared():
    line = FIRST_FRAME_LINE - 2
    refused(with_line(SMALL, line, "Frames: 2"), FIRST_FRAME_LINE + 2, "beyond Frames: 2")


@pytest.mark.parametrize("cut_line", range(1, len(LINES)))
def test_truncated_at_every_line(cut_line):
    """A file cut after any line is refused with a line inside the file (or
    read, when the cut falls after a complete frame line and Frames agrees)."""
    text = "\n".join(LINES[:cut_line]) + "\n"
    with pytest.raises(BvhError) as info:
        parse_bvh_text(text, path="clip.bvh")
    assert info.value.line is not None and 1 <= info.value.line <= cut_line, str(info.value)


@functools.lru_cache(maxsize=None)
def walk_text() -> str:
    m = builtin_motion("walk", seconds=0.2)
    return format_bvh(m, precision=3)


@settings(max_examples=60, deadline=None)
@given(st.data())
@example(None)
def test_truncated_at_any_character(data):
    text = walk_text()
    cut = len(text) - 3 if data is None else data.draw(st.integers(0, len(text) - 1))
    truncated = text[:cut]
    try:
        motion = parse_bvh_text(truncated, path="clip.bvh")
    except BvhError as err:
        assert err.line is not None and 1 <= err.line <= truncated.count("\n") + 1, str(err)
    else:
        # Only a cut inside the last number of the last frame line can still parse.
        assert motion.num_frames == parse_bvh_text(text).num_frames
        assert cut > text.rstrip().rfind("\n")


def _is_number(word: str) -> bool:
    try:
        float(word)
    except ValueError:
        return False
    return True


@settings(max_examples=60, deadline=None)
@given(st.data(), st.sampled_from(["nan", "inf", "-inf", "1e999", "x", "{", "}", "MOTION", "ROOT"]))
def test_a_bad_token_anywhere_is_refused_at_its_line(data, token):
    lines = walk_text().splitlines()
    candidates = [i for i, line in enumerate(lines) if any(_is_number(w) for w in line.split())]
    i = data.draw(st.sampled_from(candidates))
    words = lines[i].split()
    k = data.draw(st.sampled_from([k for k, w in enumerate(words) if _is_number(w)]))
    words[k] = token
    lines[i] = " ".join(words)
    with pytest.raises(BvhError) as info:
        parse_bvh_text("\n".join(lines) + "\n", path="clip.bvh")
    # Braces and keywords can upset the structure: the error may come at a later line.
    assert info.value.line is not None and info.value.line >= min(i + 1, 2), str(info.value)
    if token in ("nan", "inf", "-inf", "1e999", "x") and i + 1 > walk_text().splitlines().index("MOTION"):
        assert info.value.line == i + 1, str(info.value)


def test_zero_frames_read_but_are_too_short_to_encode(tmp_path, capsys):
    head = SMALL.split("MOTION")[0]
    path = tmp_path / "zero.bvh"
    path.write_text(head + "MOTION\nFrames: 0\nFrame Time: 0.0333333\n")
    assert read_bvh(path).num_frames == 0   # a rest pose file is valid BVH
    out = tmp_path / "zero.mbmc"
    assert main(["encode", str(path), "-o", str(out)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("mbmc: error: ") and err.count("\n") == 1 and "frames" in err, err
    assert not out.exists()


def test_one_frame_is_too_short_to_encode(tmp_path, capsys):
    head = SMALL.split("MOTION")[0]
    path = tmp_path / "one.bvh"
    path.write_text(head + "MOTION\nFrames: 1\nFrame Time: 0.0333333\n0 90 0 1 2 3 4 5 6\n")
    out = tmp_path / "one.mbmc"
    assert main(["encode", str(path), "-o", str(out)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("mbmc: error: ") and err.count("\n") == 1 and "frames" in err, err
    assert not out.exists()


def test_encode_of_a_broken_bvh_is_one_line_with_the_line(tmp_path, capsys):
    path = tmp_path / "nan.bvh"
    path.write_text(with_line(SMALL, FIRST_FRAME_LINE, "0 nan 0 1 2 3 4 5 6"))
    assert main(["encode", str(path), "-o", str(tmp_path / "x.mbmc")]) == 1
    err = capsys.readouterr().err
    assert err == f"mbmc: error: {path}:line {FIRST_FRAME_LINE}: value 2: expected a number, found 'nan'\n"


def test_binary_garbage_is_refused(tmp_path):
    path = tmp_path / "garbage.bvh"
    path.write_bytes(bytes(range(256)) * 4)
    with pytest.raises(BvhError) as info:
        read_bvh(path)
    assert info.value.line == 1


def test_motion_of_non_finite_values_cannot_be_written():
    # The writer refuses what the reader would refuse (so a round trip never fails late).
    from mbmc.errors import ParameterError
    m = parse_bvh_text(SMALL)
    values = m.values.copy()
    values[1, 3] = float("nan")
    with pytest.raises(ParameterError):
        format_bvh(Motion(m.skeleton, m.frame_rate, values))
