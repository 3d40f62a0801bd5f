"""``mbmc encode``: a BVH clip (or a built-in motion) to an MBMC stream."""

from __future__ import annotations

import sys

from ..io.atomic import write_bytes_atomic
from .common import add_encoder_options, encoder_params, load_motion, print_result


def register(subparsers) -> None:
    p = subparsers.add_parser("encode", help="encode a BVH clip to an .mbmc stream",
                              description="Encode a BVH clip (or builtin:walk|wave|dance|counting) in "
                                          "posture, gesture or hybrid mode. Without --tables, tables "
                                          "are trained on the input itself and embedded.")
    p.add_argument("input", metavar="IN", help="BVH file or builtin:NAME")
    p.add_argument("-o", "--output", required=True, metavar="OUT.mbmc", help="stream to write")
    p.add_argument("--tables", action="append", metavar="TABLES.mbmc",
                   help="table file(s) from 'mbmc train' (repeatable)")
    add_encoder_options(p)
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..encoder.encode import encode
    from ..encoder.input_checks import check_skeleton_fits
    from ..encoder.prepare import prepare
    from ..encoder.table_file import merge_table_files
    from .progress import Stages
    params = encoder_params(args)
    stages = Stages("mbmc encode")
    with stages.step(f"reading {args.input}"):
        motion = load_motion(args.input)
    check_skeleton_fits(motion, with_skeleton=params.include_skeleton)
    tables, _ = merge_table_files(args.tables)
    with stages.step("preparing (resampling, quantising)"):
        prepared = prepare(motion, frame_rate=params.frame_rate)
    library_layout = None
    if getattr(args, "layout", "auto") == "auto" and params.mode == "transform" and not params.group_modes \
            and params.include_skeleton:
        from ..encoder.layout_library import find_layouts
        library_layout = find_layouts(prepared) or None
        if library_layout:
            params.layout = tuple(ref for ref, _ in library_layout)
    if args.target_rate is not None or args.target_error is not None:
        from ..encoder.rate_control import encode_to_target
        with stages.step("choosing the qp for the target"):
            result = encode_to_target(motion, params, target_rate=args.target_rate,
                                      target_error=args.target_error, length_unit_cm=args.length_unit_cm,
                                      tables=tables, progress=lambda line: print(f"mbmc encode: {line}",
                                                                                 file=sys.stderr))
    else:
        # encode() trains the tables (unless given), codes every group and checks
        # the stream with the reference decoder; it reports nothing while it runs.
        with stages.step("training tables, coding and verifying" if tables is None else "coding and verifying"):
            result = encode(motion, params, tables=tables, prepared=prepared)
    if library_layout:
        library_layout = next(path for ref, path in library_layout if ref.name == result.layout.layout_hash)
        print(f"mbmc encode: naming the layout of {library_layout} (layout library) by hash; "
              f"decoders need that file too (--layout none carries it in the header)", file=sys.stderr)
    with stages.step(f"writing {args.output}"):
        write_bytes_atomic(args.output, result.stream)
    stages.done()
    print_result({**summary(result, args.output),
                  **({"layout_file": str(library_layout)} if library_layout else {})}, args.json)
    return 0


def summary(result, path: str) -> dict:
    modes = sorted({g.mode for g in result.layout.groups})
    from ..syntax.levels import MODE_NAMES
    return {
        "output": path,
        "bytes": len(result.stream),
        "frames": result.prepared.num_frames,
        "frame_rate": float(result.prepared.frame_rate),
        "duration_s": round(result.duration, 3),
        "profile": result.layout.profile,
        "level": result.layout.level,
        "qp": result.layout.groups[0].base_qp if any(g.mode == 3 for g in result.layout.groups) else None,
        "modes": ",".join(MODE_NAMES[m] for m in modes),
        "bits_per_second": round(result.bits_per_second(), 1),
        "bits_per_second_without_tables": round(result.bits_per_second(with_tables=False), 1),
        "segment_bits_per_second": round(8 * result.unit_bytes.get("segments", 0) / result.duration, 1),
        "unit_bytes": result.unit_bytes,
    }
