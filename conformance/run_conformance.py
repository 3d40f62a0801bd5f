#!/usr/bin/env python3
"""Run any MBMC decoder over the conformance package (bitstreams/), bit for bit.

Needs only a Python 3 standard library (3.8 or later): no numpy, no install
of the reference package. Copy this file next to a copy of bitstreams/ and run

    python3 run_conformance.py --decoder 'mydecoder {input} {output} {tables}' [--suite bitstreams]
                               [--profile P] [--level L] [--case ID ...] [--check] [--list]

The decoder command is a template: ``{input}`` becomes the case's stream,
``{output}`` the file the decoder must write, the raw form of the decoded
samples (little-endian signed 32-bit, frame-major, no header; spec 8.7), and
a token ``{tables}`` the case's table files, each after ``--tables`` (change
the flag with ``--tables-flag``; ``--tables-flag ''`` passes bare paths). A
token ``{start}`` (optional) lets the runner start the decoder mid-stream:
each entry of a case's ``expected.joins`` is one more run with ``--start
frame:N`` in its place (``--start-flag`` changes the flag), whose output must
be frames N onward, by MD5; in the run from the stream's start it becomes
nothing. The reference decoder is
``mbmc decode {input} -o {output} {tables} {start} --quiet``.

A decodable case passes when the decoder exits 0 and the MD5 of its output
equals the case's ``expected.md5``. An error case passes when the decoder
exits non-zero, is not killed by a signal and prints no Python traceback; when
its stderr carries a tag ``[class]`` (as ``mbmc decode`` prints), the class must
be the one ``case.json`` expects (with ``--require-class`` the tag is required).

``--profile P --level L`` runs the cases a decoder of profile P and level L
must pass (the lists in bitstreams/lists/, spec Annex A and E.5). ``--check``
verifies every file of the package against bitstreams/SHA256SUMS first.

Exit status: 0 when every case run passes, 1 when one fails (or the package
does not match SHA256SUMS), 2 for bad usage.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import re
import shlex
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor

ERROR_CLASSES = ("crc", "truncated", "range", "level", "profile", "syntax", "missing_table")
CLASS_TAG = re.compile(r"\[(" + "|".join(ERROR_CLASSES) + r")\]")
CHECKSUMS = "SHA256SUMS"
LISTS = "lists"


class UsageError(Exception):
    """Bad arguments or a package folder that cannot be used (exit status 2)."""


def load_cases(suite: str) -> list:
    """(folder, case.json content) of every case of the package, by id."""
    if not os.path.isdir(suite):
        raise UsageError(f"{suite}: no such conformance package folder")
    cases = []
    for name in sorted(os.listdir(suite)):
        meta_path = os.path.join(suite, name, "case.json")
        if os.path.isfile(meta_path):
            with open(meta_path, encoding="utf-8") as f:
                try:
                    cases.append((os.path.join(suite, name), json.load(f)))
                except ValueError as exc:
                    raise UsageError(f"{meta_path}: not JSON ({exc})") from None
    if not cases:
        raise UsageError(f"{suite}: no cases (folders with case.json)")
    return cases


def read_list(suite: str, name: str) -> set:
    path = os.path.join(suite, LISTS, name)
    if not os.path.isfile(path):
        raise UsageError(f"{path}: no such case list (the package has {', '.join(available_lists(suite))})")
    with open(path, encoding="utf-8") as f:
        return {line.strip() for line in f if line.strip() and not line.startswith("#")}


def available_lists(suite: str) -> list:
    folder = os.path.join(suite, LISTS)
    return sorted(os.listdir(folder)) if os.path.isdir(folder) else []


def select(cases: list, suite: str, profile, level, only, kinds) -> list:
    keep = None
    if profile is not None:
        keep = read_list(suite, f"profile_{profile}.txt")
    if level is not None:
        ids = read_list(suite, f"level_{level}.txt")
        keep = ids if keep is None else keep & ids
    out = []
    for folder, meta in cases:
        if keep is not None and meta["id"] not in keep:
            continue
        if only and meta["id"] not in only:
            continue
        if kinds and meta["kind"] not in kinds:
            continue
        out.append((folder, meta))
    if only:
        unknown = sorted(set(only) - {m["id"] for _, m in cases})
        if unknown:
            raise UsageError(f"no such case: {', '.join(unknown)}")
    return out


def check_checksums(suite: str) -> list:
    """Problems found comparing the package with its SHA256SUMS (empty: it matches)."""
    path = os.path.join(suite, CHECKSUMS)
    if not os.path.isfile(path):
        return [f"{path}: missing"]
    listed = {}
    with open(path, encoding="utf-8") as f:
        for n, line in enumerate(f, 1):
            m = re.fullmatch(r"([0-9a-f]{64})  (.+)", line.rstrip("\n"))
            if not m:
                return [f"{path}:{n}: not a line '<sha256>  <path>'"]
            listed[m.group(2)] = m.group(1)
    problems = []
    present = set()
    for root, _, files in os.walk(suite):
        for name in files:
            rel = os.path.relpath(os.path.join(root, name), suite).replace(os.sep, "/")
            if rel != CHECKSUMS:
                present.add(rel)
    for rel in sorted(present - set(listed)):
        problems.append(f"{rel}: not in {CHECKSUMS}")
    for rel in sorted(set(listed) - present):
        problems.append(f"{rel}: listed in {CHECKSUMS} but missing")
    for rel in sorted(present & set(listed)):
        with open(os.path.join(suite, rel), "rb") as f:
            if hashlib.sha256(f.read()).hexdigest() != listed[rel]:
                problems.append(f"{rel}: SHA-256 differs from {CHECKSUMS}")
    return problems


def expand(template: str, stream: str, output: str, tables: list, tables_flag: str,
           start=None, start_flag: str = "--start") -> list:
    argv = []
    for token in shlex.split(template):
        if token == "{tables}":
            for t in tables:
                argv += ([tables_flag] if tables_flag else []) + [t]
        elif token == "{start}":
            if start is not None:
                argv += ([start_flag] if start_flag else []) + ["frame:%d" % start]
        else:
            argv.append(token.replace("{input}", stream).replace("{output}", output))
    return argv


def last_line(text: str) -> str:
    lines = [line for line in text.strip().splitlines() if line.strip()]
    return lines[-1][:300] if lines else ""


def run_case(folder: str, meta: dict, args) -> tuple:
    """(case id, kind, 'pass' or 'fail', detail): the run from the stream's start, then,
    when the template has {start}, one run per entry of expected.joins."""
    expected = meta["expected"]
    tables = [os.path.join(folder, t) for t in meta.get("tables", [])]
    status, detail = run_once(folder, meta, args, tables, None)
    joins = expected.get("joins", []) if "{start}" in shlex.split(args.decoder) else []
    for join in joins:
        if status == "fail":
            break
        status, join_detail = run_once(folder, meta, args, tables, join)
        if status == "fail":
            detail = "started at frame %d: %s" % (join["start"], join_detail)
    if status == "pass" and joins:
        detail += "; %d start%s mid-stream match" % (len(joins), "s" if len(joins) > 1 else "")
    if status == "fail" and tables and "{tables}" not in args.decoder:
        detail += " (the stream names tables by hash: add {tables} to the decoder command)"
    return meta["id"], meta["kind"], status, detail


def run_once(folder: str, meta: dict, args, tables: list, join) -> tuple:
    """('pass' or 'fail', detail) of one run; ``join`` is an entry of expected.joins, or None."""
    with tempfile.TemporaryDirectory(prefix="mbmc-conformance-") as tmp:
        output = os.path.join(tmp, "decoded.raw")
        argv = expand(args.decoder, os.path.join(folder, "stream.mbmc"), output, tables, args.tables_flag,
                      None if join is None else join["start"], args.start_flag)
        try:
            proc = subprocess.run(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                  universal_newlines=True, errors="replace", timeout=args.timeout)
        except subprocess.TimeoutExpired:
            return "fail", f"timed out after {args.timeout:g} s"
        except OSError as exc:
            return "fail", f"cannot run {argv[0]!r}: {exc.strerror or exc}"
        if join is not None:
            return check_join(join, proc, output)
        if meta["expected"]["result"] == "error":
            return check_error(meta["expected"], proc, args.require_class)
        return check_decode(folder, meta["expected"], proc, output)


def check_join(join: dict, proc, output: str) -> tuple:
    """A run started at frame join["start"] outputs the frames from there on (spec E.5)."""
    if proc.returncode != 0:
        return "fail", f"exit status {proc.returncode}: {last_line(proc.stderr)}"
    if not os.path.isfile(output):
        return "fail", "decoder exited 0 but wrote no output"
    with open(output, "rb") as f:
        data = f.read()
    if hashlib.md5(data).hexdigest() == join["md5"]:
        return "pass", "raw MD5 matches"
    return "fail", (f"raw output of {len(data)} bytes, MD5 differs; expected {join['frames']} frames x "
                    f"{join['dofs']} DOFs = {4 * join['frames'] * join['dofs']} bytes")


def check_error(expected: dict, proc, require_class: bool) -> tuple:
    want = expected["error_class"]
    if proc.returncode == 0:
        return "fail", f"decoder accepted an invalid stream (expected error [{want}])"
    if proc.returncode < 0:
        return "fail", f"decoder killed by signal {-proc.returncode} (expected error [{want}])"
    if "Traceback (most recent call last)" in proc.stderr:
        return "fail", f"decoder crashed: {last_line(proc.stderr)}"
    tag = CLASS_TAG.search(proc.stderr)
    if tag is None and require_class:
        return "fail", f"no [class] tag on stderr (expected [{want}]): {last_line(proc.stderr)}"
    if tag and tag.group(1) != want:
        return "fail", f"error class [{tag.group(1)}], expected [{want}]: {last_line(proc.stderr)}"
    return "pass", f"rejected [{tag.group(1) if tag else 'untagged'}]"


def check_decode(folder: str, expected: dict, proc, output: str) -> tuple:
    if proc.returncode != 0:
        return "fail", f"exit status {proc.returncode}: {last_line(proc.stderr)}"
    if not os.path.isfile(output):
        return "fail", "decoder exited 0 but wrote no output"
    with open(os.path.join(folder, "expected.md5"), encoding="ascii") as f:
        want = f.read().strip()
    with open(output, "rb") as f:
        data = f.read()
    if hashlib.md5(data).hexdigest() == want:
        return "pass", "raw MD5 matches"
    frame_bytes = 4 * expected["dofs"]
    if len(data) != frame_bytes * expected["frames"]:
        return "fail", (f"raw output of {len(data)} bytes; expected {expected['frames']} frames x "
                        f"{expected['dofs']} DOFs = {frame_bytes * expected['frames']} bytes")
    return "fail", ("raw MD5 differs (same size); compare the decoder's trace with trace.txt, or run "
                    "'mbmc conform' for the first differing sample")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--decoder", metavar="'CMD {input} {output} {tables}'",
                    help="decoder command template (required unless --check or --list alone)")
    default_suite = os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, "bitstreams")
    ap.add_argument("--suite", default=os.path.normpath(default_suite), metavar="DIR",
                    help="the package folder (default: bitstreams/ beside this folder)")
    ap.add_argument("--profile", type=int, metavar="P", help="only the cases a profile P decoder must pass")
    ap.add_argument("--level", type=int, metavar="L", help="only the cases a level L decoder must pass")
    ap.add_argument("--case", action="append", metavar="ID", help="only this case (repeatable)")
    ap.add_argument("--kind", action="append", choices=("encoder", "stress", "invalid"),
                    help="only cases of this kind (repeatable)")
    ap.add_argument("--check", action="store_true", help="verify the package against SHA256SUMS first")
    ap.add_argument("--list", action="store_true", help="print the ids of the selected cases and stop")
    ap.add_argument("--require-class", action="store_true",
                    help="an error case also fails when the decoder prints no [class] tag")
    ap.add_argument("--tables-flag", default="--tables", metavar="FLAG",
                    help="option put before each table file where {tables} stands ('' for bare paths)")
    ap.add_argument("--start-flag", default="--start", metavar="FLAG",
                    help="option put before frame:N where {start} stands ('' for a bare frame:N)")
    ap.add_argument("--timeout", type=float, default=120.0, metavar="S", help="time limit per case (default 120)")
    ap.add_argument("--jobs", type=int, default=1, metavar="N", help="cases run in parallel (default 1)")
    ap.add_argument("--stop-on-fail", action="store_true", help="stop after the first failing case")
    ap.add_argument("--quiet", action="store_true", help="print only failures and the summary")
    args = ap.parse_args(argv)
    try:
        if args.check:
            problems = check_checksums(args.suite)
            for p in problems:
                print(f"run_conformance: {p}", file=sys.stderr)
            if problems:
                print(f"run_conformance: the package does not match {CHECKSUMS} ({len(problems)} problems)",
                      file=sys.stderr)
                return 1
            print(f"package matches {CHECKSUMS}")
        cases = select(load_cases(args.suite), args.suite, args.profile, args.level, args.case, args.kind)
        if args.list:
            print("\n".join(m["id"] for _, m in cases))
            return 0
        if args.decoder is None:
            if args.check:
                return 0
            raise UsageError("--decoder is required")
        if "{input}" not in args.decoder or "{output}" not in args.decoder:
            raise UsageError("the decoder command must contain {input} and {output}")
        if not cases:
            raise UsageError("no case selected")
    except UsageError as exc:
        print(f"run_conformance: error: {exc}", file=sys.stderr)
        return 2
    start = time.monotonic()
    failed, passed = [], 0
    stop = [False]

    def one(item):
        if stop[0]:
            return None
        return run_case(*item, args)

    with ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        for result in pool.map(one, cases):
            if result is None:
                continue
            case_id, kind, status, detail = result
            if status == "fail":
                failed.append(case_id)
                stop[0] = args.stop_on_fail
            else:
                passed += 1
            if status == "fail" or not args.quiet:
                print(f"{status.upper():4s}  {case_id}  ({kind}) {detail}", flush=True)
    print(f"{passed} of {passed + len(failed)} cases passed, {len(failed)} failed "
          f"({time.monotonic() - start:.1f} s)")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
