"""Quantisation steps (7.3.2): a DOF's sample s stands for s x step, with
step = dof_step_mantissa x 10^dof_step_exponent. Decoding never needs the
real value; output writers, the encoder and the metrics do."""


def step_value(step: tuple[int, int]) -> float:
    """The real value of one sample step, from its (mantissa, exponent) pair."""
    mantissa, exponent = step
    return mantissa * 10.0 ** exponent
