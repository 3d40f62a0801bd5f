"""Decoded-sample files: OpenEXR layout and the raw form with its MD5."""

from __future__ import annotations

import hashlib
import shutil
import struct
import subprocess

import numpy as np
import OpenEXR
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from mbmc.errors import ExrError, MbmcError, ParameterError
from mbmc.io.exr import read_samples_exr, samples_to_float, write_samples_exr
from mbmc.io.raw import RawError, raw_bytes, raw_md5, read_raw, write_raw

INT32_MIN, INT32_MAX = -(2**31), 2**31 - 1
int32_tables = arrays(np.int32, st.tuples(st.integers(0, 12), st.integers(1, 9)),
                      elements=st.integers(INT32_MIN, INT32_MAX))


def metadata(dofs, **changes):
    meta = dict(dof_names=[f"joint{i}.Zrotation" for i in range(dofs)],
                dof_units=["deg"] * dofs, dof_steps=[0.01 * (i + 1) for i in range(dofs)],
                frame_rate_num=30, frame_rate_den=1)
    meta.update(changes)
    return meta


def extremes_table():
    return np.array([[INT32_MIN, INT32_MAX, 0], [-1, 1, 123456789], [INT32_MAX, INT32_MIN, -7]],
                    dtype=np.int32)


def independent_raw(table) -> bytes:
    """The raw form written out with struct, not with the code under test."""
    flat = [int(v) for v in np.asarray(table).ravel(order="C")]
    return struct.pack(f"<{len(flat)}i", *flat)


# --- raw --------------------------------------------------------------------


def test_raw_form_is_little_endian_frame_major():
    table = np.array([[1, -2], [256, INT32_MIN]], dtype=np.int64)
    assert raw_bytes(table) == (b"\x01\x00\x00\x00" b"\xfe\xff\xff\xff"
                                b"\x00\x01\x00\x00" b"\x00\x00\x00\x80")


def test_raw_md5_is_stable():
    table = extremes_table()
    assert raw_md5(table) == hashlib.md5(independent_raw(table)).hexdigest()
    # Pinned: computed once with hashlib over struct.pack("<9i", ...).
    assert raw_md5(table) == "66e2a9dc7f7eb9a25066b973aca113d6"
    assert raw_md5(np.zeros((0, 3), dtype=np.int32)) == "d41d8cd98f00b204e9800998ecf8427e"


@settings(max_examples=50, deadline=None)
@given(int32_tables)
@example(extremes_table())
def test_raw_round_trip(tmp_path_factory, table):
    path = tmp_path_factory.mktemp("raw") / "samples.raw"
    write_raw(path, table)
    assert path.read_bytes() == independent_raw(table)
    back = read_raw(path, table.shape[1])
    assert back.dtype == np.int32 and back.shape == table.shape
    np.testing.assert_array_equal(back, table)
    assert raw_md5(table) == hashlib.md5(independent_raw(table)).hexdigest()


@pytest.mark.parametrize("bad", [np.zeros((2, 2)), np.zeros((2, 2), dtype=bool), np.arange(4),
                                 np.array([[2**31]]), np.array([[INT32_MIN - 1]]),
                                 np.array([[1, "a"]], dtype=object)])
def test_raw_rejects_non_int32_tables(bad):
    with pytest.raises(ParameterError):
        raw_bytes(bad)


def test_read_raw_errors(tmp_path):
    with pytest.raises(RawError):
        read_raw(tmp_path / "missing.raw", 3)
    (tmp_path / "short.raw").write_bytes(b"\x00" * 10)
    with pytest.raises(RawError, match="whole number of frames"):
        read_raw(tmp_path / "short.raw", 2)
    with pytest.raises(ParameterError):
        read_raw(tmp_path / "short.raw", 0)
    assert issubclass(RawError, MbmcError)


# --- EXR ----------------------------------------------------------------------


def test_exr_round_trip_with_extremes_and_header(tmp_path):
    path = tmp_path / "out.exr"
    table = extremes_table()
    meta = metadata(3, dof_units=["cm", "deg", "deg"], dof_steps=[0.1, 1 / 1024, 1e-7],
                    frame_rate_num=30000, frame_rate_den=1001)
    write_samples_exr(path, table, **meta, extra={"comment": "made by a test", "mbmc_seed": 7})
    back = read_samples_exr(path)
    assert back.samples.dtype == np.int32
    np.testing.assert_array_equal(back.samples, table)
    assert back.dof_names == meta["dof_names"]
    assert back.dof_units == ["cm", "deg", "deg"]
    assert back.dof_steps == [0.1, 1 / 1024, 1e-7]  # exact, not float32
    assert (back.frame_rate_num, back.frame_rate_den) == (30000, 1001)
    assert back.frame_rate == 30000 / 1001
    assert back.extra == {"comment": "made by a test", "mbmc_seed": 7}


def test_exr_layout_as_documented(tmp_path):
    path = tmp_path / "out.exr"
    write_samples_exr(path, extremes_table()[:2], **metadata(3))
    exr = OpenEXR.File(str(path), separate_channels=True)
    header = exr.header()
    assert header["compression"] == OpenEXR.ZIP_COMPRESSION
    assert header["mbmc_version"] == "1" and header["mbmc_num_frames"] == 2
    assert header["mbmc_dof_names"] == "joint0.Zrotation\njoint1.Zrotation\njoint2.Zrotation"
    assert header["mbmc_dof_steps"] == "0.01 0.02 0.03"
    pixels = exr.channels()["sample"].pixels
    assert pixels.dtype == np.uint32 and pixels.shape == (2, 3)
    assert pixels[0].tolist() == [2**31, INT32_MAX, 0]  # two's-complement bit patterns
    assert pixels[1].tolist() == [2**32 - 1, 1, 123456789]


@settings(max_examples=40, deadline=None)
@given(int32_tables)
def test_exr_round_trip_any_shape(tmp_path_factory, table):
    path = tmp_path_factory.mktemp("exr") / "samples.exr"
    write_samples_exr(path, table, **metadata(table.shape[1]))
    back = read_samples_exr(path)
    assert back.samples.shape == table.shape
    np.testing.assert_array_equal(back.samples, table)


def test_zero_frames_round_trip(tmp_path):
    path = tmp_path / "empty.exr"
    write_samples_exr(path, np.zeros((0, 4), dtype=np.int32), **metadata(4))
    back = read_samples_exr(path)
    assert back.samples.shape == (0, 4) and back.dof_names == metadata(4)["dof_names"]


def test_writing_leaves_no_temporary_files(tmp_path):
    write_samples_exr(tmp_path / "a.exr", extremes_table(), **metadata(3))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.exr"]
    with pytest.raises(ParameterError):
        write_samples_exr(tmp_path / "b.exr", extremes_table(), **metadata(2))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.exr"]


@pytest.mark.parametrize("changes", [
    dict(dof_names=["a", "b"]),
    dict(dof_names=["a", "b\nc", "d"]),
    dict(dof_names=["a", "", "d"]),
    dict(dof_units=["deg"] * 4),
    dict(dof_steps=[0.1, 0.0, 0.1]),
    dict(dof_steps=[0.1, float("nan"), 0.1]),
    dict(dof_steps=[0.1, "x", 0.1]),
    dict(frame_rate_num=0),
    dict(frame_rate_den=2**31),
    dict(frame_rate_num=30.0),
])
def test_write_rejects_bad_metadata(tmp_path, changes):
    with pytest.raises(ParameterError):
        write_samples_exr(tmp_path / "x.exr", extremes_table(), **metadata(3, **changes))


@pytest.mark.parametrize("extra", [{"mbmc_dof_names": "x"}, {"dataWindow": "x"},
                                   {"k": 1.5}, {"k": 2**40}, {"k": True}])
def test_write_rejects_bad_extra(tmp_path, extra):
    with pytest.raises(ParameterError):
        write_samples_exr(tmp_path / "x.exr", extremes_table(), **metadata(3), extra=extra)


def test_unwritable_destinations_raise_project_errors(tmp_path):
    missing_dir = tmp_path / "no" / "such" / "dir"
    with pytest.raises(ExrError, match="cannot write"):
        write_samples_exr(missing_dir / "x.exr", extremes_table(), **metadata(3))
    with pytest.raises(RawError, match="cannot write"):
        write_raw(missing_dir / "x.raw", extremes_table())


def test_multi_part_file_is_refused(tmp_path):
    path = tmp_path / "parts.exr"
    attributes = mbmc_attributes(tmp_path)
    parts = [OpenEXR.Part(dict(attributes), {"sample": np.zeros((2, 3), dtype=np.uint32)}, name)
             for name in ("a", "b")]
    OpenEXR.File(parts).write(str(path))
    with pytest.raises(ExrError, match="single-part"):
        read_samples_exr(path)


def test_write_rejects_float_samples_and_no_dofs(tmp_path):
    with pytest.raises(ParameterError):
        write_samples_exr(tmp_path / "x.exr", np.zeros((2, 3)), **metadata(3))
    with pytest.raises(ParameterError):
        write_samples_exr(tmp_path / "x.exr", np.zeros((2, 0), dtype=np.int32), **metadata(0))


def test_missing_and_garbage_files_raise_exr_error(tmp_path):
    with pytest.raises(ExrError, match="no such file"):
        read_samples_exr(tmp_path / "missing.exr")
    garbage = tmp_path / "garbage.exr"
    garbage.write_bytes(b"not an exr file at all" * 20)
    with pytest.raises(ExrError, match="not a readable OpenEXR"):
        read_samples_exr(garbage)
    truncated = tmp_path / "truncated.exr"
    write_samples_exr(truncated, np.arange(3000, dtype=np.int32).reshape(1000, 3), **metadata(3))
    truncated.write_bytes(truncated.read_bytes()[:400])
    with pytest.raises(ExrError):
        read_samples_exr(truncated)


def write_plain_exr(path, channels, **attributes):
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    header.update(attributes)
    OpenEXR.File(header, channels).write(str(path))


def mbmc_attributes(tmp_path, frames=2, dofs=3):
    """The MBMC attributes of a valid file, to graft onto hand-made ones."""
    path = tmp_path / "valid.exr"
    write_samples_exr(path, np.zeros((frames, dofs), dtype=np.int32), **metadata(dofs))
    header = OpenEXR.File(str(path), header_only=True).header()
    return {k: v for k, v in header.items() if k.startswith("mbmc_")}


def test_non_mbmc_exr_raises_exr_error(tmp_path):
    path = tmp_path / "plain.exr"
    write_plain_exr(path, {"sample": np.zeros((2, 3), dtype=np.uint32)})
    with pytest.raises(ExrError, match="not an MBMC sample file"):
        read_samples_exr(path)


@pytest.mark.parametrize("channels, message", [
    ({"sample": np.zeros((2, 3), dtype=np.float32)}, "FLOAT, expected UINT"),
    ({"sample": np.zeros((2, 3), dtype=np.float16)}, "HALF, expected UINT"),
    ({"value": np.zeros((2, 3), dtype=np.uint32)}, "exactly one channel"),
    ({"sample": np.zeros((2, 3), dtype=np.uint32), "extra": np.zeros((2, 3), dtype=np.uint32)},
     "exactly one channel"),
    ({"sample": np.zeros((5, 3), dtype=np.uint32)}, "does not match the image height"),
    ({"sample": np.zeros((2, 4), dtype=np.uint32)}, "holds 3 entries, expected 4"),
])
def test_wrong_channels_raise_exr_error(tmp_path, channels, message):
    path = tmp_path / "wrong.exr"
    write_plain_exr(path, channels, **mbmc_attributes(tmp_path))
    with pytest.raises(ExrError, match=message):
        read_samples_exr(path)


@pytest.mark.parametrize("changes, message", [
    ({"mbmc_version": "2"}, "unsupported mbmc_version"),
    ({"mbmc_dof_steps": "0.1 0.2"}, "expected 3"),
    ({"mbmc_dof_steps": "0.1 -1 0.2"}, "not a positive number"),
    ({"mbmc_frame_rate_den": 0}, "positive terms"),
    ({"mbmc_frame_rate_num": "30"}, "not an int"),
    ({"mbmc_dof_units": 5}, "not a string"),
    ({"mbmc_dof_names": "a\n\nc"}, "entry 1 is empty"),
    ({"mbmc_num_frames": 3}, "does not match the image height"),
])
def test_bad_attributes_raise_exr_error(tmp_path, changes, message):
    path = tmp_path / "bad.exr"
    attributes = mbmc_attributes(tmp_path)
    attributes.update(changes)
    write_plain_exr(path, {"sample": np.zeros((2, 3), dtype=np.uint32)}, **attributes)
    with pytest.raises(ExrError, match=message):
        read_samples_exr(path)


def test_samples_to_float():
    values = samples_to_float(np.array([[1, -2], [3, 4]]), [0.5, 0.01])
    np.testing.assert_array_equal(values, [[0.5, -0.02], [1.5, 0.04]])
    with pytest.raises(ParameterError):
        samples_to_float(np.array([[1, 2]]), [0.5])


@pytest.mark.skipif(shutil.which("exrheader") is None, reason="OpenEXR tools (exrheader) absent")
def test_openexr_command_line_tool_reads_the_file(tmp_path):
    path = tmp_path / "out.exr"
    write_samples_exr(path, extremes_table(), **metadata(3))
    result = subprocess.run(["exrheader", str(path)], capture_output=True, text=True, timeout=30)
    assert result.returncode == 0, result.stderr
    assert "sample, 32-bit unsigned integer" in result.stdout
    assert 'mbmc_version (type string): "1"' in result.stdout
    assert "mbmc_frame_rate_num (type int): 30" in result.stdout
