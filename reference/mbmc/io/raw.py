"""Raw form of decoded samples, and its MD5.

The raw form lets a third party check a decoder's output without an EXR
library. It is defined as follows:

    The raw form of a table of decoded samples with F frames and D DOFs is a
    sequence of exactly 4 * F * D bytes with no header, no padding and no
    trailer. It holds every sample as a signed 32-bit two's-complement integer,
    least significant byte first (little-endian), in frame-major order: frame 0
    DOF 0, frame 0 DOF 1, ..., frame 0 DOF D-1, frame 1 DOF 0, ..., frame F-1
    DOF D-1. DOFs are in the order of the stream's DOF layout. The raw MD5 is
    the MD5 digest (RFC 1321) of the raw form, written as 32 lower-case
    hexadecimal digits.

Because the raw form has no header, a reader needs D (the number of DOFs)
from elsewhere; F follows from the length. An empty table (F = 0) has an
empty raw form, whose MD5 is d41d8cd98f00b204e9800998ecf8427e.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numpy as np

from ..errors import MbmcError, ParameterError
from .atomic import write_bytes_atomic

INT32_MIN = -(2**31)
INT32_MAX = 2**31 - 1
# The byte layout of one sample: signed 32-bit, little-endian.
RAW_DTYPE = np.dtype("<i4")


class RawError(MbmcError):
    """A raw sample file cannot be read or written, or its length does not
    fit the DOF count."""


def as_int32_samples(samples, *, what: str = "samples") -> np.ndarray:
    """Check that ``samples`` is a frames x DOFs table of integers that fit
    in int32 and return it as a C-contiguous int32 array.

    Floats are refused even when they hold whole numbers: decoded samples are
    integers by definition, and silently truncating a float table would hide
    a bug upstream. Raises ParameterError naming ``what``.
    """
    array = np.asarray(samples)
    if array.dtype.kind not in "iu":
        raise ParameterError(f"{what}: expected an integer array, got dtype {array.dtype}")
    if array.ndim != 2:
        raise ParameterError(f"{what}: expected a 2-D array (frames, DOFs), "
                             f"got shape {array.shape}")
    if array.size:
        low, high = int(array.min()), int(array.max())
        if low < INT32_MIN or high > INT32_MAX:
            bad = low if low < INT32_MIN else high
            raise ParameterError(f"{what}: value {bad} is outside the signed 32-bit range "
                                 f"[{INT32_MIN}, {INT32_MAX}]")
    return np.ascontiguousarray(array, dtype=np.int32)


def raw_bytes(samples) -> bytes:
    """The raw form of ``samples`` (see the module docstring)."""
    table = as_int32_samples(samples)
    return table.astype(RAW_DTYPE, copy=False).tobytes(order="C")


def raw_md5(samples) -> str:
    """Lower-case hex MD5 of the raw form of ``samples``."""
    return hashlib.md5(raw_bytes(samples)).hexdigest()


def write_raw(path: str | os.PathLike, samples) -> None:
    """Write the raw form of ``samples`` to ``path`` atomically."""
    data = raw_bytes(samples)
    try:
        write_bytes_atomic(path, data)
    except OSError as exc:
        message = f"cannot write raw sample file: {exc.strerror or exc}"
        raise RawError(message, path=str(path)) from exc


def read_raw(path: str | os.PathLike, num_dofs: int) -> np.ndarray:
    """Read a raw sample file as an int32 array of shape (frames, num_dofs)."""
    if isinstance(num_dofs, bool) or not isinstance(num_dofs, (int, np.integer)) or num_dofs < 1:
        raise ParameterError(f"num_dofs must be a positive integer, got {num_dofs!r}")
    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        message = f"cannot read raw sample file: {exc.strerror or exc}"
        raise RawError(message, path=str(path)) from exc
    frame_bytes = RAW_DTYPE.itemsize * int(num_dofs)
    if len(data) % frame_bytes:
        raise RawError(f"length {len(data)} bytes is not a whole number of frames of "
                       f"{num_dofs} DOFs ({frame_bytes} bytes each)", path=str(path))
    table = np.frombuffer(data, dtype=RAW_DTYPE).reshape(-1, int(num_dofs))
    return table.astype(np.int32)
