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
from ..motion.skeleton import Joint, Skeleton


def group_points(skeleton: Skeleton, group_dofs: list[int]) -> tuple[int, list[int]]:
    """(top joint, points moved by the group) as FK point indices (with End Sites)."""
    dof_joint = skeleton.dof_joint  # a property that builds the whole array: once
    joints = sorted({int(dof_joint[d]) for d in group_dofs})
    parents = point_parents(skeleton, include_end_sites=True)
    members = set(joints)
    points = [p for p in range(len(parents)) if int(parents[p]) in members]
    return joints[0], points


def group_positions(skeleton: Skeleton, values: np.ndarray, group_dofs: list[int]) -> np.ndarray:
    """(frames, 3 P) flattened positions of the group's points; ``values``
    are the group's DOF values (frames, K) in the order of ``group_dofs``.

    Forward kinematics runs on the part of the skeleton the points hang
    from (their joints and those joints' ancestors): each joint's world
    transform depends only on its ancestors, and the part is computed with
    the same operations in the same order, so the positions are exactly
    those of the whole skeleton with the other DOFs at zero, at a fraction
    of the cost for a limb."""
    top, points = group_points(skeleton, group_dofs)
    if not points:  # a leaf joint's own DOFs move nothing: use the angles themselves
        return np.asarray(values, dtype=np.float64)
    part, part_dofs, point_map = _part_for(skeleton, points)
    column = {d: i for i, d in enumerate(part_dofs)}
    sub = np.zeros((values.shape[0], len(part_dofs)))
    sub[:, [column[d] for d in group_dofs]] = values
    world = forward_kinematics(part, sub, include_end_sites=True)
    rel = world[:, [point_map[p] for p in points], :] - world[:, point_map[top]:point_map[top] + 1, :]
    return rel.reshape(values.shape[0], -1)


def _part_for(skeleton: Skeleton, points: list[int]):
    """(part skeleton, its DOFs as indices of the whole skeleton's, whole point
    index -> part point index) for the joints the ``points`` need."""
    joints = skeleton.joints
    parents = point_parents(skeleton, include_end_sites=True)
    needed: set[int] = set()
    for p in points:
        j = p if p < len(joints) else int(parents[p])
        while j >= 0 and j not in needed:
            needed.add(j)
            j = joints[j].parent
    kept = sorted(needed)
    new_index = {j: i for i, j in enumerate(kept)}
    part = Skeleton([Joint(joints[j].name, new_index[joints[j].parent] if joints[j].parent >= 0 else -1,
                           joints[j].offset, list(joints[j].channels), joints[j].end_site) for j in kept])
    first_dof = np.concatenate([[0], np.cumsum([len(j.channels) for j in joints])])
    part_dofs = [int(first_dof[j]) + c for j in kept for c in range(len(joints[j].channels))]
    # Points: joints first, then End Sites in joint order (fk.point_parents).
    point_map = {j: new_index[j] for j in kept}
    part_sites = [j for j in kept if joints[j].end_site is not None]
    whole_sites = [i for i, j in enumerate(joints) if j.end_site is not None]
    site_slot = {j: len(joints) + k for k, j in enumerate(whole_sites)}
    for k, j in enumerate(part_sites):
        point_map[site_slot[j]] = len(kept) + k
    return part, part_dofs, point_map
