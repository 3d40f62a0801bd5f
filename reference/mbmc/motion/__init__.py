"""Motion model: skeleton, motion, forward kinematics, groups, built-in motion."""

from .skeleton import Joint, Skeleton
from .motion import Motion

__all__ = ["Joint", "Skeleton", "Motion"]
from .groups import GROUP_NAMES, GroupMap, GroupMapError, default_group_map, load_group_override
from .builtin import BUILTIN_MOTIONS, JOINT_LIMITS, builtin_motion, builtin_skeleton

__all__ += ["GROUP_NAMES", "GroupMap", "GroupMapError", "default_group_map",
            "load_group_override", "BUILTIN_MOTIONS", "JOINT_LIMITS", "builtin_motion",
            "builtin_skeleton"]
