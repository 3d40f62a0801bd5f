#!/usr/bin/env python3
"""Rough trials of two transform-mode tools that are not in the bitstream: a trained KLT
across the DOFs, and a velocity-extrapolated block predictor.

    .venv/bin/python tools/decorrelation_trial.py [--family bandai] [--train 40] [CLIP_NAME ...]

A model, not the codec: each test clip (default: the shared clips of the family) is
prepared as the encoder prepares it; each DOF is scaled by the square root of its FK
weight (dof_weights, averaged over 12 corpus clips), so that squared error is about joint
position error; 32-frame blocks are coded as their residual from the previous block's last
sample, by the project's DCT-like basis of B.3, with one dead-zone quantiser step for all;
rate is the static empirical entropy of the levels in the contexts of 9.9.1 (LevelClass,
the previous block's level, last or not) plus half a log2 n a distinct symbol. Arms:

- klt: the residual vectors rotated by the eigenvectors of their covariance over ``--train``
  random corpus clips (never a test clip) before the temporal transform (open loop);
- velocity / half velocity: the block predicted as the last sample plus the last
  velocity (or half of it) times the frame, in closed loop, instead of the last sample.

Prints each arm's BD-rate (this model's rate and error) against the plain arm per clip.
"""

from __future__ import annotations

import argparse
import collections
import random
import sys

import numpy as np

N = 32
DEADZONE = 0.12


def _entropy(symbols) -> float:
    by = collections.defaultdict(collections.Counter)
    for context, value in symbols:
        by[context][value] += 1
    bits = 0.0
    for counts in by.values():
        n = sum(counts.values())
        bits += sum(-m * np.log2(m / n) for m in counts.values()) + 0.5 * len(counts) * np.log2(max(n, 2))
    return bits


def _levels_bits(blocks) -> float:
    """blocks: (K, N) level arrays in coding order."""
    from mbmc.decoder.transform import LevelClass
    symbols, prev = [], None
    for q in blocks:
        for d in range(q.shape[0]):
            nz = np.nonzero(q[d])[0]
            count = int(nz[-1]) + 1 if len(nz) else 0
            symbols.append((("count",), count))
            for k in range(count):
                m = 3 if prev is None else min(abs(int(prev[d][k])), 2)
                symbols.append((("level", LevelClass(k), m, k == count - 1), int(q[d][k])))
        prev = q
    return _entropy(symbols)


def _quantise(c: np.ndarray, delta: float) -> np.ndarray:
    return (np.sign(c) * np.floor(np.abs(c) / delta + 0.5 - DEADZONE)).astype(np.int64)


def code(y: np.ndarray, delta: float, arm: str, basis: np.ndarray, klt: np.ndarray) -> tuple[float, float]:
    """(bits, RMS error per DOF sample) of signal y (frames, K) in this model."""
    inverse = np.linalg.pinv(basis)
    last, velocity = y[0].copy(), np.zeros(y.shape[1])
    ramp = np.arange(1, N + 1)[:, None]
    levels, error, count = [], 0.0, 0
    for s in range(1, len(y) - N + 1, N):
        x = y[s:s + N]
        scale = {"velocity": 1.0, "half velocity": 0.5}.get(arm, 0.0)
        prediction = last[None] + ramp * scale * velocity[None]
        residual = x - prediction
        if arm == "klt":
            residual = residual @ klt
        q = _quantise(residual.T @ inverse, delta)
        rebuilt = ((q * delta) @ basis).T
        if arm == "klt":
            rebuilt = rebuilt @ klt.T
        rebuilt = prediction + rebuilt
        error += float(np.sum((rebuilt - x) ** 2))
        count += x.size
        levels.append(q)
        velocity, last = rebuilt[-1] - rebuilt[-2], rebuilt[-1]
    return _levels_bits(levels), float(np.sqrt(error / count))


def main(argv=None) -> int:
    from mbmc.ctc.bdrate import bd_rate
    from mbmc.ctc.clips import clip_paths, corpus_clips
    from mbmc.decoder.constant_tables import BASIS_BITS, TRANSFORM_BASIS
    from mbmc.encoder.dof_weights import dof_weights
    from mbmc.encoder.prepare import prepare
    from mbmc.io.bvh import read_bvh

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("clips", nargs="*", metavar="CLIP_NAME")
    ap.add_argument("--family", default="bandai")
    ap.add_argument("--train", type=int, default=40, help="corpus clips the KLT is trained on (default 40)")
    args = ap.parse_args(argv)
    corpus = corpus_clips(args.family)
    if not corpus:
        print(f"decorrelation_trial: no corpus clips of family {args.family}", file=sys.stderr)
        return 2
    random.seed(1)
    train = random.sample(corpus, min(args.train, len(corpus)))
    prepared = [prepare(read_bvh(p)) for p in train]
    weights = np.mean([dof_weights(p.motion.skeleton, p.motion.values, p.steps) for p in prepared[:12]], axis=0)
    scale = np.sqrt(weights)
    residuals = [y[s:s + N] - y[s - 1] for y in (p.samples * scale for p in prepared)
                 for s in range(1, len(y) - N + 1, N)]
    stacked = np.concatenate(residuals)
    _, vectors = np.linalg.eigh(stacked.T @ stacked / len(stacked))
    klt = vectors[:, ::-1]
    basis = np.array(TRANSFORM_BASIS[N], dtype=float) / (1 << BASIS_BITS)
    names = args.clips or [p.stem for p in clip_paths() if p.stem.startswith(args.family)]
    arms = ("klt", "velocity", "half velocity")
    totals = {arm: [] for arm in arms}
    for path in clip_paths(names):
        y = prepare(read_bvh(path)).samples * scale
        points = {arm: [] for arm in ("plain", *arms)}
        for delta in (64, 32, 16, 8, 4, 2, 1):
            for arm in points:
                bits, rms = code(y, delta, arm, basis, klt)
                points[arm].append({"bps": bits, "joint_rms_cm": rms})
        row = {arm: bd_rate(points["plain"], points[arm], "joint").percent for arm in arms}
        for arm in arms:
            totals[arm].append(row[arm])
        print(f"{path.stem}: " + ", ".join(f"{arm} {row[arm]:+.1f}%" for arm in arms), flush=True)
    print("mean: " + ", ".join(f"{arm} {np.mean(v):+.1f}%" for arm, v in totals.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
