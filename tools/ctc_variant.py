#!/usr/bin/env python3
"""BD-rate of one encoder variant against the anchor points of an earlier CTC run: a quick
check of a coding idea before a full `tools/ctc.py` run (Annex G).

    python tools/ctc_variant.py '{"rdoq": 0}' [--layout] [--offset-scale S] [--anchor FILE] [--jobs N]

The variant is a JSON object of EncoderParams overrides on the transform configuration
(every clip of the anchor file, the CTC's qp list); --layout names each clip's family layout
by hash (transform_layout); --offset-scale sets encoder.dof_weights.OFFSET_SCALE. The anchor
points are read from --anchor (default build/ctc/full.json, written by tools/ctc.py), so the
anchor is not run again; prints the per-clip BD-rate (joint RMS) and the mean.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def _clip_points(job):
    """(clip name, its points) of the variant, measured as tools/ctc.py measures (mbmc.ctc.measure)."""
    name, variant, layout, scale = job
    if scale is not None:
        import mbmc.encoder.dof_weights as weights
        weights.OFFSET_SCALE = scale
    from mbmc.ctc.ablation import transform_variant
    from mbmc.ctc.clips import clip_paths, load_clip
    from mbmc.ctc.configs import TRANSFORM_QP, Config
    from mbmc.ctc.measure import measure_point
    clip = load_clip(clip_paths([name])[0])
    config = Config("variant", TRANSFORM_QP, transform_variant(variant, layout=layout), knob_name="qp")
    return name, [measure_point(clip, config, qp) for qp in TRANSFORM_QP]


def _encoder_offset_scale() -> float:
    from mbmc.encoder.dof_weights import OFFSET_SCALE
    return OFFSET_SCALE


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("variant", help="JSON object of EncoderParams overrides, e.g. '{\"rdoq\": 0}'")
    p.add_argument("--layout", action="store_true", help="name the family layout by hash (transform_layout)")
    p.add_argument("--offset-scale", type=float, help="encoder.dof_weights.OFFSET_SCALE (default: the encoder's)")
    p.add_argument("--anchor", default=str(REPO / "build" / "ctc" / "full.json"), help="a tools/ctc.py JSON")
    p.add_argument("--jobs", type=int, default=2)
    args = p.parse_args(argv)
    anchor_file = Path(args.anchor)
    if not anchor_file.is_file():
        print(f"ctc_variant: no anchor results at {anchor_file}; run tools/ctc.py first", file=sys.stderr)
        return 2
    anchor = json.loads(anchor_file.read_text())["clips"]
    variant = json.loads(args.variant)
    from mbmc.ctc.bdrate import bd_rate
    names = sorted(anchor, key=lambda n: -anchor[n]["frames"])
    started = time.perf_counter()
    import multiprocessing
    with multiprocessing.get_context("spawn").Pool(args.jobs) as pool:
        results = dict(pool.map(_clip_points, [(n, variant, args.layout, args.offset_scale) for n in names]))
    values = []
    for name in anchor:
        value = bd_rate(anchor[name]["configs"]["dct16"]["points"], results[name], "joint").percent
        values.append(value)
        print(f"{name:34s} {value:+6.1f}%")
    print(f"mean {sum(values) / len(values):+.2f}%, worst {max(values):+.1f}% "
          f"(variant {variant}, layout {args.layout}, offset scale {args.offset_scale or _encoder_offset_scale()}; "
          f"{time.perf_counter() - started:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
