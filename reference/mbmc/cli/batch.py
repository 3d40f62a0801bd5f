"""``mbmc batch``: encode and evaluate a library of clips, in one process or on a
Dask cluster."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from ..io.atomic import write_bytes_atomic
from .common import add_encoder_options, encoder_params
from .train import add_cluster_options

COLUMNS = {"bytes": "bytes", "bits_per_second": "bit/s", "bits_per_second_without_tables": "bit/s no tables",
           "joint_rms_cm": "joint RMS cm", "vpsnr_db": "VPSNR dB"}


def register(subparsers) -> None:
    p = subparsers.add_parser("batch", help="encode and evaluate every clip of a library",
                              description="Encode every clip (a folder stands for every .bvh below it) "
                                          "into OUTDIR/STEM.mbmc and evaluate it against its source, as "
                                          "'mbmc encode' and 'mbmc eval' do; writes OUTDIR/summary.json. "
                                          "Rows come in clip order whatever the number of workers.")
    p.add_argument("clips", nargs="+", metavar="DIR_OR_CLIP", help="clips, folders of clips, or builtin:NAME")
    p.add_argument("-o", "--output", required=True, metavar="OUTDIR", help="folder for the streams")
    p.add_argument("--tables", action="append", metavar="MODEL.mbmc",
                   help="table file(s) from 'mbmc train' (repeatable); without, each clip trains its own")
    add_encoder_options(p)
    add_cluster_options(p)
    p.add_argument("--json", action="store_true", help="print the rows as JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..encoder.cluster import batch_encode, make_runner
    from ..encoder.corpus import collect_clips
    from ..errors import ParameterError
    from ..metrics import json_safe
    from .progress import Progress
    params = encoder_params(args)
    if args.workers is not None and args.workers < 1:
        raise ParameterError(f"--workers must be >= 1, got {args.workers}")
    clips = collect_clips(args.clips)
    for path in args.tables or []:
        if not Path(path).is_file():
            raise ParameterError("no such table file", path=path)
    runner = make_runner(args.workers, args.scheduler)
    try:
        rows = batch_encode(clips, args.output, params, args.tables or [], runner, progress=Progress)
    finally:
        runner.close()
    text = json.dumps(json_safe({"clips": rows, "tables": args.tables or [], "workers": runner.workers}),
                      indent=2)
    write_bytes_atomic(str(Path(args.output) / "summary.json"), text.encode() + b"\n")
    failed = [r for r in rows if "error" in r]
    for r in failed:
        print(f"mbmc: error: {r['error']}", file=sys.stderr)
    status = 1 if failed else 0
    if args.json:
        print(json.dumps(json_safe(rows), indent=2))
        return status
    width = max(len(Path(r["clip"]).name) for r in rows)
    print(f"{'clip':<{width}}  " + "  ".join(f"{label:>15s}" for label in COLUMNS.values()))
    for r in rows:
        if "error" in r:
            print(f"{Path(r['clip']).name:<{width}}  failed (see the error above)")
            continue
        cells = [f"{r[c]:15.2f}" if isinstance(r.get(c), float) else f"{str(r.get(c, '-')):>15s}"
                 for c in COLUMNS]
        print(f"{Path(r['clip']).name:<{width}}  " + "  ".join(cells))
    return status
