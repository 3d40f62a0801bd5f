#!/usr/bin/env python3
"""Which basis should transform mode use (B.3)? BD-rate of the DST-VII (the normative one)
and of a KLT trained on corpus residual blocks against the DCT-II, on CTC clips.

    python tools/transform_basis.py [--clips NAME ...] [--train N]

Each basis replaces TRANSFORM_BASIS for the whole run, in the encoder and in the decoder
that encode() runs, and every context starts fresh (Table B.4 was trained for the
normative basis, so keeping it would favour that one); such streams decode with no
conforming decoder. The KLT is trained on every Nth corpus clip (../shared/corpus,
unpacked to ~/.cache/mbmc/corpus or $MBMC_CORPUS_DIR; none is a CTC clip): the blocks
x[t+1..t+N] - x[t] of each moving DOF, scaled by the DOF's frame-to-frame spread, rows by
decreasing energy. Prints the BD-rate (joint RMS, as Annex G.6) per clip and the mean.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "reference"))
SIZES = (4, 8, 16, 32)
DEFAULT_CLIPS = ("bandai_walk_normal", "manipnet_cup1_right_hand", "cmu_60_04_salsa")


def dct2(n: int) -> np.ndarray:
    k, i = np.arange(n)[:, None], np.arange(n)[None, :]
    scale = np.where(k == 0, math.sqrt(1 / n), math.sqrt(2 / n))
    return scale * np.cos(math.pi * (2 * i + 1) * k / (2 * n))


def dst7(n: int) -> np.ndarray:
    k, i = np.arange(n)[:, None], np.arange(n)[None, :]
    return math.sqrt(4 / (2 * n + 1)) * np.sin(math.pi * (2 * k + 1) * (i + 1) / (2 * n + 1))


def klt(every: int) -> dict[int, np.ndarray]:
    """Per size, the eigenvectors of the residual blocks' covariance, by decreasing energy."""
    from mbmc.ctc.clips import corpus_dir
    from mbmc.io.bvh import read_bvh
    files = sorted(corpus_dir().rglob("*.bvh"))[::every]
    if not files:
        raise SystemExit(f"transform_basis: no corpus clips under {corpus_dir()} (see ../shared/corpus/README)")
    cov = {n: np.zeros((n, n)) for n in SIZES}
    for f in files:
        m = read_bvh(f)
        v = np.asarray(m.values, dtype=np.float64)[::max(1, round(m.frame_rate / 30))]
        spread = np.std(np.diff(v, axis=0), axis=0)
        v = v[:, spread > 1e-6] / spread[spread > 1e-6]
        for n in SIZES:
            for t in range(0, len(v) - n - 1, n):
                r = v[t + 1:t + 1 + n] - v[t]
                cov[n] += r @ r.T
    out = {}
    for n, c in cov.items():
        w, e = np.linalg.eigh(c)
        rows = e[:, np.argsort(-w)].T
        out[n] = rows * np.sign(rows[:, -1:] + 1e-12)
    print(f"KLT trained on {len(files)} corpus clips", flush=True)
    return out


def as_table(rows: np.ndarray) -> tuple:
    return tuple(tuple(int(math.floor(v * (1 << 14) + 0.5)) for v in row) for row in rows)


def points(clip, basis: dict[int, np.ndarray]) -> list[dict]:
    from mbmc.ctc.ablation import transform_variant
    from mbmc.ctc.configs import TRANSFORM_QP, Config
    from mbmc.ctc.measure import measure_point
    from mbmc.decoder import constant_tables
    saved = dict(constant_tables.TRANSFORM_BASIS)
    constant_tables.TRANSFORM_BASIS.update({n: as_table(b) for n, b in basis.items()})
    try:
        config = Config("basis", TRANSFORM_QP, transform_variant({"fresh_contexts": True}, layout=False), knob_name="qp")
        return [measure_point(clip, config, qp) for qp in TRANSFORM_QP]
    finally:
        constant_tables.TRANSFORM_BASIS.update(saved)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--clips", nargs="+", default=list(DEFAULT_CLIPS), help="CTC clip names (file stems)")
    p.add_argument("--train", type=int, default=8, metavar="N", help="train the KLT on every Nth corpus clip (0: no KLT)")
    args = p.parse_args(argv)
    from mbmc.ctc.bdrate import bd_rate
    from mbmc.ctc.clips import clip_paths, load_clip
    bases = {"DCT-II": {n: dct2(n) for n in SIZES}, "DST-VII": {n: dst7(n) for n in SIZES}}
    if args.train:
        bases["KLT"] = klt(args.train)
    results = {name: [] for name in bases if name != "DCT-II"}
    for path in clip_paths(args.clips):
        clip = load_clip(path)
        curves = {name: points(clip, b) for name, b in bases.items()}
        line = [f"{path.stem:32s}"]
        for name in results:
            bd = bd_rate(curves["DCT-II"], curves[name], "joint").percent
            results[name].append(bd)
            line.append(f"{name} {bd:+6.1f}%")
        print("  ".join(line), flush=True)
    print("mean BD-rate (joint RMS) against the DCT-II, fresh contexts: "
          + ", ".join(f"{name} {np.mean(v):+.1f}%" for name, v in results.items()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
