"""Decoded samples stored losslessly in OpenEXR.

Layout of an MBMC sample file (layout version "1"):

- A single-part scanline OpenEXR image, ZIP compression (lossless),
  increasing-y line order. Its width is the number of DOFs D and its height
  the number of frames F: pixel (x, y) holds the sample of DOF x at frame y,
  and the data window is (0, 0) - (D-1, F-1).
- Exactly one channel, named ``sample``, of pixel type UINT (32-bit
  unsigned), x and y sampling 1. Each decoded sample, a signed 32-bit
  integer, is stored as its two's-complement bit pattern: a sample s is
  stored as s when s >= 0 and as s + 2^32 when s < 0.
- Header attributes (besides those OpenEXR requires):

  | attribute | type | value |
  | --- | --- | --- |
  | ``mbmc_version`` | string | ``"1"``, the version of this layout |
  | ``mbmc_num_frames`` | int | F (F >= 0) |
  | ``mbmc_dof_names`` | string | the D DOF names, in DOF order, joined by one LF (0x0A) |
  | ``mbmc_dof_units`` | string | the D DOF units (``deg``, ``cm``, ...), joined by LF |
  | ``mbmc_dof_steps`` | string | the D quantisation steps (real value = sample * step), decimal, joined by one space |
  | ``mbmc_frame_rate_num`` | int | frame rate numerator (> 0) |
  | ``mbmc_frame_rate_den`` | int | frame rate denominator (> 0); frame rate = num / den Hz |
  | ``mbmc_frame_rate`` | float | num / den, informative only (a 32-bit float) |

  Names and units are non-empty and contain no LF. Each step is written in
  the shortest decimal form that reads back as the same IEEE-754 double.
  Other attributes may be present; readers need not interpret them
  (``read_samples_exr`` returns them as ``ExrSamples.extra``).
- An image cannot be empty, so a table with no frames (F = 0) is stored as a
  single row of D zero samples with ``mbmc_num_frames`` = 0; readers return
  an empty table. A table with no DOFs cannot be stored.

Conformance compares samples (or the raw MD5 of ``mbmc.io.raw``), never the
bytes of EXR files: two OpenEXR builds may compress the same image to
different bytes.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import OpenEXR

from ..errors import ExrError, ParameterError
from .atomic import atomic_path
from .raw import INT32_MAX, as_int32_samples

LAYOUT_VERSION = "1"
CHANNEL = "sample"

ATTR_VERSION = "mbmc_version"
ATTR_NUM_FRAMES = "mbmc_num_frames"
ATTR_NAMES = "mbmc_dof_names"
ATTR_UNITS = "mbmc_dof_units"
ATTR_STEPS = "mbmc_dof_steps"
ATTR_RATE = "mbmc_frame_rate"
ATTR_RATE_NUM = "mbmc_frame_rate_num"
ATTR_RATE_DEN = "mbmc_frame_rate_den"
MBMC_ATTRIBUTES = (ATTR_VERSION, ATTR_NUM_FRAMES, ATTR_NAMES, ATTR_UNITS, ATTR_STEPS,
                   ATTR_RATE, ATTR_RATE_NUM, ATTR_RATE_DEN)
# Attributes OpenEXR itself writes; neither ours nor the caller's extras.
EXR_ATTRIBUTES = ("channels", "compression", "dataWindow", "displayWindow", "lineOrder",
                  "pixelAspectRatio", "screenWindowCenter", "screenWindowWidth", "type")

# The largest table written or read (samples). The reader checks it on the
# header before the pixels are allocated, so a hostile data window cannot
# exhaust memory; the writer refuses what the reader would.
MAX_SAMPLES = 2**28
# numpy dtype of a channel's pixels -> EXR pixel type name, for messages.
_PIXEL_TYPES = {"<u4": "UINT", "<f4": "FLOAT", "<f2": "HALF"}


@dataclass
class ExrSamples:
    """A decoded-sample table read from an MBMC EXR file."""

    samples: np.ndarray  # int32, (frames, DOFs)
    dof_names: list[str]
    dof_units: list[str]
    dof_steps: list[float]
    frame_rate_num: int
    frame_rate_den: int
    extra: dict = field(default_factory=dict)

    @property
    def frame_rate(self) -> float:
        return self.frame_rate_num / self.frame_rate_den


def write_samples_exr(path: str | os.PathLike, samples, *, dof_names, dof_units, dof_steps,
                      frame_rate_num: int, frame_rate_den: int, extra: dict | None = None) -> None:
    """Write ``samples`` (integers, frames x DOFs) as an MBMC sample file.

    ``extra`` adds header attributes; values must be str or int (int32), as
    OpenEXR stores floats with 32 bits only. Raises ParameterError on bad
    arguments; the file at ``path`` is replaced only when writing succeeds.
    """
    table = as_int32_samples(samples)
    frames, dofs = table.shape
    if dofs == 0:
        raise ParameterError("samples: a table with no DOFs cannot be stored in EXR")
    if frames * dofs > MAX_SAMPLES:
        raise ParameterError(f"samples: {frames} x {dofs} is more than the {MAX_SAMPLES} samples "
                             "a reader accepts")
    header = {
        ATTR_VERSION: LAYOUT_VERSION,
        ATTR_NUM_FRAMES: frames,
        ATTR_NAMES: _join_labels(dof_names, dofs, "dof_names"),
        ATTR_UNITS: _join_labels(dof_units, dofs, "dof_units"),
        ATTR_STEPS: _format_steps(dof_steps, dofs),
        ATTR_RATE_NUM: _check_positive_int32(frame_rate_num, "frame_rate_num"),
        ATTR_RATE_DEN: _check_positive_int32(frame_rate_den, "frame_rate_den"),
    }
    header[ATTR_RATE] = float(frame_rate_num) / float(frame_rate_den)
    header.update(_check_extra(extra))
    header.update({"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage,
                   "lineOrder": OpenEXR.INCREASING_Y})
    image = table if frames else np.zeros((1, dofs), dtype=np.int32)
    # int32 -> uint32 reinterprets the bits: the two's-complement storage rule.
    pixels = np.ascontiguousarray(image).view(np.uint32)
    try:
        with atomic_path(path) as tmp:
            OpenEXR.File(header, {CHANNEL: pixels}).write(str(tmp))
    except (OSError, RuntimeError, ValueError) as exc:  # what the binding and the OS raise
        raise ExrError(f"cannot write the file: {exc}", path=str(path)) from exc


def read_samples_exr(path: str | os.PathLike, *, max_samples: int = MAX_SAMPLES) -> ExrSamples:
    """Read an MBMC sample file; raises ExrError if it is missing, unreadable,
    not laid out as the module docstring says, or its header declares more
    than ``max_samples`` samples (checked before the pixels are read, so a
    caller that knows how many samples to expect bounds the memory used)."""
    where = str(path)
    if not Path(path).is_file():
        raise ExrError("no such file", path=where)
    header_file = _open(path, header_only=True)
    try:
        parts = len(header_file.parts)
        header = header_file.header() if parts == 1 else {}
    except Exception as exc:  # noqa: BLE001 - the binding raises ValueError/RuntimeError on damage
        raise ExrError(f"not a readable OpenEXR file ({exc})", path=where) from exc
    if parts != 1:
        raise ExrError(f"expected a single-part image, found {parts} parts", path=where)
    _check_layout(header, where)
    frames, dofs = _table_shape(header, where, min(max_samples, MAX_SAMPLES))
    meta = _read_meta(header, dofs, where)
    pixels = _read_pixels(path, where)
    if pixels.dtype != np.uint32:
        pixel_type = _PIXEL_TYPES.get(pixels.dtype.str, str(pixels.dtype))
        raise ExrError(f"channel {CHANNEL!r} has pixel type {pixel_type}, expected UINT",
                       path=where)
    height = frames if frames else 1
    if pixels.shape != (height, dofs):
        raise ExrError(f"channel {CHANNEL!r} holds pixels of shape {pixels.shape}, "
                       f"expected ({height}, {dofs})", path=where)
    samples = pixels.view(np.int32)[:frames].copy()
    return ExrSamples(samples=samples, **meta)


def samples_to_float(samples, steps) -> np.ndarray:
    """Real values of a sample table: sample * step of its DOF (float64)."""
    table = as_int32_samples(samples)
    step_array = np.asarray(steps, dtype=np.float64)
    if step_array.shape != (table.shape[1],):
        raise ParameterError(f"steps: expected {table.shape[1]} steps, "
                             f"got shape {step_array.shape}")
    return table.astype(np.float64) * step_array


# --- writing helpers -------------------------------------------------------


def _join_labels(labels, count: int, what: str) -> str:
    labels = list(labels)
    if len(labels) != count:
        raise ParameterError(f"{what}: expected {count} entries (one per DOF), got {len(labels)}")
    for i, label in enumerate(labels):
        if not isinstance(label, str) or not label or "\n" in label:
            raise ParameterError(f"{what}[{i}]: {label!r} must be a non-empty string "
                                 "without a line feed")
    return "\n".join(labels)


def _format_steps(steps, count: int) -> str:
    steps = list(steps)
    if len(steps) != count:
        raise ParameterError(f"dof_steps: expected {count} entries (one per DOF), got {len(steps)}")
    text = []
    for i, step in enumerate(steps):
        try:
            value = float(step)
        except (TypeError, ValueError):
            raise ParameterError(f"dof_steps[{i}]: {step!r} is not a number") from None
        if not (math.isfinite(value) and value > 0):
            raise ParameterError(f"dof_steps[{i}]: {step!r} must be a positive finite number")
        text.append(repr(value))  # shortest decimal that reads back as the same double
    return " ".join(text)


def _check_positive_int32(value, what: str) -> int:
    is_int = isinstance(value, (int, np.integer)) and not isinstance(value, bool)
    if not is_int or not 0 < value <= INT32_MAX:
        raise ParameterError(f"{what}: {value!r} must be an integer in [1, {INT32_MAX}]")
    return int(value)


def _check_extra(extra: dict | None) -> dict:
    checked = {}
    for key, value in (extra or {}).items():
        if not isinstance(key, str) or not key or key in MBMC_ATTRIBUTES or key in EXR_ATTRIBUTES:
            raise ParameterError(f"extra: attribute name {key!r} is empty or reserved")
        if isinstance(value, str):
            checked[key] = value
        elif isinstance(value, (int, np.integer)) and not isinstance(value, bool) \
                and -INT32_MAX - 1 <= value <= INT32_MAX:
            checked[key] = int(value)
        else:
            raise ParameterError(f"extra[{key!r}]: {value!r} must be a str or an int32 "
                                 "(write floats as strings to keep them exact)")
    return checked


# --- reading helpers -------------------------------------------------------


def _read_pixels(path, where: str) -> np.ndarray:
    try:
        return np.asarray(_open(path, header_only=False).channels()[CHANNEL].pixels)
    except ExrError:
        raise
    except Exception as exc:  # noqa: BLE001 - a truncated file fails here, as ValueError or RuntimeError
        raise ExrError(f"the pixels cannot be read ({exc})", path=where) from exc


def _open(path, *, header_only: bool):
    try:
        return OpenEXR.File(str(path), separate_channels=True, header_only=header_only)
    except Exception as exc:  # the binding raises RuntimeError for every failure
        raise ExrError(f"not a readable OpenEXR file ({exc})", path=str(path)) from exc


def _check_layout(header: dict, where: str) -> None:
    version = header.get(ATTR_VERSION)
    if version is None:
        raise ExrError(f"not an MBMC sample file (no {ATTR_VERSION} attribute)", path=where)
    if version != LAYOUT_VERSION:
        raise ExrError(f"unsupported {ATTR_VERSION} {version!r} (this reader knows "
                       f"{LAYOUT_VERSION!r})", path=where)
    channels = header.get("channels") or []
    names = [c.name for c in channels]
    if names != [CHANNEL]:
        raise ExrError(f"expected exactly one channel {CHANNEL!r}, found {names}", path=where)
    # The binding reports the pixel type only once pixels are read, so
    # read_samples_exr checks it on the pixel array (uint32 = UINT).
    channel = channels[0]
    if (channel.xSampling, channel.ySampling) != (1, 1):
        raise ExrError(f"channel {CHANNEL!r} is subsampled", path=where)


def _table_shape(header: dict, where: str, max_samples: int) -> tuple[int, int]:
    low, high = header["dataWindow"]
    width, height = int(high[0]) - int(low[0]) + 1, int(high[1]) - int(low[1]) + 1
    if width < 1 or height < 1 or width * height > max_samples:
        raise ExrError(f"data window {width} x {height} is empty or larger than "
                       f"{max_samples} samples", path=where)
    frames = _int_attribute(header, ATTR_NUM_FRAMES, where)
    expected_height = frames if frames else 1
    if frames < 0 or height != expected_height:
        raise ExrError(f"{ATTR_NUM_FRAMES} = {frames} does not match the image height {height}",
                       path=where)
    return frames, width


def _read_meta(header: dict, dofs: int, where: str) -> dict:
    names = _split_labels(header, ATTR_NAMES, dofs, where)
    units = _split_labels(header, ATTR_UNITS, dofs, where)
    steps = _parse_steps(header, dofs, where)
    num = _int_attribute(header, ATTR_RATE_NUM, where)
    den = _int_attribute(header, ATTR_RATE_DEN, where)
    if num < 1 or den < 1:
        raise ExrError(f"frame rate {num}/{den} must have positive terms", path=where)
    known = MBMC_ATTRIBUTES + EXR_ATTRIBUTES
    extra = {k: v for k, v in header.items() if k not in known}
    return dict(dof_names=names, dof_units=units, dof_steps=steps, frame_rate_num=num,
                frame_rate_den=den, extra=extra)


def _int_attribute(header: dict, name: str, where: str) -> int:
    value = header.get(name)
    if not isinstance(value, int) or isinstance(value, bool):
        raise ExrError(f"attribute {name} is missing or not an int", path=where)
    return value


def _str_attribute(header: dict, name: str, where: str) -> str:
    value = header.get(name)
    if not isinstance(value, str):
        raise ExrError(f"attribute {name} is missing or not a string", path=where)
    return value


def _split_labels(header: dict, name: str, dofs: int, where: str) -> list[str]:
    labels = _str_attribute(header, name, where).split("\n")
    if len(labels) != dofs:
        raise ExrError(f"attribute {name} holds {len(labels)} entries, expected {dofs} "
                       "(one per DOF)", path=where)
    if not all(labels):
        raise ExrError(f"attribute {name}: entry {labels.index('')} is empty", path=where)
    return labels


def _parse_steps(header: dict, dofs: int, where: str) -> list[float]:
    words = _str_attribute(header, ATTR_STEPS, where).split(" ")
    if len(words) != dofs:
        raise ExrError(f"attribute {ATTR_STEPS} holds {len(words)} steps, expected {dofs}",
                       path=where)
    steps = []
    for i, word in enumerate(words):
        try:
            value = float(word)
        except ValueError:
            value = math.nan
        if not (math.isfinite(value) and value > 0):
            raise ExrError(f"attribute {ATTR_STEPS}: step {i} ({word!r}) is not a positive number",
                           path=where)
        steps.append(value)
    return steps
