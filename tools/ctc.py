"""Common test conditions (Annex G): every configuration against the DCT16 anchor.

    .venv/bin/python tools/ctc.py [--quick] [--json FILE] [--clips NAME ...]
                                  [--configs NAME ...] [--jobs N] [--out DIR] [--no-spec]

Every clip in ``../shared/mocap`` (or ``$MBMC_MOCAP_DIR``; the script says so
and exits 0 when there are none) is coded at 30 Hz by every registered
configuration (``mbmc.ctc.configs``) at each of its knob values, and
measured against the file's own samples at the coded instants. BD-rates
against the anchor, per clip, per motion type and on average, on three
quality axes (joint RMS in cm, DOF-space VPSNR, position VPSNR).

Writes DIR/ctc_results.json (or --json FILE too), DIR/ctc_report.md and one
RD plot per clip, DIR/rd_CLIP.png (default DIR build/ctc). A full run (no
--quick, no --clips) also rewrites the results region of
spec/annex.g.ctc.md (--no-spec keeps it). --quick: three short clips, four
knob values per configuration. Exit 1 when any point failed.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from mbmc.ctc import report
from mbmc.ctc.clips import QUICK_CLIPS, clip_paths, mocap_dir
from mbmc.ctc.configs import REGISTRY, select
from mbmc.ctc.run import results_with_bd, run_paths
from mbmc.ctc.stamp import commit, machine
from mbmc.errors import MbmcError
from mbmc.io.atomic import write_text_atomic
from mbmc.metrics import json_safe

REPO = Path(__file__).resolve().parents[1]
ANNEX = REPO / "spec" / "annex.g.ctc.md"


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        return _run(args, argv)
    except MbmcError as exc:
        print(f"ctc: error: {exc}", file=sys.stderr)
        return 2


def _run(args, argv) -> int:
    source = mocap_dir()
    if not source.is_dir() or not any(source.glob("*.bvh")):
        print(f"ctc: no motion-capture clips in {source}; nothing to do", file=sys.stderr)
        return 0
    names = args.clips or (list(QUICK_CLIPS) if args.quick else None)
    paths = clip_paths(names, source)
    configs = [c.name for c in select(args.configs)]
    started = time.perf_counter()
    measured = commit(REPO)   # the code the run measures: a later edit does not change it
    results = results_with_bd(run_paths(paths, configs, quick=args.quick, jobs=args.jobs))
    full = not args.quick and not args.clips
    shown = " ".join(argv if argv is not None else sys.argv[1:])
    settings = {"command": f"python tools/ctc.py {shown}".strip(), "commit": measured, "machine": machine(),
                "jobs": args.jobs, "configs": configs, "quick": args.quick,
                "knobs": {c: [str(k) for k in (REGISTRY[c].quick_knobs() if args.quick else REGISTRY[c].knobs)]
                          for c in configs},
                "elapsed_s": time.perf_counter() - started}
    results["settings"] = settings
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for name, result in results["clips"].items():
        report.plot_clip(name, result, out)
    text = json.dumps(json_safe(results), indent=1, default=str) + "\n"
    write_text_atomic(out / "ctc_results.json", text)
    if args.json:
        write_text_atomic(Path(args.json), text)
    write_text_atomic(out / "ctc_report.md", report.markdown(results, settings) + "\n" +
                      report.points_markdown(results))
    if full and not args.no_spec:
        report.update_annex(ANNEX, report.markdown(results, settings))
        print(f"ctc: updated {ANNEX.relative_to(REPO)}", file=sys.stderr)
    print(f"ctc: wrote {out / 'ctc_report.md'}, {out / 'ctc_results.json'} and {len(results['clips'])} plots "
          f"in {settings['elapsed_s']:.0f} s", file=sys.stderr)
    failed = [p for r in results["clips"].values() for c in r["configs"].values() for p in c["points"] if "error" in p]
    return 1 if failed else 0


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="three short clips, four knob values per configuration")
    p.add_argument("--json", metavar="FILE", help="also write the results as JSON to FILE")
    p.add_argument("--clips", nargs="+", metavar="NAME", help="clip names (file stems) to code")
    p.add_argument("--configs", nargs="+", metavar="NAME",
                   help=f"configurations to run (the anchor always runs); known: {', '.join(REGISTRY)}")
    p.add_argument("--jobs", type=int, default=2, help="worker processes, one clip each at a time (default 2)")
    p.add_argument("--out", default=str(REPO / "build" / "ctc"), help="output directory (default build/ctc)")
    p.add_argument("--no-spec", action="store_true", help="do not rewrite spec/annex.g.ctc.md after a full run")
    return p


if __name__ == "__main__":
    sys.exit(main())
