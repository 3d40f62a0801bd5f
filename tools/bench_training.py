"""Benchmark the table-training passes of the encoder (8.4.1, 8.4.2, 8.4.3).

Times, on 30 minutes of 30 Hz capture (54,000 frames):

* the posture table's greedy pass (``select_postures``) on synthetic smooth
  random motion of realistic group sizes (P = 15, 30, 60 position values),
  at distances that give tables of a few hundred to a few thousand entries,
  with and without a ``max_entries`` limit;
* posture VQ of those frames against the table (``nearest_entries``);
* the gesture table's greedy pass and matching on 5,400 segments per group
  (L = 30, K = 20) for 8 groups;
* and, when ``../shared/mocap`` (or ``$MBMC_MOCAP_DIR``) is present, the
  posture pass on the real clips of each skeleton family concatenated
  (root-relative joint positions from ``mbmc.motion.fk``, no tiling, so
  fewer than 54,000 frames).

Prints frames (or segments) per second.

With ``--corpus DIR`` it times, instead, whole-model training as ``mbmc
train`` runs it, on every .bvh below DIR (the Bandai corpus is ~50,000
frames at 30 Hz), per stage (wall and CPU time): preparing clips, per-clip
features, posture tables, gesture tables and writing the table file; half
the corpus (every second clip in path order) first, then all of it, and
prints the scaling ratio full / half of the training CPU time (for twice
the frames: 2.0 is linear, 4.0 quadratic) and the share of the total spent
writing. The machine (CPUs, load average) is printed first: wall times on
a loaded machine are not comparable with an idle one's; the ratios use CPU
time, which other processes hardly change.

Usage:
    .venv/bin/python tools/bench_training.py [--quick]
    .venv/bin/python tools/bench_training.py --corpus ~/.cache/mbmc/corpus/bandai --mode gesture
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

from mbmc.encoder.gesture_table import nearest_gestures, select_gestures
from mbmc.encoder.posture_table import select_postures, select_postures_fitted
from mbmc.encoder.vq import nearest_entries

FRAMES = 54_000
REPO = Path(__file__).resolve().parents[1]


def smooth_motion(rng: np.random.Generator, frames: int, dims: int, step: float) -> np.ndarray:
    """A mean-reverting random walk (Ornstein-Uhlenbeck): smooth like capture,
    bounded like a body that stays in one place, with long slow drifts."""
    noise = rng.normal(scale=step, size=(frames, dims))
    out = np.empty((frames, dims))
    x = np.zeros(dims)
    velocity = np.zeros(dims)
    for n in range(frames):  # 54k x small dims: well under a second
        velocity = 0.9 * velocity + noise[n]
        x = 0.995 * x + velocity
        out[n] = x
    return out


def timed(label: str, count: int, unit: str, fn):
    start = time.perf_counter()
    result = fn()
    elapsed = time.perf_counter() - start
    print(f"  {label:<44s} {elapsed:7.2f} s  {count / elapsed:10.0f} {unit}/s", flush=True)
    return result


def bench_postures(rng: np.random.Generator, frames: int) -> None:
    print(f"posture table, synthetic, {frames} frames")
    for dims in (15, 30, 60):
        positions = smooth_motion(rng, frames, dims, 0.002)  # metres
        spread = float(np.sqrt(((positions - positions.mean(0)) ** 2).sum(1).mean()))
        for fraction in (0.5, 0.25, 0.125):
            d = fraction * spread
            kept = timed(f"P={dims} d={d:.3f} m", frames, "frames",
                         lambda: select_postures(positions, d))
            print(f"      -> {kept.shape[0]} entries")
        d = 0.125 * spread
        kept, used = timed(f"P={dims} d={d:.3f} m, max_entries=256", frames, "frames",
                           lambda: select_postures_fitted(positions, d, max_entries=256))
        print(f"      -> {kept.shape[0]} entries at d={used:.4f}")
        table = positions[select_postures(positions, 0.25 * spread)]
        queries = positions[::10]  # about one posture sample per 10 frames
        timed(f"VQ of {queries.shape[0]} samples vs {table.shape[0]} entries",
              queries.shape[0], "samples", lambda: nearest_entries(queries, table))


def bench_gestures(rng: np.random.Generator, segments: int, groups: int) -> None:
    length, dofs = 30, 20
    print(f"gesture table, synthetic, {groups} groups x {segments} segments, L={length} K={dofs}")
    for label, vocabulary in (("repeated gestures", 300), ("all distinct (worst case)", None)):
        total_select = total_match = 0.0
        sizes = []
        for _ in range(groups):
            segs, threshold = gesture_segments(rng, segments, length, dofs, vocabulary)
            t0 = time.perf_counter()
            kept = select_gestures(segs, threshold, a=3.0, b=1.0, measure="mean")
            t1 = time.perf_counter()
            nearest_gestures(segs, segs[kept], 3.0, 1.0, measure="mean")
            t2 = time.perf_counter()
            total_select += t1 - t0
            total_match += t2 - t1
            sizes.append(kept.shape[0])
        n = segments * groups
        print(f"  {label}: tables of {min(sizes)}..{max(sizes)} entries (e={threshold:.1f} "
              f"deg^2 mean)\n    select {total_select:.2f} s ({n / total_select:.0f} segments/s), "
              f"match {total_match:.2f} s ({n / total_match:.0f} segments/s)", flush=True)


def gesture_segments(rng, segments: int, length: int, dofs: int, vocabulary: int | None):
    """(segments, L, K) time-normalised segments in degrees and a threshold.

    With a ``vocabulary``, every segment is one of that many prototype
    gestures plus a smooth deviation of about 2 degrees RMS, as a training
    set of repeated moves would be; the threshold (16 deg^2, RMS 4 degrees)
    merges repetitions. Without, segments are windows of one long random
    motion, all farther apart than the threshold, so every one is kept.
    """
    motion = smooth_motion(rng, segments * 10 + length, dofs, 0.5)
    windows = motion[(np.arange(segments) * 10)[:, None] + np.arange(length)[None, :]]
    windows = windows - windows[:, :1]
    if vocabulary is None:
        return windows, 16.0
    prototypes = windows[rng.integers(0, segments, size=vocabulary)]
    wobble = np.cumsum(rng.normal(scale=0.4, size=(segments, length, dofs)), axis=1)
    return prototypes[rng.integers(0, vocabulary, size=segments)] + wobble, 16.0


def bench_real(frames_limit: int) -> None:
    mocap = Path(os.environ.get("MBMC_MOCAP_DIR", REPO.parent / "shared" / "mocap"))
    clips = sorted(mocap.glob("*.bvh")) if mocap.is_dir() else []
    if not clips:
        print("real clips: absent, skipped")
        return
    from mbmc.io.bvh import read_bvh

    families: dict[tuple, list[np.ndarray]] = {}
    for clip in clips:
        motion = read_bvh(clip)
        families.setdefault(motion.skeleton.signature(), []).append(root_relative_positions(motion))
    print("posture table, real clips concatenated per skeleton family")
    for parts in families.values():
        positions = np.concatenate(parts)[:frames_limit]
        spread = float(np.sqrt(((positions - positions.mean(0)) ** 2).sum(1).mean()))
        for fraction in (0.25, 0.125):
            d = fraction * spread
            kept = timed(f"{len(parts)} clips, P={positions.shape[1]}, d={d:.3g}",
                         positions.shape[0], "frames", lambda: select_postures(positions, d))
            print(f"      -> {kept.shape[0]} entries of {positions.shape[0]} frames")


def root_relative_positions(motion) -> np.ndarray:
    """Positions of up to 20 non-root joints relative to the root, (frames, 3 J)."""
    from mbmc.motion.fk import forward_kinematics

    world = forward_kinematics(motion.skeleton, motion.values)
    chosen = [i for i, j in enumerate(motion.skeleton.joints) if j.parent >= 0][:20]
    return (world[:, chosen, :] - world[:, :1, :]).reshape(world.shape[0], 3 * len(chosen))


def train_stages(clips: list[str], mode: str, workers: int | None) -> dict[str, float]:
    """Seconds per stage of ``mbmc train`` on ``clips`` (the CLI's own calls)."""
    from mbmc.encoder.cluster import make_runner
    from mbmc.encoder.params import EncoderParams
    from mbmc.encoder.table_file import table_file_bytes
    from mbmc.encoder.training import (check_summaries, gesture_tables, reduce_centres,
                                       tables_from_features)
    import mbmc.encoder.cluster as cluster

    params = EncoderParams(mode=mode)
    runner = make_runner(workers)
    marks = [(time.perf_counter(), time.process_time())]

    def mark():
        marks.append((time.perf_counter(), time.process_time()))

    try:
        prepared = runner.map(cluster._prepare_task, clips, params.frame_rate)
        summaries = runner.results(runner.map(cluster._summary_task, list(zip(prepared, clips)), params))
        check_summaries(summaries)
        centres = reduce_centres(summaries)
        mark()
        first = runner.results(prepared[:1])[0]
        features = runner.results(runner.map(cluster._features_task, prepared, params, centres,
                                             first.motion.skeleton, False))
        mark()
    finally:
        runner.close()
    modes = [params.mode_of(n) for n in first.group_names]
    no_gesture = EncoderParams(mode="posture")
    posture_only = [params.mode_of(n) if params.mode_of(n) != 1 else 0 for n in first.group_names]
    tables = tables_from_features(summaries[0].signature, features, first, no_gesture, posture_only)
    mark()
    tables.gesture = gesture_tables(features, first, params, modes)
    mark()
    data = table_file_bytes(tables, first, params, modes)
    mark()
    stages = ("prepare", "features", "posture_tables", "gesture_tables", "write")
    times: dict[str, float] = {}
    for stage, (start, end) in zip(stages, zip(marks[:-1], marks[1:])):
        times[stage] = end[0] - start[0]
        times[stage + "_cpu"] = end[1] - start[1]
    # Baseline in the same run: the table units through the syntax-driven
    # writer (mbmc.encoder.stream_writer), the path table files took before.
    from mbmc.encoder import stream_writer
    start = time.perf_counter()
    for table in tables.posture.values():
        stream_writer.posture_table_payload(0, table, 3)
    for table in tables.gesture.values():
        stream_writer.gesture_table_payload(0, table, 3)
    times["write_syntax_writer"] = time.perf_counter() - start
    times["total"] = marks[-1][0] - marks[0][0]
    times["total_cpu"] = marks[-1][1] - marks[0][1]
    times["frames"] = sum(s.frames for s in summaries)
    times["bytes"] = len(data)
    return times


def bench_corpus(folder: str, mode: str, workers: int | None) -> None:
    from mbmc.encoder.corpus import collect_clips

    clips = collect_clips([folder])
    print(f"training on {folder}: {len(clips)} clips, mode {mode}, "
          f"{'one process' if workers is None else f'{workers} Dask workers'}", flush=True)
    rows = {}
    for label, subset in (("half", clips[::2]), ("full", clips)):
        t = train_stages(subset, mode, workers)
        rows[label] = t
        print(f"  {label}: {int(t['frames'])} frames, table file {int(t['bytes'])} bytes", flush=True)
        for stage in ("prepare", "features", "posture_tables", "gesture_tables", "write", "total"):
            print(f"    {stage:<16s} {t[stage]:8.2f} s wall {t[stage + '_cpu']:8.2f} s CPU", flush=True)
    full, half = rows["full"], rows["half"]
    # Ratios of this process's CPU time: other work on the machine changes wall
    # time between the two runs, hardly CPU time. (With Dask workers the
    # per-clip stages run elsewhere: their CPU time here is not theirs.)
    cpu = {k: v["total_cpu"] - v["write_cpu"] for k, v in rows.items()}
    print(f"  scaling full/half, CPU time ({full['frames'] / half['frames']:.2f}x the frames): training "
          f"{cpu['full'] / cpu['half']:.2f}x; " + ", ".join(
              f"{stage} {full[stage + '_cpu'] / max(half[stage + '_cpu'], 1e-9):.2f}x"
              for stage in ("prepare", "features", "posture_tables") +
              (("gesture_tables",) if mode == "gesture" else ())))
    print(f"  write share of the full run: {full['write'] / full['total']:.1%} "
          f"({full['write']:.2f} of {full['total']:.2f} s wall); the table units through the "
          f"syntax-driven writer: {full['write_syntax_writer']:.2f} s "
          f"({full['write_syntax_writer'] / max(full['write'], 1e-9):.0f}x the file's write)")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a tenth of the data")
    parser.add_argument("--corpus", metavar="DIR", help="time whole-model training on the clips below DIR")
    parser.add_argument("--mode", choices=["posture", "gesture"], default="posture")
    parser.add_argument("--workers", type=int, help="with --corpus: a local Dask cluster of N workers")
    args = parser.parse_args(argv)
    scale = 10 if args.quick else 1
    rng = np.random.default_rng(20240601)
    load = ", load average %.1f %.1f %.1f" % os.getloadavg() if hasattr(os, "getloadavg") else ""
    print(f"numpy {np.__version__}, {os.cpu_count()} CPUs{load}", flush=True)
    if args.corpus:
        bench_corpus(args.corpus, args.mode, args.workers)
        return 0
    bench_postures(rng, FRAMES // scale)
    bench_gestures(rng, 5_400 // scale, 8)
    bench_real(FRAMES)
    return 0


if __name__ == "__main__":
    sys.exit(main())
