"""``mbmc conform``: run a decoder over the conformance package, bit for bit."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

DEFAULT_SUITE = Path(__file__).resolve().parents[3] / "bitstreams"

TEMPLATE_RULES = """\
The decoder command template:
  - is split into words by POSIX shell rules; no shell runs unless the
    template calls one (sh -c '...');
  - {input}, {output} or {tables} standing as a whole word is replaced by the
    value as one argument, whatever it contains; {tables} must stand alone and
    becomes FLAG PATH for each of the case's table files (nothing if none);
  - {input} or {output} inside a longer word (--out={output}, an sh -c
    script) is replaced by the shell-quoted value (ordinary paths unchanged);
  - is expanded in one pass: a value is never scanned for placeholders again;
  - may hold a word {start}: then each of a case's expected.joins is one more
    run with --start frame:N there (change the flag with --start-flag), whose
    output must be frames N onward of the full decode (by MD5); in the run
    from the stream's start {start} becomes nothing.
Table files named in case.json must lie inside the package; a case whose
case.json is malformed or points outside fails. The decoder runs in its own
process group, killed when it times out or exits; its stdout and stderr are
kept only in part (first and last 64 kB)."""


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "conform", help="check a decoder against the conformance package",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Run DECODER on every case of the package with a time limit and compare its output "
                    "with the expected samples bit for bit; invalid streams must be rejected. Exit status 1 "
                    "if any case fails.\n\n" + TEMPLATE_RULES)
    p.add_argument("--decoder", required=True, metavar="'CMD {input} {output}'",
                   help="decoder command template, e.g. "
                        "'mbmc decode {input} -o {output} {tables} {start} --quiet'")
    p.add_argument("--output-format", choices=("raw", "exr"), default="raw",
                   help="what the decoder writes to {output} (default raw)")
    p.add_argument("--suite", default=str(DEFAULT_SUITE), metavar="DIR", help="package folder (default bitstreams/)")
    p.add_argument("--junit", metavar="FILE", help="also write the results as JUnit XML")
    p.add_argument("--timeout", type=float, default=60.0, metavar="S", help="time limit per case (default 60 s)")
    p.add_argument("--jobs", type=int, default=1, metavar="N", help="cases run in parallel (default 1)")
    p.add_argument("--case", action="append", metavar="ID", help="run only this case (repeatable)")
    p.add_argument("--profile", type=int, metavar="P",
                   help="only the cases a decoder of profile P must pass (bitstreams/lists/profile_P.txt)")
    p.add_argument("--level", type=int, metavar="L",
                   help="only the cases a decoder of level L must pass (bitstreams/lists/level_L.txt)")
    p.add_argument("--tables-flag", default="--tables", metavar="FLAG",
                   help="option put before each table file where {tables} stands ('' for bare paths)")
    p.add_argument("--start-flag", default="--start", metavar="FLAG",
                   help="option put before frame:N where {start} stands ('' for a bare frame:N)")
    p.add_argument("--stop-on-fail", action="store_true", help="stop after the first failing case")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..conformance.checker import format_table, run_suite, write_junit
    results = run_suite(Path(args.suite), args.decoder, output_format=args.output_format, timeout=args.timeout,
                        jobs=args.jobs, only=args.case, stop_on_fail=args.stop_on_fail,
                        tables_flag=args.tables_flag, profile=args.profile, level=args.level,
                        start_flag=args.start_flag)
    print(format_table(results))
    if args.junit:
        write_junit(Path(args.junit), results)
    sys.stdout.flush()
    return 1 if any(r.status == "fail" for r in results) else 0
