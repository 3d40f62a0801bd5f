"""Table training (informative, seed 8.4.1 and 8.4.2): posture and gesture
tables of every group from one or more prepared training motions of one
layout."""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from ..syntax.levels import MODE_GESTURE, MODE_HYBRID, MODE_TRANSFORM
from .angles import canonical
from .gesture_coder import segmentation_params, train_gesture_entries
from .params import EncoderParams
from .posture_coder import train_posture_entries
from .prepare import PreparedMotion, step_value
from .tableset import LayoutSignature, TableSet


def train_tables(prepared_list: list[PreparedMotion], params: EncoderParams, modes: list[int]) -> TableSet:
    if not prepared_list:
        raise ParameterError("no training motion")
    first = prepared_list[0]
    signature = LayoutSignature.of(first)
    for other in prepared_list[1:]:
        signature.check(LayoutSignature.of(other), f"training clip {other.motion.name!r}")
    rates = {float(p.frame_rate) for p in prepared_list}
    if len(rates) != 1:
        raise ParameterError(f"training clips have different frame rates: {sorted(rates)}")
    rate = rates.pop()
    tables = TableSet(signature)
    skeleton = first.motion.skeleton
    for name, dofs, mode in zip(first.group_names, first.group_dofs, modes):
        if mode in (MODE_HYBRID, MODE_TRANSFORM):
            continue
        steps = np.array([step_value(first.steps[d]) for d in dofs])
        rotation = skeleton.dof_is_rotation[dofs]
        values, samples, centres = canonical(
            np.concatenate([p.motion.values[:, dofs] for p in prepared_list]),
            np.concatenate([p.samples[:, dofs] for p in prepared_list]), rotation, steps)
        tables.posture[name] = train_posture_entries(skeleton, values, samples, dofs,
                                                     params.table_distance, params.max_posture_entries)
        if mode == MODE_GESTURE:
            seg = segmentation_params(rate, 1 << params.lag_bits, params.segmentation)
            tables.gesture[name] = train_gesture_entries(
                [p.motion.values[:, dofs] for p in prepared_list], steps, seg, params.gesture_length,
                params.gesture_table_threshold, params.max_gesture_entries, 1 << params.lag_bits,
                centres, rotation)
    return tables
