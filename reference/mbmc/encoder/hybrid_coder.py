"""Hybrid-mode coding of one group (informative, seed 8.5).

Each segment's DOFs, taken relative to the previous segment's decoded last
sample, are transformed by an (N = lag + 1)-point DCT and the first K
coefficients quantised with a step that grows with the coefficient index.
The coding runs in closed loop: the prediction of every segment is the
normative decoder's reconstruction of the one before.
"""

from __future__ import annotations

import numpy as np

from ..decoder.constant_tables import BASIS_BITS, DCT_BASIS
from ..decoder.hybrid import hybrid_segment
from ..decoder.segments import KIND_HYBRID
from .stream_writer import CodedSegment

DEFAULT_COEFFS = 3       # the seed keeps the first three frequency components
DEFAULT_QUALITY = 50
DEFAULT_BLEND = 4


def quality_steps(quality: float, num_coeffs: int) -> list[tuple[int, int]]:
    """(rotation, translation) quantiser steps per coefficient, in sample units.

    Quality 100 is the finest (a step of one sample on the DC term); every
    12.5 quality points below doubles the step; higher frequencies get
    coarser steps (1 + k/2), the eye being less sensitive to their errors.
    """
    # C.9 Bit allocation: the coefficient steps of a quality setting
    base = 2.0 ** ((100.0 - quality) / 12.5)
    return [(max(1, int(round(base * (1 + k / 2)))), max(1, int(round(base * (1 + k / 2)))))
            for k in range(num_coeffs)]


def forward_dct(residual: np.ndarray, count: int) -> np.ndarray:
    """(count, K) coefficients of the (N, K) residual with the normative basis."""
    n = residual.shape[0]
    basis = np.array(DCT_BASIS[n][:count], dtype=np.float64) / (1 << BASIS_BITS)
    return basis @ residual


def code_hybrid_group(samples: np.ndarray, boundaries: np.ndarray, kinds: list[int],
                      steps: list[tuple[int, int]], blend: int):
    """(initial values, segments, reconstruction) for one group's (frames, K) samples."""
    prev = [int(v) for v in samples[0]]
    recon = [prev]
    segments = []
    step_array = np.array([[s[kind] for kind in kinds] for s in steps], dtype=np.float64)
    for a, b in zip(boundaries[:-1], boundaries[1:]):
        lag = int(b - a)
        count = min(len(steps), lag + 1)
        residual = samples[a:b + 1].astype(np.float64) - np.array(prev, dtype=np.float64)
        levels = np.rint(forward_dct(residual, count) / step_array[:count]).astype(np.int64)
        levels_by_dof = tuple(tuple(int(v) for v in levels[:, j]) for j in range(len(kinds)))
        coeffs = [[levels_by_dof[j][k] * steps[k][kinds[j]] for k in range(count)] for j in range(len(kinds))]
        rows = hybrid_segment(prev, coeffs, lag, blend)
        recon.extend(rows)
        prev = rows[-1]
        segments.append(CodedSegment(KIND_HYBRID, lag, levels=levels_by_dof))
    return [int(v) for v in samples[0]], segments, np.array(recon, dtype=np.int64)
