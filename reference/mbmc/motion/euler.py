"""Euler-angle continuity: choose, frame by frame, the equivalent Euler
solution closest to the previous frame.

For three rotations about distinct axes in any order, (a, b, c) and
(a + 180, 180 - b, c + 180) give the same rotation. Capture software picks
one of the two per frame, and near gimbal lock it switches: the pose is
continuous but the angles jump (real clips do this, e.g. Bandai's Spine
near X = 75 degrees). A coder sees such a jump as violent motion. After
this pass (and unwrapping) the angles of every frame are those of the
solution nearest the previous frame's, so they move only where the pose
moves; forward kinematics gives exactly the same joint positions.
"""

from __future__ import annotations

import numpy as np

from .skeleton import ROTATION_CHANNELS, Skeleton

TURN = 360.0


def _wrapped(d: np.ndarray) -> np.ndarray:
    return (d + TURN / 2) % TURN - TURN / 2


def euler_triples(skeleton: Skeleton) -> list[tuple[int, int, int]]:
    """DOF indices (first, second, third rotation) of joints with three rotations about distinct axes."""
    triples, first = [], 0
    for joint in skeleton.joints:
        rot = [first + i for i, c in enumerate(joint.channels) if c in ROTATION_CHANNELS]
        axes = {joint.channels[i - first][0] for i in rot}
        if len(rot) == 3 and len(axes) == 3:
            triples.append(tuple(rot))
        first += len(joint.channels)
    return triples


def continuous_euler(skeleton: Skeleton, values: np.ndarray) -> np.ndarray:
    """``values`` with every three-rotation joint switched, per frame, to the
    Euler solution whose angles are closest (mod 360) to the previous frame's;
    frame 0 takes the solution with its middle angle in [-90, 90]."""
    out = np.array(values, dtype=np.float64, copy=True)
    if out.shape[0] == 0:
        return out
    for i, j, k in euler_triples(skeleton):
        same = (out[:, i].copy(), out[:, j].copy(), out[:, k].copy())
        other = (same[0] + TURN / 2, TURN / 2 - same[1], same[2] + TURN / 2)
        # The choice at frame n depends only on which solution frame n - 1
        # took, so both cases are costed for every frame at once; the scan
        # that follows the chain is over booleans. The costs are the same
        # float64 operations, in the same order, as a frame-by-frame loop.
        cost_same_after_same = _cost(same, same)
        cost_other_after_same = _cost(other, same)
        cost_same_after_other = _cost(same, other)
        cost_other_after_other = _cost(other, other)
        take_other_after_same = (cost_other_after_same < cost_same_after_same).tolist()
        take_other_after_other = (cost_other_after_other < cost_same_after_other).tolist()
        # Frame 0 takes the solution whose middle angle lies in [-90, 90].
        state = bool(abs(_wrapped(np.float64(same[1][0]))) > TURN / 4)
        chosen = [state]
        for n in range(out.shape[0] - 1):
            state = take_other_after_other[n] if state else take_other_after_same[n]
            chosen.append(state)
        mask = np.array(chosen)
        for column, s_values, o_values in zip((i, j, k), same, other):
            out[:, column] = np.where(mask, o_values, s_values)
    return out


def _cost(current: tuple, previous: tuple) -> np.ndarray:
    """For frames 1..N-1: sum over the three angles of |wrapped(current[n] - previous[n - 1])|."""
    total = 0.0
    for x, p in zip(current, previous):
        total = total + np.abs(_wrapped(x[1:] - p[:-1]))
    return total
