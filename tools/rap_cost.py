#!/usr/bin/env python3
"""Where the rate of random access goes (issue 17): per random access point after frame 0,
the extra segment bits against a stream with none, and the bits its initial levels would
take as se(v) codes (a stand-in for their arithmetic-coded cost; the rest is the context
restart and the block boundary).

    python tools/rap_cost.py [--clips NAME ...] [--qp N ...] [--interval SECONDS] [--family-layout]

Then a floor under the cost of points that depend on no earlier data: the bits the
initial levels of the points after frame 0 really take in the stream (from its trace:
the arithmetic decoder's position before and after each initial_level but the first), as a share of
the whole stream with frame 0 the only point. An interval whose floor is above a rate
budget cannot meet it with independent points, whatever their contexts cost.

Clips come from ../shared/mocap (or $MBMC_MOCAP_DIR); default: the Bandai dance and one
ManipNet hand, at qp 62 and 42, with a 2 s interval. ``--family-layout`` codes them as the
CTC's transform_layout (the family's layout from the corpus, Annex G.4).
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
    p.add_argument("--family-layout", action="store_true",
                   help="name the family's layout by hash, as the CTC's transform_layout (needs the corpus)")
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
        layout = _family_layout(path) if args.family_layout else None
        for qp in args.qp:
            params = EncoderParams(qp=qp, rap_interval=args.interval, layout=layout)
            with_raps = encode(motion, params)
            later = with_raps.coded[0].initial[1:]
            if not later:
                print(f"{name} qp {qp}: no random access point after frame 0")
                continue
            none = encode(motion, EncoderParams(qp=qp, rap_interval=0, layout=layout))
            extra = 8 * (with_raps.unit_bytes["segments"] - none.unit_bytes["segments"]) / len(later)
            levels = sum(int(se_bits(lv).sum()) for _, lv in later) / len(later)
            floor = _initial_level_bits(with_raps) - _initial_level_bits(none)
            print(f"{name} qp {qp}: {len(later)} random access points after frame 0, {extra:.0f} extra bits each; "
                  f"their initial levels as se(v): {levels:.0f} bits ({100 * levels / extra:.0f}% of the extra); "
                  f"as coded: {floor / len(later):.0f} bits each, together {100 * floor / (8 * len(none.stream)):.1f}% "
                  f"of the {8 * len(none.stream)}-bit stream without points")
    return 0


def _family_layout(path: Path):
    from mbmc.ctc.clips import load_clip
    from mbmc.ctc.configs import family_layouts
    return family_layouts(load_clip(path))


def _initial_level_bits(result) -> int:
    """The arithmetic-coded bits of the initial levels of the stream, from its trace (E.4): the
    decoder's position after each initial_level[j] less its position after initial_level[j - 1].
    The first DOF's level of each point is left out (its line follows the unit header's), so
    this is a floor."""
    from mbmc.decoder.decoder import decode_stream
    trace: list = []
    decode_stream(result.stream, library=result.library, trace=trace)
    return sum(entry.bit_offset - before.bit_offset for before, entry in zip(trace, trace[1:])
               if entry.name.startswith("initial_level") and before.name.startswith("initial_level"))


if __name__ == "__main__":
    sys.exit(main())
