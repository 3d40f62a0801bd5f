"""``mbmc eval --stream S.mbmc --reference REF.bvh``: what a stream costs and how far
its decoded motion is from the original.

The reference is the input as the user gave it: the BVH file's own samples at
the stream's coded instants (plain decimation when the stream's rate divides
the file's, else the unfiltered cubic of
:func:`mbmc.motion.signal.sample_original`), with no low-pass filter and no
change of Euler branch. Joint position error (cm, by forward kinematics) is
the headline; position VPSNR is the smoothness measure that Euler branches
cannot move; DOF-space SNR and VPSNR compare with the file's own angles under
the wrap rule of :mod:`mbmc.metrics`. ``--prepared-reference`` adds the same
figures against the encoder's prepared input (filtered, Euler-continuous),
labelled as such. Bit rates come from the unit sizes in the stream.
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
METRIC_KEYS = ("joint_rms_cm", "joint_max_cm", "position_vpsnr_db", "snr_db", "vpsnr_db",
               "dof_rms_error", "dof_max_error")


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
    p.add_argument("--prepared-reference", action="store_true",
                   help="also report the figures against the encoder's prepared input (low-pass "
                        "filtered, Euler-continuous), labelled as such")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..metrics import json_safe
    report = evaluate_stream(args.stream, args.reference, tables=args.tables,
                             length_unit_cm=args.length_unit_cm,
                             prepared_reference=args.prepared_reference)
    print(json.dumps(json_safe(report), indent=2) if args.json else format_report(report))
    return 0


def evaluate_stream(stream_path: str, reference_path: str, *, tables=None,
                    length_unit_cm: float | None = None, prepared_reference: bool = False) -> dict:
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
    motion = read_bvh(reference_path)
    reference = _original_reference(motion, seq, samples.shape[0], reference_path)
    reference_note = _reference_note(motion.frame_rate, reference.frame_rate)
    unit_cm, unit_note = _length_unit_cm(seq.length_unit, length_unit_cm)
    rate = Fraction(seq.frame_rate_num, seq.frame_rate_den)
    duration = samples.shape[0] / float(rate)
    sizes = unit_sizes(data, units)
    total = sum(sizes.values())
    tables_bytes = sum(v for k, v in sizes.items() if k in TABLE_UNIT_NAMES)
    values = dequantise(samples, seq.dof_steps)
    metrics = evaluate(values, reference, length_unit_cm=unit_cm)
    report = {
        "stream": stream_path, "reference": reference_path,
        "frames": int(samples.shape[0]), "frame_rate": float(rate), "duration_s": duration,
        "dofs": seq.num_dofs, "stream_bytes": len(data), "unit_bytes": sizes,
        "bits_per_second": 8 * total / duration,
        "bits_per_second_without_tables": 8 * (total - tables_bytes) / duration,
        "bits_per_frame": 8 * total / samples.shape[0],
        "bits_per_frame_without_tables": 8 * (total - tables_bytes) / samples.shape[0],
        "length_unit": seq.length_unit, "length_unit_cm": unit_cm, "length_unit_note": unit_note,
        "reference": "the file's samples at the coded instants (" + reference_note + ")",
        **{k: metrics[k] for k in METRIC_KEYS},
    }
    if prepared_reference:
        prepared = _prepared_reference(motion, seq, samples.shape[0], reference_path)
        report["prepared_reference"] = {k: v for k, v in evaluate(values, prepared, length_unit_cm=unit_cm).items()
                                        if k in METRIC_KEYS}
    return report


def unit_sizes(data: bytes, units) -> dict[str, int]:
    """Bytes per unit type name, each unit with its header and CRC; the 4-byte
    signature counts as ``signature``."""
    sizes: dict[str, int] = {"signature": units[0].offset if units else len(data)}
    for unit, nxt in zip(units, [*units[1:], None]):
        end = nxt.offset if nxt is not None else len(data)
        sizes[unit.name] = sizes.get(unit.name, 0) + end - unit.offset
    return sizes


def _check_names(motion, seq, path: str) -> None:
    if list(motion.dof_names) != list(seq.dof_names):
        extra = sorted(set(motion.dof_names) ^ set(seq.dof_names))
        detail = f" (differing: {', '.join(extra[:5])})" if extra else " (same names, other order)"
        raise SkeletonMismatchError(f"the reference has {len(motion.dof_names)} DOFs, the stream "
                                    f"{seq.num_dofs}, and their names differ{detail}", path=path)


def _check_frames(reference, frames: int, rate: float, path: str) -> None:
    if reference.num_frames != frames:
        raise ParameterError(f"the reference gives {reference.num_frames} frames at {rate:g} Hz, the "
                             f"stream decodes to {frames}: not the motion this stream was coded from",
                             path=path)


def _original_reference(motion, seq, frames: int, path: str):
    """The file's own samples at the stream's coded instants (module docstring)."""
    from ..motion.signal import sample_original
    _check_names(motion, seq, path)
    rate = seq.frame_rate_num / seq.frame_rate_den
    reference = sample_original(motion, rate)
    if reference.num_frames != frames and abs(motion.frame_rate - rate) <= 1e-3 * rate:
        # The encoder kept the input rate (--frame-rate 0); the stream's rate
        # is that rate as a fraction, which may differ in the last digits.
        reference = motion
    _check_frames(reference, frames, rate, path)
    return reference


def _reference_note(file_rate: float, coded_rate: float) -> str:
    from ..motion.signal import RATIO_TOLERANCE
    ratio = file_rate / coded_rate
    if abs(ratio - 1) <= RATIO_TOLERANCE:
        return "every frame"
    if abs(ratio - round(ratio)) <= RATIO_TOLERANCE * ratio:
        return f"every {round(ratio)}th frame, no filter"
    return f"{file_rate:g} Hz to {coded_rate:g} Hz by an unfiltered Catmull-Rom cubic"


def _prepared_reference(motion, seq, frames: int, path: str):
    """The reference as the encoder saw it: at the stream's rate, filtered, unwrapped."""
    from ..encoder.prepare import prepare
    _check_names(motion, seq, path)
    rate = seq.frame_rate_num / seq.frame_rate_den
    prepared = prepare(motion, frame_rate=rate)
    if prepared.num_frames != frames and abs(motion.frame_rate - rate) <= 1e-3 * rate:
        prepared = prepare(motion, frame_rate=None)
    _check_frames(prepared, frames, rate, path)
    return prepared


def _length_unit_cm(unit: str, given: float | None) -> tuple[float, str]:
    if given is not None:
        if not given > 0:
            raise ParameterError(f"--length-unit-cm must be > 0, got {given}")
        return given, "given"
    if unit in KNOWN_LENGTH_UNITS_CM:
        return KNOWN_LENGTH_UNITS_CM[unit], f"from the stream's length unit {unit!r}"
    return 1.0, f"assumed (the stream's length unit is {unit!r}; pass --length-unit-cm)"


def format_report(r: dict) -> str:
    lines = [
        f"stream:        {r['stream']} ({r['stream_bytes']} bytes)",
        f"frames:        {r['frames']} at {r['frame_rate']:.6g} Hz ({r['duration_s']:.3f} s), {r['dofs']} DOFs",
        f"bit rate:      {r['bits_per_second']:.1f} bit/s, {r['bits_per_second_without_tables']:.1f} bit/s "
        f"without table units",
        f"bits/frame:    {r['bits_per_frame']:.1f}, {r['bits_per_frame_without_tables']:.1f} without table units",
        f"reference:     {r['reference']}",
        *_metric_lines(r, ""),
        f"               (1 length unit = {r['length_unit_cm']:g} cm, {r['length_unit_note']})",
    ]
    if "prepared_reference" in r:
        lines += ["against the encoder's prepared input (filtered, Euler-continuous; not the file):",
                  *_metric_lines(r["prepared_reference"], "  ")]
    lines.append("unit bytes:    " + ", ".join(f"{k} {v}" for k, v in r["unit_bytes"].items()))
    return "\n".join(lines)


def _metric_lines(r: dict, indent: str) -> list[str]:
    def db(v) -> str:
        return "n/a" if v is None else "inf (exact)" if v == float("inf") else f"{v:.2f} dB"

    def cm(v) -> str:
        return "n/a" if v is None else f"{v:.3f} cm"

    return [f"{indent}joint error:   RMS {cm(r['joint_rms_cm'])}, max {cm(r['joint_max_cm'])}",
            f"{indent}pos. VPSNR:    {db(r['position_vpsnr_db'])}",
            f"{indent}SNR:           {db(r['snr_db'])} (DOFs)",
            f"{indent}VPSNR:         {db(r['vpsnr_db'])} (DOFs)"]
