"""Group joint positions for posture tables (informative, seed 8.4.1).

The seed builds posture tables on "the position of joints in 3D space"
rather than on the angles. Here a group's position vector holds the points
its DOFs move - every joint or End Site whose parent joint is in the group -
relative to the group's top joint, computed with every DOF outside the
group at zero. So the vector depends on the group's own DOFs only, and a
table trained on one clip applies to another clip of the same skeleton.
"""

from __future__ import annotations

import numpy as np

from ..motion.fk import forward_kinematics, point_parents
from ..motion.skeleton import Skeleton


def group_points(skeleton: Skeleton, group_dofs: list[int]) -> tuple[int, list[int]]:
    """(top joint, points moved by the group) as FK point indices (with End Sites)."""
    joints = sorted({int(skeleton.dof_joint[d]) for d in group_dofs})
    parents = point_parents(skeleton, include_end_sites=True)
    members = set(joints)
    points = [p for p in range(len(parents)) if int(parents[p]) in members]
    return joints[0], points


def group_positions(skeleton: Skeleton, values: np.ndarray, group_dofs: list[int]) -> np.ndarray:
    """(frames, 3 P) flattened positions of the group's points; ``values``
    are the group's DOF values (frames, K) in the order of ``group_dofs``."""
    top, points = group_points(skeleton, group_dofs)
    full = np.zeros((values.shape[0], skeleton.num_dofs))
    full[:, group_dofs] = values
    world = forward_kinematics(skeleton, full, include_end_sites=True)
    if not points:  # a leaf joint's own DOFs move nothing: use the angles themselves
        return np.asarray(values, dtype=np.float64)
    rel = world[:, points, :] - world[:, top:top + 1, :]
    return rel.reshape(values.shape[0], -1)
