"""The conformance checker: runs any decoder command over the package.

The decoder is a command template. ``{input}`` is replaced by the stream's
path, ``{output}`` by the path the decoder must write (ending in ``.raw`` or
``.exr``), and a token ``{tables}`` by the case's table files, each
preceded by the tables flag (``--tables`` unless told otherwise; an empty
flag passes bare paths). Cases with table files are cases whose streams
name tables by hash; a template without ``{tables}`` fails them.

A decodable case passes when the decoder exits 0 and its output holds
exactly the expected samples (raw: the MD5 of the raw form, then the
samples; exr: the samples read back). An invalid case passes when the
decoder exits non-zero without crashing (no signal, no Python traceback);
when its stderr carries a ``[class]`` tag, as ``mbmc decode`` prints, the
class must be the expected one.
"""

from __future__ import annotations

import hashlib
import json
import re
import shlex
import subprocess
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import quoteattr, escape

import numpy as np

from ..errors import MbmcError, ParameterError
from .trace_map import locate, read_trace

ERROR_CLASSES = ("crc", "truncated", "range", "level", "profile", "syntax", "missing_table")
_CLASS_TAG = re.compile(r"\[(" + "|".join(ERROR_CLASSES) + r")\]")


@dataclass
class Result:
    case_id: str
    kind: str
    status: str          # pass | fail
    detail: str
    seconds: float


def load_suite(suite: Path, only: list[str] | None = None, *, profile: int | None = None,
               level: int | None = None) -> list[tuple[Path, dict]]:
    """The cases of the package; with ``profile`` / ``level``, those a decoder of that
    profile and level must pass (the package's lists/, :func:`.package.in_profile_list`)."""
    from ..syntax.levels import LEVELS, PROFILES
    from .package import in_level_list, in_profile_list
    suite = Path(suite)
    if not suite.is_dir():
        raise ParameterError(f"{suite}: no such conformance package folder")
    if profile is not None and profile not in PROFILES:
        raise ParameterError(f"--profile must be one of {sorted(PROFILES)}, not {profile}")
    if level is not None and level not in LEVELS:
        raise ParameterError(f"--level must be one of {sorted(LEVELS)}, not {level}")
    cases = []
    for meta_path in sorted(suite.glob("*/case.json")):
        meta = json.loads(meta_path.read_text())
        if only is not None and meta["id"] not in only:
            continue
        if profile is not None and not in_profile_list(meta, profile):
            continue
        if level is not None and not in_level_list(meta, level):
            continue
        cases.append((meta_path.parent, meta))
    if not cases:
        raise ParameterError(f"{suite}: no cases (folders with case.json) selected")
    return cases


def expand(template: str, stream: Path, output: Path, tables: list[Path], tables_flag: str = "--tables") -> list[str]:
    argv = []
    for token in shlex.split(template):
        if token == "{tables}":
            for t in tables:
                argv += ([tables_flag] if tables_flag else []) + [str(t)]
        else:
            argv.append(token.replace("{input}", str(stream)).replace("{output}", str(output)))
    return argv


def run_case(folder: Path, meta: dict, template: str, *, output_format: str = "raw", timeout: float = 60.0,
             tables_flag: str = "--tables") -> Result:
    start = time.monotonic()
    with tempfile.TemporaryDirectory(prefix="mbmc-conform-") as tmp:
        output = Path(tmp) / f"decoded.{output_format}"
        tables = [folder / t for t in meta.get("tables", [])]
        argv = expand(template, folder / "stream.mbmc", output, tables, tables_flag)
        try:
            proc = subprocess.run(argv, capture_output=True, text=True, timeout=timeout)
        except subprocess.TimeoutExpired:
            return _result(meta, "fail", f"timed out after {timeout:g} s", start)
        except OSError as exc:
            return _result(meta, "fail", f"cannot run {argv[0]!r}: {exc.strerror or exc}", start)
        if meta["expected"]["result"] == "error":
            status, detail = _check_error(meta, proc)
        else:
            status, detail = _check_decode(folder, meta, proc, output, output_format)
        if status == "fail" and tables and "{tables}" not in template:
            detail += " (the stream references tables by hash; add {tables} to the decoder command)"
        return _result(meta, status, detail, start)


def _result(meta, status, detail, start) -> Result:
    return Result(meta["id"], meta["kind"], status, detail, time.monotonic() - start)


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


def _check_decode(folder: Path, meta: dict, proc, output: Path, fmt: str) -> tuple[str, str]:
    if proc.returncode != 0:
        return "fail", f"exit status {proc.returncode}: {_last_line(proc.stderr)}"
    if not output.is_file():
        return "fail", f"decoder exited 0 but wrote no {output.name}"
    expected = meta["expected"]
    dofs = expected["dofs"]
    try:
        if fmt == "raw":
            data = output.read_bytes()
            if hashlib.md5(data).hexdigest() == expected["md5"]:
                return "pass", "raw MD5 matches"
            if len(data) % (4 * dofs):
                return "fail", f"raw output of {len(data)} bytes is not whole frames of {dofs} DOFs"
            actual = np.frombuffer(data, dtype="<i4").reshape(-1, dofs)
        else:
            from ..io.exr import read_samples_exr
            actual = read_samples_exr(output).samples
    except MbmcError as exc:
        return "fail", f"cannot read the output: {exc}"
    from ..io.exr import read_samples_exr
    want = read_samples_exr(folder / "expected.exr").samples
    return _compare(folder, want, actual)


def _compare(folder: Path, want: np.ndarray, actual: np.ndarray) -> tuple[str, str]:
    if actual.ndim != 2 or actual.shape[1] != want.shape[1]:
        return "fail", f"output has shape {actual.shape}, expected {want.shape}"
    n = min(len(want), len(actual))
    diff = np.argwhere(want[:n] != actual[:n])
    if len(diff):
        f, d = (int(x) for x in diff[0])
        where = locate(read_trace(folder / "trace.txt"), f, d)
        return "fail", (f"first difference at frame {f}, DOF {d}: expected {int(want[f, d])}, got "
                        f"{int(actual[f, d])}; {len(diff)} samples differ; produced by {where}")
    if len(want) != len(actual):
        return "fail", f"{len(actual)} frames, expected {len(want)} (the first {n} match)"
    return "pass", "samples match"


def run_suite(suite: Path, template: str, *, output_format: str = "raw", timeout: float = 60.0, jobs: int = 1,
              only: list[str] | None = None, stop_on_fail: bool = False, tables_flag: str = "--tables",
              progress=None, profile: int | None = None, level: int | None = None) -> list[Result]:
    if output_format not in ("raw", "exr"):
        raise ParameterError(f"output format must be raw or exr, not {output_format!r}")
    if "{input}" not in template or "{output}" not in template:
        raise ParameterError("the decoder command must contain {input} and {output}")
    cases = load_suite(suite, only, profile=profile, level=level)
    results: list[Result] = []
    failed = False

    def one(item):
        if stop_on_fail and failed:
            return None
        return run_case(*item, template, output_format=output_format, timeout=timeout, tables_flag=tables_flag)

    with ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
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
        head = f'  <testcase classname={quoteattr("conformance." + r.kind)} name={quoteattr(r.case_id)} ' \
               f'time="{r.seconds:.3f}"'
        if r.status == "fail":
            out.append(f'{head}>\n    <failure message={quoteattr(r.detail[:500])}>{escape(r.detail)}'
                       f'</failure>\n  </testcase>')
        else:
            out.append(f"{head}/>")
    out.append("</testsuite>\n")
    write_text_atomic(path, "\n".join(out))
