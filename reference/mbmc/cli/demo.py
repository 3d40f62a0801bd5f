"""``mbmc demo``: the main job on built-in data, end to end.

For every built-in motion: write it as BVH and as the EXR of its quantised
samples; train tables on the motion itself (as ``mbmc encode`` does
without ``--tables``) or, with ``--tables others``, on the other built-in
motions only; encode it in each mode (posture, gesture, hybrid, and a
mixed stream); decode every stream with the reference decoder, check the
decoder's output equals the encoder's reconstruction, write the decoded
EXR and BVH, and print bit rates and errors.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

DEMO_MODES = {
    "posture": {"mode": "posture"},
    "gesture": {"mode": "gesture"},
    "hybrid": {"mode": "hybrid"},
    "mixed": {"mode": "gesture", "group_modes": {"torso": "hybrid", "default": "gesture"}},
    "transform": {"mode": "transform"},
}


def register(subparsers) -> None:
    p = subparsers.add_parser("demo", help="run the whole codec on the built-in motions",
                              description=__doc__.splitlines()[0])
    p.add_argument("--out", default="out", help="folder for the files it writes (default ./out)")
    p.add_argument("--motions", default="walk,wave,dance,counting",
                   help="comma-separated built-in motions (default all)")
    p.add_argument("--modes", default=",".join(DEMO_MODES), help="comma-separated modes (default all)")
    p.add_argument("--tables", choices=["own", "others"], default="own",
                   help="train tables on the motion itself (default) or only on the other built-in "
                        "motions (how tables generalise)")
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..decoder.decoder import decode_stream
    from ..encoder.encode import encode
    from ..encoder.params import EncoderParams
    from ..encoder.prepare import prepare, step_value
    from ..encoder.training import train_tables
    from ..errors import ParameterError
    from ..io.atomic import write_bytes_atomic
    from ..io.bvh import write_bvh
    from ..io.decoded import write_decoded
    from ..io.exr import write_samples_exr
    from ..metrics import evaluate
    from ..motion.builtin import BUILTIN_MOTIONS, builtin_motion
    from .progress import Progress

    names = [n for n in args.motions.split(",") if n]
    modes = [m for m in args.modes.split(",") if m]
    for n in names:
        if n not in BUILTIN_MOTIONS:
            raise ParameterError(f"unknown built-in motion {n!r}")
    for m in modes:
        if m not in DEMO_MODES:
            raise ParameterError(f"unknown demo mode {m!r}; choose from {', '.join(DEMO_MODES)}")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    motions = {n: builtin_motion(n) for n in BUILTIN_MOTIONS}
    prepared = {n: prepare(m) for n, m in motions.items()}
    rows = []
    progress = Progress("demo", len(names) * len(modes), enabled=not args.json)
    for name in names:
        write_bvh(motions[name], out / f"{name}.bvh")
        p = prepared[name]
        write_samples_exr(out / f"{name}.input.exr", p.samples.astype(np.int32),
                          dof_names=p.motion.dof_names, dof_units=p.motion.dof_units,
                          dof_steps=[step_value(s) for s in p.steps],
                          frame_rate_num=p.frame_rate.numerator, frame_rate_den=p.frame_rate.denominator)
        training = [p] if args.tables == "own" else [prepared[n] for n in BUILTIN_MOTIONS if n != name]
        for mode in modes:
            params = EncoderParams(**DEMO_MODES[mode])
            group_modes = [params.mode_of(g) for g in p.group_names]
            start = time.perf_counter()
            tables = train_tables(training, params, group_modes)
            result = encode(motions[name], params, tables=tables, prepared=p)
            encode_s = time.perf_counter() - start
            stream_path = out / f"{name}.{mode}.mbmc"
            write_bytes_atomic(stream_path, result.stream)
            start = time.perf_counter()
            decoded = decode_stream(result.stream, library=result.library)
            decode_s = time.perf_counter() - start
            samples = decoded.samples()
            if not np.array_equal(samples, result.reconstruction):
                raise AssertionError(f"{stream_path}: decoder output differs from the encoder's reconstruction")
            write_decoded(str(out / f"{name}.{mode}.decoded.exr"), decoded.seq, samples)
            write_decoded(str(out / f"{name}.{mode}.decoded.bvh"), decoded.seq, samples)
            m = evaluate(result, motions[name])  # against the motion as given, not the prepared input
            rows.append({"motion": name, "mode": mode, "bytes": len(result.stream),
                         "bits_per_second": round(result.bits_per_second(), 1),
                         "bits_per_second_without_tables": round(result.bits_per_second(with_tables=False), 1),
                         "segment_bits_per_second": round(8 * result.unit_bytes.get("segments", 0) / result.duration, 1),
                         "vpsnr_db": _r(m["vpsnr_db"]), "snr_db": _r(m["snr_db"]),
                         "joint_rms_cm": _r(m["joint_rms_cm"]), "joint_max_cm": _r(m["joint_max_cm"]),
                         "encode_x_realtime": round(result.duration / encode_s, 1),
                         "decode_x_realtime": round(result.duration / decode_s, 1)})
            progress.update(len(rows), f"{name} {mode}")
    progress.done()
    if args.json:
        print(json.dumps(rows, indent=2))
    else:
        _print_table(rows, out, args.tables)
    return 0


def _r(x):
    return None if x is None or not np.isfinite(x) else round(float(x), 2)


def _print_table(rows: list[dict], out: Path, tables: str) -> None:
    head = f"{'motion':<9} {'mode':<8} {'bytes':>7} {'bit/s':>8} {'w/o tab':>8} {'segm.':>7} " \
           f"{'VPSNR':>6} {'SNR':>6} {'jointRMS':>8} {'enc x':>6} {'dec x':>6}"
    print(head)
    print("-" * len(head))
    for r in rows:
        print(f"{r['motion']:<9} {r['mode']:<8} {r['bytes']:>7} {r['bits_per_second']:>8.0f} "
              f"{r['bits_per_second_without_tables']:>8.0f} {r['segment_bits_per_second']:>7.0f} "
              f"{_f(r['vpsnr_db']):>6} {_f(r['snr_db']):>6} {_f(r['joint_rms_cm']):>8} "
              f"{r['encode_x_realtime']:>6} {r['decode_x_realtime']:>6}")
    print(f"\nbit/s: whole stream; w/o tab: without table units; segm.: segment data only. "
          f"VPSNR/SNR in dB, joint RMS in cm; enc/dec x: speed as multiples of real time.\n"
          f"Tables were trained on {'each motion itself' if tables == 'own' else 'the other built-in motions'}"
          f" and embedded. Files are in {out}/.")


def _f(x) -> str:
    return "-" if x is None else f"{x:.1f}"
