"""How precisely a transform stream codes its skeleton's offsets (informative, Annex C.12.2).

Bone lengths are header bits that do not shrink with the rate: at 10^-3 length
units an offset coordinate costs about 10-35 bits, and a Bandai skeleton
carried inline is about 70 of the header's 240 bytes, which is 240 bit/s on
a 2.3 s clip. The decoder poses its output on the offsets the stream codes
(7.3.4, 7.3.5), and the joint error is measured on them, so an encoder may
code them less precisely where the rate cannot pay for the precision. It
decides as it decides levels (encoder.rdoq): least D + lambda R, with D the
squared joint displacement summed over the points and frames, and lambda the
one the levels use, carried into joint units by the weight of the DOF that
moves the joints most (dof_weights), at the stream's base qp.

- A header that carries the skeleton (no layout named): one offset_exponent
  for all offsets, from the finest the DOF steps ask for (offset_exponent_of)
  to 10^0; each candidate's D by forward kinematics of the clip's poses on
  the rounded skeleton, its R by writing the header.
- A header that names a layout: each offset coordinate either as the clip's
  (a delta from the layout's, 6.3.5) or as the layout's (a delta of 0, one
  bit). Moving the offset of joint n by d moves n and every point below it by
  the same vector (rigidly rotated) in every frame: D = frames x points x |d|^2;
  offset along an axis that a position channel of the joint replaces (a
  root's, and every Bandai joint's) moves nothing.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..decoder.transform import QSTEP_BITS, QStep
from ..motion.fk import forward_kinematics
from ..syntax.levels import LEVELS
from .code_lengths import se_bit
from .dof_weights import dof_weights, sample_poses
from .stream_writer import joint_values, offset_exponent_of, sequence_header_payload

COARSEST_EXPONENT = 0   # 1 length unit (1 cm on Bandai): coarser saves little and moves joints far


def joint_lambda(prepared, qp: int, mu: float) -> float:
    """lambda in squared length units per bit: mu x (the base qp's step)^2 x the weight of the
    DOF that moves the joints most, which DofQpOffset 0 gives (dof_weights.qp_offsets): one of
    the root's, since the root moves every point."""
    skeleton = prepared.motion.skeleton
    root = list(range(len(skeleton.joints[0].channels))) or None
    weights = dof_weights(skeleton, prepared.motion.values, prepared.steps, dofs=root)
    step = QStep(qp) / (1 << QSTEP_BITS)            # samples per level at DofQpOffset 0
    return mu * step * step * float(weights.max())


def rounded(skeleton, exponent: int):
    """The skeleton with every offset and end site rounded to a multiple of 10^exponent."""
    unit = 10.0 ** exponent

    def r(v):
        return tuple(round(x / unit) * unit for x in v)
    joints = [replace(j, offset=r(j.offset), end_site=None if j.end_site is None else r(j.end_site))
              for j in skeleton.joints]
    return replace(skeleton, joints=joints)


def inline_choice(layout, prepared, lam: float):
    """The StreamLayout with the offset_exponent (and rounded skeleton) of least D + lam R."""
    skeleton, frames = layout.skeleton, prepared.num_frames
    poses = sample_poses(prepared.motion.values)
    exact = forward_kinematics(skeleton, poses, include_end_sites=True)
    best = None
    for e in range(offset_exponent_of(skeleton, layout.dof_steps), COARSEST_EXPONENT + 1):
        candidate = replace(layout, skeleton=rounded(skeleton, e), offset_exponent=e)
        moved = forward_kinematics(candidate.skeleton, poses, include_end_sites=True) - exact
        distortion = frames * float(np.mean(np.sum(moved ** 2, axis=(1, 2))))
        header = sequence_header_payload(replace(candidate, level=max(LEVELS)))   # the level is a u(8)
        cost = distortion + lam * 8 * len(header)
        if best is None or cost < best[0]:
            best = (cost, candidate)
    return best[1]


def points_below(skeleton) -> list[int]:
    """Per joint, the FK points (joints and end sites) at or below it."""
    count = [1 + (j.end_site is not None) for j in skeleton.joints]
    for i in range(len(count) - 1, 0, -1):
        count[skeleton.joints[i].parent] += count[i]
    return count


def delta_choice(layout, prepared, lam: float):
    """The StreamLayout whose skeleton takes the named layout's value for every offset
    coordinate whose delta costs more, lam R, than the displacement it saves."""
    joints, _ = _delta_joints(layout, prepared, lam)
    return replace(layout, skeleton=replace(layout.skeleton, joints=joints))


def skeleton_cost(layout, prepared, lam: float | None) -> float:
    """What the named layout's skeleton costs this clip: D + lam R of the offset deltas
    delta_choice codes, or with lam None (exact offsets) their bits. Of several layouts
    that describe a clip (one per actor of a family) the encoder names the cheapest."""
    if layout.skeleton is None or not layout.layout_joints:
        return 0.0
    return _delta_joints(layout, prepared, lam)[1]


def _delta_joints(layout, prepared, lam: float | None) -> tuple[list, float]:
    """The coded joints of delta_choice and their summed cost (skeleton_cost)."""
    skeleton, frames = layout.skeleton, prepared.num_frames
    exponent = layout.coded_offset_exponent()   # the named layout's too: same steps
    unit = 10.0 ** exponent
    below = points_below(skeleton)
    joints, total = [], 0.0
    for n, (joint, ref) in enumerate(zip(skeleton.joints, layout.layout_joints)):
        coded = joint_values(joint, exponent)
        weight = {a: 0 if a in joint.position_axes else frames * below[n] for a in "xyz"}
        offset, cost = _chosen(coded, ref, "offset", weight, lam, unit)
        total += cost
        end_site = joint.end_site
        if joint.end_site is not None and ref["end_site_present"]:
            end_site, cost = _chosen(coded, ref, "end_site", dict.fromkeys("xyz", frames), lam, unit)
            total += cost
        joints.append(replace(joint, offset=offset, end_site=end_site))
    return joints, total


def _chosen(coded: dict, ref: dict, name: str, weight: dict, lam: float | None, unit: float) -> tuple:
    """Per axis the clip's value or the layout's, and the summed D + lam R of the choice;
    ``weight``: frames x points a unit of it moves. lam None keeps the clip's (R in bits)."""
    out, total = [], 0.0
    for a in "xyz":
        mine, theirs = coded[f"{name}_{a}"], ref[f"{name}_{a}"]
        delta = mine - theirs
        if lam is None:
            out.append(mine * unit)
            total += se_bit(delta)
            continue
        keep = lam * se_bit(delta)                                  # the delta coded: no displacement
        drop = weight[a] * (delta * unit) ** 2 + lam * se_bit(0)    # a delta of 0: the joints move
        out.append((mine if keep < drop else theirs) * unit)
        total += min(keep, drop)
    return tuple(out), total


def skeleton_lambda(prepared, params) -> float | None:
    """The lam of coded_skeleton's choice, or None when params.skeleton_rd asks for exact offsets."""
    return joint_lambda(prepared, params.qp, params.skeleton_rd) if params.skeleton_rd > 0 else None


def coded_skeleton(layout, prepared, params):
    """The layout with the skeleton its header codes: exact offsets when params.skeleton_rd is 0."""
    if params.skeleton_rd <= 0 or layout.skeleton is None:
        return layout
    lam = joint_lambda(prepared, params.qp, params.skeleton_rd)
    if layout.layout_hash is not None:
        return delta_choice(layout, prepared, lam) if layout.layout_joints else layout
    return inline_choice(layout, prepared, lam)
