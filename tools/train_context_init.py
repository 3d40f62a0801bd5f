#!/usr/bin/env python3
"""Train the initial states of the transform contexts (Annex B.4, clause 9.9.1) on the
corpus, and write reference/mbmc/decoder/transform_context_init.py.

    python tools/train_context_init.py [--corpus DIR] [--per-family N] [--seconds S] [--jobs J]
    python tools/train_context_init.py --check   # exit 1 if the module differs from a new run

Every corpus clip whose SHA-256 equals a test clip of ../shared/mocap is left out, so no
CTC clip trains the table. Each training clip (its first S seconds) is coded in transform
mode at every CTC qp with a random access point every 2 s, and the bits each context codes
after each restart are recorded. The coded levels depend on the table in force, a little:
the encoder prices its levels with the contexts (encoder.rate_model), which start from it.
A run therefore trains against the encoder as it codes with the current table, and --check
tells whether the table is what such a run gives (a fixed point), not only whether the
corpus changed. Per context the tool then chooses the initial (p, n) that minimises the
bits the adaptation of 9.2 spends on the first 256 bits after a restart, over a grid of n
and of p around the observed early frequency; a context whose trained state saves fewer
than --min-gain bits over the whole training set keeps the fresh state of 9.2, which keeps
the table to the contexts that matter.
"""

from __future__ import annotations

import argparse
import hashlib
import os
import sys
from collections import defaultdict
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "reference"))
OUT = ROOT / "reference" / "mbmc" / "decoder" / "transform_context_init.py"
MOCAP = Path(os.environ.get("MBMC_MOCAP_DIR", ROOT.parent / "shared" / "mocap"))
CORPUS = Path(os.environ.get("MBMC_CORPUS_DIR", Path.home() / ".cache" / "mbmc" / "corpus"))
FAMILIES = (("bandai", 30), ("cmu_daz", 16), ("manipnet", 9))
RAP_SECONDS = 2.0
HORIZON = 256          # bits after a restart that the choice of initial state is judged on
MAX_EPOCHS = 600       # restarts per context the search uses (a fixed subsample when more)
N_GRID = (0, 1, 2, 3, 4, 6, 8, 11, 16, 22, 32, 45, 62)
P_OFFSETS = np.linspace(-1.5, 1.5, 7)   # log-odds around the observed early frequency


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def training_clips(corpus: Path, per_family: int) -> list[Path]:
    """Every k-th clip of each corpus family, without any clip equal to a test clip."""
    test = {_sha256(p) for p in MOCAP.glob("*.bvh")}
    picked = []
    for family, default in FAMILIES:
        paths = sorted((corpus / family).rglob("*.bvh"))
        paths = [p for p in paths if _sha256(p) not in test]
        n = per_family or default
        picked += paths[::max(1, len(paths) // n)][:n]
    return picked


class Recorder:
    """Stands in for the range encoder: records each context-coded bit under its context's
    name (model, 'p', k) or (model, 's', k, i); bypass bits are not modelled."""

    def __init__(self) -> None:
        self.names: dict[int, tuple] = {}
        self.epoch: dict[tuple, bytearray] = {}

    def restart(self, state) -> None:
        from mbmc.decoder.transform import transform_models
        self.names.clear()
        self.epoch = defaultdict(bytearray)
        for m, model in enumerate(transform_models(state)):
            for k, ctx in enumerate(model.prefix):
                self.names[id(ctx)] = (m, "p", k)
            for k, row in enumerate(model.suffix):
                for i, ctx in enumerate(row):
                    self.names[id(ctx)] = (m, "s", k, i)

    def encode_bit(self, ctx, bit: int) -> None:
        self.epoch[self.names[id(ctx)]].append(bit)

    def encode_bypass(self, bit: int) -> None:
        pass


def record_clip(path: str, seconds: float) -> list[dict]:
    """The bits of every restart epoch of one clip at every CTC qp."""
    from mbmc.ctc.configs import TRANSFORM_QP
    from mbmc.decoder.transform import TransformState
    from mbmc.encoder.encode import encode
    from mbmc.encoder.params import EncoderParams
    from mbmc.encoder.stream_writer import write_transform_levels
    from mbmc.entropy.binarization_encoder import encode_svlc
    from mbmc.io.bvh import read_bvh
    motion = read_bvh(path)
    frames = int(seconds * motion.frame_rate)
    if motion.num_frames > frames:
        motion = replace(motion, values=motion.values[:frames])
    epochs = []
    for qp in TRANSFORM_QP:
        params = EncoderParams(mode="transform", qp=qp, rap_interval=RAP_SECONDS, layout=None)
        result = encode(motion, params)
        coded = result.coded[0]
        raps = dict(coded.initial)
        rec, frame = Recorder(), 0
        state = TransformState(len(result.layout.groups[0].dofs))
        for s in coded.segments:
            if frame in raps:
                if frame:
                    epochs.append(dict(rec.epoch))
                state = TransformState(len(result.layout.groups[0].dofs))
                rec.restart(state)
                for v, kind in zip(raps[frame], result.layout.groups[0].dof_kinds, strict=True):
                    encode_svlc(rec, state.initial[kind], int(v))
            write_transform_levels(rec, state, s.levels)
            frame += s.lag
        epochs.append(dict(rec.epoch))
    return [{k: bytes(v) for k, v in e.items()} for e in epochs]


def simulate(bits: np.ndarray, mask: np.ndarray, p0: np.ndarray, n0: np.ndarray) -> np.ndarray:
    """Bits spent (-log2 of the coded bit's probability) by the adaptation of 9.2 from each
    candidate initial state (p0[c], n0[c]) over the epochs bits (E, T) where mask is set."""
    p = np.repeat(p0[:, None], bits.shape[0], 1).astype(np.int64)
    n = np.repeat(n0[:, None], bits.shape[0], 1).astype(np.int64)
    cost = np.zeros(len(p0))
    for t in range(bits.shape[1]):
        bit, live = bits[None, :, t], mask[None, :, t]
        cost += np.sum(np.where(live, -np.log2(np.where(bit == 0, p, 32768 - p) / 32768.0), 0.0), axis=1)
        d = n + 2
        adapted = np.clip(np.where(bit == 0, p + (32768 - p) // d, p - p // d), 32, 32768 - 32)
        p = np.where(live, adapted, p)
        n = np.where(live, np.minimum(n + 1, 62), n)
    return cost


def _padded(seqs: list[bytes], horizon: int) -> tuple[np.ndarray, np.ndarray]:
    width = min(horizon, max(len(s) for s in seqs))
    bits = np.zeros((len(seqs), width), np.uint8)
    mask = np.zeros((len(seqs), width), bool)
    for e, s in enumerate(seqs):
        k = min(width, len(s))
        bits[e, :k] = np.frombuffer(s[:k], np.uint8)
        mask[e, :k] = True
    return bits, mask


def train_context(seqs: list[bytes]) -> tuple[int, int, float]:
    """(p, n, bits saved against the fresh state) of one context's restart epochs."""
    if len(seqs) > MAX_EPOCHS:
        pick = np.random.default_rng(len(seqs)).choice(len(seqs), MAX_EPOCHS, replace=False)
        seqs = [seqs[i] for i in sorted(pick)]
    bits, mask = _padded(seqs, HORIZON)
    early = bits[:, :32][mask[:, :32]]
    f0 = (np.sum(early == 0) + 0.5) / (early.size + 1.0)
    ps = np.clip(np.rint(32768 / (1 + np.exp(-(np.log(f0 / (1 - f0)) + P_OFFSETS)))), 32, 32768 - 32)
    grid_p, grid_n = (a.ravel() for a in np.meshgrid(ps, np.array(N_GRID), indexing="ij"))
    cost = simulate(bits, mask, np.append(grid_p, 16384), np.append(grid_n, 0))
    best = int(np.argmin(cost[:-1]))
    return int(grid_p[best]), int(grid_n[best]), float(cost[-1] - cost[best])


def render(table: dict, clips: list[Path], args) -> str:
    prefix = sorted((m, k, p, n) for (m, kind, k, *i), (p, n) in table.items() if kind == "p")
    suffix = sorted((m, k, i[0], p, n) for (m, kind, k, *i), (p, n) in table.items() if kind == "s")
    digest = hashlib.sha256("\n".join(sorted(_sha256(c) for c in clips)).encode()).hexdigest()[:16]
    lines = [
        '"""Trained initial states of the transform contexts (Annex B.4, clause 9.9.1). Normative.',
        "",
        "GENERATED by tools/train_context_init.py: do not edit. Trained on "
        f"{len(clips)} corpus clips (first {args.seconds:g} s each,",
        f"SHA-256 set digest {digest}), none of them a CTC test clip; min gain {args.min_gain:g} bits.",
        '"""',
        "",
        "# (model, k, p, n): the context prefix[k] of transform model `model` starts with p and n",
        "PREFIX_INIT = (",
    ]
    lines += [f"    ({m}, {k}, {p}, {n})," for m, k, p, n in prefix]
    lines += [")", "", "# (model, k, i, p, n): the context suffix[k][i] of transform model `model`", "SUFFIX_INIT = ("]
    lines += [f"    ({m}, {k}, {i}, {p}, {n})," for m, k, i, p, n in suffix]
    lines += [")", ""]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--corpus", type=Path, default=CORPUS, help="the unpacked corpus (default %(default)s)")
    ap.add_argument("--per-family", type=int, default=0, help="clips per corpus family (default 30/16/9)")
    ap.add_argument("--seconds", type=float, default=30.0, help="seconds of each clip (default %(default)s)")
    ap.add_argument("--min-gain", type=float, default=100.0, help="bits a trained state must save (default %(default)s)")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--check", action="store_true", help="exit 1 if the module differs from this run")
    args = ap.parse_args(argv)
    if not args.corpus.is_dir():
        print(f"train_context_init: no corpus at {args.corpus}; unpack ../shared/corpus there", file=sys.stderr)
        return 2
    clips = training_clips(args.corpus, args.per_family)
    records: dict[tuple, list[bytes]] = defaultdict(list)
    with ProcessPoolExecutor(args.jobs) as pool:
        for n, epochs in enumerate(pool.map(record_clip, map(str, clips), [args.seconds] * len(clips)), 1):
            for epoch in epochs:
                for name, bits in epoch.items():
                    records[name].append(bits)
            print(f"recorded {n}/{len(clips)}: {clips[n - 1].name}", file=sys.stderr, flush=True)
    names = sorted(records)
    with ProcessPoolExecutor(args.jobs) as pool:
        trained = list(pool.map(train_context, [records[k] for k in names], chunksize=16))
    table = {k: (p, n) for k, (p, n, gain) in zip(names, trained) if gain >= args.min_gain}
    saved = sum(g for _, _, g in trained if g >= args.min_gain)
    print(f"{len(table)} of {len(names)} contexts trained; {saved:.0f} bits saved on the training set "
          f"(first {HORIZON} bits after each restart)", file=sys.stderr)
    text = render(table, clips, args)
    if args.check:
        same = OUT.is_file() and OUT.read_text() == text
        print("transform context table matches its training" if same else f"{OUT} differs from a new training run")
        return 0 if same else 1
    OUT.write_text(text)
    print(f"wrote {OUT}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
