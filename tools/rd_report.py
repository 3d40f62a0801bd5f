"""Rate-distortion report on real motion capture: MBMC's modes against measured baselines.

    .venv/bin/python tools/rd_report.py [--quick] [--out DIR] [--clips NAME ...]
                                        [--max-seconds S] [--no-spec]

Over the clips in ``../shared/mocap`` (or ``$MBMC_MOCAP_DIR``; the script
says so and exits 0 when they are absent), coded at 30 Hz:

* every MBMC mode swept over its rate parameter (posture d, gesture e,
  hybrid quality), tables trained leave-one-out: on the other clips of the
  coded clip's skeleton family, never on the clip itself;
* baselines on the same clips and metrics: raw float32, BVH text, gzip/xz/zstd
  of the BVH text and of the quantised DOFs (plain and delta-coded), xz of
  delta-coded DOFs quantised to a sweep of coarser steps (a lossy
  general-purpose curve), and the MPEG-4-BAP-like DCT coder of
  :mod:`mbmc.baselines.waveform` swept over its quantiser;
* per point: bit rates, bits per frame, SNR, VPSNR, joint RMS / max error
  (cm) and, for MBMC, encode and decode speed as multiples of real time
  (``encode()`` and ``decode_stream()`` timed in this process).

Writes DIR/rd_results.json, DIR/rd_report.md and DIR/rd_*.png (default DIR
build/rd_report). A full run over every clip also rewrites the part of
spec/annex.f.performance.md between the GENERATED markers and
spec/figures/rd_*.png (``--no-spec`` keeps spec/ untouched).

``--quick`` codes one short clip per motion type (at most 10 s), one point
per mode and baseline, checks every number is in a sane range and exits 1
otherwise; it never touches spec/.

Rates. The headline figures and plots use the *payload* rate: the bits of
MBMC's segment_data units, without the one-time sequence header and table
units (a live connection sends those once), against the baselines' payload
(the waveform coder's range-coded data, the compressors' output). The
tables also give MBMC's rate without table units (header included) and
with everything.
"""

from __future__ import annotations

import argparse
import fnmatch
import json
import math
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from mbmc.baselines import (WaveformParams, compressed_sizes, encode_waveform, general_sizes, quantise,
                            quantised_bytes)
from mbmc.decoder.decoder import decode_stream
from mbmc.encoder.encode import encode
from mbmc.encoder.params import EncoderParams
from mbmc.encoder.prepare import prepare
from mbmc.encoder.training import train_tables
from mbmc.ctc.stamp import machine
from mbmc.errors import MbmcError
from mbmc.io.atomic import write_text_atomic
from mbmc.io.bvh import read_bvh
from mbmc.metrics import evaluate, json_safe
from mbmc.motion.motion import Motion

REPO = Path(__file__).resolve().parents[1]
FRAME_RATE = 30.0

# Motion types (mocap README); the hand-only ManipNet clips are the closest
# to the seed's finger-counting gesture sequence.
CLIP_TYPES = {
    "conversational": ["bandai_guide_feminine", "bandai_call_normal"],
    "wave": ["bandai_wave_right_hand_normal", "bandai_byebye_both_hands_happy"],
    "dance": ["bandai_dance_short_normal", "cmu_60_04_salsa", "cmu_indian_dance_07"],
    "hand gesture": ["manipnet_cup1_right_hand", "manipnet_teapot2_left_hand",
                     "manipnet_cube_med2_right_hand", "manipnet_cyl_med3_left_hand"],
    "locomotion": ["bandai_walk_normal", "bandai_run_normal", "cmu_131_01_start_walk_stop"],
    "other": ["bandai_punch_normal", "cmu_131_03_start_hop_stop", "cmu_martial_arts_04"],
}
# --quick: one short clip per type.
QUICK_CLIPS = ["bandai_call_normal", "bandai_wave_right_hand_normal", "cmu_60_04_salsa",
               "manipnet_cup1_right_hand", "bandai_run_normal", "bandai_punch_normal"]

# Skeleton families (tables only apply within one: same DOF layout and group
# map) by file-name prefix, the first match wins, and centimetres per file
# length unit for joint errors. The ManipNet hands split by side: the group
# map names the hand (left_hand / right_hand), so a left hand's tables do not
# fit a right hand; each side has two clips, so each is trained on the other.
FAMILIES = [("bandai", "bandai_"), ("cmu_131", "cmu_131_"), ("cmu_daz", "cmu_"),
            ("manipnet_left", "manipnet_*_left"), ("manipnet_right", "manipnet_*_right")]
LENGTH_UNIT_CM = {
    "bandai": (1.0, "cm (mocap README)"),
    "cmu_131": (5.64, "CMU units, 1 unit = 0.0564 m (mocap README)"),
    "cmu_daz": (1.0, "assumed cm: README says 'about cm'; the rest-pose figure is about 153 units tall"),
    "manipnet_left": (10.0, "assumed dm: README says '~dm'; the hand spans about 1.4 units"),
    "manipnet_right": (10.0, "as manipnet_left"),
}

# EncoderParams settings of every point. Hybrid's error at the seed's K = 3
# coefficients is mostly truncation, which quality does not touch, so its
# sweep also raises K.
SWEEPS = {"posture": [{"distance": d} for d in (5, 10, 20, 40)],
          "gesture": [{"threshold": e} for e in (1, 5, 20, 100)],
          "hybrid": [{"quality": q} for q in (20, 40, 60, 80)] +
                    [{"quality": 80, "coefficients": k} for k in (5, 8)]}
QUICK_SWEEPS = {"posture": [{"distance": 20}], "gesture": [{"threshold": 5}], "hybrid": [{"quality": 50}]}
ABBREVIATIONS = {"distance": "d", "threshold": "e", "quality": "Q", "coefficients": "K"}
MODES = tuple(SWEEPS)
WAVEFORM_Q = (0.5, 1, 2, 4, 8, 16, 32, 64, 128)  # degrees (and cm for translations)
XZ_STEPS = (0.1, 0.5, 1, 2, 4, 8, 16)            # degrees (and cm for translations)
QUICK_WAVEFORM_Q, QUICK_XZ_STEPS = (8,), (1,)
CODERS = (*MODES, "waveform", "xz")
SELF_TRAINED_DISTANCE = 20
TARGETS = [("vpsnr_db", 15.0, "VPSNR >= 15 dB"), ("vpsnr_db", 20.0, "VPSNR >= 20 dB"),
           ("joint_rms_cm", 2.0, "joint RMS <= 2 cm"), ("joint_rms_cm", 5.0, "joint RMS <= 5 cm")]
# VPSNR levels of the waveform / MBMC rate ratio: the targets, and lower
# levels that the model-based modes may reach when they miss the targets.
RATIO_VPSNR = (5.0, 10.0, 15.0, 20.0)
# The seed's operating points (chapter 8 and 9) and the published MPEG-4 ranges.
SEED_POINTS = {"dance": [("seed posture d = 20", 450.0), ("seed gesture e = 5", 220.0)],
               "hand gesture": [("seed: finger-counting entropy", 7.5)]}
MPEG4_RANGES = {"hand gesture": ("MPEG-4 BAP, sign language", 3300.0, 12000.0)}
MPEG4_BODY = ("MPEG-4 BAP, whole body", 10000.0, 40000.0)
SPEC_FILE = REPO / "spec" / "annex.f.performance.md"
BEGIN, END = "<!-- BEGIN GENERATED: rd_report -->", "<!-- END GENERATED: rd_report -->"


@dataclass
class Clip:
    name: str
    kind: str                 # motion type
    family: str
    prepared: object          # PreparedMotion at 30 Hz
    length_unit_cm: float
    source_seconds: float
    results: dict = field(default_factory=dict)

    @property
    def duration(self) -> float:
        return self.prepared.num_frames / float(self.prepared.frame_rate)


@dataclass
class Coded:
    """One coded clip's results, as a worker process returns them."""
    name: str
    results: dict

    @property
    def kind(self) -> str:
        return self.results["type"]

    @property
    def duration(self) -> float:
        return self.results["duration_s"]

    @property
    def frames(self) -> int:
        return self.results["frames"]


# -- clips -----------------------------------------------------------------------
def mocap_dir() -> Path:
    return Path(os.environ.get("MBMC_MOCAP_DIR", REPO.parent / "shared" / "mocap"))


def family_of(name: str) -> str:
    return next((f for f, pattern in FAMILIES if fnmatch.fnmatch(name, pattern + "*")), name)


def type_of(name: str) -> str:
    return next((t for t, names in CLIP_TYPES.items() if name in names), "other")


def load_clip(path: Path, max_seconds: float) -> Clip:
    motion = read_bvh(path)
    keep = min(motion.num_frames, max(2, int(round(max_seconds * motion.frame_rate))))
    cut = Motion(motion.skeleton, motion.frame_rate, motion.values[:keep], motion.length_unit, motion.name)
    family = family_of(path.stem)
    unit_cm = LENGTH_UNIT_CM.get(family, (1.0, ""))[0]
    return Clip(path.stem, type_of(path.stem), family, prepare(cut, frame_rate=FRAME_RATE),
                unit_cm, motion.duration)


# -- measuring ---------------------------------------------------------------------
def rates(bits: float, clip: Clip) -> dict:
    return {"payload_bps": bits / clip.duration, "bits_per_frame": bits / clip.prepared.num_frames}


def label_of(settings: dict) -> str:
    return " ".join(f"{ABBREVIATIONS.get(k, k)}={v:g}" for k, v in settings.items())


def code_point(clip: Clip, mode: str, settings: dict, tables) -> dict:
    """One MBMC point; a failure of the encoder or decoder is recorded, not raised."""
    head = {"coder": mode, "settings": settings, "label": label_of(settings)}
    try:
        return {**head, **_code_point(clip, mode, settings, tables)}
    except MbmcError as exc:
        return {**head, "error": f"{type(exc).__name__}: {exc}"}


def _code_point(clip: Clip, mode: str, settings: dict, tables) -> dict:
    params = EncoderParams(mode=mode, **settings)
    start = time.perf_counter()
    result = encode(clip.prepared.motion, params, tables=tables, prepared=clip.prepared)
    encode_s = time.perf_counter() - start
    start = time.perf_counter()
    decoded = decode_stream(result.stream, library=result.library)
    decode_s = time.perf_counter() - start
    if not np.array_equal(decoded.samples(), result.reconstruction):
        raise MbmcError("decoder output differs from the encoder's reconstruction")
    segments = 8 * result.unit_bytes.get("segments", 0)
    point = {**rates(segments, clip),
             "bps_without_tables": result.bits_per_second(with_tables=False),
             "bps_total": result.bits_per_second(), "unit_bytes": dict(result.unit_bytes),
             "encode_x_realtime": clip.duration / encode_s, "decode_x_realtime": clip.duration / decode_s}
    point.update(_metrics(evaluate(result, length_unit_cm=clip.length_unit_cm)))
    return point


def waveform_point(clip: Clip, q: float) -> dict:
    rotation = clip.prepared.motion.skeleton.dof_is_rotation
    params = WaveformParams(q, translation_q=q / clip.length_unit_cm)
    start = time.perf_counter()
    coded = encode_waveform(clip.prepared.motion.values, rotation, params)
    elapsed = time.perf_counter() - start
    point = {"coder": "waveform", "settings": {"q": q}, "label": f"q={q:g}", **rates(coded.bits, clip),
             "encode_x_realtime": clip.duration / elapsed}
    point.update(_metrics(evaluate(coded.reconstruction, clip.prepared, length_unit_cm=clip.length_unit_cm)))
    return point


def xz_point(clip: Clip, step: float) -> dict:
    """Delta-coded DOFs quantised to ``step`` degrees (translations ``step`` cm), xz."""
    rotation = clip.prepared.motion.skeleton.dof_is_rotation
    steps = np.where(rotation, step, step / clip.length_unit_cm)
    samples = quantise(clip.prepared.motion.values, steps)
    size = compressed_sizes(quantised_bytes(samples, delta=True))["xz"]
    point = {"coder": "xz", "settings": {"step": step}, "label": f"step={step:g}", **rates(8 * size, clip)}
    point.update(_metrics(evaluate(samples * steps, clip.prepared, length_unit_cm=clip.length_unit_cm)))
    return point


def _metrics(m: dict) -> dict:
    return {k: m[k] for k in ("snr_db", "vpsnr_db", "joint_rms_cm", "joint_max_cm")}


def run_clip(clip: Clip, family_clips: list[Clip], sweeps: dict, waveform_q, xz_steps, log) -> None:
    train = [c for c in family_clips if c.name != clip.name]
    points = []
    clip.results = {"type": clip.kind, "family": clip.family, "frames": clip.prepared.num_frames,
                    "duration_s": clip.duration, "source_duration_s": clip.source_seconds,
                    "dofs": len(clip.prepared.steps), "length_unit_cm": clip.length_unit_cm,
                    "train_clips": [c.name for c in train]}
    if train:
        params = EncoderParams(mode="gesture")
        modes = [params.mode_of(n) for n in clip.prepared.group_names]
        start = time.perf_counter()
        tables = train_tables([c.prepared for c in train], params, modes)  # posture + gesture tables
        clip.results["train_s"] = time.perf_counter() - start
        for mode, settings_list in sweeps.items():
            for settings in settings_list:
                p = code_point(clip, mode, settings, tables)
                points.append(p)
                log(f"  {clip.name} {mode} {p['label']}: " + (f"FAILED {p['error']}" if "error" in p else
                    f"{p['payload_bps']:.0f} bit/s, VPSNR {p['vpsnr_db']:.1f} dB"))
        # Diagnostic, not leave-one-out: tables trained on the coded clip itself
        # (what `mbmc encode` does without --tables), to show what table mismatch costs.
        self_point = code_point(clip, "posture", {"distance": SELF_TRAINED_DISTANCE}, None)
        points.append({**self_point, "coder": "posture_self"})
    else:
        clip.results["note"] = "no other clip of its skeleton family: model-based modes not run"
    points += [waveform_point(clip, q) for q in waveform_q]
    points += [xz_point(clip, s) for s in xz_steps]
    clip.results["points"] = points
    sizes = general_sizes(clip.prepared.motion, clip.prepared.samples)
    clip.results["general_bps"] = {k: (8 * v / clip.duration if v is not None else None) for k, v in sizes.items()}


# -- aggregation ---------------------------------------------------------------------
def code_clip(job: tuple) -> tuple[str, dict]:
    """Worker: load the clip's skeleton family, code the clip, return its results."""
    name, source, max_seconds, sweeps, waveform_q, xz_steps = job
    family = family_of(name)
    family_clips = [load_clip(p, max_seconds) for p in sorted(Path(source).glob("*.bvh"))
                    if family_of(p.stem) == family]
    clip = next(c for c in family_clips if c.name == name)
    log = (lambda msg: print(msg, file=sys.stderr, flush=True))
    log(f"{clip.name} ({clip.kind}, {clip.duration:.1f} s, {len(family_clips) - 1} training clip(s))")
    run_clip(clip, family_clips, sweeps, waveform_q, xz_steps, log)
    return name, clip.results


def aggregate(clips: list[Coded]) -> dict:
    """Per motion type, coder and parameter value: rates pooled over the type's clips
    (total bits / total time), VPSNR and SNR the mean of the clips' dB values, joint RMS
    pooled over frames, joint max the largest. Only values every clip of the type has."""
    out: dict = {}
    for kind in CLIP_TYPES:
        members = [c for c in clips if c.kind == kind]
        if not members:
            continue
        out[kind] = {}
        for coder in CODERS:
            groups: dict = {}
            for c in members:
                for p in c.results["points"]:
                    if p["coder"] == coder and "error" not in p:
                        groups.setdefault(p["label"], []).append((c, p))
            rows = [_pool(v, pairs) for v, pairs in sorted(groups.items()) if len(pairs) == len(members)]
            if rows:
                out[kind][coder] = rows
    return out


def _pool(value, pairs) -> dict:
    seconds = sum(c.duration for c, _ in pairs)
    frames = sum(c.frames for c, _ in pairs)
    row = {"label": value, "clips": len(pairs),
           "payload_bps": sum(p["payload_bps"] * c.duration for c, p in pairs) / seconds,
           "vpsnr_db": _mean_db([p["vpsnr_db"] for _, p in pairs]),
           "snr_db": _mean_db([p["snr_db"] for _, p in pairs]),
           "joint_rms_cm": math.sqrt(sum(p["joint_rms_cm"] ** 2 * c.frames
                                         for c, p in pairs) / frames),
           "joint_max_cm": max(p["joint_max_cm"] for _, p in pairs)}
    for key in ("encode_x_realtime", "decode_x_realtime"):
        if all(key in p for _, p in pairs):  # pooled: total duration over total time
            row[key] = seconds / sum(c.duration / p[key] for c, p in pairs)
    return row


def _mean_db(values) -> float:
    return float(np.mean(values)) if all(math.isfinite(v) for v in values) else math.inf


def reaches(row: dict, key: str, target: float) -> bool:
    return row[key] >= target if key == "vpsnr_db" else row[key] <= target


def lowest_rate(rows: list[dict], key: str, target: float) -> dict | None:
    ok = [r for r in rows if reaches(r, key, target)]
    return min(ok, key=lambda r: r["payload_bps"]) if ok else None


def rate_at(rows: list[dict], key: str, target: float) -> tuple[float, bool] | None:
    """The rate where the curve first reaches ``target`` (log-rate interpolated between
    the sweep points either side), and whether it is only an upper bound (the
    lowest-rate point already reaches it). None when no point reaches it."""
    ordered = sorted(rows, key=lambda r: r["payload_bps"])
    for i, row in enumerate(ordered):
        if reaches(row, key, target):
            if i == 0:
                return row["payload_bps"], True
            a, b = ordered[i - 1], row
            if not (math.isfinite(a[key]) and math.isfinite(b[key])) or a[key] == b[key]:
                return b["payload_bps"], False
            t = (target - a[key]) / (b[key] - a[key])
            la, lb = math.log(a["payload_bps"]), math.log(b["payload_bps"])
            return math.exp(la + t * (lb - la)), False
    return None


def headline(aggregated: dict) -> dict:
    out = {}
    for kind, coders in aggregated.items():
        out[kind] = {"lowest": {}, "ratio": {}}
        for coder, rows in coders.items():
            out[kind]["lowest"][coder] = {label: lowest_rate(rows, key, t) for key, t, label in TARGETS}
        for target in RATIO_VPSNR:
            key, label = "vpsnr_db", f"VPSNR {target:g} dB"
            wave = rate_at(coders.get("waveform", []), key, target)
            model = [(rate_at(coders[m], key, target), m) for m in MODES if m in coders]
            model = [(r, m) for r, m in model if r is not None]
            if wave and model:
                (rate, bound), mode = min(model, key=lambda x: x[0][0])
                out[kind]["ratio"][label] = {"mode": mode, "model_bps": rate, "model_upper_bound": bound,
                                             "waveform_bps": wave[0], "waveform_upper_bound": wave[1],
                                             "ratio": wave[0] / rate}
            else:
                out[kind]["ratio"][label] = None
    return out


# -- checks -------------------------------------------------------------------------
def sanity_problems(clips: list[Coded]) -> list[str]:
    """Numbers outside sane ranges: what --quick exists to catch."""
    problems = []
    for c in clips:
        for p in c.results["points"]:
            where = f"{c.name} {p['coder']} {p['label']}"
            if "error" in p:
                problems.append(f"{where}: {p['error']}")
                continue
            if not (0 < p["payload_bps"] < 1e7):
                problems.append(f"{where}: payload rate {p['payload_bps']}")
            if not (-30 < p["vpsnr_db"] < 200) and p["vpsnr_db"] != math.inf:
                problems.append(f"{where}: VPSNR {p['vpsnr_db']}")
            if not (0 <= p["joint_rms_cm"] <= p["joint_max_cm"] < 1e4):
                problems.append(f"{where}: joint error RMS {p['joint_rms_cm']} max {p['joint_max_cm']}")
            for key in ("encode_x_realtime", "decode_x_realtime"):
                if key in p and not (0 < p[key] < 1e6):
                    problems.append(f"{where}: {key} {p[key]}")
        if c.results.get("note") is None and not any(p["coder"] in MODES for p in c.results["points"]):
            problems.append(f"{c.name}: no MBMC point")
        for k, v in c.results["general_bps"].items():
            if v is not None and not v > 0:
                problems.append(f"{c.name}: baseline {k} rate {v}")
    return problems


# -- output -------------------------------------------------------------------------
def fmt_rate(bps: float | None) -> str:
    if bps is None:
        return "-"
    return f"{bps / 1000:.1f} k" if bps >= 10000 else f"{bps:.0f}"


def fmt_db(v) -> str:
    return "inf" if v == math.inf else f"{v:.1f}"




def report_markdown(clips, aggregated, heads, settings, problems, figure_prefix: str) -> str:
    lines = [
        "## Rate-distortion results (generated)",
        "",
        f"Generated by `{settings['command']}` on {settings['machine']} "
        f"in {settings['elapsed_s']:.0f} s with {settings['jobs']} worker process(es). Clips are coded at {FRAME_RATE:g} Hz"
        f"{', cut to the first %g s' % settings['max_seconds']}; tables are trained leave-one-out on the "
        "other clips of the coded clip's skeleton family, never on the clip itself.",
        "",
        "Rates in bit/s (k = 1000). *Payload* is what is sent per second once the sequence header and "
        "tables are in place: MBMC's segment_data units, the waveform coder's range-coded data, xz's output. "
        "Metrics are those of `mbmc.metrics` (SNR, VPSNR with a = (0.25, 0.5, 1, 2.25), joint "
        "position error over joints and End Sites, in cm). Per motion type, rates are pooled "
        "(total bits over total time), VPSNR is the mean of the clips' values and joint RMS is "
        "pooled over frames.",
        "",
        "Length units (for joint errors in cm): " + "; ".join(
            f"{f}: 1 unit = {v:g} cm ({note})" for f, (v, note) in LENGTH_UNIT_CM.items()) + ".",
        "",
        "### Headline: lowest payload rate reaching each target",
        "",
        "Per motion type and coder, the lowest swept point that reaches the target (its parameter in "
        "brackets: d, e, quality, waveform q, xz step). waveform = the MPEG-4-BAP-like DCT coder; "
        "xz = delta-coded quantised DOFs.",
        "",
        "| type | coder | " + " | ".join(label for _, _, label in TARGETS) + " |",
        "|---|---|" + "---|" * len(TARGETS),
    ]
    for kind, head in heads.items():
        for coder in CODERS:
            if coder not in head["lowest"]:
                continue
            cells = []
            for _, _, label in TARGETS:
                row = head["lowest"][coder][label]
                cells.append("-" if row is None else f"{fmt_rate(row['payload_bps'])} ({row['label']})")
            lines.append(f"| {kind} | {coder} | " + " | ".join(cells) + " |")
    lines += ["", "### Waveform baseline rate over best MBMC rate at equal VPSNR", "",
              "Rates where each curve first reaches the VPSNR (log-rate interpolated between sweep "
              "points; '<=' where the curve's lowest point already reaches it, so the true rate is lower).",
              "", "| type | target | best MBMC mode | MBMC bit/s | waveform bit/s | waveform / MBMC |",
              "|---|---|---|---|---|---|"]
    for kind, head in heads.items():
        for label, r in head["ratio"].items():
            if r is None:
                lines.append(f"| {kind} | {label} | - | - | - | not reached by both |")
                continue
            mb = ("<= " if r["model_upper_bound"] else "") + fmt_rate(r["model_bps"])
            wb = ("<= " if r["waveform_upper_bound"] else "") + fmt_rate(r["waveform_bps"])
            lines.append(f"| {kind} | {label} | {r['mode']} | {mb} | {wb} | {r['ratio']:.2f} |")
    if problems:
        lines += ["", "### Failures and out-of-range numbers", "",
                  "Points that failed are left out of the pooled figures (a motion type's point is "
                  "pooled only when every clip of the type has it).", ""]
        lines += [f"- {p}" for p in problems]
    lines += _speed_section(clips)
    lines += ["", "### Figures", ""]
    for kind in aggregated:
        slug = slug_of(kind)
        for name, caption in (("vpsnr", "VPSNR"), ("joint", "Joint RMS error")):
            # In the spec, figures carry an ID so the build numbers and embeds them.
            label = f"{{#fig:rd_{name}_{slug}}}" if figure_prefix else ""
            lines += [f"![{caption} against payload bit rate, {kind}]({figure_prefix}rd_{name}_{slug}.png){label}", ""]
    lines += _self_trained_table(clips)
    lines += _per_type_tables(clips, aggregated)
    lines += _general_table(clips)
    return "\n".join(lines) + "\n"


def _speed_section(clips) -> list[str]:
    lines = ["", "### Speed (multiples of real time, this machine)", "",
             "`encode()` (with given tables: training excluded) and `decode_stream()` timed in the "
             "report's process; pooled per mode over every clip (total duration over total time), "
             "with the slowest clip.", "",
             "| mode | encode x RT (pooled) | encode x RT (slowest) | decode x RT (pooled) | decode x RT (slowest) |",
             "|---|---|---|---|---|"]
    for mode in MODES:
        pts = [(c, p) for c in clips for p in c.results["points"] if p["coder"] == mode and "error" not in p]
        if not pts:
            continue
        cells = []
        for key in ("encode_x_realtime", "decode_x_realtime"):
            total = sum(c.duration for c, _ in pts) / sum(c.duration / p[key] for c, p in pts)
            cells += [f"{total:.1f}", f"{min(p[key] for _, p in pts):.1f}"]
        lines.append(f"| {mode} | " + " | ".join(cells) + " |")
    train = [(c.name, c.results["train_s"]) for c in clips if "train_s" in c.results]
    if train:
        lines += ["", "Table training time (posture and gesture tables, on the other clips of the "
                  "family): " + ", ".join(f"{name} {s:.1f} s" for name, s in train) + "."]
    return lines


def _self_trained_table(clips) -> list[str]:
    lines = ["", f"### What table mismatch costs (posture, d = {SELF_TRAINED_DISTANCE})", "",
             "Leave-one-out (tables from the other clips of the family, as everywhere above) against "
             "tables trained on the coded clip itself (`posture_self`, what `mbmc encode` does without "
             "`--tables`; a diagnostic, never used in the headline). Payload bit/s / VPSNR dB / joint RMS cm.",
             "", "| clip | leave-one-out | self-trained |", "|---|---|---|"]
    for c in clips:
        pts = {p["coder"]: p for p in c.results["points"]
               if p["coder"] == "posture_self" or (p["coder"] == "posture" and p["label"] == f"d={SELF_TRAINED_DISTANCE}")}
        if len(pts) == 2 and not any("error" in p for p in pts.values()):
            cells = [f"{fmt_rate(p['payload_bps'])} / {fmt_db(p['vpsnr_db'])} / {p['joint_rms_cm']:.2f}"
                     for p in (pts["posture"], pts["posture_self"])]
            lines.append(f"| {c.name} | {cells[0]} | {cells[1]} |")
    return lines + [""]


def _per_type_tables(clips, aggregated) -> list[str]:
    lines = ["### Per clip", "",
             "payload / no-tables / total: bit/s of segment data; of everything but table units; of "
             "the whole stream. b/f: payload bits per frame.", ""]
    for kind in aggregated:
        members = [c for c in clips if c.kind == kind]
        lines += [f"#### {kind}", "",
                  "| clip | coder | param | payload | no tables | total | b/f | SNR | VPSNR | joint RMS cm | "
                  "joint max cm | enc x RT | dec x RT |", "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
        for c in members:
            for p in c.results["points"]:
                if p["coder"] not in (*MODES, "posture_self"):
                    continue
                if "error" in p:
                    lines.append(f"| {c.name} | {p['coder']} | {p['label']} | failed: {p['error']} |||||||||")
                    continue
                lines.append(
                    f"| {c.name} | {p['coder']} | {p['label']} | "
                    f"{fmt_rate(p['payload_bps'])} | {fmt_rate(p['bps_without_tables'])} | "
                    f"{fmt_rate(p['bps_total'])} | {p['bits_per_frame']:.1f} | {fmt_db(p['snr_db'])} | "
                    f"{fmt_db(p['vpsnr_db'])} | {p['joint_rms_cm']:.2f} | {p['joint_max_cm']:.1f} | "
                    f"{p['encode_x_realtime']:.1f} | {p['decode_x_realtime']:.1f} |")
            if c.results.get("note"):
                lines.append(f"| {c.name} | - | - | {c.results['note']} |||||||||")
        lines += ["", f"Pooled over the {len(members)} clip(s) of this type, MBMC and baselines:", "",
                  "| coder | param | payload bit/s | SNR | VPSNR | joint RMS cm | joint max cm |",
                  "|---|---|---|---|---|---|---|"]
        for coder, rows in aggregated[kind].items():
            for r in rows:
                lines.append(f"| {coder} | {r['label']} | {fmt_rate(r['payload_bps'])} | "
                             f"{fmt_db(r['snr_db'])} | {fmt_db(r['vpsnr_db'])} | {r['joint_rms_cm']:.2f} | "
                             f"{r['joint_max_cm']:.1f} |")
        lines.append("")
    return lines


def _general_table(clips) -> list[str]:
    keys = ["raw_float32", "bvh_text", "bvh_text_gzip", "bvh_text_xz", "bvh_text_zstd", "quantised_gzip",
            "quantised_xz", "quantised_zstd", "quantised_delta_gzip", "quantised_delta_xz",
            "quantised_delta_zstd"]
    lines = ["### General-purpose baselines (bit/s at 30 Hz)", "",
             "The BVH text as `mbmc.io.bvh.format_bvh` writes the 30 Hz motion (6 decimals); quantised: "
             "the DOFs at the decoder's output step (0.01 degree, 0.001 length unit) as int32 "
             "little-endian, frame-major; delta: differences along time first. These are "
             "(near-)lossless: compare their rates, not their errors.", "",
             "| clip | " + " | ".join(k.replace("_", " ") for k in keys) + " |",
             "|---|" + "---|" * len(keys)]
    for c in clips:
        g = c.results["general_bps"]
        lines.append(f"| {c.name} | " + " | ".join(fmt_rate(g[k]) for k in keys) + " |")
    return lines + [""]


def slug_of(kind: str) -> str:
    return kind.replace(" ", "_")


def plot_type(kind: str, coders: dict, out_dir: Path) -> list[Path]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    styles = {"posture": ("o-", "tab:blue"), "gesture": ("s-", "tab:orange"), "hybrid": ("^-", "tab:green"),
              "waveform": ("d--", "tab:red"), "xz": ("x:", "tab:gray")}
    written = []
    for key, label, name in (("vpsnr_db", "VPSNR (dB)", "vpsnr"), ("joint_rms_cm", "joint RMS error (cm)", "joint")):
        fig, ax = plt.subplots(figsize=(6.4, 4.4))
        for coder, rows in coders.items():
            rows = sorted(rows, key=lambda r: r["payload_bps"])
            xs = [r["payload_bps"] for r in rows]
            ys = [r[key] if math.isfinite(r[key]) else np.nan for r in rows]
            fmt, colour = styles[coder]
            ax.plot(xs, ys, fmt, color=colour, label=coder, markersize=5)
        low, high = MPEG4_RANGES.get(kind, MPEG4_BODY)[1:]
        ax.axvspan(low, high, color="tab:red", alpha=0.07,
                   label=MPEG4_RANGES.get(kind, MPEG4_BODY)[0] + " (published)")
        for text, bps in SEED_POINTS.get(kind, []):
            ax.axvline(bps, color="k", linestyle="-.", linewidth=0.8)
            ax.annotate(f"{text}\n({bps:g} bit/s)", (bps, 0.02), xycoords=("data", "axes fraction"),
                        rotation=90, fontsize=7, ha="right", va="bottom")
        if key == "vpsnr_db":
            for level in (15, 20):
                ax.axhline(level, color="0.7", linewidth=0.6)
        else:
            for level in (2, 5):
                ax.axhline(level, color="0.7", linewidth=0.6)
            ax.set_yscale("log")
        ax.set_xscale("log")
        ax.set_xlabel("payload bit rate (bit/s)")
        ax.set_ylabel(label)
        ax.set_title(f"{label.split(' (')[0]} vs bit rate: {kind} (30 Hz)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7, loc="best")
        fig.tight_layout()
        path = out_dir / f"rd_{name}_{slug_of(kind)}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(path)
    return written


def update_spec(markdown: str, figures: list[Path]) -> None:
    block = f"{BEGIN}\n{markdown}{END}"
    if SPEC_FILE.exists():
        text = SPEC_FILE.read_text(encoding="utf-8")
        if BEGIN in text and END in text:
            head, rest = text.split(BEGIN, 1)
            tail = rest.split(END, 1)[1]
            text = head + block + tail
        else:
            text = text.rstrip("\n") + "\n\n" + block + "\n"
    else:
        text = ("# Annex F (informative): Coding performance\n\n"
                "The results below are regenerated by `python tools/rd_report.py`; do not edit "
                "between the markers by hand.\n\n" + block + "\n")
    write_text_atomic(SPEC_FILE, text)
    target = SPEC_FILE.parent / "figures"
    target.mkdir(parents=True, exist_ok=True)
    for path in figures:
        (target / path.name).write_bytes(path.read_bytes())


# -- main ---------------------------------------------------------------------------
def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    source = mocap_dir()
    if not source.is_dir() or not any(source.glob("*.bvh")):
        print(f"rd_report: no motion-capture clips in {source}; nothing to do", file=sys.stderr)
        return 0
    started = time.perf_counter()
    max_seconds = args.max_seconds if args.max_seconds is not None else (10.0 if args.quick else 60.0)
    available = sorted(p.stem for p in source.glob("*.bvh"))
    wanted = args.clips or (QUICK_CLIPS if args.quick else [n for names in CLIP_TYPES.values() for n in names])
    missing = [n for n in wanted if n not in available]
    if args.clips and missing:
        print(f"rd_report: unknown clip(s) {', '.join(missing)}; available: {', '.join(available)}",
              file=sys.stderr)
        return 2
    wanted = [n for n in wanted if n in available]
    sweeps = QUICK_SWEEPS if args.quick else SWEEPS
    waveform_q = QUICK_WAVEFORM_Q if args.quick else WAVEFORM_Q
    xz_steps = QUICK_XZ_STEPS if args.quick else XZ_STEPS
    log = (lambda msg: print(msg, file=sys.stderr, flush=True))
    jobs = [(n, str(source), max_seconds, sweeps, waveform_q, xz_steps) for n in wanted]
    # Longest clips first, so that the workers finish together.
    jobs.sort(key=lambda j: -(source / f"{j[0]}.bvh").stat().st_size)
    if args.jobs > 1:
        import multiprocessing
        with multiprocessing.get_context("spawn").Pool(args.jobs) as pool:
            done = dict(pool.imap_unordered(code_clip, jobs))
    else:
        done = dict(map(code_clip, jobs))
    coded = [Coded(n, done[n]) for n in wanted]
    aggregated = aggregate(coded)
    heads = headline(aggregated)
    problems = sanity_problems(coded)
    full = not args.quick and not args.clips and args.max_seconds is None
    command = "python tools/rd_report.py" + ("" if full else " " + " ".join(argv if argv is not None else sys.argv[1:]))
    settings = {"command": command.strip(), "machine": machine(), "jobs": args.jobs, "frame_rate": FRAME_RATE,
                "max_seconds": max_seconds, "quick": args.quick, "sweeps": sweeps,
                "waveform_q": waveform_q, "xz_steps": xz_steps,
                "length_unit_cm": {k: v for k, (v, _) in LENGTH_UNIT_CM.items()},
                "elapsed_s": time.perf_counter() - started}
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    figures = [f for kind, coders in aggregated.items() for f in plot_type(kind, coders, out)]
    settings["elapsed_s"] = time.perf_counter() - started
    results = {"settings": settings, "clips": {c.name: c.results for c in coded},
               "by_type": aggregated, "headline": heads, "problems": problems}
    write_text_atomic(out / "rd_results.json", json.dumps(json_safe(results), indent=1) + "\n")
    write_text_atomic(out / "rd_report.md", report_markdown(coded, aggregated, heads, settings, problems, ""))
    if full and not args.no_spec:
        update_spec(report_markdown(coded, aggregated, heads, settings, problems, "figures/"), figures)
        log(f"updated {SPEC_FILE.relative_to(REPO)} and spec/figures/rd_*.png")
    log(f"wrote {out / 'rd_report.md'}, {out / 'rd_results.json'} and {len(figures)} figures "
        f"in {settings['elapsed_s']:.0f} s")
    for p in problems:
        print(f"rd_report: out of range: {p}", file=sys.stderr)
    return 1 if problems else 0


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true",
                   help="one short clip per type, one point per coder; check the numbers are sane")
    p.add_argument("--out", default=str(REPO / "build" / "rd_report"), help="output directory")
    p.add_argument("--clips", nargs="+", metavar="NAME", help="clip names (file stems) to code")
    p.add_argument("--max-seconds", type=float, default=None,
                   help="cut every clip to its first S seconds (default 60, 10 with --quick)")
    p.add_argument("--no-spec", action="store_true", help="do not update spec/ after a full run")
    p.add_argument("--jobs", type=int, default=2,
                   help="worker processes, one clip each at a time (default 2: the cores here)")
    return p


if __name__ == "__main__":
    sys.exit(main())
