"""``mbmc eval --stream S.mbmc --reference REF.bvh``: what a stream costs and how far
its decoded motion is from the original.

The reference is prepared exactly as the encoder prepares its input (resampled
to the stream's frame rate, Euler angles unwrapped), so the error measured is
the coding error and not a resampling or wrapping artefact. Metrics are those
of :mod:`mbmc.metrics`; bit rates come from the unit sizes in the stream.
"""

from __future__ import annotations

import argparse
import json
from fractions import Fraction
from pathlib import Path

from ..errors import ParameterError, SkeletonMismatchError

# File length unit -> centimetres, for the stream's length_unit string. BVH
# carries no unit, so streams made from BVH say "unit" and --length-unit-cm
# is the way to give it.
KNOWN_LENGTH_UNITS_CM = {"cm": 1.0, "mm": 0.1, "m": 100.0, "dm": 10.0, "inch": 2.54, "in": 2.54}
TABLE_UNIT_NAMES = ("posture_table", "gesture_table", "table_ref")


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "eval", help="bit rate, SNR, VPSNR and joint error of a stream against its source BVH",
        description="Decode a stream and compare it with the BVH it was coded from: bit rate "
                    "(with and without table units), bits per frame, SNR, VPSNR and joint "
                    "position error (RMS and max, cm).")
    p.add_argument("--stream", required=True, metavar="S.mbmc", help="the coded stream")
    p.add_argument("--reference", required=True, metavar="REF.bvh", help="the original motion")
    p.add_argument("--tables", action="append", metavar="TABLES.mbmc",
                   help="table file(s) the stream references by hash (repeatable)")
    p.add_argument("--length-unit-cm", type=float, default=None,
                   help="centimetres per file length unit, for the joint error (default: from the "
                        "stream's length unit when it is a known one, else 1.0)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..metrics import json_safe
    report = evaluate_stream(args.stream, args.reference, tables=args.tables,
                             length_unit_cm=args.length_unit_cm)
    print(json.dumps(json_safe(report), indent=2) if args.json else format_report(report))
    return 0


def evaluate_stream(stream_path: str, reference_path: str, *, tables=None,
                    length_unit_cm: float | None = None) -> dict:
    """The figures ``eval`` prints, as the dict ``--json`` prints (before json_safe)."""
    from ..decoder.decoder import decode_stream
    from ..errors import naming_file
    from .common import load_tables
    from ..io.bvh import read_bvh
    from ..metrics import dequantise, evaluate
    from ..syntax.units import split_units

    data = Path(stream_path).read_bytes()
    library = load_tables(tables)
    with naming_file(stream_path):
        units = split_units(data, path=stream_path)
        decoded = decode_stream(data, library=library, path=stream_path)
    seq = decoded.seq
    samples = decoded.samples()
    reference = _prepared_reference(read_bvh(reference_path), seq, samples.shape[0], reference_path)
    unit_cm, unit_note = _length_unit_cm(seq.length_unit, length_unit_cm)
    rate = Fraction(seq.frame_rate_num, seq.frame_rate_den)
    duration = samples.shape[0] / float(rate)
    sizes = unit_sizes(data, units)
    total = sum(sizes.values())
    tables_bytes = sum(v for k, v in sizes.items() if k in TABLE_UNIT_NAMES)
    metrics = evaluate(dequantise(samples, seq.dof_steps), reference,
                       length_unit_cm=unit_cm)
    return {
        "stream": stream_path, "reference": reference_path,
        "frames": int(samples.shape[0]), "frame_rate": float(rate), "duration_s": duration,
        "dofs": seq.num_dofs, "stream_bytes": len(data), "unit_bytes": sizes,
        "bits_per_second": 8 * total / duration,
        "bits_per_second_without_tables": 8 * (total - tables_bytes) / duration,
        "bits_per_frame": 8 * total / samples.shape[0],
        "bits_per_frame_without_tables": 8 * (total - tables_bytes) / samples.shape[0],
        "length_unit": seq.length_unit, "length_unit_cm": unit_cm, "length_unit_note": unit_note,
        **{k: metrics[k] for k in ("snr_db", "vpsnr_db", "joint_rms_cm", "joint_max_cm",
                                   "dof_rms_error", "dof_max_error")},
    }


def unit_sizes(data: bytes, units) -> dict[str, int]:
    """Bytes per unit type name, each unit with its header and CRC; the 4-byte
    signature counts as ``signature``."""
    sizes: dict[str, int] = {"signature": units[0].offset if units else len(data)}
    for unit, nxt in zip(units, [*units[1:], None]):
        end = nxt.offset if nxt is not None else len(data)
        sizes[unit.name] = sizes.get(unit.name, 0) + end - unit.offset
    return sizes


def _prepared_reference(motion, seq, frames: int, path: str):
    """The reference as the encoder saw it: at the stream's rate, unwrapped."""
    from ..encoder.prepare import prepare
    rate = seq.frame_rate_num / seq.frame_rate_den
    if list(motion.dof_names) != list(seq.dof_names):
        extra = sorted(set(motion.dof_names) ^ set(seq.dof_names))
        detail = f" (differing: {', '.join(extra[:5])})" if extra else " (same names, other order)"
        raise SkeletonMismatchError(f"the reference has {len(motion.dof_names)} DOFs, the stream "
                                    f"{seq.num_dofs}, and their names differ{detail}", path=path)
    prepared = prepare(motion, frame_rate=rate)
    if prepared.num_frames != frames and abs(motion.frame_rate - rate) <= 1e-3 * rate:
        # The encoder kept the input rate (--frame-rate 0); the stream's rate
        # is that rate as a fraction, which may differ in the last digits.
        prepared = prepare(motion, frame_rate=None)
    if prepared.num_frames != frames:
        raise ParameterError(f"the reference gives {prepared.num_frames} frames at {rate:g} Hz, the "
                             f"stream decodes to {frames}: not the motion this stream was coded from",
                             path=path)
    return prepared.motion


def _length_unit_cm(unit: str, given: float | None) -> tuple[float, str]:
    if given is not None:
        if not given > 0:
            raise ParameterError(f"--length-unit-cm must be > 0, got {given}")
        return given, "given"
    if unit in KNOWN_LENGTH_UNITS_CM:
        return KNOWN_LENGTH_UNITS_CM[unit], f"from the stream's length unit {unit!r}"
    return 1.0, f"assumed (the stream's length unit is {unit!r}; pass --length-unit-cm)"


def format_report(r: dict) -> str:
    def db(v) -> str:
        return "inf (exact)" if v == float("inf") else f"{v:.2f} dB"

    def cm(v) -> str:
        return "n/a" if v is None else f"{v:.3f} cm"

    lines = [
        f"stream:        {r['stream']} ({r['stream_bytes']} bytes)",
        f"frames:        {r['frames']} at {r['frame_rate']:.6g} Hz ({r['duration_s']:.3f} s), {r['dofs']} DOFs",
        f"bit rate:      {r['bits_per_second']:.1f} bit/s, {r['bits_per_second_without_tables']:.1f} bit/s "
        f"without table units",
        f"bits/frame:    {r['bits_per_frame']:.1f}, {r['bits_per_frame_without_tables']:.1f} without table units",
        f"SNR:           {db(r['snr_db'])}",
        f"VPSNR:         {db(r['vpsnr_db'])}",
        f"joint error:   RMS {cm(r['joint_rms_cm'])}, max {cm(r['joint_max_cm'])} "
        f"(1 length unit = {r['length_unit_cm']:g} cm, {r['length_unit_note']})",
        "unit bytes:    " + ", ".join(f"{k} {v}" for k, v in r["unit_bytes"].items()),
    ]
    return "\n".join(lines)

