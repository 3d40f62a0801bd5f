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
    for i, j, k in euler_triples(skeleton):
        a, b, c = out[:, i].copy(), out[:, j].copy(), out[:, k].copy()
        alt = (a + TURN / 2, TURN / 2 - b, c + TURN / 2)
        # Frame 0 takes the solution whose middle angle lies in [-90, 90].
        if abs(_wrapped(np.float64(b[0]))) > TURN / 4:
            out[0, i], out[0, j], out[0, k] = alt[0][0], alt[1][0], alt[2][0]
        prev = (out[0, i], out[0, j], out[0, k])
        for n in range(1, out.shape[0]):
            same = (a[n], b[n], c[n])
            other = (alt[0][n], alt[1][n], alt[2][n])
            cost_same = sum(abs(_wrapped(np.float64(x - p))) for x, p in zip(same, prev))
            cost_other = sum(abs(_wrapped(np.float64(x - p))) for x, p in zip(other, prev))
            chosen = other if cost_other < cost_same else same
            out[n, i], out[n, j], out[n, k] = chosen
            prev = chosen
    return out
