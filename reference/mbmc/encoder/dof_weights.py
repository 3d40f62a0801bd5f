"""How much each DOF moves the figure (informative, Annex C.12).

The headline distortion is the joint position error, so a DOF's quantiser
step should shrink where an error in it moves many joints far: a hip
rotation swings the whole leg, a finger joint one fingertip. For small
errors the mean squared position error is sum_d w_d e_d^2, with
w_d = mean over points and poses of |d p / d theta_d|^2; minimising it at a
given rate makes every DOF's step proportional to w_d^(-1/2) (the usual
reverse water-filling result for independent high-resolution quantisers).
In qp units (8 per octave of step) that is an offset of -4 log2 w_d.
Measured, a flatter -3.5 log2 w_d codes better: at the CTC's rates many DOFs
are below the water level of reverse water-filling (their coefficients are
dropped whatever their step), where the high-rate rule overstates how coarse
the small DOFs' steps should be.
"""

from __future__ import annotations

import numpy as np

from ..motion.fk import forward_kinematics
from ..motion.skeleton import Skeleton
from ..syntax.steps import step_value
from .code_lengths import se_bits  # noqa: F401 - also the module tests and tools/rap_cost.py use

POSES = 32            # poses the Jacobian is averaged over
WEIGHT_FLOOR = 1e-12  # a DOF that moves nothing (an end joint's twist) still gets a finite step
MAX_OFFSET = 64
# qp per octave of weight: QStep doubles every 8 qp, so 4 qp per octave would make each DOF's
# step proportional to w^(-1/2), the high-rate optimum for an error weighted by w. Chosen on ten
# corpus clips (none a CTC clip; tools/ctc_variant.py --offset-scale S with MBMC_MOCAP_DIR on
# them): mean joint-RMS BD-rate against dct16 -36.7% at 4.0, -40.1% at 3.5, -39.8% at 3.0;
# on the CTC clips -49.4%, -50.2%, -50.1%.
OFFSET_SCALE = 3.5


def sample_poses(poses: np.ndarray) -> np.ndarray:
    """Up to POSES of the given poses, evenly spread over them (first and last included)."""
    poses = np.asarray(poses, dtype=np.float64)
    pick = np.unique(np.linspace(0, len(poses) - 1, min(POSES, len(poses))).round().astype(int))
    return poses[pick]


def dof_weights(skeleton: Skeleton, poses: np.ndarray, steps, dofs=None) -> np.ndarray:
    """w_d per DOF in (length unit / sample)^2, averaged over up to POSES of the given poses;
    with ``dofs``, of those DOFs only (the others get WEIGHT_FLOOR)."""
    base = sample_poses(poses)
    step = np.array([step_value(s) for s in steps])
    delta = np.where(skeleton.dof_is_rotation, 0.5, 1.0)  # degrees, length units (FK is linear in the latter)
    reference = forward_kinematics(skeleton, base, include_end_sites=True)
    weights = np.zeros(skeleton.num_dofs)
    for d in range(skeleton.num_dofs) if dofs is None else dofs:
        moved = base.copy()
        moved[:, d] += delta[d]
        shift = forward_kinematics(skeleton, moved, include_end_sites=True) - reference
        weights[d] = np.mean(np.sum(shift ** 2, axis=2)) / delta[d] ** 2
    return np.maximum(weights * step ** 2, WEIGHT_FLOOR)


def qp_offsets(weights: np.ndarray) -> list[int]:
    """DofQpOffset per DOF (7.3.2): 0 for the DOF that matters most, larger steps for the
    rest; never negative, so neighbouring offsets differ by a legal dof_qp_delta."""
    offsets = np.rint(-OFFSET_SCALE * np.log2(weights / weights.max()))
    return [int(v) for v in np.clip(offsets, -MAX_OFFSET, MAX_OFFSET)]


def rest_defaults(skeleton: Skeleton, steps) -> list[int]:
    """DofDefault per DOF at the rest pose: the joint's OFFSET for position channels (which
    BVH exporters often repeat in them), 0 for rotations, in samples - RestSample of 7.3.2,
    so every dof_default_delta is 0 and costs one bit."""
    from .stream_writer import rest_samples_of
    return rest_samples_of(skeleton, steps)


def median_defaults(poses: np.ndarray, steps) -> list[int]:
    """DofDefault per DOF: the median of the training poses, in samples. A random access
    point codes each DOF's offset from its default, so a typical pose makes it cheap."""
    step = np.array([step_value(s) for s in steps])
    return [int(v) for v in np.rint(np.median(np.asarray(poses, dtype=np.float64), axis=0) / step)]


def rap_defaults(rap_samples: np.ndarray, rest: list[int], qstep8: np.ndarray) -> list[int]:
    """DofDefault per DOF for an inline layout: the value that costs least as its
    dof_default_delta (se(v) from RestSample, once in the header) plus the initial levels of
    every random access point (frame 0 included) coded from it. Candidates: RestSample, and
    the median of the random access poses rounded to 2^b samples, which trades header bits
    against level bits. With one random access point this keeps RestSample unless a DOF sits
    far from it; with many, a typical pose wins."""
    x = np.asarray(rap_samples, dtype=np.int64)          # (points, DOFs)
    out = []
    for j, r in enumerate(rest):
        median = int(np.median(x[:, j]))
        candidates = {r} | {r + ((median - r) >> b << b) for b in range(0, 24)}
        def cost(d):
            levels = np.rint((x[:, j] - d) * 8 / qstep8[j]).astype(np.int64)
            return int(se_bits(d - r) + se_bits(levels).sum())
        out.append(min(candidates, key=lambda d: (cost(d), abs(d - r), d)))
    return out
