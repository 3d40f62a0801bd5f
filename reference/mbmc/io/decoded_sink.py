"""Decoded frames written as they come out of a streaming decoder.

``mbmc decode`` feeds the stream to the decoder in chunks and hands every
batch of completed frames to a sink, so the decoder never holds the whole
output:

- :class:`RawSink` appends each batch to the raw file as little-endian
  int32 and keeps a running MD5; memory does not grow with the stream.
- :class:`TableSink` (EXR and BVH, which are written whole) keeps the
  frames in one int32 array grown in blocks: 4 bytes a sample instead of
  the 60-odd of a list of Python ints.

Sinks are context managers writing through :func:`mbmc.io.atomic.atomic_path`:
the output appears when the ``with`` block ends normally (the stream has
decoded without error); leaving it by an exception leaves any old output
as it was and no partial file.
"""

from __future__ import annotations

import contextlib
import hashlib
from pathlib import Path

import numpy as np

from ..errors import ParameterError
from .atomic import atomic_path
from .decoded import OUTPUT_SUFFIXES, write_decoded
from .exr import MAX_SAMPLES
from .raw import RAW_DTYPE, RawError

# Frames by which a TableSink's array grows at least (and at least by half its size).
GROW_FRAMES = 4096


def open_sink(path: str, seq):
    suffix = Path(path).suffix.lower()
    if suffix == ".raw":
        return RawSink(path, seq.num_dofs)
    if suffix in OUTPUT_SUFFIXES:
        return TableSink(path, seq)
    raise ParameterError(f"{path}: output must end in one of {', '.join(OUTPUT_SUFFIXES)}")


def as_frame_array(frames, num_dofs: int) -> np.ndarray:
    """A batch of decoded frames (the decoder's Frames, or lists of ints) as an
    int32 array, frames x DOFs; samples are 24-bit by 7.2, so int32 holds them
    exactly. A Frames batch is viewed, not copied."""
    from ..decoder.frames import Frames
    if isinstance(frames, Frames):
        return np.frombuffer(frames.samples, dtype=np.int32).reshape(len(frames), num_dofs)
    return np.array(frames, dtype=np.int32).reshape(len(frames), num_dofs)


class _Sink:
    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb) -> bool:
        if exc_type is None:
            self.commit()
        else:
            self.abort(exc_type, exc, tb)
        return False


class RawSink(_Sink):
    def __init__(self, path: str, num_dofs: int):
        self.path = path
        self.num_dofs = num_dofs
        self.frames = 0
        self.md5 = hashlib.md5()
        self._exit = contextlib.ExitStack()
        try:
            tmp = self._exit.enter_context(atomic_path(path))
            self._file = self._exit.enter_context(open(tmp, "wb"))
        except OSError as exc:
            self._exit.close()
            raise RawError(f"cannot write raw sample file: {exc.strerror or exc}", path=str(path)) from exc

    def add(self, frames: np.ndarray) -> None:
        data = frames.astype(RAW_DTYPE, copy=False).tobytes(order="C")
        self.md5.update(data)
        try:
            self._file.write(data)
        except OSError as exc:
            raise RawError(f"cannot write raw sample file: {exc.strerror or exc}", path=str(self.path)) from exc
        self.frames += len(frames)

    def samples_md5(self) -> str:
        return self.md5.hexdigest()

    def commit(self) -> None:
        self._exit.close()          # closes the file, renames the temporary over the output

    def abort(self, exc_type, exc, tb) -> None:
        self._exit.__exit__(exc_type, exc, tb)   # closes the file, removes the temporary


class TableSink(_Sink):
    def __init__(self, path: str, seq):
        self.path = path
        self.seq = seq
        self.frames = 0
        self._table = np.empty((0, seq.num_dofs), dtype=np.int32)
        # An EXR holds at most MAX_SAMPLES: refuse as soon as the output
        # passes it, not after holding all of a longer stream.
        self.max_frames = MAX_SAMPLES // seq.num_dofs if path.lower().endswith(".exr") else None

    def add(self, frames: np.ndarray) -> None:
        end = self.frames + len(frames)
        if self.max_frames is not None and end > self.max_frames:
            raise ParameterError(f"{self.path}: more than {MAX_SAMPLES} samples, the most an MBMC EXR "
                                 f"file holds; write .raw instead")
        if end > len(self._table):
            grown = max(end, len(self._table) + max(GROW_FRAMES, len(self._table) // 2))
            table = np.empty((grown, self.seq.num_dofs), dtype=np.int32)
            table[:self.frames] = self._table[:self.frames]
            self._table = table
        self._table[self.frames:end] = frames
        self.frames = end

    def samples(self) -> np.ndarray:
        return self._table[:self.frames]

    def samples_md5(self) -> str:
        return hashlib.md5(self.samples().astype(RAW_DTYPE, copy=False).tobytes()).hexdigest()

    def commit(self) -> None:
        write_decoded(self.path, self.seq, self.samples())   # atomic itself

    def abort(self, exc_type, exc, tb) -> None:
        self._table = self._table[:0]
