"""Skeleton: joint hierarchy, offsets, channels and rotation orders (as in BVH)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import ParameterError

POSITION_CHANNELS = ("Xposition", "Yposition", "Zposition")
ROTATION_CHANNELS = ("Xrotation", "Yrotation", "Zrotation")
ALL_CHANNELS = POSITION_CHANNELS + ROTATION_CHANNELS


@dataclass
class Joint:
    """One joint. ``parent`` is the index of the parent joint, -1 for the root.

    ``channels`` keeps the file's order (for example ``["Zrotation",
    "Xrotation", "Yrotation"]``); the rotation order is the order in which
    the rotation channels appear, applied as R = R_first @ R_second @ R_third
    (the BVH convention). ``end_site`` is the End Site offset or None.
    """

    name: str
    parent: int
    offset: tuple[float, float, float]
    channels: list[str] = field(default_factory=list)
    end_site: tuple[float, float, float] | None = None

    @property
    def rotation_order(self) -> str:
        """Axes of the rotation channels in file order, for example ``"ZXY"``."""
        return "".join(c[0] for c in self.channels if c in ROTATION_CHANNELS)

    @property
    def position_axes(self) -> set[str]:
        """Axes ("x", "y", "z") with a position channel: forward kinematics takes them from the
        channel, not the OFFSET (motion.fk, positions="replace"), so offsets there move nothing."""
        return {c[0].lower() for c in self.channels if c.endswith("position")}


@dataclass
class Skeleton:
    joints: list[Joint]

    def __post_init__(self) -> None:
        for i, j in enumerate(self.joints):
            if not (-1 <= j.parent < i):
                raise ParameterError(f"joint {j.name!r}: parent index {j.parent} must precede it")

    @property
    def num_joints(self) -> int:
        return len(self.joints)

    def joint_index(self, name: str) -> int:
        for i, j in enumerate(self.joints):
            if j.name == name:
                return i
        raise KeyError(name)

    def children(self, index: int) -> list[int]:
        return [i for i, j in enumerate(self.joints) if j.parent == index]

    @property
    def dof_names(self) -> list[str]:
        """``joint.channel`` for every channel in BVH frame order."""
        return [f"{j.name}.{c}" for j in self.joints for c in j.channels]

    @property
    def dof_joint(self) -> np.ndarray:
        """Joint index of every DOF, in DOF order."""
        return np.array([i for i, j in enumerate(self.joints) for _ in j.channels], dtype=np.int64)

    @property
    def dof_is_rotation(self) -> np.ndarray:
        return np.array([c in ROTATION_CHANNELS for j in self.joints for c in j.channels], dtype=bool)

    @property
    def num_dofs(self) -> int:
        return sum(len(j.channels) for j in self.joints)

    def signature(self) -> tuple:
        """What tables depend on: joint names, parents and channel lists."""
        return tuple((j.name, j.parent, tuple(j.channels)) for j in self.joints)
