"""Bjontegaard delta rate (BD-rate) of a configuration against the anchor.

The computation is the ``bjontegaard`` package (FAU-LMS, pinned in
pyproject.toml) with piecewise cubic Hermite interpolation ('pchip'), the
method of the JCT-VC and JVET common test conditions: log10 rate as a
function of quality for each curve, integrated over the quality range both
curves cover, the mean difference turned into a percentage. Negative means
the configuration needs less rate than the anchor at equal quality.

Quality axes (higher is better, as the BD machinery assumes):

* ``joint``: joint RMS error e in cm, taken as q = -20 log10(e / 1 cm) (a
  "dB below 1 cm"; any affine map of log e gives the same BD-rate);
* ``vpsnr``: DOF-space VPSNR in dB;
* ``position_vpsnr``: position VPSNR in dB.

Curves. A curve's points are sorted by rate, and a point that is not better
in quality than every cheaper point is dropped (it is dominated: a better
operating point exists at lower rate; interpolation needs a monotone curve).
Non-finite qualities (exact reconstructions) are dropped too. A BD-rate is
'n/a', with the reason, when a curve keeps fewer than 2 points or the two
quality ranges do not overlap. The overlap is the common quality range as a
fraction of the narrower curve's range (1 when one curve lies within the
other); a result on an overlap under 75% is kept but flagged, since it
describes only that part of the narrower curve.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

AXES = {
    "joint": ("joint_rms_cm", "joint RMS (cm)"),
    "vpsnr": ("vpsnr_db", "VPSNR (dB)"),
    "position_vpsnr": ("position_vpsnr_db", "position VPSNR (dB)"),
}
LOW_OVERLAP = 0.75
METHOD = "pchip"


@dataclass
class BdResult:
    percent: float | None             # None: n/a
    reason: str = ""                  # why n/a, or a flag (low overlap)
    overlap: float = 0.0              # common quality range / the narrower curve's range
    dropped: int = 0                  # points dropped as dominated or non-finite

    def as_dict(self) -> dict:
        return {"bd_rate_percent": self.percent, "reason": self.reason, "overlap": self.overlap,
                "dropped_points": self.dropped}


def quality(axis: str, value: float | None) -> float:
    """The higher-is-better quality of a metric value on ``axis``."""
    if value is None:
        return math.nan
    if axis == "joint":
        return math.inf if value <= 0 else -20.0 * math.log10(value)
    return float(value)


def curve(points: list[dict], axis: str) -> tuple[list[float], list[float], int]:
    """(rates, qualities) of the monotone curve through ``points``, and how many were dropped."""
    key = AXES[axis][0]
    usable = sorted((p["bps"], quality(axis, p.get(key))) for p in points if "error" not in p)
    rates, qualities = [], []
    for rate, q in usable:
        if rate > 0 and math.isfinite(q) and (not qualities or q > qualities[-1]):
            rates.append(rate)
            qualities.append(q)
    return rates, qualities, len(points) - len(rates)


def bd_rate(anchor_points: list[dict], test_points: list[dict], axis: str) -> BdResult:
    ra, qa, da = curve(anchor_points, axis)
    rt, qt, dt = curve(test_points, axis)
    dropped = da + dt
    for who, q in (("anchor", qa), ("test", qt)):
        if len(q) < 2:
            return BdResult(None, f"{who} has {len(q)} usable point(s) on this axis", 0.0, dropped)
    low, high = max(qa[0], qt[0]), min(qa[-1], qt[-1])
    span = min(qa[-1] - qa[0], qt[-1] - qt[0])
    if high <= low:
        return BdResult(None, f"quality ranges do not overlap (anchor {qa[0]:.2f}..{qa[-1]:.2f}, "
                              f"test {qt[0]:.2f}..{qt[-1]:.2f} on the {axis} axis)", 0.0, dropped)
    overlap = (high - low) / span
    import bjontegaard
    with warnings.catch_warnings():  # the overlap is reported here instead
        warnings.simplefilter("ignore")
        percent = float(bjontegaard.bd_rate(ra, qa, rt, qt, method=METHOD, require_matching_points=False,
                                            min_overlap=0))
    reason = f"overlap only {100 * overlap:.0f}%" if overlap < LOW_OVERLAP else ""
    return BdResult(percent, reason, overlap, dropped)


def mean_percent(results: list[BdResult]) -> tuple[float | None, int]:
    """Arithmetic mean of the BD-rates that exist (as the JVET sheets average
    sequences of a class), and how many there were."""
    values = [r.percent for r in results if r.percent is not None]
    return (sum(values) / len(values) if values else None), len(values)


def summarise(clips: dict[str, dict], anchor: str) -> dict:
    """BD-rate of every configuration against ``anchor``: per clip and axis, the
    mean per motion type and the mean over all clips (JSON-ready)."""
    configs = sorted({c for r in clips.values() for c in r["configs"]} - {anchor})
    out = {}
    for config in configs:
        per_clip, by_type, overall = {}, {}, {}
        for axis in AXES:
            results = {}
            for name, r in clips.items():
                if config in r["configs"] and anchor in r["configs"]:
                    results[name] = bd_rate(r["configs"][anchor]["points"], r["configs"][config]["points"], axis)
                    per_clip.setdefault(name, {})[axis] = results[name].as_dict()
            kinds = sorted({clips[n]["type"] for n in results})
            for kind in kinds:
                members = [results[n] for n in results if clips[n]["type"] == kind]
                mean, count = mean_percent(members)
                by_type.setdefault(kind, {})[axis] = {"mean_percent": mean, "clips": count, "of": len(members)}
            mean, count = mean_percent(list(results.values()))
            overall[axis] = {"mean_percent": mean, "clips": count, "of": len(results)}
        out[config] = {"per_clip": per_clip, "by_type": by_type, "mean": overall}
    return out


GOAL_RATES = (300.0, 15000.0)   # bit/s: the range issue 12 asks to be never worse than the anchor in


def worse_than_anchor(anchor_points: list[dict], test_points: list[dict], axis: str = "joint",
                      rates: tuple[float, float] = GOAL_RATES, samples: int = 400) -> dict:
    """Where, within ``rates`` and the range both curves cover, the test curve's quality is
    below the anchor's (both interpolated linearly in log rate on their monotone curves).

    Returns {"covered": (lo, hi) or None, "worse": [(lo, hi), ...], "worst_db": float}: the
    rate range compared, the sub-ranges where the test is worse, and the largest deficit
    (quality units of the axis: dB, or for joint RMS -20 log10 of the error ratio)."""
    ra, qa, _ = curve(anchor_points, axis)
    rt, qt, _ = curve(test_points, axis)
    if len(ra) < 2 or len(rt) < 2:
        return {"covered": None, "worse": [], "worst_db": 0.0}
    lo, hi = max(rates[0], ra[0], rt[0]), min(rates[1], ra[-1], rt[-1])
    if hi <= lo:
        return {"covered": None, "worse": [], "worst_db": 0.0}
    import numpy as np
    grid = np.logspace(math.log10(lo), math.log10(hi), samples)
    gap = np.interp(np.log10(grid), np.log10(ra), qa) - np.interp(np.log10(grid), np.log10(rt), qt)
    worse, start = [], None
    for rate, bad in zip(grid, gap > 1e-9):
        if bad and start is None:
            start = rate
        if not bad and start is not None:
            worse.append((float(start), float(rate)))
            start = None
    if start is not None:
        worse.append((float(start), float(grid[-1])))
    return {"covered": (float(lo), float(hi)), "worse": worse, "worst_db": float(max(0.0, gap.max()))}
