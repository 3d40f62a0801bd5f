"""Signal helpers on DOF tables: angle unwrapping and frame-rate conversion.

Euler channels in real clips jump by 360 degrees when they cross +-180 (15
of the 17 clips in shared/mocap do, in spine, thigh, shin, thumb, wrist and
finger channels). Such a jump is a change of
representation, not of pose, but it wrecks anything that looks at the
signal as a waveform (segmentation speed, interpolation, filtering), so
those steps work on unwrapped angles.

Resampling (``resample``), the method in full:

1. Rotation DOFs are unwrapped (``unwrap_angles``).
2. When the rate goes down, every DOF is low-pass filtered at the new
   Nyquist frequency with a zero-phase windowed-sinc FIR (Blackman window,
   16 * ceil(old/new) + 1 taps: 65 for 120 -> 30 Hz, which passes up to
   10 Hz within 0.05 %, halves 15 Hz and
   attenuates 20 Hz and above by 69 dB or more). The ends are extended by point
   reflection (2 x[0] - x[k]), which keeps a linear trend such as root
   travel intact up to the ends. Upsampling needs no filter.
3. Output frame k lies at time k / new_rate; there are
   floor((N - 1) * new_rate / old_rate) + 1 of them, so the first output
   frame is the first input frame and none lies past the last. Each is
   interpolated with a Catmull-Rom cubic (it passes through the samples, is
   C1, and needs no solve), the ends again extended linearly. When the ratio
   old/new is an integer, every output time falls on an input frame, the
   interpolation returns that (filtered) frame exactly, and the whole
   process is plain low-pass then decimate. "Integer" allows a relative
   error of RATIO_TOLERANCE (a BVH frame time of 0.0083333 s is 120.0005
   Hz); the ratio is then taken as exactly that integer r, also in the frame
   count, which becomes (N - 1) // r + 1. A ratio within tolerance of 1
   returns the values unchanged under the new rate.
4. Every rotation is shifted back by the whole turns its unwrapping added at
   the nearest input frame, so angles stay in the clip's own range.

DOFs that are constant over the clip are copied exactly (a filter would
perturb their last bits and hide that they are constant).

Determinism: the filter taps are rounded to multiples of 2^-40 (so libm
differences in sin/cos between machines do not reach them), and filtering
and interpolation are written as element-wise numpy operations in a fixed
order, without BLAS, so a given input gives the same output bits on every
machine (unless a tap lands within a rounding error of a multiple of 2^-41).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import ParameterError
from .motion import Motion

TURN = 360.0
TAPS_PER_RATIO = 16
# When old/new is within this relative distance of an integer, the ratio is
# taken as that integer: BVH frame times such as 0.0083333 s give 120.0005 Hz.
RATIO_TOLERANCE = 1e-4
_TAP_QUANTUM = 2.0**-40


def wrap_to_180(values) -> np.ndarray:
    """Angles (degrees) mapped into [-180, 180), congruent modulo 360."""
    angles = np.asarray(values, dtype=np.float64)
    return np.mod(angles + 180.0, TURN) - 180.0


def unwrap_angles(values, is_rotation) -> np.ndarray:
    """Remove 360-degree jumps along time (axis 0) from the rotation DOFs.

    Wherever two consecutive frames differ by more than 180 degrees, the
    rest of the channel is shifted by the whole number of turns that brings
    the step into [-180, 180]; a step of exactly +-180 is left alone, so the
    result is a fixed point (unwrapping twice changes nothing). Shifts are
    exact multiples of 360 and the first frame is never moved. Columns where
    ``is_rotation`` is False (translations) are returned unchanged.
    """
    table, mask = _check_table(values, is_rotation)
    turns = _unwrap_turns(table[:, mask])
    out = table.copy()
    out[:, mask] = table[:, mask] + TURN * turns
    return out


def resample(motion: Motion, frame_rate: float) -> Motion:
    """``motion`` converted to ``frame_rate`` (method in the module docstring)."""
    new_rate = _check_rate(frame_rate, "frame_rate")
    old_rate = _check_rate(motion.frame_rate, "motion.frame_rate")
    source = motion.values
    if source.shape[0] == 0:
        return _with_values(motion, source.copy(), new_rate)
    times, decimation = _output_times(source.shape[0], old_rate, new_rate)
    if decimation == 1:  # same rate, or within RATIO_TOLERANCE of it
        return _with_values(motion, source.copy(), new_rate)
    mask = np.asarray(motion.skeleton.dof_is_rotation, dtype=bool)
    turns = np.zeros(source.shape)
    turns[:, mask] = _unwrap_turns(source[:, mask])
    smooth = source + TURN * turns
    if decimation:
        # Filter only the frames that are kept: same numbers, 1/decimation the work.
        values = _low_pass(smooth, new_rate / old_rate, every=decimation)
    else:
        if new_rate < old_rate:
            smooth = _low_pass(smooth, new_rate / old_rate)
        values = _catmull_rom(smooth, times)
    values -= TURN * turns[np.rint(times).astype(np.int64)]
    constant = np.all(source == source[:1], axis=0)
    values[:, constant] = source[0, constant]
    return _with_values(motion, values, new_rate)


def sample_original(motion: Motion, frame_rate: float) -> Motion:
    """The motion's own samples at the instants a coder at ``frame_rate`` codes.

    This is the reference an honest error measure compares against: the
    input as the user gave it, with no low-pass filter and no Euler-branch
    or whole-turn change (``resample`` filters; the encoder also does both).
    The instants and their count are those of ``resample``, so the frames
    line up with any stream coded at ``frame_rate``:

    * when old/new is an integer r (within RATIO_TOLERANCE), frames 0, r,
      2r, ... are returned exactly (plain decimation);
    * otherwise each instant is the Catmull-Rom cubic of step 3 of the
      module docstring through the unfiltered input, rotations unwrapped
      for the interpolation and shifted back by the whole turns of the
      nearest input frame, so angles stay on the file's own branch; DOFs
      constant over the clip are copied exactly.
    """
    new_rate = _check_rate(frame_rate, "frame_rate")
    old_rate = _check_rate(motion.frame_rate, "motion.frame_rate")
    source = motion.values
    if source.shape[0] == 0:
        return _with_values(motion, source.copy(), new_rate)
    times, decimation = _output_times(source.shape[0], old_rate, new_rate)
    if decimation:
        return _with_values(motion, source[::decimation].copy(), new_rate)
    mask = np.asarray(motion.skeleton.dof_is_rotation, dtype=bool)
    turns = np.zeros(source.shape)
    turns[:, mask] = _unwrap_turns(source[:, mask])
    values = _catmull_rom(source + TURN * turns, times)
    values -= TURN * turns[np.rint(times).astype(np.int64)]
    constant = np.all(source == source[:1], axis=0)
    values[:, constant] = source[0, constant]
    return _with_values(motion, values, new_rate)


def resampled_frame_count(num_frames: int, old_rate: float, new_rate: float) -> int:
    """floor((N - 1) * new / old) + 1 output frames (0 for an empty clip)."""
    old_rate, new_rate = _check_rate(old_rate, "old_rate"), _check_rate(new_rate, "new_rate")
    if num_frames <= 0:
        return 0
    return len(_output_times(num_frames, old_rate, new_rate)[0])


# --- helpers ---------------------------------------------------------------


def _check_table(values, is_rotation) -> tuple[np.ndarray, np.ndarray]:
    try:
        table = np.asarray(values, dtype=np.float64)
        mask = np.asarray(is_rotation, dtype=bool)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"values: not a numeric table ({exc})") from None
    if table.ndim != 2 or mask.shape != (table.shape[1],):
        raise ParameterError(f"values of shape {table.shape} need a 2-D table and one "
                             f"is_rotation flag per column (got {mask.shape})")
    return table, mask


def _check_rate(rate, what: str) -> float:
    try:
        value = float(rate)
    except (TypeError, ValueError):
        raise ParameterError(f"{what}: {rate!r} is not a number") from None
    if not (math.isfinite(value) and value > 0):
        raise ParameterError(f"{what}: {rate!r} must be a positive finite frame rate")
    return value


def _unwrap_turns(angles: np.ndarray) -> np.ndarray:
    """Whole turns to add to each frame of each column (first frame: 0)."""
    steps = np.diff(angles, axis=0)
    jumps = np.zeros(steps.shape)
    wrapped = np.abs(steps) > TURN / 2  # few; a step of exactly 180 stays
    big = steps[wrapped]
    # Round big/360 half towards zero: 540 is one turn (leaving 180), 541 two.
    jumps[wrapped] = np.sign(big) * np.ceil(np.abs(big) / TURN - 0.5)
    turns = np.zeros(angles.shape)
    turns[1:] = -np.cumsum(jumps, axis=0)
    return turns


def _output_times(num_frames: int, old_rate: float, new_rate: float) -> tuple[np.ndarray, int]:
    """Output frame times in input frames, and the decimation factor when
    old/new is an integer (0 otherwise)."""
    ratio = old_rate / new_rate
    nearest = round(ratio)
    if nearest >= 1 and abs(ratio - nearest) <= RATIO_TOLERANCE * ratio:
        count = (num_frames - 1) // nearest + 1
        return np.arange(count, dtype=np.float64) * nearest, int(nearest)
    # The small slack keeps (N-1) * new / old = 7.0 from flooring to 6.
    count = math.floor((num_frames - 1) / ratio + 1e-9) + 1
    times = np.minimum(np.arange(count, dtype=np.float64) * ratio, num_frames - 1)
    return times, 0


def _low_pass(table: np.ndarray, cutoff: float, every: int = 1) -> np.ndarray:
    """Zero-phase FIR low-pass, evaluated at rows 0, every, 2 every, ...;
    ``cutoff`` is the new rate over the old one, so the cut-off frequency is
    cutoff / 2 cycles per input frame (the new Nyquist frequency)."""
    taps = _low_pass_taps(cutoff)
    half = len(taps) // 2
    padded = np.pad(table, ((half, half), (0, 0)), mode="reflect", reflect_type="odd")
    frames = table.shape[0]
    out = np.zeros(((frames - 1) // every + 1, table.shape[1]))
    for k, tap in enumerate(taps):
        out += tap * padded[k:k + frames:every]
    return out


def _low_pass_taps(cutoff: float) -> np.ndarray:
    half = TAPS_PER_RATIO * math.ceil(1.0 / cutoff) // 2
    n = np.arange(-half, half + 1, dtype=np.float64)
    ideal = cutoff * np.sinc(cutoff * n)
    taps = ideal * np.blackman(2 * half + 1)
    taps = np.round(taps / taps.sum() / _TAP_QUANTUM)
    taps[half] += 1.0 / _TAP_QUANTUM - taps.sum()  # unit DC gain, exactly
    return taps * _TAP_QUANTUM


def _catmull_rom(table: np.ndarray, times: np.ndarray) -> np.ndarray:
    """Catmull-Rom interpolation of the rows of ``table`` at fractional rows."""
    frames = table.shape[0]
    if frames == 1:
        return np.repeat(table, len(times), axis=0)
    extended = np.concatenate([2 * table[:1] - table[1:2], table, 2 * table[-1:] - table[-2:-1]])
    base = np.minimum(np.floor(times).astype(np.int64), frames - 2)
    u = (times - base)[:, None]
    u2, u3 = u * u, u * u * u
    weights = ((-u3 + 2 * u2 - u) / 2, (3 * u3 - 5 * u2 + 2) / 2,
               (-3 * u3 + 4 * u2 + u) / 2, (u3 - u2) / 2)
    out = np.zeros((len(times), table.shape[1]))
    for shift, weight in enumerate(weights):
        out += weight * extended[base + shift]
    return out


def _with_values(motion: Motion, values: np.ndarray, frame_rate: float) -> Motion:
    return Motion(skeleton=motion.skeleton, frame_rate=frame_rate, values=values,
                  length_unit=motion.length_unit, name=motion.name)
