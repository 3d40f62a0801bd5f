"""Forward kinematics: world positions of joints (and End Sites) per frame.

Convention (BVH). A joint's local transform is a translation followed by a
rotation, and world = parent_world @ local (column vectors):

- translation: the joint's OFFSET, except that each axis carrying a position
  channel takes the channel's value instead (``positions="replace"``, the
  default). This is how BVH exporters write 6-channel joints: the Bandai
  Namco clips repeat every joint's OFFSET in its position channels and give
  the root its absolute position there, so adding the two would double every
  bone. ``positions="add"`` (OFFSET + channel) is available for files written
  the other way; for the CMU and ManipNet clips, whose 6-channel roots have a
  zero OFFSET, both give the same result.
- rotation: R = R_first @ R_second @ R_third, the axis rotations in the order
  the rotation channels appear in the file (channels ``Zrotation Xrotation
  Yrotation`` give R = Rz @ Rx @ Ry). Angles are in degrees; a positive angle
  turns counter-clockwise about its axis (right-handed).

Everything is vectorised over frames; the only Python loop is over joints.
The rotation matrices are stored axis-major, shape (3, 3, frames), so that
every update below is an element-wise operation on contiguous rows. That
also keeps the arithmetic free of BLAS calls, whose summation order can
differ between machines (the encoder builds its posture tables from these
positions and must be deterministic).
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from .skeleton import POSITION_CHANNELS, ROTATION_CHANNELS, Skeleton

_AXIS = {"X": 0, "Y": 1, "Z": 2}
# Right-multiplying M by the rotation about axis a changes only the columns
# (i, j) of the other two axes, taken cyclically so that the rotation turns
# e_i towards e_j: M_i' = M_i c + M_j s, M_j' = M_j c - M_i s.
_OTHER_AXES = {0: (1, 2), 1: (2, 0), 2: (0, 1)}
POSITION_MODES = ("replace", "add")


def forward_kinematics(skeleton: Skeleton, values, *, include_end_sites: bool = False,
                       positions: str = "replace") -> np.ndarray:
    """World positions, shape (frames, points, 3), float64.

    ``values`` is the (frames, DOFs) table in BVH channel order (degrees and
    file length units). The points are the joints in skeleton order, then,
    with ``include_end_sites``, the End Sites in the order of their joints
    (see :func:`point_parents`). ``positions`` says how position channels
    combine with the OFFSET (module docstring).
    """
    table = _check_values(skeleton, values)
    if positions not in POSITION_MODES:
        raise ParameterError(f"positions must be one of {POSITION_MODES}, got {positions!r}")
    frames = table.shape[0]
    channels_by_row = np.ascontiguousarray(table.T)  # (DOFs, frames): each channel contiguous
    joints = skeleton.joints
    end_sites = [i for i, j in enumerate(joints) if include_end_sites and j.end_site is not None]
    world = np.empty((len(joints) + len(end_sites), 3, frames))
    rotations: dict[int, np.ndarray] = {}
    last_use = _last_use(skeleton, end_sites)
    first = 0
    for index, joint in enumerate(joints):
        columns = channels_by_row[first:first + len(joint.channels)]
        first += len(joint.channels)
        translation = _local_translation(joint, columns, frames, positions)
        if joint.parent < 0:
            world[index] = translation
            rotation = np.broadcast_to(np.eye(3)[:, :, None], (3, 3, frames)).copy()
        else:
            parent_rotation = rotations[joint.parent]
            world[index] = world[joint.parent] + _rotate(parent_rotation, translation)
            rotation = parent_rotation.copy()
            _release(rotations, joint.parent, last_use, index)
        _apply_joint_rotation(rotation, joint, columns)
        rotations[index] = rotation
        _release(rotations, index, last_use, index)
    for slot, index in enumerate(end_sites, start=len(joints)):
        offset = np.asarray(joints[index].end_site, dtype=np.float64)[:, None]
        world[slot] = world[index] + _rotate(rotations.pop(index), offset)
    return np.ascontiguousarray(world.transpose(2, 0, 1))


def point_parents(skeleton: Skeleton, *, include_end_sites: bool = False) -> np.ndarray:
    """Parent point of every point :func:`forward_kinematics` returns (-1 for
    the root); an End Site's parent is its joint. Useful for bones."""
    parents = [j.parent for j in skeleton.joints]
    if include_end_sites:
        parents += [i for i, j in enumerate(skeleton.joints) if j.end_site is not None]
    return np.array(parents, dtype=np.int64)


def _check_values(skeleton: Skeleton, values) -> np.ndarray:
    try:
        table = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"values: not a numeric array ({exc})") from None
    if table.ndim != 2 or table.shape[1] != skeleton.num_dofs:
        raise ParameterError(f"values: shape {table.shape} does not match (frames, "
                             f"{skeleton.num_dofs} DOFs) of the skeleton")
    return table


def _local_translation(joint, columns: np.ndarray, frames: int, mode: str) -> np.ndarray:
    """(3, frames): OFFSET with the position channels replacing or added to it.
    ``columns`` holds the joint's channels, one row each."""
    translation = np.repeat(np.asarray(joint.offset, dtype=np.float64)[:, None], frames, axis=1)
    for k, channel in enumerate(joint.channels):
        if channel in POSITION_CHANNELS:
            axis = _AXIS[channel[0]]
            if mode == "replace":
                translation[axis] = columns[k]
            else:
                translation[axis] += columns[k]
    return translation


def _rotate(rotation: np.ndarray, vector: np.ndarray) -> np.ndarray:
    """rotation @ vector per frame; (3, 3, F) times (3, F) or (3, 1)."""
    return rotation[:, 0] * vector[0] + rotation[:, 1] * vector[1] + rotation[:, 2] * vector[2]


def _apply_joint_rotation(rotation: np.ndarray, joint, columns: np.ndarray) -> None:
    """Right-multiply ``rotation`` in place by the joint's axis rotations in
    channel order, so the result is parent @ R_first @ R_second @ R_third."""
    for k, channel in enumerate(joint.channels):
        if channel not in ROTATION_CHANNELS:
            continue
        i, j = _OTHER_AXES[_AXIS[channel[0]]]
        radians = np.radians(columns[k])
        c, s = np.cos(radians), np.sin(radians)
        column_i, column_j = rotation[:, i].copy(), rotation[:, j].copy()
        rotation[:, i] = column_i * c + column_j * s
        rotation[:, j] = column_j * c - column_i * s


def _last_use(skeleton: Skeleton, end_sites: list[int]) -> dict[int, int]:
    """For each joint, the index of the last joint that needs its world
    rotation (itself if none does); End Sites count as a use after all joints."""
    last = {i: i for i in range(skeleton.num_joints)}
    for i, joint in enumerate(skeleton.joints):
        if joint.parent >= 0:
            last[joint.parent] = i
    for i in end_sites:
        last[i] = skeleton.num_joints
    return last


def _release(rotations: dict[int, np.ndarray], joint: int, last_use: dict[int, int],
             now: int) -> None:
    """Drop a world rotation nobody needs any more (bounds memory on long clips)."""
    if last_use[joint] <= now:
        rotations.pop(joint, None)
