"""Hybrid-mode reconstruction (clause 8.6). Normative.

A hybrid segment of lag r covers frames n_(m-1) .. n_m, r + 1 samples that
include the previous segment's last frame. Each DOF is that last sample
plus an (r + 1)-point inverse DCT of K dequantised coefficients (seed 8.5:
gesture segmentation with transform coding of segments). The residual the
inverse DCT gives at the shared frame is faded out over the blend length
by the raised-cosine window, so segments join without the seed's
"occasional jerks" and without pausing the motion.
"""

from ..syntax.levels import SAMPLE_MAX, SAMPLE_MIN
from .constant_tables import BASIS_BITS, DCT_BASIS
from .conventions import Clip3, Round2
from .window import window_weight


def inverse_dct(coeffs: list[int], size: int) -> list[int]:
    # 8.6.2 Inverse DCT of Min(K, N) coefficients with the basis of Annex B.2
    basis = DCT_BASIS[size]
    out = []
    for i in range(size):
        acc = 0
        for k in range(len(coeffs)):
            acc += coeffs[k] * basis[k][i]
        out.append(Round2(acc, BASIS_BITS))
    return out


def hybrid_dof(prev: int, coeffs: list[int], lag: int, blend_length: int) -> list[int]:
    # 8.6.3 One DOF of a hybrid segment: prediction from prev, residual, fade of the start offset
    residual = inverse_dct(coeffs, lag + 1)
    offset = -residual[0]
    out = []
    for k in range(1, lag + 1):
        value = prev + residual[k]
        if k < blend_length:
            value = value + Round2(offset * window_weight(k, blend_length), 15)
        out.append(Clip3(SAMPLE_MIN, SAMPLE_MAX, value))
    return out


def hybrid_segment(prev: list[int], coeffs: list[list[int]], lag: int, blend_length: int) -> list[list[int]]:
    # 8.6.3 Hybrid segment: frames 1 .. lag of every DOF of the group
    columns = [hybrid_dof(prev[j], coeffs[j], lag, blend_length) for j in range(len(prev))]
    return [[columns[j][k] for j in range(len(prev))] for k in range(lag)]
