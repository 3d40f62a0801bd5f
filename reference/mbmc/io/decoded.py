"""Writing decoded streams: EXR (conformance form), raw (for MD5), BVH (to look at)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import ParameterError
from ..motion.motion import Motion
from ..motion.skeleton import Joint, Skeleton
from ..syntax.steps import step_value
from ..syntax.structures import CHANNEL_TYPES
from .bvh import write_bvh
from .exr import write_samples_exr
from .raw import write_raw

OUTPUT_SUFFIXES = (".exr", ".raw", ".bvh")


def step_values(seq) -> list[float]:
    return [step_value(step) for step in seq.dof_steps]


def dof_units(seq) -> list[str]:
    return ["deg" if k == 0 else seq.length_unit for k in seq.dof_kinds]


def skeleton_of(seq) -> Skeleton:
    if seq.skeleton is None:
        raise ParameterError("the stream carries no skeleton, so it cannot be written as BVH; "
                             "write .exr or .raw instead")
    exponent = seq.header["offset_exponent"]

    def length(v: int) -> float:
        # v x 10^e as the nearest double to the decimal: a division by 10^-e, so that
        # 12 at 10^-1 and 1200 at 10^-3 both print as 1.2 in a BVH file
        return v / 10 ** -exponent if exponent < 0 else float(v * 10 ** exponent)

    joints = []
    for j in seq.skeleton:
        end = tuple(length(j[f"end_site_{a}"]) for a in "xyz") if j["end_site_present"] else None
        joints.append(Joint(j["joint_name"], j["joint_parent"], tuple(length(j[f"offset_{a}"]) for a in "xyz"),
                            [CHANNEL_TYPES[c] for c in j["channel_type"]], end))
    return Skeleton(joints)


def decoded_motion(seq, samples: np.ndarray, name: str = "") -> Motion:
    values = samples.astype(np.float64) * np.array(step_values(seq))
    rate = seq.frame_rate_num / seq.frame_rate_den
    return Motion(skeleton_of(seq), rate, values, seq.length_unit, name)


def write_decoded(path: str, seq, samples: np.ndarray) -> None:
    suffix = Path(path).suffix.lower()
    if suffix == ".exr":
        write_samples_exr(path, samples, dof_names=list(seq.dof_names), dof_units=dof_units(seq),
                          dof_steps=step_values(seq), frame_rate_num=seq.frame_rate_num,
                          frame_rate_den=seq.frame_rate_den)
    elif suffix == ".raw":
        write_raw(path, samples)
    elif suffix == ".bvh":
        write_bvh(decoded_motion(seq, samples, Path(path).stem), path)
    else:
        raise ParameterError(f"{path}: output must end in one of {', '.join(OUTPUT_SUFFIXES)}")
