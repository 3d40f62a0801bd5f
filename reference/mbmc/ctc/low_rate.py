"""Joint error at fixed rates (Annex G.9): each configuration's joint RMS at 250, 500 and
1000 bit/s, the anchor's beside it.

A configuration's points are reduced to their monotone curve (:func:`.bdrate.curve`:
rate up, joint RMS down) and read at a rate R by linear interpolation of
log(joint RMS) in log(rate) between the two points around R. Outside the curve
there is no value (n/a): nothing is extrapolated. The anchor runs at a dense
ladder of quantiser steps (``ANCHOR_LADDER``, half-octaves from 1024 down to
1/16 degree) so that its interpolation spans the low rates the CTC's six points
do not reach. The transform configurations run at a ladder of the same density
(``TRANSFORM_LADDER``: every 4 qp is half an octave of step, from qp 94 down to
14, which holds 250 - 1000 bit/s on every CTC clip), so that neither curve is read
between points further apart than the other's.
"""

from __future__ import annotations

import math
import sys
from dataclasses import replace
from pathlib import Path

from .bdrate import curve
from .clips import load_clip
from .configs import ANCHOR, REGISTRY, TRANSFORM_QP, select
from .measure import measure_clip
from .run import run_paths

RATES = (250.0, 500.0, 1000.0)
ANCHOR_LADDER = tuple(2.0 ** (k / 2) for k in range(20, -9, -1))   # 1024 .. 1/16, coarse to fine
TRANSFORM_LADDER = tuple(range(94, 13, -4))                        # qp 94 .. 14: half-octave steps (8.8.1)


def error_at(points: list[dict], rate: float) -> float | None:
    """Joint RMS (cm) of the monotone curve through ``points`` at ``rate`` bit/s, or None
    outside it."""
    rates, qualities, _ = curve(points, "joint")
    for (r0, q0), (r1, q1) in zip(zip(rates, qualities), zip(rates[1:], qualities[1:])):
        if r0 <= rate <= r1:
            t = (math.log(rate) - math.log(r0)) / (math.log(r1) - math.log(r0))
            return 10.0 ** (-(q0 + t * (q1 - q0)) / 20.0)
    if rates and rate == rates[0]:
        return 10.0 ** (-qualities[0] / 20.0)
    return None


def configurations(names) -> list:
    """The anchor on its dense ladder, then the named configurations, those on the CTC's
    transform qps on TRANSFORM_LADDER instead."""
    dense = lambda c: replace(c, knobs=TRANSFORM_LADDER) if c.knobs == TRANSFORM_QP else c  # noqa: E731
    return [replace(REGISTRY[ANCHOR], knobs=ANCHOR_LADDER), *map(dense, select(names)[1:])]


def code_path(job: tuple) -> tuple[str, dict]:
    """Worker of run_paths: (clip path, configuration names, quick) -> (clip name, measured points)."""
    path, names, _ = job
    clip = load_clip(Path(path))
    log = lambda m: print(m, file=sys.stderr, flush=True)  # noqa: E731
    log(f"{clip.name} ({clip.duration:.1f} s coded)")
    return clip.name, measure_clip(clip, configurations(names), log=log)


def run(paths: list[Path], names, jobs: int = 1) -> dict:
    """Measured points per clip (the anchor on its ladder), in the order given."""
    return run_paths(paths, names, jobs=jobs, worker=code_path)


def table(clips: dict, names, rates=RATES) -> list[dict]:
    """One row per clip and rate: the joint RMS of the anchor and of every configuration."""
    rows = []
    for clip, result in clips.items():
        for rate in rates:
            row = {"clip": clip, "type": result["type"], "rate": rate}
            for name in [ANCHOR, *names]:
                row[name] = error_at(result["configs"][name]["points"], rate)
            rows.append(row)
    return rows
