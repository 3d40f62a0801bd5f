"""Transform-mode coding of one group (informative, Annex C.11).

Blocks of ``block`` frames, each DOF predicted from its last decoded sample
and its residual transformed by the normative DCT basis (B.3). Levels come
from a dead-zone quantiser with the DOF's step, QStep(base_qp +
DofQpOffset) / 8 samples. The coding runs in closed loop: every block is
predicted from the reconstruction the normative decoder will make of the
one before, computed here with exact integer arithmetic (the same sums,
roundings and clips as :func:`mbmc.decoder.transform.transform_dof`;
``tests/test_transform_mode.py`` checks the two agree).

Random access points restart the prediction from the DOF defaults, so a
decoder can start there; they cost the initial levels and a fresh set of
contexts, which is what ``--rap-interval`` trades.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..decoder.constant_tables import BASIS_BITS, TRANSFORM_BASIS
from ..decoder.segments import KIND_TRANSFORM
from ..decoder.transform import QSTEP_BITS, QStep, TransformSize
from ..syntax.levels import SAMPLE_MAX, SAMPLE_MIN
from .rdoq import rd_levels
from .stream_writer import CodedSegment

DEFAULT_BLOCK = 32
DEFAULT_DEADZONE = 0.12   # rounding offset 0.5 - DEADZONE (0.12 measured 0.4-0.7 % BD-rate better than 0.22 and 0.30)


@dataclass
class TransformCoded:
    """One group: (frame, initial levels) per random access point, segments, reconstruction."""
    initial: list[tuple[int, list[int]]]
    segments: list[CodedSegment]
    reconstruction: np.ndarray       # (frames, K) int64, what the decoder outputs


def _basis(n: int) -> np.ndarray:
    return np.array(TRANSFORM_BASIS[n], dtype=np.int64)


def _round2(x: np.ndarray, n: int) -> np.ndarray:
    return (x + (1 << (n - 1))) >> n


def quantise_initial(values: np.ndarray, defaults: np.ndarray, qstep8: np.ndarray) -> tuple[list[int], np.ndarray]:
    """Levels of an initial sample and the sample the decoder rebuilds from them (9.9.2)."""
    levels = np.rint((values - defaults) * 8 / qstep8).astype(np.int64)
    rebuilt = np.clip(defaults + _round2(levels * qstep8, QSTEP_BITS), SAMPLE_MIN, SAMPLE_MAX)
    return [int(v) for v in levels], rebuilt


def code_block(target: np.ndarray, prev: np.ndarray, qstep8: np.ndarray, deadzone: float, mu: float = 0.0):
    """Levels per DOF (trailing zeros dropped) and the decoder's samples for one block.

    target: (lag, K) samples; prev: (K,) last decoded samples."""
    lag = target.shape[0]
    n = TransformSize(lag)
    padded = np.concatenate([target, np.repeat(target[-1:], n - lag, axis=0)]).astype(np.float64)
    basis = _basis(n)
    coeffs = (basis / (1 << BASIS_BITS)) @ (padded - prev)          # (N, K), in samples
    step = qstep8 / 8.0
    if mu > 0:
        levels = rd_levels(coeffs / step, mu)
    else:
        magnitude = np.floor(np.abs(coeffs) / step + (0.5 - deadzone))
        levels = (np.sign(coeffs) * np.maximum(magnitude, 0)).astype(np.int64)
    scaled = levels * qstep8                                         # (N, K) exact integers
    recon = np.clip(prev + _round2(basis.T @ scaled, BASIS_BITS + QSTEP_BITS), SAMPLE_MIN, SAMPLE_MAX)
    rows = []
    for j in range(levels.shape[1]):
        nz = np.flatnonzero(levels[:, j])
        count = int(nz[-1]) + 1 if nz.size else 0
        rows.append(tuple(int(v) for v in levels[:count, j]))
    return tuple(rows), recon[:lag]


def code_transform_group(samples: np.ndarray, qstep8: np.ndarray, defaults: np.ndarray,
                         block: int = DEFAULT_BLOCK, rap_frames: tuple[int, ...] = (),
                         deadzone: float = DEFAULT_DEADZONE, mu: float = 0.0, split_mu: float = 0.0,
                         min_block: int = 8) -> TransformCoded:
    """Code a group's (frames, K) samples; random access points at frame 0 and ``rap_frames``."""
    frames = samples.shape[0]
    samples = samples.astype(np.int64)
    raps = sorted({0, *[f for f in rap_frames if 0 < f < frames - 1]})
    recon = np.empty_like(samples)
    initial, segments = [], []
    for i, start in enumerate(raps):
        end = raps[i + 1] if i + 1 < len(raps) else frames - 1
        levels, prev = quantise_initial(samples[start], defaults, qstep8)
        initial.append((start, levels))
        if start == 0:
            recon[0] = prev
        frame = start
        while frame < end:
            lag = min(block, end - frame)
            if split_mu > 0:
                _, blocks = best_split(samples, frame, lag, prev, qstep8, deadzone, mu, split_mu, min_block)
            else:
                blocks = [(lag, *code_block(samples[frame + 1:frame + 1 + lag], prev, qstep8, deadzone, mu))]
            for lag_i, rows, out in blocks:
                recon[frame + 1:frame + 1 + lag_i] = out
                prev = out[-1]
                segments.append(CodedSegment(KIND_TRANSFORM, lag_i, levels=rows))
                frame += lag_i
    return TransformCoded(initial, segments, recon)


def qstep8_of(qps) -> np.ndarray:
    return np.array([QStep(int(q)) for q in qps], dtype=np.int64)


SEGMENT_BITS = 4.0   # model bits of a segment's own syntax (kind, lag)


def block_cost(target, out, rows, qstep8, split_mu: float) -> float:
    """D + mu R of one coded block: squared error in steps, model bits of its levels."""
    from .rdoq import count_bits, level_bits
    step = qstep8 / 8.0
    d = float(np.sum(((target - out) / step) ** 2))
    r = SEGMENT_BITS
    for row in rows:
        r += 0.3 + float(count_bits(len(row)))
        if row:
            r += float(np.sum(level_bits(np.abs(np.array(row)))))
    return d + split_mu * r


def best_split(samples, frame, lag, prev, qstep8, deadzone, mu, split_mu, min_block):
    """(cost, [(lag, rows, out), ...]): one block of ``lag`` frames, or its two halves
    (each split again), whichever costs less."""
    target = samples[frame + 1:frame + 1 + lag]
    rows, out = code_block(target, prev, qstep8, deadzone, mu)
    whole = block_cost(target, out, rows, qstep8, split_mu)
    if lag < 2 * min_block or lag & (lag - 1):
        return whole, [(lag, rows, out)]
    half = lag // 2
    c1, b1 = best_split(samples, frame, half, prev, qstep8, deadzone, mu, split_mu, min_block)
    c2, b2 = best_split(samples, frame + half, half, b1[-1][2][-1], qstep8, deadzone, mu, split_mu, min_block)
    if c1 + c2 < whole:
        return c1 + c2, b1 + b2
    return whole, [(lag, rows, out)]
