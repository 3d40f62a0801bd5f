"""Baseline coders the rate-distortion report measures MBMC against (informative).

They are not part of the format: a baseline's job is to give an honest
"what you would otherwise use" figure on the same clips and metrics.

* :mod:`.general`: raw float32 size, BVH text size, and general-purpose
  compressors (gzip, xz, zstd) of the BVH text and of quantised DOFs;
* :mod:`.waveform`: a transform coder in the manner of MPEG-4 body
  animation parameter (BAP) DCT coding, the anchor of the seed's chapter 9.
"""

from .general import (compressed_sizes, delta_code, general_sizes, quantise, quantised_bytes,
                      raw_float32_bytes)
from .waveform import WaveformCoded, WaveformParams, decode_waveform, encode_waveform

__all__ = ["compressed_sizes", "delta_code", "general_sizes", "quantise", "quantised_bytes",
           "raw_float32_bytes", "WaveformCoded", "WaveformParams", "decode_waveform",
           "encode_waveform"]
