"""Coding delay of streaming decode, per mode, in frames.

The stream is fed to :class:`mbmc.decoder.decoder.StreamDecoder` one unit
at a time. After each unit we know how many frames of input have been
coded so far (for every group, ``first_frame`` + the lags of its units fed
so far; the stream has coded frame n once every group has) and which frames
have come out. A frame's delay is the number of frames coded beyond it by
the time it comes out::

    delay(n) = coded_until(when n is output) - 1 - n

so 0 means it came out as soon as the unit that codes it arrived. Posture
mode needs the key after next (a key's slope uses its successor, 8.4.1), so
about one segment beyond the unit is expected; gesture and hybrid modes
reconstruct each segment as it is parsed.

Usage: python tools/streaming_delay.py [--motion walk] [--seconds 4] [--unit-frames 10] [--json]
Prints a table: per mode and stream kind (live with --unit-frames, file),
the max and mean delay in frames, and the longest segment (lag) coded.
Writes nothing.
"""

from __future__ import annotations

import argparse
import json
import sys

from mbmc.decoder.decoder import StreamDecoder
from mbmc.encoder.encode import encode
from mbmc.encoder.params import EncoderParams
from mbmc.motion.builtin import builtin_motion
from mbmc.syntax.structures import UNIT_SEGMENT_DATA
from mbmc.syntax.units import split_units

MODES = {
    "posture": {"mode": "posture"},
    "gesture": {"mode": "gesture"},
    "hybrid": {"mode": "hybrid"},
    "mixed": {"mode": "posture", "group_modes": {"torso": "gesture", "left_arm": "hybrid"}},
}


def measure(stream: bytes, library=None) -> dict:
    """Per-frame delays of ``stream`` fed unit by unit."""
    decoder = StreamDecoder(library=library)
    units = split_units(stream)
    delays: list[int] = []
    max_lag = 0
    for i, unit in enumerate(units):
        end = unit.payload_offset + len(unit.payload) + 4
        out = decoder.feed(stream[unit.offset if i else 0:end])
        if unit.unit_type == UNIT_SEGMENT_DATA:
            max_lag = max(max_lag, _longest_lag(decoder))
        coded_until = min((g.next_frame for g in decoder.groups), default=0)
        first = len(delays)
        delays.extend(coded_until - 1 - n for n in range(first, first + len(out)))
    decoder.finish()
    return {"frames": len(delays), "max_delay": max(delays, default=0),
            "mean_delay": sum(delays) / max(len(delays), 1), "longest_lag": max_lag,
            "units": sum(u.unit_type == UNIT_SEGMENT_DATA for u in units)}


def _longest_lag(decoder: StreamDecoder) -> int:
    # The keys a posture group holds show its last lag; other modes keep no keys.
    longest = 0
    for g in decoder.groups:
        if len(g.keys) >= 2:
            longest = max(longest, g.keys[-1][0] - g.keys[-2][0])
    return longest


def run(motion_name: str, seconds: float, unit_frames: int, lag_bits: int) -> list[dict]:
    motion = builtin_motion(motion_name, seconds=seconds)
    rows = []
    for mode, kwargs in MODES.items():
        for kind, extra in (("live", {"live": True, "unit_frames": unit_frames}), ("file", {})):
            result = encode(motion, EncoderParams(lag_bits=lag_bits, **kwargs, **extra))
            row = measure(result.stream, result.library)
            rows.append({"mode": mode, "stream": kind, **row})
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--motion", default="walk")
    parser.add_argument("--seconds", type=float, default=4.0)
    parser.add_argument("--unit-frames", type=int, default=10)
    parser.add_argument("--lag-bits", type=int, default=6)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    rows = run(args.motion, args.seconds, args.unit_frames, args.lag_bits)
    if args.json:
        print(json.dumps(rows, indent=2))
        return 0
    print(f"{args.motion}, {args.seconds:g} s at 30 Hz, live units of {args.unit_frames} frames, "
          f"lag_bits {args.lag_bits}; delay in frames")
    print(f"{'mode':<9}{'stream':<7}{'frames':>7}{'units':>7}{'max':>6}{'mean':>8}")
    for r in rows:
        print(f"{r['mode']:<9}{r['stream']:<7}{r['frames']:>7}{r['units']:>7}{r['max_delay']:>6}"
              f"{r['mean_delay']:>8.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
