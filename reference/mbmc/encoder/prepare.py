"""Input preparation (informative, Annex C.1): from a Motion to the integer
DOF samples and the group layout the stream describes.

1. make Euler angles continuous: where capture switches between the two
   equivalent Euler solutions of a joint (near gimbal lock), take the one
   nearest the previous frame (``mbmc.motion.euler``), so the pose, not its
   representation, is what gets coded;
2. resample to the coding frame rate (the seed codes at 30 Hz) and unwrap
   Euler angles, so a wrap at +-180 degrees is not coded as motion;
3. quantise every DOF to an integer multiple of its step;
4. group the DOFs: the default humanoid map, with the root's DOFs (its
   translation and orientation) split into a group of their own
   (``root``): a posture table of joint positions can hold neither where
   the figure walks to nor every heading it faces, and the seed (8.5)
   advises accurate coding of the root, whose errors propagate through the
   whole figure. So that group is coded in hybrid mode unless told otherwise.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from ..errors import ParameterError
from .input_checks import check_skeleton_fits, check_values, coded_frame_count
from ..motion.euler import continuous_euler
from ..motion.groups import GroupMap, default_group_map, side_hint_from_name
from ..motion.motion import Motion
from ..motion.signal import resample, unwrap_angles
from ..syntax.levels import SAMPLE_MAX, SAMPLE_MIN
from ..syntax.steps import step_value  # noqa: F401 (re-exported for the encoder modules)

ROOT_GROUP = "root"
DEFAULT_ROTATION_STEP = (1, -2)     # 0.01 degree
DEFAULT_TRANSLATION_STEP = (1, -3)  # 0.001 length unit


@dataclass
class PreparedMotion:
    """The coding-rate motion: float values (unwrapped) and their integer samples."""

    motion: Motion                 # resampled, unwrapped
    samples: np.ndarray            # (frames, DOFs) int64
    steps: list[tuple[int, int]]   # per DOF (mantissa, exponent)
    kinds: list[int]               # per DOF: 0 rotation, 1 translation
    group_names: list[str]
    group_dofs: list[list[int]]
    frame_rate: Fraction

    @property
    def num_frames(self) -> int:
        return self.samples.shape[0]

    def dequantised(self) -> np.ndarray:
        return self.samples * np.array([step_value(s) for s in self.steps])


def root_chain(skeleton) -> set[int]:
    """The root and its single-child descendants down to the first branching
    joint (Bandai's ``joint_Root`` -> ``Hips``): where the figure's position is."""
    chain = {0}
    joint = 0
    while True:
        children = skeleton.children(joint)
        if len(children) != 1:
            return chain
        joint = children[0]
        chain.add(joint)
        if len(skeleton.children(joint)) != 1:
            return chain


def coding_group_map(motion: Motion, group_map: GroupMap | None = None) -> tuple[list[str], list[list[int]]]:
    """Non-empty groups in canonical order, the root's DOFs split out."""
    gm = group_map or default_group_map(motion.skeleton, side_hint=side_hint_from_name(motion.name))
    chain = root_chain(motion.skeleton)
    dof_joint = motion.skeleton.dof_joint  # a property that builds the array: once
    root_dofs = [d for d in range(motion.skeleton.num_dofs) if int(dof_joint[d]) in chain]
    names, dofs = [], []
    if root_dofs:
        names.append(ROOT_GROUP)
        dofs.append(root_dofs)
    for name, members in zip(gm.names, gm.dofs):
        members = [d for d in members if d not in root_dofs]
        if members:
            names.append(name)
            dofs.append(members)
    return names, dofs


def _decimate(motion: Motion, frame_rate: float) -> Motion | None:
    """Every k-th frame when the coding rate divides the input rate by a whole k, else None.

    Plain decimation keeps the coded instants equal to the captured ones, which is what
    the metrics compare against (C.1); a low-pass filter would smear sharp captured
    motion (and frame 0's rest pose) into neighbouring frames."""
    ratio = motion.frame_rate / frame_rate
    k = int(round(ratio))
    if k < 2 or abs(ratio - k) > 1e-4 * k:
        return None
    return Motion(motion.skeleton, frame_rate, motion.values[::k].copy(), motion.length_unit, motion.name)


def frame_rate_fraction(rate: float) -> Fraction:
    if not (rate > 0 and np.isfinite(rate)):
        raise ParameterError(f"frame rate must be positive, got {rate}")
    return Fraction(rate).limit_denominator(1001)


def prepare(motion: Motion, *, frame_rate: float | None = 30.0, group_map: GroupMap | None = None,
            rotation_step: tuple[int, int] = DEFAULT_ROTATION_STEP,
            translation_step: tuple[int, int] = DEFAULT_TRANSLATION_STEP) -> PreparedMotion:
    if motion.num_frames < 2:
        raise ParameterError(f"{motion.name or 'motion'}: {motion.num_frames} frames; at least 2 are needed")
    # Cheap checks first: nothing below runs on an input that cannot be coded.
    check_skeleton_fits(motion, with_skeleton=False)   # joints: by callers that code the skeleton
    check_values(motion)
    coded_frame_count(motion, frame_rate)
    motion = Motion(motion.skeleton, motion.frame_rate, continuous_euler(motion.skeleton, motion.values),
                    motion.length_unit, motion.name)
    if frame_rate is not None and abs(frame_rate - motion.frame_rate) > 1e-6 * frame_rate:
        motion = _decimate(motion, frame_rate) or resample(motion, frame_rate)
    rotation = motion.skeleton.dof_is_rotation
    values = unwrap_angles(motion.values, rotation)
    motion = Motion(motion.skeleton, motion.frame_rate, values, motion.length_unit, motion.name)
    steps = [rotation_step if r else translation_step for r in rotation]
    step_array = np.array([step_value(s) for s in steps])
    scaled = np.rint(values / step_array)
    if scaled.size and (scaled.min() < SAMPLE_MIN or scaled.max() > SAMPLE_MAX):
        worst = int(np.argmax(np.abs(scaled).max(axis=0)))
        raise ParameterError(f"DOF {motion.dof_names[worst]} does not fit the 24-bit sample range "
                             f"with step {step_value(steps[worst])}; use a larger step")
    names, dofs = coding_group_map(motion, group_map)
    return PreparedMotion(motion=motion, samples=scaled.astype(np.int64), steps=steps,
                          kinds=[0 if r else 1 for r in rotation], group_names=names, group_dofs=dofs,
                          frame_rate=frame_rate_fraction(motion.frame_rate))
