#!/usr/bin/env python3
"""Speed of the default (transform-mode) encoder and of the reference decoder on one clip,
as CPU seconds and multiples of real time (issue 12's floors: a one-minute clip encoded
at one rate point in under 10 s; decoding at least 10x real time).

    python tools/bench_transform.py [--clip PATH] [--qp N]

The default clip is the one-minute Bandai dance of ../shared/mocap (or $MBMC_MOCAP_DIR).
CPU time (time.process_time) is used so that a busy machine changes the figures little;
the machine is printed with them.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

MOCAP = Path(os.environ.get("MBMC_MOCAP_DIR", Path(__file__).resolve().parents[2] / "shared" / "mocap"))


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--clip", default=str(MOCAP / "bandai_dance_short_normal.bvh"), help="BVH clip to code")
    p.add_argument("--qp", type=int, default=42, help="transform qp (default 42)")
    args = p.parse_args(argv)
    if not Path(args.clip).is_file():
        print(f"bench_transform: no clip at {args.clip}; nothing to do", file=sys.stderr)
        return 0
    from mbmc.decoder.decoder import decode_stream
    from mbmc.encoder.encode import encode
    from mbmc.encoder.params import EncoderParams
    from mbmc.io.bvh import read_bvh
    motion = read_bvh(args.clip)
    start = time.process_time()
    result = encode(motion, EncoderParams(qp=args.qp))
    encode_s = time.process_time() - start
    start = time.process_time()
    decode_stream(result.stream).samples()
    decode_s = time.process_time() - start
    print(f"{Path(args.clip).name}: {result.duration:.1f} s at 30 Hz, {motion.skeleton.num_dofs} DOFs, qp {args.qp}, "
          f"{8 * len(result.stream) / result.duration:.0f} bit/s")
    print(f"encode {encode_s:.2f} s CPU (with the encoder's own verifying decode), "
          f"{result.duration / encode_s:.1f}x real time")
    print(f"decode {decode_s:.2f} s CPU, {result.duration / decode_s:.0f}x real time")
    from mbmc.ctc.stamp import machine
    print(f"machine: {machine()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
