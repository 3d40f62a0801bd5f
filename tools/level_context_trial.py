#!/usr/bin/env python3
"""Trial of contexts that are not in the bitstream, coded for real: the levels and counts of
a transform stream under the contexts of 9.9.1 and with one more condition each.

    .venv/bin/python tools/level_context_trial.py [--qp 72 52 32] [CLIP_NAME ...]

Codes each CTC clip (default: the Bandai dance and walk, cmu_60_04_salsa and the cup1
hand) as the transform_layout configuration, then codes its coeff_level values, and
separately its coeff_count values, again with the project's range coder and uvlc/svlc
models, every context fresh (9.2) in every arm, so that each arm pays its own learning
cost: the 9.9.1 contexts; levels also conditioned on the previous DOF's level at the same
k in the block, or on whether it is nonzero, or on level k - 1 of the same DOF; counts
also conditioned on the previous DOF's count class in the block. Prints each arm's
change as a share of the whole stream. Every arm runs across the stream's random access
points as if there were none (they restart the 9.9.1 history; all arms alike).
tools/count_context_trial.py gives the
empirical-entropy bounds of such contexts, which pay no learning cost.
"""

from __future__ import annotations

import argparse
import sys

from mbmc.ctc.clips import clip_paths, load_clip
from mbmc.ctc.configs import family_layouts
from mbmc.ctc.tool import one_line_errors
from mbmc.decoder.transform import NO_PREVIOUS, CountClass, CountContext, LevelClass, MagnitudeClass
from mbmc.encoder.encode import encode
from mbmc.encoder.params import EncoderParams
from mbmc.entropy.binarization import SvlcModel, UvlcModel
from mbmc.entropy.binarization_encoder import encode_nonzero_svlc, encode_svlc, encode_uvlc
from mbmc.entropy.range_encoder import RangeEncoder

DEFAULT_CLIPS = ("bandai_dance_short_normal", "bandai_walk_normal", "cmu_60_04_salsa", "manipnet_cup1_right_hand")


def _neighbour_level(rows, j, k):
    return (3,) if j == 0 else ((min(abs(rows[j - 1][k]), 2) if k < len(rows[j - 1]) else 0),)


def _neighbour_nonzero(rows, j, k):
    return (2,) if j == 0 else (int(k < len(rows[j - 1]) and rows[j - 1][k] != 0),)


def _level_before(rows, j, k):
    return (3 if k == 0 else min(abs(rows[j][k - 1]), 2),)


LEVEL_ARMS = {"9.9.1": lambda rows, j, k: (), "+ previous DOF's level": _neighbour_level,
              "+ previous DOF's level nonzero": _neighbour_nonzero, "+ level k - 1": _level_before}
COUNT_ARMS = {"9.9.1": lambda counts, j: (),
              "+ previous DOF's count": lambda counts, j: (CountClass(counts[j - 1]) if j else 6,)}


def level_bits(segments, extra) -> int:
    enc, models = RangeEncoder(), {}
    prev = [NO_PREVIOUS] * len(segments[0].levels)
    for s in segments:
        rows = [list(r) for r in s.levels]
        for j, row in enumerate(rows):
            for k, q in enumerate(row):
                last = k == len(row) - 1
                context = (LevelClass(k), MagnitudeClass(prev[j], k), last)
                model = models.setdefault(context + extra(rows, j, k), SvlcModel())
                (encode_nonzero_svlc if last else encode_svlc)(enc, model, int(q))
        prev = rows
    return 8 * len(enc.finish())


def count_bits(segments, extra) -> int:
    enc, models = RangeEncoder(), {}
    prev = [NO_PREVIOUS] * len(segments[0].levels)
    moved = [False] * len(prev)
    for s in segments:
        counts = [len(r) for r in s.levels]
        for j, c in enumerate(counts):
            encode_uvlc(enc, models.setdefault((CountContext(prev[j], moved[j]),) + extra(counts, j), UvlcModel()), c)
            moved[j] = moved[j] or c > 0
        prev = [list(r) for r in s.levels]
    return 8 * len(enc.finish())


@one_line_errors("level_context_trial")
def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("clips", nargs="*", default=list(DEFAULT_CLIPS), metavar="CLIP_NAME")
    ap.add_argument("--qp", type=int, nargs="+", default=[72, 52, 32])
    args = ap.parse_args(argv)
    for path in clip_paths(args.clips):
        clip = load_clip(path)
        for qp in args.qp:
            result = encode(clip.motion, EncoderParams(mode="transform", qp=qp, layout=family_layouts(clip)))
            segments, stream = result.coded[0].segments, 8 * len(result.stream)
            out = []
            for label, arms, fn in (("levels", LEVEL_ARMS, level_bits), ("counts", COUNT_ARMS, count_bits)):
                base = fn(segments, arms["9.9.1"])
                out += [f"{label} {base} bits"] + [f"{name} {100 * (fn(segments, f) - base) / stream:+.2f}%"
                                                   for name, f in arms.items() if name != "9.9.1"]
            print(f"{clip.name} qp {qp}: stream {stream} bits; " + "; ".join(out), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
