"""Reading a conformance package without trusting it.

A package is a folder of case folders, each with a ``case.json``. A case
whose ``case.json`` is not valid JSON, lacks a field the checker needs, or
names a file outside the package (an absolute path, ``..``, a symbolic
link leading out) is kept as a :class:`Case` with a ``problem``: the
checker fails that case and goes on, and never hands such a path to the
decoder.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import ParameterError

ERROR_CLASSES = ("crc", "truncated", "range", "level", "profile", "syntax", "missing_table")
# A case.json larger than this is not a case description (the committed ones are < 2 kB).
MAX_CASE_JSON_BYTES = 1 << 20
_MD5 = re.compile(r"[0-9a-f]{32}")
# Runs of one case that start decoding mid-stream; the committed cases have at most a handful.
MAX_JOINS = 64
# The files of a case folder the checker or the decoder reads.
CASE_FILES = ("stream.mbmc", "expected.exr", "trace.txt")


class CaseProblem(Exception):
    """Why a case.json cannot be used (becomes the case's failure detail)."""


@dataclass
class Case:
    folder: Path
    case_id: str
    kind: str = "?"
    meta: dict = field(default_factory=dict)
    tables: list[Path] = field(default_factory=list)
    problem: str = ""


def load_suite(suite: Path, only: list[str] | None = None, *, profile: int | None = None,
               level: int | None = None) -> list[Case]:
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
    root = suite.resolve()
    cases = [read_case(meta_path.parent, root) for meta_path in sorted(suite.glob("*/case.json"))]
    if only is not None:
        cases = [c for c in cases if c.case_id in only or c.folder.name in only]
    if profile is not None:
        cases = [c for c in cases if not c.meta or in_profile_list(c.meta, profile)]
    if level is not None:
        cases = [c for c in cases if not c.meta or in_level_list(c.meta, level)]
    if not cases:
        raise ParameterError(f"{suite}: no cases (folders with case.json)")
    return cases


def read_case(folder: Path, root: Path) -> Case:
    try:
        _inside(folder, root, "the case folder")
        meta = _read_json(folder / "case.json")
        case_id, kind, expected = _check_meta(meta)
        for name in CASE_FILES:
            _inside(folder / name, root, name)
        tables = [_table_path(folder, entry, root) for entry in meta.get("tables", [])]
    except CaseProblem as exc:
        return Case(folder, folder.name, problem=str(exc))
    return Case(folder, case_id, kind, meta, tables)


def _read_json(path: Path) -> dict:
    try:
        if path.stat().st_size > MAX_CASE_JSON_BYTES:
            raise CaseProblem(f"larger than {MAX_CASE_JSON_BYTES} bytes")
        meta = json.loads(path.read_bytes())
    except OSError as exc:
        raise CaseProblem(f"cannot read it: {exc.strerror or exc}") from None
    except (ValueError, RecursionError) as exc:   # JSONDecodeError and UnicodeDecodeError are ValueErrors
        raise CaseProblem(f"not valid JSON: {str(exc)[:200]}") from None
    if not isinstance(meta, dict):
        raise CaseProblem("not a JSON object")
    return meta


def _check_meta(meta: dict) -> tuple[str, str, dict]:
    case_id, kind, expected = meta.get("id"), meta.get("kind"), meta.get("expected")
    if not isinstance(case_id, str) or not case_id or not isinstance(kind, str):
        raise CaseProblem("'id' and 'kind' must be non-empty strings")
    if not isinstance(expected, dict):
        raise CaseProblem("'expected' must be an object")
    result = expected.get("result")
    if result == "decode":
        for key, least in (("frames", 0), ("dofs", 1)):
            value = expected.get(key)
            if not isinstance(value, int) or isinstance(value, bool) or value < least:
                raise CaseProblem(f"expected.{key} must be a whole number >= {least}")
        if not isinstance(expected.get("md5"), str) or not _MD5.fullmatch(expected["md5"]):
            raise CaseProblem("expected.md5 must be 32 lower-case hexadecimal digits")
    elif result == "error":
        if expected.get("error_class") not in ERROR_CLASSES:
            raise CaseProblem(f"expected.error_class must be one of {', '.join(ERROR_CLASSES)}")
    else:
        raise CaseProblem("expected.result must be 'decode' or 'error'")
    _check_joins(expected.get("joins", []))
    tables = meta.get("tables", [])
    if not isinstance(tables, list) or not all(isinstance(t, str) and t for t in tables):
        raise CaseProblem("'tables' must be a list of relative paths")
    return case_id, kind, expected


def _check_joins(joins) -> None:
    """expected.joins: the runs that start decoding at a frame (E.5), each
    {"start": N >= 1, "frames": F >= 1, "dofs": D >= 1, "md5": M}."""
    if not isinstance(joins, list) or len(joins) > MAX_JOINS:
        raise CaseProblem(f"expected.joins must be a list of at most {MAX_JOINS} entries")
    for join in joins:
        if not isinstance(join, dict):
            raise CaseProblem("each expected.joins entry must be an object")
        for key in ("start", "frames", "dofs"):
            value = join.get(key)
            if not isinstance(value, int) or isinstance(value, bool) or value < 1:
                raise CaseProblem(f"expected.joins[].{key} must be a whole number >= 1")
        if not isinstance(join.get("md5"), str) or not _MD5.fullmatch(join["md5"]):
            raise CaseProblem("expected.joins[].md5 must be 32 lower-case hexadecimal digits")


def _table_path(folder: Path, entry: str, root: Path) -> Path:
    if Path(entry).is_absolute():
        raise CaseProblem(f"table entry {entry!r} is an absolute path, which points outside the suite "
                          f"(entries are relative to the case folder)")
    path = folder / entry
    _inside(path, root, f"table entry {entry!r}")
    return path


def _inside(path: Path, root: Path, what: str) -> None:
    """CaseProblem unless ``path``, with every link followed, is inside ``root``."""
    try:
        resolved = path.resolve()
    except (OSError, RuntimeError) as exc:   # a symbolic link loop
        raise CaseProblem(f"{what}: cannot resolve {path}: {exc}") from None
    if not resolved.is_relative_to(root):
        raise CaseProblem(f"{what} points outside the suite ({resolved})")
