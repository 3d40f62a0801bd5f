"""Checking what a decoder wrote against a case's expected samples, in
bounded memory.

Nothing is read whole on the decoder's word: a raw output is measured
first and read in blocks of frames, at most as many bytes as the expected
samples take; an EXR output's header must declare no more samples than
expected before its pixels are read. ``expected.exr`` is read the same
way, bounded by the frame and DOF counts of ``case.json``. Any file that
cannot be read fails the case, with the reason.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np

from ..errors import MbmcError
from .trace_map import locate, read_trace

BLOCK_BYTES = 1 << 20
_SAMPLE = np.dtype("<i4")


class _Differences:
    """The first differing sample and how many differ, over blocks of frames."""

    def __init__(self):
        self.first: tuple[int, int, int, int] | None = None   # frame, dof, expected, actual
        self.count = 0

    def add(self, first_frame: int, want: np.ndarray, actual: np.ndarray) -> None:
        diff = np.argwhere(want != actual)
        if len(diff) and self.first is None:
            f, d = (int(x) for x in diff[0])
            self.first = (first_frame + f, d, int(want[f, d]), int(actual[f, d]))
        self.count += len(diff)


def check_decoded(folder: Path, expected: dict, output: Path, fmt: str) -> tuple[str, str]:
    """("pass" | "fail", detail) for the decoder's output of a decodable case."""
    if not output.is_file():
        return "fail", f"decoder exited 0 but wrote no {output.name}"
    try:
        if fmt == "raw":
            return _check_raw(folder, expected, output)
        return _check_exr(folder, expected, output)
    except _Unreadable as exc:
        return "fail", str(exc)


class _Unreadable(Exception):
    pass


def _expected_samples(folder: Path, expected: dict) -> np.ndarray:
    from ..io.exr import read_samples_exr
    limit = max(expected["frames"], 1) * expected["dofs"]
    try:
        want = read_samples_exr(folder / "expected.exr", max_samples=limit).samples
    except MbmcError as exc:
        raise _Unreadable(f"the case's expected.exr cannot be read: {exc}") from None
    if want.shape != (expected["frames"], expected["dofs"]):
        raise _Unreadable(f"the case's expected.exr holds {want.shape[0]} x {want.shape[1]} samples, "
                          f"case.json says {expected['frames']} x {expected['dofs']}")
    return want


def _check_raw(folder: Path, expected: dict, output: Path) -> tuple[str, str]:
    dofs, frame_bytes = expected["dofs"], _SAMPLE.itemsize * expected["dofs"]
    size = output.stat().st_size
    if size == expected["frames"] * frame_bytes and _file_md5(output) == expected["md5"]:
        return "pass", "raw MD5 matches"
    if size % frame_bytes:
        return "fail", f"raw output of {size} bytes is not whole frames of {dofs} DOFs"
    want = _expected_samples(folder, expected)
    differences = _Differences()
    frames_per_block = max(1, BLOCK_BYTES // frame_bytes)
    with output.open("rb") as f:
        for start in range(0, min(size // frame_bytes, len(want)), frames_per_block):
            block = want[start:start + frames_per_block]
            data = f.read(len(block) * frame_bytes)
            actual = np.frombuffer(data, dtype=_SAMPLE).reshape(-1, dofs)
            differences.add(start, block[:len(actual)], actual)
    return _verdict(folder, differences, size // frame_bytes, len(want))


def _check_exr(folder: Path, expected: dict, output: Path) -> tuple[str, str]:
    from ..io.exr import read_samples_exr
    limit = max(expected["frames"], 1) * expected["dofs"]
    try:
        actual = read_samples_exr(output, max_samples=limit).samples
    except MbmcError as exc:
        return "fail", f"cannot read the output: {exc}"
    want = _expected_samples(folder, expected)
    if actual.shape[1] != want.shape[1]:
        return "fail", f"output has shape {actual.shape}, expected {want.shape}"
    differences = _Differences()
    n = min(len(want), len(actual))
    differences.add(0, want[:n], actual[:n])
    return _verdict(folder, differences, len(actual), len(want))


def check_join(join: dict, output: Path, fmt: str) -> tuple[str, str]:
    """("pass" | "fail", detail) for the output of a run started at frame join["start"]:
    the frames from there to the end, compared by the MD5 of their raw form."""
    if not output.is_file():
        return "fail", f"decoder exited 0 but wrote no {output.name}"
    frame_bytes = _SAMPLE.itemsize * join["dofs"]
    if fmt == "raw":
        size = output.stat().st_size
        if size != join["frames"] * frame_bytes:
            return "fail", f"raw output of {size} bytes, expected {join['frames']} frames of {join['dofs']} DOFs"
        md5 = _file_md5(output)
    else:
        from ..io.exr import read_samples_exr
        try:
            samples = read_samples_exr(output, max_samples=join["frames"] * join["dofs"]).samples
        except MbmcError as exc:
            return "fail", f"cannot read the output: {exc}"
        if samples.shape != (join["frames"], join["dofs"]):
            return "fail", f"output holds {samples.shape[0]} x {samples.shape[1]} samples, expected " \
                           f"{join['frames']} x {join['dofs']}"
        md5 = hashlib.md5(samples.astype(_SAMPLE).tobytes()).hexdigest()
    if md5 != join["md5"]:
        return "fail", f"MD5 {md5} of its {join['frames']} frames, expected {join['md5']}"
    return "pass", "MD5 matches"


def _verdict(folder: Path, differences: _Differences, got_frames: int, want_frames: int) -> tuple[str, str]:
    if differences.first is not None:
        f, d, want, got = differences.first
        return "fail", (f"first difference at frame {f}, DOF {d}: expected {want}, got {got}; "
                        f"{differences.count} samples differ; produced by {_where(folder, f, d)}")
    if got_frames != want_frames:
        n = min(got_frames, want_frames)
        return "fail", f"{got_frames} frames, expected {want_frames} (the first {n} match)"
    return "pass", "samples match"


def _where(folder: Path, frame: int, dof: int) -> str:
    try:
        return locate(read_trace(folder / "trace.txt"), frame, dof)
    except (OSError, ValueError) as exc:   # a missing or garbled trace only loses the explanation
        return f"(trace.txt unusable: {exc})"


def _file_md5(path: Path) -> str:
    digest = hashlib.md5()
    with path.open("rb") as f:
        while chunk := f.read(BLOCK_BYTES):
            digest.update(chunk)
    return digest.hexdigest()
