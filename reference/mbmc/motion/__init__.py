"""Motion model: skeleton, motion, forward kinematics, groups, built-in motion."""

from .skeleton import Joint, Skeleton
from .motion import Motion

__all__ = ["Joint", "Skeleton", "Motion"]
