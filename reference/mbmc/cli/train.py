"""``mbmc train``: a model (every table the modes need) from clips and folders of
clips of one skeleton, as a table file."""

from __future__ import annotations

import time

from ..errors import ParameterError
from ..io.atomic import write_bytes_atomic
from .common import add_encoder_options, encoder_params, print_result


def register(subparsers) -> None:
    p = subparsers.add_parser("train", help="train a model (posture/gesture tables) from clips and folders",
                              description="Build the tables of seed 8.4.1/8.4.2 from clips of one skeleton "
                                          "and write them as a table file for 'mbmc encode --tables'. A "
                                          "folder stands for every .bvh file below it, in path order. The "
                                          "model's size is --max-entries (posture) and --gesture-entries "
                                          "(gesture) per group; --mode gesture trains both kinds, a model for "
                                          "every mode.")
    p.add_argument("clips", nargs="+", metavar="DIR_OR_CLIP",
                   help="training clips (one skeleton), folders of them, or builtin:NAME")
    p.add_argument("-o", "--output", required=True, metavar="MODEL.mbmc")
    add_encoder_options(p, training=True)
    p.add_argument("--level", type=int, choices=[1, 2, 3],
                   help="level the file must fit: tables are trained smaller when they would not "
                        "(default: the lowest level that holds the tables)")
    add_cluster_options(p)
    p.add_argument("--clip-candidates", action="store_true",
                   help="thin each clip to its own table candidates before the corpus-wide pass: "
                        "memory for candidates, not frames (for corpora larger than one machine)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=run)


def add_cluster_options(p) -> None:
    g = p.add_mutually_exclusive_group()
    g.add_argument("--workers", type=int, metavar="N",
                   help="run the per-clip work on a local Dask cluster of N worker processes "
                        "(needs mbmc[cluster]; results are the same for any N)")
    g.add_argument("--scheduler", metavar="ADDRESS",
                   help="run the per-clip work on the Dask scheduler at ADDRESS (tcp://host:8786); "
                        "clips must be at the same paths on the workers")


def run(args) -> int:
    from ..encoder.cluster import make_runner, train_corpus
    from ..encoder.corpus import collect_clips
    from .progress import Progress
    from ..encoder.table_file import table_file_bytes, table_file_level
    params = encoder_params(args)
    params.level = args.level
    if args.workers is not None and args.workers < 1:
        raise ParameterError(f"--workers must be >= 1, got {args.workers}")
    clips = collect_clips(args.clips)
    start = time.monotonic()
    runner = make_runner(args.workers, args.scheduler)
    try:
        if args.level is not None:
            from ..syntax.levels import LEVELS
            limits = LEVELS[args.level]
            params.max_posture_entries = min(params.max_posture_entries, limits.MaxPostureEntries)
            params.max_gesture_entries = min(params.max_gesture_entries, limits.MaxGestureEntries)
        model = train_corpus(clips, params, runner, clip_candidates=args.clip_candidates,
                             progress=Progress)
        if not model.tables.posture:
            raise ParameterError("no group needs a table in this mode")
        data = _fitted_file(model, params, table_file_bytes)
    finally:
        runner.close()
    write_bytes_atomic(args.output, data)
    tables = model.tables
    print_result({"output": args.output, "bytes": len(data), "level": table_file_level(data),
                  "clips": len(clips), "training_frames": model.frames,
                  "workers": runner.workers, "seconds": round(time.monotonic() - start, 1),
                  "posture_entries": {k: int(v.shape[0]) for k, v in tables.posture.items()},
                  "gesture_entries": {k: int(v.shape[0]) for k, v in tables.gesture.items()}}, args.json)
    return 0


def _fitted_file(model, params, table_file_bytes) -> bytes:
    """The table file; with --level, gesture tables are retrained smaller until
    every unit fits that level's MaxUnitSize (posture tables of a level's
    MaxPostureEntries always do)."""
    from ..encoder.training import refit_gesture_tables
    while True:
        try:
            return table_file_bytes(model.tables, model.first, params, model.modes)
        except ParameterError as exc:
            if params.level is None or not model.tables.gesture or "MaxUnitSize" not in str(exc):
                raise
            biggest = max(t.shape[0] for t in model.tables.gesture.values())
            if biggest <= 1:
                raise
            params.max_gesture_entries = max(1, (biggest * 3) // 4)
            refit_gesture_tables(model, params)
