#!/usr/bin/env python3
"""How close the arithmetic coder comes to the zeroth-order empirical
entropy of the symbols it codes, on real streams.

    python tools/entropy_report.py [CLIP.bvh ...] [--mode posture|gesture|hybrid]

For every segment_data unit, the symbols the decoder parses (from its
trace: lags, entry indices, fallback flags, hybrid coefficients) are
grouped by syntax element; the zeroth-order empirical entropy of each
element's symbols (N * H of their empirical distribution) is summed and
compared with the unit's arithmetic-coded payload size. Contexts restart
in every unit, so each unit is measured on its own and the figures summed.
"""

from __future__ import annotations

import argparse
import math
import os
import re
import sys
from collections import Counter, defaultdict
from pathlib import Path

from mbmc.decoder.decoder import decode_stream
from mbmc.encoder.encode import encode
from mbmc.encoder.params import EncoderParams
from mbmc.io.bvh import read_bvh
from mbmc.syntax.bits import BitReader
from mbmc.syntax import dsl
from mbmc.syntax.structures import SEGMENT_DATA_HEADER, UNIT_SEGMENT_DATA, level_limits
from mbmc.syntax.units import split_units

MOCAP = Path(os.environ.get("MBMC_MOCAP_DIR", Path(__file__).resolve().parents[2] / "shared" / "mocap"))
DEFAULT_CLIPS = ["bandai_dance_short_normal.bvh", "cmu_60_04_salsa.bvh", "manipnet_cup1_right_hand.bvh"]


def element_of(name: str) -> str:
    """``segment[12].coeff[3][1]`` -> ``coeff[k=1]``; ``segment[4].lag`` -> ``lag``."""
    name = re.sub(r"^segment\[\d+\]\.", "", name)
    match = re.match(r"coeff\[\d+\]\[(\d+)\]", name)
    if match:
        return f"coeff[k={match.group(1)}]"
    return re.sub(r"\[\d+\]", "", name)


def empirical_bits(symbols: list) -> float:
    counts = Counter(symbols)
    n = len(symbols)
    return -sum(c * math.log2(c / n) for c in counts.values())


def measure(stream: bytes, library, level: int) -> tuple[float, float, int]:
    """(coded payload bits, empirical entropy bits, symbols) over segment_data units."""
    trace = []
    decode_stream(stream, library=library, trace=trace)
    by_unit = defaultdict(lambda: defaultdict(list))
    for entry in trace:
        if entry.unit == "segment_data" and entry.name.startswith(("segment[", "initial")):
            by_unit[entry.unit_index][element_of(entry.name)].append(entry.value)
    coded = 0.0
    units = [u for u in split_units(stream)]
    for index, unit in enumerate(units):
        if unit.unit_type == UNIT_SEGMENT_DATA:
            reader = BitReader(unit.payload)
            dsl.parse(SEGMENT_DATA_HEADER, reader, limits=level_limits(level))
            coded += 8 * (len(unit.payload) - reader.pos // 8)
    entropy = sum(empirical_bits(s) for unit in by_unit.values() for s in unit.values())
    count = sum(len(s) for unit in by_unit.values() for s in unit.values())
    return coded, entropy, count


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("clips", nargs="*")
    ap.add_argument("--mode", action="append", choices=["posture", "gesture", "hybrid"])
    args = ap.parse_args()
    clips = [Path(c) for c in args.clips] or [MOCAP / c for c in DEFAULT_CLIPS]
    clips = [c for c in clips if c.exists()]
    if not clips:
        print("entropy_report: no clips found", file=sys.stderr)
        return 1
    print(f"{'clip':<34} {'mode':<8} {'symbols':>8} {'entropy bits':>13} {'coded bits':>11} {'excess':>8}")
    for clip in clips:
        motion = read_bvh(clip)
        for mode in args.mode or ["posture", "gesture", "hybrid"]:
            result = encode(motion, EncoderParams(mode=mode))
            coded, entropy, count = measure(result.stream, result.library, result.layout.level)
            excess = 100 * (coded / entropy - 1) if entropy else float("nan")
            print(f"{clip.name:<34} {mode:<8} {count:>8} {entropy:>13.0f} {coded:>11.0f} {excess:>7.1f}%")
    return 0


if __name__ == "__main__":
    sys.exit(main())
