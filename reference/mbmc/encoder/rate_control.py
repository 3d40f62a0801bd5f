"""Rate control (informative, Annex C.10): the transform-mode qp that meets a target.

``--target-rate`` is whole-stream bits per second as the common test
conditions count them (header and payload; a layout or tables named by hash
are not in the stream); ``--target-error`` is the joint RMS position error
in cm against the coded instants of the input. Both move monotonically with
qp (tests/test_transform_mode.py), so a bisection over the 128 qp values
finds the coarsest qp that meets the target in at most 8 encodes; coding
decisions at one qp do not depend on the others.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..errors import ParameterError
from ..metrics import joint_errors_cm
from ..syntax.steps import step_value
from .prepare import prepare


def encode_to_target(motion, params, *, target_rate: float | None = None, target_error: float | None = None,
                     length_unit_cm: float = 1.0, tables=None, progress=None):
    """The encode result at the qp that meets the target most cheaply (a rate target: the finest
    qp within it; an error target: the coarsest qp within it), or the nearest qp when none does."""
    from .encode import encode
    if (target_rate is None) == (target_error is None):
        raise ParameterError("give exactly one of --target-rate and --target-error")
    if params.mode != "transform" or params.group_modes:
        raise ParameterError("--target-rate and --target-error choose the transform mode's qp; use --mode transform")
    prepared = prepare(motion, frame_rate=params.frame_rate)
    cache = {}

    def trial(qp: int):
        if qp not in cache:
            result = encode(motion, replace(params, qp=qp), tables=tables, prepared=prepared)
            cache[qp] = (result, _meets(result, target_rate, target_error, length_unit_cm))
            if progress:
                progress(f"qp {qp}: {result.bits_per_second():.0f} bit/s")
        return cache[qp]

    if target_error is not None:
        # The largest qp whose error is within the target (error grows with qp)
        lo, hi = 0, 127
        if not trial(lo)[1]:
            return trial(lo)[0]
        while lo < hi:
            mid = (lo + hi + 1) // 2
            lo, hi = (mid, hi) if trial(mid)[1] else (lo, mid - 1)
        return trial(lo)[0]
    # The smallest qp whose rate is within the target (rate falls with qp)
    lo, hi = 0, 127
    if not trial(hi)[1]:
        return trial(hi)[0]
    while lo < hi:
        mid = (lo + hi) // 2
        lo, hi = (lo, mid) if trial(mid)[1] else (mid + 1, hi)
    return trial(lo)[0]


def _meets(result, target_rate, target_error, length_unit_cm) -> bool:
    if target_rate is not None:
        return result.bits_per_second() <= target_rate
    return joint_rms_cm(result, length_unit_cm) <= target_error


def joint_rms_cm(result, length_unit_cm: float = 1.0) -> float:
    """Joint RMS error of a result against the prepared motion (the input at the coded instants;
    its Euler branches may differ from the file's, which forward kinematics does not see)."""
    motion = result.prepared.motion
    values = result.reconstruction * np.array([step_value(s) for s in result.prepared.steps])
    return joint_errors_cm(motion.skeleton, motion.values, values, length_unit_cm=length_unit_cm)[0]
