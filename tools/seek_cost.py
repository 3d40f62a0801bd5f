#!/usr/bin/env python3
"""What seeking and decoding a subset of the groups cost in the reference decoder (issue 17).

    python tools/seek_cost.py [CLIP.bvh] [--rap-interval 2] [--seeks 200] [--seed 1]

Encodes the clip (default: the shared Bandai dance, 132 DOFs: 22 joints of 6 channels, at 30 Hz, 63 s;
``--rotations-only`` keeps the 66 rotation channels, the DOF count of issue 17's goal, as
tools/bench_web_decoder.py does)
with the default encoder and ``--rap-interval``, then seeks to ``--seeks``
frames drawn at random: each seek decodes frame t only (``Seeker.frames(t, t +
1)``, the head decoded once for all seeks), and the tool reports the bytes read and frames decoded against the
largest random access interval, and the time of a seek against the time of
decoding the whole stream in the same run (best of 3 each, so a busy machine
moves both).

Then it encodes the clip with one hybrid group per body part (transform mode
merges every group into one) and decodes each group alone: the time of a
group against its share of the DOFs times the full decode, and the overhead
that is left (parsing every unit header, the sequence header and the
output).
"""

from __future__ import annotations

import argparse
import random
import statistics
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "reference"))

DEFAULT_CLIP = REPO.parent / "shared" / "mocap" / "bandai_dance_short_normal.bvh"


def best_of(n: int, fn) -> float:
    times = []
    for _ in range(n):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def main(argv=None) -> int:
    from mbmc.ctc.stamp import machine
    from mbmc.decoder.decoder import decode_stream
    from mbmc.encoder.encode import encode
    from mbmc.encoder.params import EncoderParams
    from mbmc.io.bvh import read_bvh
    from mbmc.seek import SeekCost, Seeker, access_points, decode_from, header_info

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("clip", nargs="?", default=str(DEFAULT_CLIP), help="a BVH clip (default: the Bandai dance)")
    ap.add_argument("--rap-interval", type=float, default=2.0, metavar="S", help="seconds between points (default 2)")
    ap.add_argument("--seeks", type=int, default=200, help="random frames to seek to (default 200)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--rotations-only", action="store_true",
                    help="code only the rotation channels (66 DOFs for the Bandai skeleton)")
    args = ap.parse_args(argv)
    if not Path(args.clip).is_file():
        print(f"seek_cost: no clip {args.clip}", file=sys.stderr)
        return 2
    motion = read_bvh(args.clip)
    if args.rotations_only:
        from bench_web_decoder import rotations_only   # tools/, beside this script
        motion = rotations_only(motion)
    print(f"{Path(args.clip).name}: {motion.num_frames} frames, {len(motion.dof_names)} DOFs; {machine()}",
          flush=True)

    stream = encode(motion, EncoderParams(rap_interval=args.rap_interval)).stream
    points = access_points(stream)
    bounds = [p.offset for p in points] + [len(stream)]
    largest = max(b - a for a, b in zip(bounds, bounds[1:]))
    head = points[0].offset
    frames = header_info(stream).num_frames
    full = best_of(3, lambda: decode_stream(stream))
    t0 = time.perf_counter()
    seeker = Seeker(stream)
    opened = time.perf_counter() - t0
    rng = random.Random(args.seed)
    times, read, decoded = [], [], []
    for t in [rng.randrange(frames) for _ in range(args.seeks)]:
        cost = SeekCost()
        times.append(best_of(3, lambda: seeker.frames(t, t + 1, cost=cost)))
        read.append(cost.bytes_read - head)
        decoded.append(cost.frames_decoded)
    interval_frames = max(b.frame - a.frame for a, b in zip(points, points[1:] + [type(points[0])(frames, 0)]))
    print(f"stream {len(stream)} bytes, {len(points)} random access points every {args.rap_interval:g} s; "
          f"largest interval {largest} bytes, {interval_frames} frames")
    print(f"full decode {full * 1e3:.1f} ms; opening a Seeker (points, head) {opened * 1e3:.1f} ms, once")
    print(f"seek to one frame ({args.seeks} frames at random): median {statistics.median(times) * 1e3:.2f} ms, "
          f"max {max(times) * 1e3:.2f} ms ({max(times) / full:.4f} of the full decode); segment bytes read "
          f"max {max(read)} (largest interval {largest}); frames decoded max {max(decoded)} "
          f"(interval {interval_frames} + the unit that completes the frame)")

    params = EncoderParams(mode="hybrid")
    stream = encode(motion, params).stream
    seq = header_info(stream)
    full = best_of(3, lambda: decode_stream(stream))
    total = seq.num_dofs
    print(f"hybrid stream, {len(seq.groups)} groups: full decode {full * 1e3:.1f} ms")
    print("group            DOFs  decode ms  share ms  over share ms")
    for g in seq.groups:
        alone = best_of(3, lambda: decode_from(stream, 0, groups=[g.name]))
        share = full * len(g.dofs) / total
        print(f"{g.name:<16} {len(g.dofs):>4}  {alone * 1e3:>9.1f}  {share * 1e3:>8.1f}  {(alone - share) * 1e3:>13.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
