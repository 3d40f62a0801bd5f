"""What a motion must satisfy before any coding work starts (informative).

Everything here is cheap and runs before resampling and training, so an
input that cannot become a stream fails at once with a one-line
ParameterError instead of after minutes of work, or with a numpy
overflow, a RecursionError or an allocation of the resampled clip:

- the skeleton fits the largest level (MaxDofs; MaxJoints when the
  skeleton goes into the stream);
- the input and coding frame rates can be written in the sequence header
  and the resampled clip has 2 to MaxFrames frames;
- OFFSETs fit the header's se(v) fields, and every value is a finite
  number of a size capture can have.
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from ..motion.motion import Motion
from ..motion.signal import resampled_frame_count
from ..syntax.levels import LEVELS
from .stream_writer import FINEST_OFFSET_EXPONENT

HIGHEST = LEVELS[max(LEVELS)]
# frame_rate_num / frame_rate_den with den <= 1001 (prepare.frame_rate_fraction)
# and num <= 2^20 (the field's range): rates outside cannot be written.
MIN_FRAME_RATE, MAX_FRAME_RATE = 1e-3, float(1 << 20)
# OFFSETs are coded as se(v) integers of 10^offset_exponent length units, at finest
# 10^FINEST_OFFSET_EXPONENT (stream_writer.offset_exponent_of).
MAX_OFFSET = ((1 << 31) - 1) * 10.0 ** FINEST_OFFSET_EXPONENT
# Degrees or length units. No 24-bit sample holds more than about 1e5 at the
# encoder's steps, so nothing larger can be coded; larger values (up to
# 1e308) would also overflow the float arithmetic of preparation.
MAX_ABS_VALUE = 1e9


def check_skeleton_fits(motion: Motion, *, with_skeleton: bool = True) -> None:
    """MaxDofs (and MaxJoints when the skeleton is coded) of the largest level."""
    skeleton = motion.skeleton
    if skeleton.num_dofs > HIGHEST.MaxDofs:
        raise ParameterError(f"{_name(motion)}: {skeleton.num_dofs} DOFs; no level allows more than "
                             f"{HIGHEST.MaxDofs} (MaxDofs of level {HIGHEST.level})")
    if with_skeleton and skeleton.num_joints > HIGHEST.MaxJoints:
        raise ParameterError(f"{_name(motion)}: {skeleton.num_joints} joints; no level allows more than "
                             f"{HIGHEST.MaxJoints} (MaxJoints of level {HIGHEST.level}); "
                             f"--no-skeleton leaves the skeleton out")


def check_frame_rate(rate: float, what: str) -> None:
    # "not a <= x <= b" is also true of NaN.
    if not MIN_FRAME_RATE <= rate <= MAX_FRAME_RATE:
        raise ParameterError(f"{what} {rate:g} Hz is outside {MIN_FRAME_RATE:g}..{MAX_FRAME_RATE:.0f} Hz, "
                             f"the rates a stream can hold")


def coded_frame_count(motion: Motion, frame_rate: float | None) -> int:
    """Frames after resampling to ``frame_rate`` (None: the input's rate),
    checked to be 2..MaxFrames before anything is resampled."""
    check_frame_rate(motion.frame_rate, "the input frame rate")
    rate = motion.frame_rate if frame_rate is None else frame_rate
    check_frame_rate(rate, "the coding frame rate (--frame-rate)")
    frames = resampled_frame_count(motion.num_frames, motion.frame_rate, rate)
    if frames < 2:
        raise ParameterError(f"{_name(motion)}: {motion.num_frames} frames at {motion.frame_rate:g} Hz "
                             f"become {frames} at {rate:g} Hz; at least 2 are needed")
    if frames > HIGHEST.MaxFrames:
        raise ParameterError(f"{_name(motion)}: {frames} frames at {rate:g} Hz; no level allows more than "
                             f"{HIGHEST.MaxFrames} (MaxFrames of level {HIGHEST.level})")
    return frames


def check_values(motion: Motion) -> None:
    """Finite values and OFFSETs of a size a stream can hold."""
    for joint in motion.skeleton.joints:
        for point in (joint.offset, joint.end_site):
            if point is not None and not max(abs(v) for v in point) <= MAX_OFFSET:
                raise ParameterError(f"joint {joint.name!r}: OFFSET {point} is beyond +-{MAX_OFFSET:g}, "
                                     f"the largest offset a stream can hold")
    values = motion.values
    bad = ~(np.abs(values) <= MAX_ABS_VALUE)   # NaN and inf included
    if bad.any():
        frame, dof = (int(i) for i in np.argwhere(bad)[0])
        raise ParameterError(f"{_name(motion)}: value {values[frame, dof]:g} of DOF {motion.dof_names[dof]} "
                             f"at frame {frame} is beyond +-{MAX_ABS_VALUE:g}; it cannot be coded")


def _name(motion: Motion) -> str:
    return motion.name or "motion"
