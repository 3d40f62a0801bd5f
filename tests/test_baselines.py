"""Baseline coders (mbmc.baselines): the MPEG-4-BAP-like DCT coder and the
general-purpose sizes the rate-distortion report compares against."""

from __future__ import annotations

import gzip
import lzma

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from mbmc.baselines import (WaveformParams, compressed_sizes, decode_waveform, delta_code,
                            encode_waveform, general_sizes, quantise, quantised_bytes,
                            raw_float32_bytes)
from mbmc.baselines.general import zstandard
from mbmc.baselines.waveform import dct_basis
from mbmc.errors import ParameterError
from mbmc.motion.builtin import builtin_motion

SETTINGS = settings(max_examples=30, deadline=None)


@pytest.fixture(scope="module")
def wave():
    motion = builtin_motion("wave", seconds=4)
    return motion.values, motion.skeleton.dof_is_rotation


@pytest.mark.parametrize("n", [2, 7, 16])
def test_dct_basis_is_orthonormal(n):
    basis = dct_basis(n)
    assert np.allclose(basis @ basis.T, np.eye(n), atol=1e-12)


def test_waveform_error_and_rate_follow_the_quantiser(wave):
    values, rotation = wave
    errors, bits = [], []
    for q in (0.25, 1, 4, 16, 64):
        coded = encode_waveform(values, rotation, WaveformParams(q))
        errors.append(float(np.sqrt(np.mean((coded.reconstruction - values) ** 2))))
        bits.append(coded.bits)
        # Parseval: the RMS sample error is at most the RMS coefficient error <= q/2
        assert errors[-1] <= q / 2 + 1e-9
    assert errors == sorted(errors) and len(set(errors)) == len(errors)
    assert bits == sorted(bits, reverse=True) and len(set(bits)) == len(bits)


def test_waveform_decoder_inverts_the_encoder(wave):
    values, rotation = wave
    params = WaveformParams(2.0, translation_q=0.5)
    coded = encode_waveform(values, rotation, params)
    decoded = decode_waveform(coded.payload, values.shape[0], rotation, params)
    assert np.array_equal(decoded, coded.reconstruction)


@SETTINGS
@given(hnp.arrays(np.float64, st.tuples(st.integers(1, 40), st.integers(1, 4)),
                  elements=st.floats(-200, 200, allow_nan=False)),
       st.sampled_from([0.01, 0.3, 1.0, 7.5]), st.integers(2, 16))
def test_waveform_round_trip_any_length(values, q, block):
    rotation = [d % 2 == 0 for d in range(values.shape[1])]
    params = WaveformParams(q, translation_q=q / 2, block=block)
    coded = encode_waveform(values, rotation, params)
    decoded = decode_waveform(coded.payload, values.shape[0], rotation, params)
    assert decoded.shape == values.shape
    assert np.array_equal(decoded, coded.reconstruction)
    steps = params.steps(rotation)
    rms = np.sqrt(np.mean((decoded - values) ** 2, axis=0))
    # The DCT is orthonormal, so the error energy of a padded block equals that of its
    # coefficients, at most N (q/2)^2; the frames inside the clip see at most all of it. Over
    # whole blocks that is RMS <= q/2; a short last block can put its padding's share on
    # fewer frames (values [6, 0], q 7.5, block 5: the block [6, 0, 0, 0, 0] has every
    # coefficient below q/2 in magnitude, all round to 0, and the RMS is 4.24 > 3.75).
    padded = -(-values.shape[0] // block) * block
    assert np.all(rms <= steps / 2 * np.sqrt(padded / values.shape[0]) + 1e-9)


def test_still_motion_costs_almost_nothing():
    values = np.tile([10.0, -35.5, 90.0], (320, 1))
    coded = encode_waveform(values, [True] * 3, WaveformParams(1.0))
    assert np.all(coded.indices[:, 1:, :] == 0)
    assert coded.bits < 200  # 20 blocks x 3 DOFs: the first DC, then zeros
    assert np.allclose(coded.reconstruction, np.rint(values * 4) / 4, atol=1e-9)


def test_waveform_rejects_bad_input():
    with pytest.raises(ParameterError):
        encode_waveform(np.zeros((10, 2)), [True], WaveformParams(1.0))
    with pytest.raises(ParameterError):
        encode_waveform(np.zeros((10, 1)), [True], WaveformParams(0.0))
    with pytest.raises(ParameterError):
        encode_waveform(np.full((10, 1), np.nan), [True], WaveformParams(1.0))


@SETTINGS
@given(hnp.arrays(np.int64, st.tuples(st.integers(1, 30), st.integers(1, 5)),
                  elements=st.integers(-(1 << 20), 1 << 20)))
def test_quantised_bytes_and_delta_code(samples):
    data = quantised_bytes(samples)
    assert len(data) == 4 * samples.size
    assert np.array_equal(np.frombuffer(data, "<i4").reshape(samples.shape), samples)
    assert np.array_equal(np.cumsum(delta_code(samples), axis=0), samples)
    delta = np.frombuffer(quantised_bytes(samples, delta=True), "<i4").reshape(samples.shape)
    assert np.array_equal(np.cumsum(delta, axis=0), samples)


def test_quantise_and_range_checks():
    assert quantise(np.array([[0.26, -0.24]]), [0.5, 0.1]).tolist() == [[1, -2]]
    with pytest.raises(ParameterError):
        quantise(np.zeros((1, 1)), [0.0])
    with pytest.raises(ParameterError):
        quantised_bytes(np.array([[1 << 40]]))


def test_compressed_sizes_are_real_compressions():
    data = b"0.000000 12.5 -3.25\n" * 500
    sizes = compressed_sizes(data)
    assert sizes["gzip"] == len(gzip.compress(data, compresslevel=9, mtime=0))
    assert sizes["xz"] == len(lzma.compress(data, preset=9))
    assert all(v is None or 0 < v < len(data) for v in sizes.values())
    if zstandard is not None:
        assert zstandard.ZstdDecompressor().decompress(
            zstandard.ZstdCompressor(level=19).compress(data)) == data


def test_general_sizes_of_a_motion():
    motion = builtin_motion("walk", seconds=2)
    samples = np.rint(motion.values / 0.01).astype(np.int64)
    sizes = general_sizes(motion, samples)
    assert sizes["raw_float32"] == raw_float32_bytes(*motion.values.shape) == 4 * motion.values.size
    assert sizes["bvh_text_xz"] < sizes["bvh_text"]
    # delta coding helps smooth motion
    assert sizes["quantised_delta_xz"] < sizes["quantised_xz"]
