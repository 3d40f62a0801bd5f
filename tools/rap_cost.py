#!/usr/bin/env python3
"""Where the rate of random access goes (issue 17): per random access point after frame 0,
the extra segment bits against a stream with none, and the bits its initial levels would
take as se(v) codes (a stand-in for their arithmetic-coded cost; the rest is the context
restart and the block boundary).

    python tools/rap_cost.py [--clips NAME ...] [--qp N ...] [--interval SECONDS]

Clips come from ../shared/mocap (or $MBMC_MOCAP_DIR); default: the Bandai dance and one
ManipNet hand, at qp 62 and 42, with a 2 s interval.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

MOCAP = Path(os.environ.get("MBMC_MOCAP_DIR", Path(__file__).resolve().parents[2] / "shared" / "mocap"))


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--clips", nargs="+", default=["bandai_dance_short_normal", "manipnet_cup1_right_hand"])
    p.add_argument("--qp", nargs="+", type=int, default=[62, 42])
    p.add_argument("--interval", type=float, default=2.0, help="seconds between random access points")
    args = p.parse_args(argv)
    from mbmc.encoder.code_lengths import se_bits
    from mbmc.encoder.encode import encode
    from mbmc.encoder.params import EncoderParams
    from mbmc.io.bvh import read_bvh
    for name in args.clips:
        path = MOCAP / f"{name}.bvh"
        if not path.is_file():
            print(f"rap_cost: no clip {path}; skipped", file=sys.stderr)
            continue
        motion = read_bvh(path)
        for qp in args.qp:
            params = EncoderParams(qp=qp, rap_interval=args.interval)
            with_raps = encode(motion, params)
            later = with_raps.coded[0].initial[1:]
            if not later:
                print(f"{name} qp {qp}: no random access point after frame 0")
                continue
            none = encode(motion, EncoderParams(qp=qp, rap_interval=0))
            extra = 8 * (with_raps.unit_bytes["segments"] - none.unit_bytes["segments"]) / len(later)
            levels = sum(int(se_bits(lv).sum()) for _, lv in later) / len(later)
            print(f"{name} qp {qp}: {len(later)} random access points after frame 0, {extra:.0f} extra bits each; "
                  f"their initial levels as se(v): {levels:.0f} bits ({100 * levels / extra:.0f}% of the extra)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
