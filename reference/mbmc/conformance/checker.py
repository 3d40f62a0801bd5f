"""The conformance checker: runs any decoder command over the package.

The decoder is a command template (rules in
:mod:`mbmc.conformance.decoder_command`). ``{input}`` is replaced by the
stream's path, ``{output}`` by the path the decoder must write (ending in
``.raw`` or ``.exr``), and a word ``{tables}`` by the case's table files,
each preceded by the tables flag (``--tables`` unless told otherwise; an
empty flag passes bare paths). Cases with table files are cases whose
streams name tables by hash; a template without ``{tables}`` fails them.
A word ``{start}`` lets the checker start the decoder at a frame: each of a
case's ``expected.joins`` is one more run, with ``--start frame:N`` there,
whose output must be the frames from N on (by their MD5).

A decodable case passes when the decoder exits 0 and its output holds
exactly the expected samples (raw: the MD5 of the raw form, then the
samples; exr: the samples read back). An invalid case passes when the
decoder exits non-zero without crashing (no signal, no Python traceback);
when its stderr carries a ``[class]`` tag, as ``mbmc decode`` prints, the
class must be the expected one.

The checker survives the decoder and the suite: a decoder that hangs,
crashes, prints binary or gigabytes, writes garbage or huge output, or
leaves children running fails its case (:mod:`.bounded_process`,
:mod:`.case_output`), and so does a case whose ``case.json`` is malformed
or names files outside the suite (:mod:`.suite`); the run goes on.
"""

from __future__ import annotations

import re
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import quoteattr, escape

from ..errors import ParameterError
from .bounded_process import run_bounded
from .case_output import check_decoded, check_join
from .decoder_command import expand as expand_words, parse_template, takes_start
from .suite import ERROR_CLASSES, Case, load_suite

_CLASS_TAG = re.compile(r"\[(" + "|".join(ERROR_CLASSES) + r")\]")
# Characters XML 1.0 cannot hold; a decoder's stderr may carry any of them.
_NOT_XML = re.compile("[^\t\n\r\x20-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]")

__all__ = ["Result", "expand", "load_suite", "run_case", "run_suite", "format_table", "write_junit"]


@dataclass
class Result:
    case_id: str
    kind: str
    status: str          # pass | fail
    detail: str
    seconds: float


def expand(template: str, stream: Path, output: Path, tables: list[Path], tables_flag: str = "--tables",
           start: int | None = None, start_flag: str = "--start") -> list[str]:
    """The argv of one case for ``template`` (see decoder_command)."""
    return expand_words(parse_template(template), stream, output, tables, tables_flag, start, start_flag)


def check_timeout(timeout: float) -> float:
    # NaN compares false with everything, so "not 0 < t" also catches it.
    if not 0 < timeout < float("inf"):
        raise ParameterError(f"--timeout must be a positive number of seconds, not {timeout!r}")
    return timeout


def run_case(case: Case, words: list[str], *, output_format: str = "raw", timeout: float = 60.0,
             tables_flag: str = "--tables", start_flag: str = "--start") -> Result:
    """Run the decoder on a case from the stream's start and, when the template
    has {start}, once for each of the case's expected.joins; all must pass."""
    start = time.monotonic()
    if case.problem:
        return _result(case, "fail", f"case.json: {case.problem}", start)
    status, detail = _run_once(case, words, case.meta["expected"], output_format, timeout, tables_flag)
    joins = case.meta["expected"].get("joins", []) if takes_start(words) else []
    for join in joins:
        if status == "fail":
            break
        status, join_detail = _run_once(case, words, join, output_format, timeout, tables_flag,
                                        start=join["start"], start_flag=start_flag)
        if status == "fail":
            detail = f"started at frame {join['start']}: {join_detail}"
    if status == "pass" and joins:
        detail += f"; {len(joins)} start{'s' if len(joins) > 1 else ''} mid-stream match"
    if status == "fail" and case.tables and "{tables}" not in words:
        detail += " (the stream references tables by hash; add {tables} to the decoder command)"
    return _result(case, status, detail, start)


def _run_once(case: Case, words: list[str], expected: dict, output_format: str, timeout: float,
              tables_flag: str, start: int | None = None, start_flag: str = "--start") -> tuple[str, str]:
    """One run of the decoder; ``expected`` is the case's expected result, or one of its
    expected.joins when ``start`` is given."""
    with tempfile.TemporaryDirectory(prefix="mbmc-conform-") as tmp:
        output = Path(tmp) / f"decoded.{output_format}"
        argv = expand_words(words, case.folder / "stream.mbmc", output, case.tables, tables_flag,
                            start=start, start_flag=start_flag)
        try:
            proc = run_bounded(argv, timeout)
        except OSError as exc:
            return "fail", f"cannot run {argv[0]!r}: {exc.strerror or exc}"
        if proc.timed_out:
            return "fail", f"timed out after {timeout:g} s (its process group was killed)"
        if start is None and expected["result"] == "error":
            return _check_error(case.meta, proc)
        if proc.returncode != 0:
            return "fail", f"exit status {proc.returncode}: {_last_line(proc.stderr)}"
        if start is not None:
            return check_join(expected, output, output_format)
        return check_decoded(case.folder, expected, output, output_format)


def _result(case: Case, status, detail, start) -> Result:
    return Result(case.case_id, case.kind, status, detail, time.monotonic() - start)


def _last_line(text: str) -> str:
    lines = [line for line in text.strip().splitlines() if line.strip()]
    return lines[-1][:300] if lines else ""


def _check_error(meta: dict, proc) -> tuple[str, str]:
    want = meta["expected"]["error_class"]
    if proc.returncode == 0:
        return "fail", f"decoder accepted an invalid stream (expected error [{want}])"
    if proc.returncode < 0:
        return "fail", f"decoder killed by signal {-proc.returncode} (expected error [{want}])"
    if "Traceback (most recent call last)" in proc.stderr:
        return "fail", f"decoder crashed: {_last_line(proc.stderr)}"
    tag = _CLASS_TAG.search(proc.stderr)
    if tag and tag[1] != want:
        return "fail", f"error class [{tag[1]}], expected [{want}]: {_last_line(proc.stderr)}"
    return "pass", f"rejected [{tag[1] if tag else 'untagged'}]"


def run_suite(suite: Path, template: str, *, output_format: str = "raw", timeout: float = 60.0, jobs: int = 1,
              only: list[str] | None = None, stop_on_fail: bool = False, tables_flag: str = "--tables",
              progress=None, profile: int | None = None, level: int | None = None,
              start_flag: str = "--start") -> list[Result]:
    if output_format not in ("raw", "exr"):
        raise ParameterError(f"output format must be raw or exr, not {output_format!r}")
    words = parse_template(template)
    check_timeout(timeout)
    if jobs < 1:
        raise ParameterError(f"--jobs must be at least 1, not {jobs}")
    cases = load_suite(suite, only, profile=profile, level=level)
    results: list[Result] = []
    failed = False

    def one(case):
        if stop_on_fail and failed:
            return None
        return run_case(case, words, output_format=output_format, timeout=timeout, tables_flag=tables_flag,
                        start_flag=start_flag)

    with ThreadPoolExecutor(max_workers=jobs) as pool:
        for result in pool.map(one, cases):
            if result is None:
                continue
            results.append(result)
            failed = failed or result.status == "fail"
            if progress:
                progress(result)
    return results


def format_table(results: list[Result]) -> str:
    width = max([len(r.case_id) for r in results] + [4])
    lines = [f"{'case':<{width}}  {'kind':<8}  result  detail"]
    for r in results:
        lines.append(f"{r.case_id:<{width}}  {r.kind:<8}  {r.status.upper():<6}  {r.detail}")
    passed = sum(r.status == "pass" for r in results)
    lines.append(f"{passed} of {len(results)} cases passed")
    return "\n".join(lines)


def write_junit(path: Path, results: list[Result]) -> None:
    from ..io.atomic import write_text_atomic
    failures = sum(r.status == "fail" for r in results)
    total = sum(r.seconds for r in results)
    out = ['<?xml version="1.0" encoding="UTF-8"?>',
           f'<testsuite name="mbmc-conformance" tests="{len(results)}" failures="{failures}" errors="0" '
           f'time="{total:.3f}">']
    for r in results:
        head = f'  <testcase classname={quoteattr(_NOT_XML.sub("?", "conformance." + r.kind))} ' \
               f'name={quoteattr(_NOT_XML.sub("?", r.case_id))} ' \
               f'time="{r.seconds:.3f}"'
        if r.status == "fail":
            detail = _NOT_XML.sub("?", r.detail)
            out.append(f'{head}>\n    <failure message={quoteattr(detail[:500])}>{escape(detail)}'
                       f'</failure>\n  </testcase>')
        else:
            out.append(f"{head}/>")
    out.append("</testsuite>\n")
    write_text_atomic(path, "\n".join(out))
