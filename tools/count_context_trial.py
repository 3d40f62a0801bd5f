"""Trial of a context that is not in the bitstream: coeff_count conditioned on the DOF
before it in the same block, besides the DOF's own previous count (9.9.1).

    .venv/bin/python tools/count_context_trial.py [--qp 52] [CLIP_NAME ...]

Codes each CTC clip (default: the Bandai dance, wave and the cup1 hand) as the
transform_layout configuration at ``--qp`` and sums, over every coeff_count the
stream codes, the empirical conditional entropy of the counts given (a) the
context of 9.9.1 (the count class of the DOF's previous segment), (b) that and
the class of the previous DOF's count in the same block, (c) that and the class
of the count of the previous DOF of the same joint (DOFs in threes). Empirical
entropies: no learning cost, which more contexts pay in a real coder, so the
saving is an upper bound. Prints bits beside the whole stream's.
"""

from __future__ import annotations

import argparse
import collections
import math
import sys

from mbmc.ctc.clips import clip_paths, load_clip
from mbmc.ctc.configs import family_layouts
from mbmc.decoder.transform import CountClass
from mbmc.encoder.encode import encode
from mbmc.encoder.params import EncoderParams
from mbmc.ctc.tool import one_line_errors

DEFAULT_CLIPS = ("bandai_dance_short_normal", "bandai_wave_right_hand_normal", "manipnet_cup1_right_hand")
NO_PREVIOUS = 5   # the class of 9.9.1 for a DOF with no previous segment
NO_NEIGHBOUR = 6


def entropy_bits(pairs) -> float:
    """Sum over the symbols of -log2 of their empirical probability within their context."""
    by = collections.defaultdict(collections.Counter)
    for context, symbol in pairs:
        by[context][symbol] += 1
    return sum(-n * math.log2(n / sum(c.values())) for c in by.values() for n in c.values())


def count_contexts(segments) -> dict[str, list]:
    """(context, count) of every coeff_count under the three context choices."""
    dofs = len(segments[0].levels)
    previous = [None] * dofs
    out = {"own": [], "own + previous DOF": [], "own + same joint's previous DOF": []}
    for s in segments:
        counts = [len(row) for row in s.levels]
        for j in range(dofs):
            own = NO_PREVIOUS if previous[j] is None else CountClass(previous[j])
            before = CountClass(counts[j - 1]) if j > 0 else NO_NEIGHBOUR
            joint = CountClass(counts[j - 1]) if j % 3 else NO_NEIGHBOUR
            out["own"].append((own, counts[j]))
            out["own + previous DOF"].append(((own, before), counts[j]))
            out["own + same joint's previous DOF"].append(((own, joint), counts[j]))
        previous = counts
    return out


@one_line_errors("count_context_trial")
def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("clips", nargs="*", default=list(DEFAULT_CLIPS), metavar="CLIP_NAME")
    ap.add_argument("--qp", type=int, default=52)
    args = ap.parse_args(argv)
    for path in clip_paths(args.clips):
        clip = load_clip(path)
        result = encode(clip.motion, EncoderParams(mode="transform", qp=args.qp, layout=family_layouts(clip)))
        stream_bits = 8 * len(result.stream)
        rows = {name: entropy_bits(pairs) for name, pairs in count_contexts(result.coded[0].segments).items()}
        base = rows["own"]
        print(f"{clip.name} qp {args.qp}: stream {stream_bits} bits; coeff_count " + "; ".join(
            f"{name} {bits:.0f} bits ({100 * (bits - base) / stream_bits:+.2f}% of the stream)"
            for name, bits in rows.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
