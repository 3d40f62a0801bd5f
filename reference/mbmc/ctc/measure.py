"""One clip through every configuration's knob values, with honest metrics.

Per point: the rate (every stream byte, or the bits a streamless coder
counts) over the coded duration, the one-time side bytes, and the metrics
of :func:`mbmc.metrics.evaluate` against ``clip.reference`` (the file's own
samples at the coded instants; joint positions of the decoded motion on the
skeleton the stream decodes to, which a layout named by hash supplies): joint RMS / max in cm (headline), position
VPSNR, DOF-space VPSNR and SNR (wrap rule). A configuration that fails on a
clip is recorded with its error, not raised: one bad point must not lose a
whole run.
"""

from __future__ import annotations

import time

import numpy as np

from ..errors import MbmcError, ParameterError
from ..metrics import evaluate
from .configs import Config, knob_label

METRICS = ("joint_rms_cm", "joint_max_cm", "position_vpsnr_db", "vpsnr_db", "snr_db")


def measure_point(clip, config: Config, knob) -> dict:
    head = {"knob": knob, "label": knob_label(config, knob)}
    try:
        start = time.perf_counter()
        coded = config.encode(clip, knob)
        seconds = time.perf_counter() - start
        values = np.asarray(coded.reconstruction, dtype=np.float64)
        if values.shape != clip.reference.values.shape:
            raise ParameterError(f"{config.name} returned {values.shape} values for a reference of "
                                 f"{clip.reference.values.shape} (frames, DOFs) at the coded instants")
        m = evaluate(values, clip.reference, skeleton=clip.reference.skeleton,
                     decoded_skeleton=coded.skeleton, length_unit_cm=clip.length_unit_cm)
    except MbmcError as exc:
        return {**head, "error": f"{type(exc).__name__}: {exc}"}
    bits = coded.rate_bits
    return {**head, "bits": bits, "bps": bits / clip.duration, "side_bytes": coded.side_bytes,
            "encode_s": seconds, **{k: m[k] for k in METRICS}}


def measure_clip(clip, configs: list[Config], *, quick: bool = False, log=None) -> dict:
    """Every point of every configuration on ``clip``, as a JSON-ready dict."""
    out = {"type": clip.kind, "family": clip.family, "frames": clip.frames, "duration_s": clip.duration,
           "source_rate": clip.motion.frame_rate, "dofs": clip.motion.skeleton.num_dofs,
           "length_unit_cm": clip.length_unit_cm, "training_clips": len(clip.training_clips()),
           "configs": {}}
    for config in configs:
        points = []
        for knob in (config.quick_knobs() if quick else config.knobs):
            point = measure_point(clip, config, knob)
            points.append(point)
            if log:
                log(f"  {clip.name} {config.name} {point['label']}: " + (
                    f"FAILED {point['error']}" if "error" in point else
                    f"{point['bps']:.0f} bit/s, joint RMS {point['joint_rms_cm']:.2f} cm, "
                    f"VPSNR {point['vpsnr_db']:.1f} dB"))
        out["configs"][config.name] = {"rate_note": config.rate_note, "points": points}
    return out
