#!/usr/bin/env python3
"""What the layout's dictionary (8.8.5) costs in time: the encoder and the reference decoder
with the family layouts that name a dictionary, against the same layouts without one, in
the same run, as CPU-time ratios (time.process_time, interleaved, best of --repeat).

    python tools/bench_dictionary.py [--clip NAME] [--qp 42] [--repeat 3]
    python tools/bench_dictionary.py --builtin      (no corpus: built-in motions)

The default clip is the CTC's one-minute Bandai dance with its family layouts (Annex G.3:
trained on the corpus and the other test clips, never the clip). ``--builtin`` codes the
built-in walk with a layout and a dictionary of the built-in walk and dance (a smoke run:
the figures mean little). The decoder is timed after the encoder has decoded the stream
once, so its dictionary is parsed (the reference decoder keeps the last ones it parsed);
the first parse is timed apart.
"""

from __future__ import annotations

import argparse
import sys
import time


def _layouts(args):
    """(clip motion, duration s, layouts with a dictionary, without)."""
    if args.builtin:
        from mbmc.encoder.dictionary import dictionary_entries, dictionary_payload
        from mbmc.encoder.layout_file import family_layouts, layout_payload_ref
        from mbmc.encoder.prepare import prepare
        from mbmc.motion.builtin import builtin_motion
        clips = [prepare(builtin_motion(m, seconds=6.0)) for m in ("walk", "dance")]
        values = dictionary_entries(clips, length=40)
        payload = dictionary_payload(values)
        with_d = layout_payload_ref(family_layouts(clips, dictionary=payload)[0], payload, values)
        without = layout_payload_ref(family_layouts(clips)[0])
        motion = builtin_motion("walk", seconds=3.0)
        return motion, motion.duration, with_d, without
    from mbmc.ctc.clips import clip_paths, load_clip
    from mbmc.ctc.configs import family_layouts
    paths = clip_paths([args.clip])
    if not paths:
        raise SystemExit(f"bench_dictionary: no clip {args.clip}")
    clip = load_clip(paths[0])
    return clip.motion, clip.duration, family_layouts(clip), family_layouts(clip, dictionary=False)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--clip", default="bandai_dance_short_normal", help="CTC clip (default the Bandai dance)")
    p.add_argument("--builtin", action="store_true", help="built-in motions instead of a CTC clip")
    p.add_argument("--qp", type=int, default=42, help="transform qp (default 42)")
    p.add_argument("--repeat", type=int, default=3, help="runs of each, the best kept (default 3)")
    args = p.parse_args(argv)
    from mbmc.ctc.stamp import machine
    from mbmc.decoder.decoder import PARSED_DICTIONARIES, decode_stream
    from mbmc.encoder.encode import encode
    from mbmc.encoder.params import EncoderParams
    motion, duration, with_d, without = _layouts(args)
    times = {"with": ([], []), "without": ([], [])}
    first_parse = None
    for _ in range(max(1, args.repeat)):
        for name, layouts in (("without", without), ("with", with_d)):
            if name == "with" and first_parse is None:
                PARSED_DICTIONARIES.clear()
            start = time.process_time()
            result = encode(motion, EncoderParams(mode="transform", qp=args.qp, layout=layouts))
            times[name][0].append(time.process_time() - start)
            if name == "with" and first_parse is None:
                PARSED_DICTIONARIES.clear()
                start = time.process_time()
                decode_stream(result.stream, library=result.library)
                first_parse = time.process_time() - start
            start = time.process_time()
            decode_stream(result.stream, library=result.library)
            times[name][1].append(time.process_time() - start)
    (enc_w, dec_w), (enc_o, dec_o) = ([min(x) for x in times["with"]], [min(x) for x in times["without"]])
    print(f"{machine()}; clip {'builtin walk' if args.builtin else args.clip} ({duration:.1f} s) at qp {args.qp}, "
          f"best of {args.repeat}, CPU seconds")
    print(f"encode: {enc_w:.2f} with the dictionary, {enc_o:.2f} without: {enc_w / enc_o:.2f}x")
    print(f"decode: {dec_w:.2f} with (parsed), {dec_o:.2f} without: {dec_w / dec_o:.2f}x; "
          f"the first decode with the dictionary, parse included: {first_parse:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
