#!/usr/bin/env python3
"""Speed benchmark: table training on 54,000 frames (30 minutes at 30 Hz),
encoding a one-minute clip, and decoding, as multiples of real time.

    python tools/bench_speed.py [--clip PATH] [--training-frames N]

Real clips come from ../shared/mocap (or $MBMC_MOCAP_DIR). Training data is
the clips of the coded clip's skeleton family, tiled to the frame count.
All figures come from one process on this machine (its CPU is printed).
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

from mbmc.decoder.decoder import decode_stream
from mbmc.encoder.encode import encode
from mbmc.encoder.params import EncoderParams
from mbmc.encoder.prepare import prepare
from mbmc.encoder.training import train_tables
from mbmc.io.bvh import read_bvh

MOCAP = Path(os.environ.get("MBMC_MOCAP_DIR", Path(__file__).resolve().parents[2] / "shared" / "mocap"))


def cpu_name() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def tiled(prepared, frames: int):
    """One PreparedMotion-like training set of ``frames`` frames, by repeating the clips."""
    reps = -(-frames // sum(p.num_frames for p in prepared))
    out = (prepared * reps)
    total, kept = 0, []
    for p in out:
        kept.append(p)
        total += p.num_frames
        if total >= frames:
            break
    return kept, total


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--clip", default=str(MOCAP / "bandai_dance_short_normal.bvh"))
    ap.add_argument("--training-frames", type=int, default=54_000)
    args = ap.parse_args()
    clip = Path(args.clip)
    if not clip.exists():
        print(f"bench_speed: {clip} is absent; nothing measured", file=sys.stderr)
        return 1
    family = sorted(clip.parent.glob(clip.name.split("_")[0] + "_*.bvh"))
    print(f"machine: {cpu_name()}, {os.cpu_count()} cores, Python {platform.python_version()}")
    motion = read_bvh(clip)
    t = time.perf_counter()
    train_set = [prepare(read_bvh(p)) for p in family]
    print(f"prepared {len(family)} training clips in {time.perf_counter() - t:.1f} s")
    training, total = tiled(train_set, args.training_frames)
    for mode in ("posture", "gesture"):
        params = EncoderParams(mode=mode)
        modes = [params.mode_of(n) for n in training[0].group_names]
        t = time.perf_counter()
        tables = train_tables(training, params, modes)
        print(f"train {mode:8s}: {total} frames in {time.perf_counter() - t:6.1f} s")
    prepared = prepare(motion)
    seconds = prepared.num_frames / float(prepared.frame_rate)
    for mode in ("posture", "gesture", "hybrid"):
        params = EncoderParams(mode=mode)
        modes = [params.mode_of(n) for n in prepared.group_names]
        tables = train_tables([p for p in train_set if p.motion.name != motion.name], params, modes) \
            if mode != "hybrid" else None
        t = time.perf_counter()
        result = encode(motion, params, tables=tables, prepared=prepared)
        enc = time.perf_counter() - t
        t = time.perf_counter()
        decoded = decode_stream(result.stream, library=result.library)
        dec = time.perf_counter() - t
        assert np.array_equal(decoded.samples(), result.reconstruction)
        print(f"{mode:8s} {clip.name} ({seconds:.1f} s, {prepared.samples.shape[1]} DOFs at 30 Hz): "
              f"encode {enc:5.2f} s = {seconds / enc:6.1f}x real time, "
              f"decode {dec:5.2f} s = {seconds / dec:6.1f}x real time")
    return 0


if __name__ == "__main__":
    sys.exit(main())
