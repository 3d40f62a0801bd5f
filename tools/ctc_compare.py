#!/usr/bin/env python3
"""BD-rate of a coding change: each configuration's points in one CTC run against the same
configuration's points in another, clip by clip (Annex G.6's method).

    python tools/ctc_compare.py BEFORE.json AFTER.json [--configs NAME ...] [--axis joint]

BEFORE.json and AFTER.json are ``tools/ctc.py --json`` results, typically of the commit
before a change and of the change (run the CTC in a worktree at each). Negative: the
change needs less rate at equal quality. Prints per clip, the mean over the clips both
runs hold, and each run's mean BD-rate against the anchor.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "reference"))


def compare(before: dict, after: dict, config: str, axis: str) -> list[tuple[str, float | None, str]]:
    from mbmc.ctc.bdrate import bd_rate
    rows = []
    for clip, entry in after["clips"].items():
        old = before["clips"].get(clip, {}).get("configs", {}).get(config)
        new = entry["configs"].get(config)
        if old is None or new is None:
            continue
        result = bd_rate(old["points"], new["points"], axis)
        rows.append((clip, result.percent, result.reason))
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("before", type=Path)
    ap.add_argument("after", type=Path)
    ap.add_argument("--configs", nargs="+", help="configurations (default: every one both runs hold, not the anchor)")
    ap.add_argument("--axis", default="joint", choices=["joint", "vpsnr", "position_vpsnr"])
    args = ap.parse_args(argv)
    try:
        before, after = (json.loads(p.read_text()) for p in (args.before, args.after))
    except (OSError, ValueError) as exc:
        print(f"ctc_compare: cannot read the results: {exc}", file=sys.stderr)
        return 2
    from mbmc.ctc.configs import ANCHOR
    configs = args.configs or [c for c in after["bd_rate"] if c in before.get("bd_rate", {}) and c != ANCHOR]
    for config in configs:
        rows = compare(before, after, config, args.axis)
        for clip, percent, reason in rows:
            print(f"{config:18} {clip:34} " + (f"{percent:+7.2f}%" if percent is not None else f"n/a ({reason})"))
        values = [p for _, p, _ in rows if p is not None]
        means = [run["bd_rate"].get(config, {}).get("mean", {}).get(args.axis, {}).get("mean_percent")
                 for run in (before, after)]
        print(f"{config}: mean {statistics.mean(values):+.2f}% over {len(values)} clips; against the anchor "
              + " -> ".join("n/a" if m is None else f"{m:+.2f}%" for m in means) if values else
              f"{config}: no clip in both runs")
    return 0


if __name__ == "__main__":
    sys.exit(main())
