"""Trial of a coding tool that is not in the bitstream: a corpus pose codebook as
the predictor of transform-mode blocks (issue 13, "prediction plus residual").

    .venv/bin/python tools/prediction_trial.py [--variant block|groups|rap]
        [--entries 256] [--candidates 4] [--margin 40] [--rap-interval 10]
        [--clips NAME ...] [--json FILE]

Every Bandai clip of the CTC (or those named) is coded as the CTC's
``transform_layout`` configuration at qp 82 .. 22, once as it is and once
with the trial tool, and the tool's BD-rate (joint RMS) against the plain
configuration is printed per clip and on average.

The tool, as a decoder would run it: a transform block of lag r from the
last samples p may name a codebook entry c; each DOF's prediction then
ramps from p to c by a raised cosine, p + (c - p)(1 - cos(pi i / r)) / 2 at
frame i = 1 .. r (rotations moved by whole turns next to p), and the DST-VII
residual is coded as today. The root's six DOFs are never predicted.

* ``block``: one whole-body codebook (the root left out) of ``--entries``
  k-means centres, trained on every third clip of the family's training set
  (the corpus and the other test clips of the family, never the coded clip),
  in units of the family layout's quantiser steps;
* ``groups``: one codebook per body group, each chosen on its own;
* ``rap``: no block prediction; the initial sample of each random access
  point is coded against the nearest entry instead of the DOF defaults.

Per block the encoder tries no prediction and the ``--candidates`` nearest
entries to the block's last frame, and keeps the least D + mu R (the split
decision's model), an entry charged log2(entries) + ``--margin`` bits.

What is measured and what is estimated: the levels are coded by the real
range coder in a real stream, so their bits are exact; the decoder does not
know the tool, so the distortion is that of the encoder's own closed loop
(equal to the decoder's output for the plain configuration, which the
transform tests check), and the tool's own syntax is charged, not coded:
per block the binary entropy of the stream's share of predicted blocks,
and log2(entries) bits per predicted block (per random access point for
``rap``). A real coder with adaptive contexts would spend a little less.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from mbmc.ctc.bdrate import bd_rate
from mbmc.ctc.clips import clip_paths, load_clip
from mbmc.ctc.configs import TRANSFORM_QP, family_layouts
from mbmc.ctc.stamp import commit, machine
from mbmc.ctc.tool import one_line_errors
from mbmc.decoder.transform import QStep
from mbmc.encoder import transform_coder
from mbmc.encoder.encode import encode
from mbmc.encoder.params import EncoderParams
from mbmc.encoder.prepare import ROOT_GROUP, prepare, step_value
from mbmc.errors import MbmcError
from mbmc.io.bvh import read_bvh
from mbmc.metrics import dequantise, evaluate

REPO = Path(__file__).resolve().parents[1]
ROOT_DOFS = 6            # the Bandai root: three translations, three rotations
WEIGHT_QP = 40           # codebook distances in units of the steps at this base qp
QPS = TRANSFORM_QP[:-1]  # 82 .. 22


def kmeans(x: np.ndarray, weights: np.ndarray, k: int, iterations: int = 12) -> np.ndarray:
    """k centres of the rows of x, distances weighted per column (seeded, deterministic)."""
    xw = x * weights
    rng = np.random.default_rng(1)
    centres = xw[rng.choice(len(xw), k, replace=False)]
    for _ in range(iterations):
        d = (xw ** 2).sum(1)[:, None] - 2 * xw @ centres.T + (centres ** 2).sum(1)[None]
        nearest = d.argmin(1)
        for j in range(k):
            members = nearest == j
            if members.any():
                centres[j] = xw[members].mean(0)
    return centres / weights


def near_turn(prev: np.ndarray, value: np.ndarray, turn: np.ndarray) -> np.ndarray:
    """value moved by whole turns (rotation DOFs, turn > 0) to within half a turn of prev."""
    d = value - prev
    safe = np.where(turn > 0, turn, 1)
    return prev + d - np.where(turn > 0, np.round(d / safe) * turn, 0)


class Codebooks:
    """The trial's codebooks for one clip's family, and the choices the encoder made."""

    def __init__(self, clip, variant: str, entries: int, candidates: int, margin: float):
        train = [prepare(read_bvh(p)) for p in clip.training_clips()[::3]]
        layout = family_layouts(clip)[0]
        x = np.concatenate([p.samples for p in train]).astype(np.float64)
        self.turn = np.array([360.0 / step_value(s) if k == 0 else 0.0
                              for s, k in zip(train[0].steps, train[0].kinds)])
        self.weights = 1.0 / np.array([QStep(WEIGHT_QP + o) for o in layout.qp_offsets], dtype=np.float64)
        self.frames = len(x)
        x = near_turn(np.median(x, 0)[None], x, self.turn)[::2]
        if variant == "groups":
            coded = prepare(clip.motion)
            self.groups = [np.array(d) for n, d in zip(coded.group_names, coded.group_dofs) if n != ROOT_GROUP and d]
        else:
            self.groups = [np.arange(ROOT_DOFS, x.shape[1])]
        self.books = [kmeans(x[:, d], self.weights[d], entries) for d in self.groups]
        self.entries, self.candidates, self.margin = entries, candidates, margin
        self.choices: list[bool] = []
        self.mu = 0.0

    def nearest(self, g: int, target: np.ndarray, prev: np.ndarray) -> list[np.ndarray]:
        d = self.groups[g]
        keys = near_turn(prev[None], self.books[g], self.turn[d])
        cost = (((keys - target[None]) * self.weights[d]) ** 2).sum(1)
        return [keys[i] for i in np.argsort(cost)[:self.candidates]]

    def code_block(self, plain):
        """A transform_coder.code_block that tries each group's candidate entries."""
        def coded(target, prev, qstep8, deadzone, mu=0.0, pred=None, rates=None):
            if pred is not None:   # a long-term prediction candidate (8.8.4): coded as it is
                return plain(target, prev, qstep8, deadzone, mu, pred, rates)
            rows, out = plain(target, prev, qstep8, deadzone, mu, rates=rates)
            rows, out = list(rows), out.copy()
            lag = target.shape[0]
            ramp = (1 - np.cos(np.pi * np.arange(1, lag + 1) / lag)) / 2
            for g, d in enumerate(self.groups):
                t, p, q = target[:, d], prev[d], qstep8[d]
                priced = rates.of(d) if rates is not None else None
                best = (transform_coder.block_cost(t, out[:, d], [rows[j] for j in d], q, self.mu, priced), None, None)
                for key in (self.nearest(g, t[-1].astype(np.float64), p.astype(np.float64)) if lag > 1 else []):
                    pred = np.rint(ramp[:, None] * (key - p)[None]).astype(np.int64)
                    r2, o2 = plain(t - pred, p, q, deadzone, mu, rates=priced)
                    cost = transform_coder.block_cost(t, o2 + pred, r2, q, self.mu, priced) + \
                        self.mu * (math.log2(self.entries) + self.margin)
                    if cost < best[0]:
                        best = (cost, r2, o2 + pred)
                self.choices.append(best[1] is not None)
                if best[1] is not None:
                    for n, j in enumerate(d):
                        rows[j] = best[1][n]
                    out[:, d] = best[2]
            return tuple(rows), out
        return coded

    def quantise_initial(self, plain):
        """A transform_coder.quantise_initial against the nearest whole-body entry."""
        def coded(values, defaults, qstep8):
            d = self.groups[0]
            moved = defaults.copy()
            moved[d] = np.rint(self.nearest(0, values[d].astype(np.float64), defaults[d].astype(np.float64))[0])
            self.choices.append(True)
            return plain(values, moved, qstep8)
        return coded

    def side_bits(self) -> float:
        """The tool's syntax, charged: a flag's entropy per decision, the entry's bits per use."""
        if not self.choices:
            return 0.0
        used = np.array(self.choices)
        share = used.mean()
        flag = 0.0 if share in (0.0, 1.0) else -(share * math.log2(share) + (1 - share) * math.log2(1 - share))
        return used.size * flag + used.sum() * math.log2(self.entries)


@contextlib.contextmanager
def trial_tool(books: Codebooks | None, variant: str):
    """Route the transform coder's block (or initial sample) coding through the trial tool."""
    saved = transform_coder.code_block, transform_coder.quantise_initial
    if books is not None:
        books.choices = []
        if variant == "rap":
            transform_coder.quantise_initial = books.quantise_initial(saved[1])
        else:
            transform_coder.code_block = books.code_block(saved[0])
    try:
        yield
    finally:
        transform_coder.code_block, transform_coder.quantise_initial = saved


def point(clip, qp: int, rap_interval: float, books: Codebooks | None, variant: str) -> dict:
    params = EncoderParams(mode="transform", qp=qp, layout=family_layouts(clip), rap_interval=rap_interval)
    if books is not None:
        books.mu = params.split or params.rdoq
    with trial_tool(books, variant):
        result = encode(clip.motion, params)
    samples = result.reconstruction if books is None else result.encoder_reconstruction
    m = evaluate(dequantise(samples, result.prepared.steps), clip.reference, skeleton=clip.reference.skeleton,
                 decoded_skeleton=result.decoded_skeleton, length_unit_cm=clip.length_unit_cm)
    side = books.side_bits() if books is not None else 0.0
    used = float(np.mean(books.choices)) if books is not None and books.choices else 0.0
    return {"qp": qp, "bps": (8 * len(result.stream) + side) / clip.duration, "joint_rms_cm": m["joint_rms_cm"],
            "predicted_share": used}


@one_line_errors("prediction_trial", code=1)
def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--variant", choices=("block", "groups", "rap"), default="block")
    ap.add_argument("--entries", type=int, default=256, help="codebook entries (default 256)")
    ap.add_argument("--candidates", type=int, default=4, help="entries tried per block (default 4)")
    ap.add_argument("--margin", type=float, default=40.0,
                    help="extra model bits charged per predicted block in the decision (default 40)")
    ap.add_argument("--rap-interval", type=float, default=10.0, help="seconds (default 10, as the CTC)")
    ap.add_argument("--clips", nargs="*", help="clip names (default: every bandai clip)")
    ap.add_argument("--json", help="write the points to this file")
    args = ap.parse_args()
    paths = [p for p in clip_paths(args.clips) if p.stem.startswith("bandai")]
    if not paths:
        raise MbmcError("the trial runs on Bandai clips only (its root is six DOFs)")
    out, rates = {"machine": machine(), "commit": commit(REPO), "settings": vars(args), "clips": {}}, []
    for path in paths:
        clip = load_clip(path)
        start = time.monotonic()
        books = Codebooks(clip, args.variant, args.entries, args.candidates, args.margin)
        print(f"{clip.name}: codebooks from {books.frames} frames in {time.monotonic() - start:.0f} s",
              file=sys.stderr, flush=True)
        plain = [point(clip, qp, args.rap_interval, None, args.variant) for qp in QPS]
        tried = [point(clip, qp, args.rap_interval, books, args.variant) for qp in QPS]
        bd = bd_rate(plain, tried, "joint").percent
        rates.append(bd)
        out["clips"][clip.name] = {"plain": plain, "trial": tried, "bd_rate_percent": bd}
        print(f"{clip.name}: BD-rate {bd:+.1f}% (joint RMS) against no prediction; predicted share "
              + " ".join(f"qp{p['qp']}:{p['predicted_share']:.2f}" for p in tried), flush=True)
    print(f"mean BD-rate over {len(rates)} clips: {np.mean(rates):+.1f}%")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(out, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
