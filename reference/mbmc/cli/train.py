"""``mbmc train``: posture (and gesture) tables from training clips, as a table file."""

from __future__ import annotations

from ..errors import ParameterError
from ..io.atomic import write_bytes_atomic
from .common import add_encoder_options, encoder_params, load_motion, print_result


def register(subparsers) -> None:
    p = subparsers.add_parser("train", help="build posture/gesture tables from training clips",
                              description="Build the tables of seed 8.4.1/8.4.2 from clips of one skeleton "
                                          "and write them as a table file for 'mbmc encode --tables'.")
    p.add_argument("clips", nargs="+", metavar="CLIP.bvh", help="training clips (one skeleton) or builtin:NAME")
    p.add_argument("-o", "--output", required=True, metavar="TABLES.mbmc")
    add_encoder_options(p, training=True)
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..encoder.input_checks import check_skeleton_fits
    from ..encoder.prepare import prepare
    from ..encoder.table_file import table_file_bytes
    from ..encoder.training import train_tables
    from .progress import Progress
    params = encoder_params(args)
    progress = Progress("preparing clips", len(args.clips))
    prepared = []
    for i, clip in enumerate(args.clips):
        motion = load_motion(clip)
        check_skeleton_fits(motion, with_skeleton=params.include_skeleton)   # before any training
        prepared.append(prepare(motion, frame_rate=params.frame_rate))
        progress.update(i + 1)
    progress.done()
    modes = [params.mode_of(n) for n in prepared[0].group_names]
    tables = train_tables(prepared, params, modes)
    if not tables.posture:
        raise ParameterError("no group needs a table in this mode")
    data = table_file_bytes(tables, prepared[0], params, modes)
    write_bytes_atomic(args.output, data)
    print_result({"output": args.output, "bytes": len(data), "clips": len(prepared),
                  "training_frames": sum(p.num_frames for p in prepared),
                  "posture_entries": {k: int(v.shape[0]) for k, v in tables.posture.items()},
                  "gesture_entries": {k: int(v.shape[0]) for k, v in tables.gesture.items()}}, args.json)
    return 0
