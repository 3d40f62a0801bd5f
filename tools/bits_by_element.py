#!/usr/bin/env python3
"""Where a stream's bits go: the bits of each syntax element, summed over the stream.

    python tools/bits_by_element.py CLIP.bvh [--qp 62] [--rap-interval 0 2] [--top 12]

Encodes the clip with the default encoder at each random access interval
given (seconds; 0 is none), decodes it with a trace (E.4) and charges each
element the bits between its trace offset and the next one's in the same
unit. For arithmetic-coded elements the offset is the range decoder's byte
position, so single elements are coarse but sums over a stream are close.
Loop indices are dropped from the names (``coeff_level[3][1]`` counts as
``coeff_level``). Informative: a look at the header and random-access costs
behind Annex G, not a CTC figure.
"""

from __future__ import annotations

import argparse
import collections
import re
import sys


def element_bits(stream: bytes, library) -> collections.Counter:
    from mbmc.decoder.decoder import decode_stream
    trace = []
    decode_stream(stream, library=library, trace=trace)
    bits = collections.Counter()
    for prev, entry in zip(trace, trace[1:]):
        if (entry.unit_index, entry.unit) == (prev.unit_index, prev.unit):
            name = re.sub(r"\[\d+\]", "", entry.name).replace("segment.", "")
            bits[(entry.unit, name)] += entry.bit_offset - prev.bit_offset
    return bits


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("clip", help="a BVH clip (it is encoded here)")
    parser.add_argument("--qp", type=int, default=62)
    parser.add_argument("--rap-interval", type=float, nargs="+", default=[0.0, 2.0])
    parser.add_argument("--top", type=int, default=12, help="elements to print per stream")
    args = parser.parse_args(argv)
    from mbmc.encoder.encode import encode
    from mbmc.encoder.params import EncoderParams
    from mbmc.errors import MbmcError
    from mbmc.io.bvh import read_bvh
    try:
        motion = read_bvh(args.clip)
    except (MbmcError, OSError) as exc:   # a stream, a missing file: one line, not a traceback
        print(f"bits_by_element: {exc}", file=sys.stderr)
        return 2
    for interval in args.rap_interval:
        result = encode(motion, EncoderParams(frame_rate=30.0, qp=args.qp, rap_interval=interval))
        total = 8 * len(result.stream)
        print(f"{args.clip}: qp {args.qp}, random access every {interval:g} s: {total} bits, "
              f"{total / motion.duration:.0f} bit/s")
        for (unit, name), bits in element_bits(result.stream, result.library).most_common(args.top):
            print(f"  {unit:16s} {name:32s} {bits:8d}  {100 * bits / total:5.1f}%")
    return 0


if __name__ == "__main__":
    sys.exit(main())
