"""A waveform transform coder in the manner of MPEG-4 BAP DCT coding (informative baseline).

MPEG-4 face and body animation codes each body animation parameter (a joint
angle) as a waveform: blocks of frames, a DCT per parameter, the DC term
predicted from the previous block, uniform quantisation, entropy coding.
The seed's chapter 9 compares model-based coding against exactly this kind
of coder, so the rate-distortion report measures one on the same clips:

* each DOF is cut into blocks of 16 frames (the last block is padded with
  the DOF's last value; the decoder drops the padding);
* each block is transformed by the orthonormal DCT-II, so a coefficient
  error of energy E is a sample error of energy E (Parseval) and the step
  ``q`` is in DOF units (degrees, or file length units for translations);
* every coefficient is quantised uniformly with step ``q`` (to the nearest
  integer multiple); the DC index is sent as the difference from the
  previous block's DC index of the same DOF (DC prediction; because both
  sides predict from the quantised DC, this closed loop reconstructs
  exactly ``q`` times the DC index);
* per block and DOF the coder sends, with the project's adaptive range
  coder (:mod:`mbmc.entropy`): the number of AC coefficients up to the last
  non-zero one (a uvlc, the analogue of MPEG-4's end-of-block), the DC
  difference and those AC indices (svlc), each coefficient index with its
  own adaptive model, shared by all DOFs.

Symbols go block by block (all DOFs of a block, then the next block), the
order a streaming coder would use. The decoder here is a float inverse; a
baseline is not normative. Only the payload is counted: the frame count,
DOF count and steps are assumed known (as MBMC's sequence header is not
counted in its payload rate either).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..entropy.binarization import SvlcModel, UvlcModel, decode_svlc, decode_uvlc
from ..entropy.binarization_encoder import encode_svlc, encode_uvlc
from ..entropy.range_decoder import RangeDecoder
from ..entropy.range_encoder import RangeEncoder
from ..errors import ParameterError

BLOCK = 16


@dataclass(frozen=True)
class WaveformParams:
    #: Quantiser step of the rotation DOFs' DCT coefficients, degrees.
    q: float
    #: Step of the translation DOFs, file length units; None uses ``q``.
    translation_q: float | None = None
    block: int = BLOCK

    def steps(self, is_rotation) -> np.ndarray:
        """The quantiser step of every DOF."""
        tq = self.q if self.translation_q is None else self.translation_q
        if not (self.q > 0 and tq > 0):
            raise ParameterError(f"waveform quantiser steps must be > 0, got q={self.q}, translation_q={tq}")
        if self.block < 2:
            raise ParameterError(f"waveform block length must be >= 2, got {self.block}")
        return np.where(np.asarray(is_rotation, dtype=bool), self.q, tq).astype(np.float64)


@dataclass
class WaveformCoded:
    payload: bytes
    indices: np.ndarray         # (blocks, block, DOFs) quantised coefficient indices (DC absolute)
    reconstruction: np.ndarray  # (frames, DOFs) decoded values, DOF units

    @property
    def bits(self) -> int:
        return 8 * len(self.payload)


def dct_basis(n: int) -> np.ndarray:
    """Orthonormal DCT-II matrix: coefficients = basis @ samples."""
    k = np.arange(n)[:, None]
    i = np.arange(n)[None, :]
    basis = np.cos(np.pi * (2 * i + 1) * k / (2 * n)) * np.sqrt(2.0 / n)
    basis[0] /= np.sqrt(2.0)
    return basis


def encode_waveform(values: np.ndarray, is_rotation, params: WaveformParams) -> WaveformCoded:
    """Code a (frames, DOFs) motion; returns the payload and its reconstruction."""
    values = _check_values(values, is_rotation)
    steps = params.steps(is_rotation)
    basis = dct_basis(params.block)
    blocks = _blocks(values, params.block)                     # (B, N, D)
    coefficients = np.einsum("kn,bnd->bkd", basis, blocks)
    indices = np.rint(coefficients / steps).astype(np.int64)
    payload = _entropy_code(indices)
    return WaveformCoded(payload, indices, _reconstruct(indices, steps, basis, values.shape[0]))


def decode_waveform(payload: bytes, frames: int, is_rotation, params: WaveformParams) -> np.ndarray:
    """The inverse of :func:`encode_waveform`: the payload back to (frames, DOFs) values."""
    dofs = len(is_rotation)
    steps = params.steps(is_rotation)
    block = params.block
    num_blocks = -(-frames // block)
    dec = RangeDecoder(payload, unit_name="waveform baseline")
    count_model, models = UvlcModel(), [SvlcModel() for _ in range(block)]
    indices = np.zeros((num_blocks, block, dofs), dtype=np.int64)
    previous_dc = [0] * dofs
    for b in range(num_blocks):
        for d in range(dofs):
            count = decode_uvlc(dec, count_model)
            if count >= block:
                raise ParameterError(f"waveform payload: AC count {count} in block {b}, DOF {d}")
            previous_dc[d] += decode_svlc(dec, models[0])
            indices[b, 0, d] = previous_dc[d]
            for k in range(1, count + 1):
                indices[b, k, d] = decode_svlc(dec, models[k])
    return _reconstruct(indices, steps, dct_basis(block), frames)


def _entropy_code(indices: np.ndarray) -> bytes:
    num_blocks, block, dofs = indices.shape
    nonzero = indices[:, 1:, :] != 0
    # Index (1-based) of the last non-zero AC coefficient, 0 when there is none.
    last = np.where(nonzero.any(axis=1), block - 1 - np.argmax(nonzero[:, ::-1, :], axis=1), 0)
    dc_diff = np.diff(indices[:, 0, :], axis=0, prepend=0)
    enc = RangeEncoder()
    count_model, models = UvlcModel(), [SvlcModel() for _ in range(block)]
    rows = indices.tolist()  # plain ints: the coder loop is Python
    for b in range(num_blocks):
        for d in range(dofs):
            count = int(last[b, d])
            encode_uvlc(enc, count_model, count)
            encode_svlc(enc, models[0], int(dc_diff[b, d]))
            for k in range(1, count + 1):
                encode_svlc(enc, models[k], rows[b][k][d])
    return enc.finish()


def _blocks(values: np.ndarray, block: int) -> np.ndarray:
    frames, dofs = values.shape
    num_blocks = -(-frames // block)
    padded = np.concatenate([values, np.repeat(values[-1:], num_blocks * block - frames, axis=0)])
    return padded.reshape(num_blocks, block, dofs)


def _reconstruct(indices: np.ndarray, steps: np.ndarray, basis: np.ndarray, frames: int) -> np.ndarray:
    coefficients = indices * steps
    blocks = np.einsum("kn,bkd->bnd", basis, coefficients)
    return blocks.reshape(-1, indices.shape[2])[:frames]


def _check_values(values, is_rotation) -> np.ndarray:
    values = np.asarray(values, dtype=np.float64)
    if values.ndim != 2 or values.shape[0] < 1 or values.shape[1] != len(is_rotation):
        raise ParameterError(f"waveform coder needs (frames >= 1, {len(is_rotation)} DOFs) values, "
                             f"got shape {values.shape}")
    if not np.all(np.isfinite(values)):
        raise ParameterError("waveform coder: values are not all finite")
    return values
