"""General-purpose baselines (informative): what storing or zipping the motion costs.

Sizes, in bytes, of

* raw 32-bit floats, one per DOF per frame;
* the BVH text (as :func:`mbmc.io.bvh.format_bvh` writes it, 6 decimals);
* gzip (level 9), xz (preset 9) and zstd (level 19) of the BVH text and of
  the DOFs quantised to a step (the decoder's output step, or a coarser one
  for a rate sweep), written as int32 little-endian, frame-major; and of the
  same integers delta-coded along time first (each DOF minus its value in
  the previous frame; the fairer variant, since motion is smooth and the
  compressors know nothing of that).

zstd needs the ``zstandard`` package; without it its sizes are None.
"""

from __future__ import annotations

import gzip
import lzma

import numpy as np

from ..errors import ParameterError

try:  # optional: the report says "n/a" without it
    import zstandard
except ImportError:  # pragma: no cover - depends on the environment
    zstandard = None

COMPRESSORS = ("gzip", "xz", "zstd")
INT32_MIN, INT32_MAX = -(1 << 31), (1 << 31) - 1


def raw_float32_bytes(frames: int, dofs: int) -> int:
    return 4 * frames * dofs


def compressed_sizes(data: bytes) -> dict[str, int | None]:
    """Compressed size of ``data`` with each general-purpose compressor."""
    return {
        "gzip": len(gzip.compress(data, compresslevel=9, mtime=0)),
        "xz": len(lzma.compress(data, preset=9)),
        "zstd": len(zstandard.ZstdCompressor(level=19).compress(data)) if zstandard else None,
    }


def quantise(values: np.ndarray, steps) -> np.ndarray:
    """Nearest integer multiple of each DOF's step (``steps``: one float per DOF)."""
    steps = np.asarray(steps, dtype=np.float64)
    if np.any(steps <= 0):
        raise ParameterError("quantiser steps must be positive")
    return np.rint(np.asarray(values, dtype=np.float64) / steps).astype(np.int64)


def delta_code(samples: np.ndarray) -> np.ndarray:
    """First frame as is, then each frame minus the previous one (exactly invertible
    by a cumulative sum)."""
    samples = np.asarray(samples, dtype=np.int64)
    out = samples.copy()
    out[1:] = samples[1:] - samples[:-1]
    return out


def quantised_bytes(samples: np.ndarray, *, delta: bool = False) -> bytes:
    """int32 little-endian, frame-major, optionally delta-coded along time."""
    table = delta_code(samples) if delta else np.asarray(samples, dtype=np.int64)
    if table.size and (table.min() < INT32_MIN or table.max() > INT32_MAX):
        raise ParameterError("quantised samples do not fit int32; use a larger step")
    return np.ascontiguousarray(table, dtype="<i4").tobytes()


def general_sizes(motion, samples: np.ndarray) -> dict[str, int | None]:
    """Every size of the module docstring for one motion and its quantised samples."""
    from ..io.bvh import format_bvh
    text = format_bvh(motion).encode("utf-8")
    out: dict[str, int | None] = {
        "raw_float32": raw_float32_bytes(*np.shape(samples)),
        "bvh_text": len(text),
    }
    for label, data in (("bvh_text", text), ("quantised", quantised_bytes(samples)),
                        ("quantised_delta", quantised_bytes(samples, delta=True))):
        for name, size in compressed_sizes(data).items():
            out[f"{label}_{name}"] = size
    return out
