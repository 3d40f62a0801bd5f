"""Mutation testing of the normative decoder, with the conformance package as the test suite.

Why our own harness: mutmut 3 drives a pytest suite through trampolines in a
copy of the source tree, and its coverage phase does not see this project's
editable ``reference/`` layout; the conformance package is not a pytest
suite anyway. The package decodes in-process in about a second, so a simple
harness is fast: every mutant runs in a forked child that imports a fresh
``mbmc`` with one module's source replaced, decodes the cases (cheapest
first, and those that killed earlier mutants before the rest) and stops at
the first case whose outcome differs from the package's expectation.

A mutant is *killed* when some case decodes to a different MD5, raises an
exception (for a decodable case), is accepted or rejected with another error
class (for an invalid case), or crashes; *timed out* when the child runs
past the timeout, in CPU seconds (counted as detected); *survived* otherwise.

Operators (each mutant changes one node): arithmetic and bitwise operator
swaps, comparison swaps (< <=, > >=, == !=, in / not in, is / is not),
integer constants +1 and -1, ``and``/``or`` swap, unary minus and ``not``
removal, negation of ``if``/``while``/ternary conditions, and ``return 0``
(or ``return 1``) in functions annotated ``-> int``.

Not mutated, because they cannot change what a decoder outputs or which
error class it reports: docstrings and f-strings, the arguments of ``raise``
statements (messages and byte offsets), trace and error-reporting helpers,
and the spec rendering that shares the syntax modules (the writers, ``BitWriter``,
``build_syntax`` and ``build_unit``, are in ``mbmc.writer``, which is not mutated).

Equivalence verdicts are data: ``conformance/mutation_verdicts.json`` holds
one record per surviving mutant that a reviewer judged equivalent, keyed by
the module and the mutated source text (the original line(s) and the mutant's
line(s), as :meth:`Mutant.diff` prints them; the line number is kept only for
people). A changed line no longer matches its record, so its verdict is void.
A run fails (exit 1) when a mutant survives without a verdict, or when a
mutant with a verdict is killed (the verdict was wrong). ``--pending FILE``
writes the survivors without a verdict in the file's format, for review.
``--report FILE`` writes the whole run as Markdown, stamped with the commit
it ran on (and whether the normative code had uncommitted changes).

Usage::

    python tools/mutation_test.py --report conformance/mutation_report.md   # every default module
    python tools/mutation_test.py --modules mbmc.decoder.window,mbmc.decoder.posture
    python tools/mutation_test.py --module mbmc.decoder.window --sample 20
    python tools/mutation_test.py --json out.json --max-minutes 30
"""

from __future__ import annotations

import argparse
import ast
import datetime
import difflib
import importlib.abc
import importlib.util
import json
import multiprocessing
import math
import random
import signal
import subprocess
import sys
import time
from dataclasses import asdict, dataclass, field
from multiprocessing.connection import wait
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PACKAGE_ROOT = ROOT / "reference"
SUITE = ROOT / "bitstreams"
VERDICTS = ROOT / "conformance" / "mutation_verdicts.json"

# Priority order: the decoding processes first, then parsing.
DEFAULT_MODULES = [
    "mbmc.decoder.posture", "mbmc.decoder.window", "mbmc.decoder.gesture", "mbmc.decoder.hybrid",
    "mbmc.syntax.arith", "mbmc.entropy.context", "mbmc.entropy.range_decoder",
    "mbmc.entropy.binarization", "mbmc.decoder.segments", "mbmc.decoder.reconstruct",
    "mbmc.decoder.tables", "mbmc.decoder.decoder", "mbmc.decoder.sequence",
    "mbmc.syntax.bits", "mbmc.syntax.dsl", "mbmc.syntax.units", "mbmc.syntax.structures",
    "mbmc.syntax.levels",
]

# Functions and classes whose code only reports (messages, offsets, traces)
# or only renders the spec's syntax tables.
SKIP_FUNCTIONS = {
    "error", "_error", "_fail", "_table_error", "_trace", "_trace_fn", "__repr__", "line",
    "position", "bytes_consumed", "overread", "spec", "range_text",
    "render_rows", "_render_body",
    "unit_name", "_header_fields", "_header_bytes",
}
SKIP_CLASSES = {"Row", "TraceEntry"}

BINOP_SWAPS = {
    ast.Add: [ast.Sub], ast.Sub: [ast.Add], ast.Mult: [ast.FloorDiv, ast.Add], ast.FloorDiv: [ast.Mult],
    ast.Mod: [ast.FloorDiv], ast.LShift: [ast.RShift], ast.RShift: [ast.LShift],
    ast.BitAnd: [ast.BitOr], ast.BitOr: [ast.BitAnd], ast.BitXor: [ast.BitOr], ast.Pow: [ast.Mult],
}
CMP_SWAPS = {
    ast.Lt: ast.LtE, ast.LtE: ast.Lt, ast.Gt: ast.GtE, ast.GtE: ast.Gt, ast.Eq: ast.NotEq, ast.NotEq: ast.Eq,
    ast.In: ast.NotIn, ast.NotIn: ast.In, ast.Is: ast.IsNot, ast.IsNot: ast.Is,
}


@dataclass
class Mutant:
    module: str
    number: int          # position in the module's mutant list
    line: int
    operator: str
    original: str        # the source text replaced
    replacement: str
    source: str = field(repr=False, default="")

    @property
    def id(self) -> str:
        return f"{self.module}:{self.number}"

    def diff(self, original_source: str) -> str:
        lines = difflib.unified_diff(original_source.splitlines(), self.source.splitlines(),
                                     lineterm="", n=0)
        return "\n".join(x for x in lines if not x.startswith(("---", "+++", "@@")))


@dataclass
class Outcome:
    mutant: str
    status: str          # killed | survived | timeout | invalid
    case: str = ""       # the case that killed it
    detail: str = ""
    seconds: float = 0.0


# -- generating mutants -------------------------------------------------------

def module_path(module: str) -> Path:
    return PACKAGE_ROOT.joinpath(*module.split(".")).with_suffix(".py")


class _Collector(ast.NodeVisitor):
    """Collects (node, operator name, replacement text) for every mutation point."""

    def __init__(self, source: str):
        self.source = source
        self.points: list[tuple[ast.AST, str, str]] = []
        self.int_function = False

    def text(self, node: ast.AST) -> str:
        return ast.get_source_segment(self.source, node)

    def add(self, node, operator, replacement_node_or_text):
        text = replacement_node_or_text if isinstance(replacement_node_or_text, str) \
            else ast.unparse(replacement_node_or_text)
        self.points.append((node, operator, text))

    # Skipped regions ---------------------------------------------------------
    def visit_FunctionDef(self, node):
        if node.name in SKIP_FUNCTIONS:
            return
        saved = self.int_function
        self.int_function = isinstance(node.returns, ast.Name) and node.returns.id == "int"
        for stmt in _without_docstring(node.body):
            self.visit(stmt)
        for default in node.args.defaults + node.args.kw_defaults:
            if default is not None:
                self.visit(default)
        self.int_function = saved

    def visit_ClassDef(self, node):
        if node.name in SKIP_CLASSES:
            return
        for stmt in _without_docstring(node.body):
            self.visit(stmt)

    def visit_Module(self, node):
        for stmt in _without_docstring(node.body):
            self.visit(stmt)

    def visit_Raise(self, node):
        return  # messages and offsets only

    def visit_JoinedStr(self, node):
        return

    def visit_AnnAssign(self, node):
        if node.value is not None:
            self.visit(node.value)

    # Mutation points ---------------------------------------------------------
    def visit_BinOp(self, node):
        for new_op in BINOP_SWAPS.get(type(node.op), []):
            self.add(node, f"binop {_op(node.op)} -> {_op(new_op())}",
                     f"({ast.unparse(ast.BinOp(node.left, new_op(), node.right))})")
        self.generic_visit(node)

    def visit_AugAssign(self, node):
        for new_op in BINOP_SWAPS.get(type(node.op), []):
            self.add(node, f"augassign {_op(node.op)}= -> {_op(new_op())}=",
                     ast.AugAssign(node.target, new_op(), node.value))
        self.generic_visit(node)

    def visit_Compare(self, node):
        for i, op in enumerate(node.ops):
            new = CMP_SWAPS.get(type(op))
            if new is not None:
                ops = list(node.ops)
                ops[i] = new()
                self.add(node, f"compare {_op(op)} -> {_op(new())}",
                         f"({ast.unparse(ast.Compare(node.left, ops, node.comparators))})")
        self.generic_visit(node)

    def visit_BoolOp(self, node):
        new = ast.Or() if isinstance(node.op, ast.And) else ast.And()
        self.add(node, f"boolop {_op(node.op)} -> {_op(new)}", f"({ast.unparse(ast.BoolOp(new, node.values))})")
        self.generic_visit(node)

    def visit_UnaryOp(self, node):
        if isinstance(node.op, (ast.USub, ast.Not)):
            self.add(node, f"unary drop {_op(node.op)}", f"({self.text(node.operand)})")
        self.generic_visit(node)

    def visit_Constant(self, node):
        if type(node.value) is int:
            for delta in (1, -1):
                self.add(node, f"constant {node.value} -> {node.value + delta}", f"({node.value + delta})")

    def visit_If(self, node):
        self._negate(node.test, "if")
        self.generic_visit(node)

    def visit_While(self, node):
        self._negate(node.test, "while")
        self.generic_visit(node)

    def visit_IfExp(self, node):
        self._negate(node.test, "ternary")
        self.generic_visit(node)

    def _negate(self, test, kind):
        self.add(test, f"negate {kind} condition", f"(not ({self.text(test)}))")

    def visit_Return(self, node):
        if self.int_function and node.value is not None:
            zero = isinstance(node.value, ast.Constant) and node.value.value == 0
            self.add(node.value, "return 0" if not zero else "return 1", "(1)" if zero else "(0)")
        self.generic_visit(node)


def _without_docstring(body):
    if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant) \
            and isinstance(body[0].value.value, str):
        return body[1:]
    return body


_OP_TEXT = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.FloorDiv: "//", ast.Mod: "%", ast.LShift: "<<",
            ast.RShift: ">>", ast.BitAnd: "&", ast.BitOr: "|", ast.BitXor: "^", ast.Pow: "**", ast.Lt: "<",
            ast.LtE: "<=", ast.Gt: ">", ast.GtE: ">=", ast.Eq: "==", ast.NotEq: "!=", ast.In: "in",
            ast.NotIn: "not in", ast.Is: "is", ast.IsNot: "is not", ast.And: "and", ast.Or: "or",
            ast.USub: "-", ast.Not: "not"}


def _op(op) -> str:
    return _OP_TEXT[type(op)]


def _replace_span(source: str, node: ast.AST, text: str) -> str:
    """The source with the node's text replaced (AST columns are UTF-8 byte offsets)."""
    lines = source.encode("utf-8").splitlines(keepends=True)
    start = sum(len(x) for x in lines[:node.lineno - 1]) + node.col_offset
    end = sum(len(x) for x in lines[:node.end_lineno - 1]) + node.end_col_offset
    data = source.encode("utf-8")
    return (data[:start] + text.encode("utf-8") + data[end:]).decode("utf-8")


def mutants_of(module: str, source: str | None = None) -> list[Mutant]:
    """Every mutant of a module, in source order; each one compiles and differs from the original."""
    source = module_path(module).read_text() if source is None else source
    tree = ast.parse(source)
    collector = _Collector(source)
    collector.visit(tree)
    original_dump = ast.dump(tree)
    out = []
    for node, operator, text in sorted(collector.points, key=lambda p: (p[0].lineno, p[0].col_offset)):
        mutated = _replace_span(source, node, text)
        try:
            if ast.dump(ast.parse(mutated)) == original_dump:
                continue
        except SyntaxError:
            continue
        out.append(Mutant(module, len(out), node.lineno, operator, collector.text(node), text, mutated))
    return out


# -- running the package --------------------------------------------------------

@dataclass
class Case:
    id: str
    stream: bytes
    tables: list[str]
    expected: dict
    seconds: float = 0.0


def load_cases(suite: Path = SUITE) -> list[Case]:
    cases = []
    for meta_path in sorted(Path(suite).glob("*/case.json")):
        meta = json.loads(meta_path.read_text())
        folder = meta_path.parent
        cases.append(Case(meta["id"], (folder / "stream.mbmc").read_bytes(),
                          [str(folder / t) for t in meta.get("tables", [])], meta["expected"]))
    return cases


def check_case(case: Case) -> str | None:
    """None when the (possibly mutated) decoder meets the case's expectation, else why not:
    the decode from the stream's start, then each start mid-stream (expected.joins, E.5)."""
    try:
        return _check_whole(case) or next(filter(None, (_check_join(case, j) for j in case.expected.get("joins", []))),
                                          None)
    except RecursionError:
        return "crash: RecursionError"
    except Exception as exc:  # a crash of the mutated decoder is a detection
        return f"crash: {type(exc).__name__}: {exc}"[:300]


def _check_whole(case: Case) -> str | None:
    from mbmc.decoder.decoder import decode_stream, load_table_library
    from mbmc.errors import BitstreamError
    from mbmc.io.raw import raw_md5
    want = case.expected
    try:
        decoded = decode_stream(case.stream, library=load_table_library(case.tables))
        if want["result"] == "error":
            return f"accepted an invalid stream (expected [{want['error_class']}])"
        md5 = raw_md5(decoded.samples())
        return None if md5 == want["md5"] else f"MD5 {md5}, expected {want['md5']}"
    except BitstreamError as exc:
        if want["result"] == "decode":
            return f"rejected a valid stream: [{exc.error_class}] {exc}"[:300]
        if exc.error_class != want["error_class"]:
            return f"error class [{exc.error_class}], expected [{want['error_class']}]"
        return None


def _check_join(case: Case, join: dict) -> str | None:
    from mbmc.decoder.decoder import load_table_library
    from mbmc.errors import BitstreamError
    from mbmc.io.decoded_sink import as_frame_array
    from mbmc.io.raw import raw_md5
    from mbmc.seek import decode_from
    try:
        _, frames = decode_from(case.stream, join["start"], library=load_table_library(case.tables))
    except BitstreamError as exc:
        return f"started at frame {join['start']}: [{exc.error_class}] {exc}"[:300]
    md5 = raw_md5(as_frame_array(frames, join["dofs"]))
    return None if md5 == join["md5"] else f"started at frame {join['start']}: MD5 {md5}, expected {join['md5']}"


class _MutantFinder(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Serves one module from the mutant's source; every other module as usual."""

    def __init__(self, module: str, source: str):
        self.module, self.source = module, source

    def find_spec(self, fullname, path=None, target=None):
        if fullname != self.module:
            return None
        return importlib.util.spec_from_file_location(fullname, str(module_path(fullname)), loader=self)

    def create_module(self, spec):
        return None

    def exec_module(self, module):
        exec(compile(self.source, module.__file__, "exec"), module.__dict__)  # noqa: S102 - our own mutant


def _fresh_mbmc(module: str | None, source: str | None) -> None:
    for name in [n for n in sys.modules if n == "mbmc" or n.startswith("mbmc.")]:
        del sys.modules[name]
    if module is not None:
        sys.meta_path.insert(0, _MutantFinder(module, source))


# A child that has used its CPU time is stopped by SIGXCPU (RLIMIT_CPU), so
# load on the machine does not turn a slow survivor into a timeout; the
# parent kills a child only after WALL_FACTOR x the limit of wall-clock
# time, for one that hangs without using the CPU.
WALL_FACTOR = 20


def _child(conn, module, source, cases, cpu_seconds):
    """Runs in a forked process: import the mutant, run the cases, send (case, detail) or None."""
    try:
        import resource
        resource.setrlimit(resource.RLIMIT_AS, (6 << 30, 6 << 30))
        limit = math.ceil(cpu_seconds)   # whole seconds; a forked child's CPU time starts at 0
        resource.setrlimit(resource.RLIMIT_CPU, (limit, limit + 5))
    except (ImportError, ValueError, OSError):
        pass
    sys.setrecursionlimit(3000)
    try:
        _fresh_mbmc(module, source)
        for case in cases:
            start = time.monotonic()
            problem = check_case(case)
            case.seconds = time.monotonic() - start
            if problem is not None:
                conn.send((case.id, problem))
                return
        conn.send(None)
    except BaseException as exc:  # noqa: BLE001 - the import of the mutant itself failed
        conn.send(("<import>", f"crash: {type(exc).__name__}: {exc}"[:300]))


class Runner:
    """Runs mutants in forked children, at most ``jobs`` at a time."""

    def __init__(self, cases: list[Case], *, jobs: int = 2, timeout: float = 30.0):
        self.cases = cases
        self.jobs = jobs
        self.timeout = timeout
        self.kills: dict[str, int] = {}
        self.ctx = multiprocessing.get_context("fork")

    def order(self) -> list[Case]:
        # cases that killed mutants first (mutants cluster), then the cheapest
        return sorted(self.cases, key=lambda c: (-self.kills.get(c.id, 0), c.seconds))

    def baseline(self) -> None:
        """Every case passes unmutated; measures each case's time for the ordering.
        Runs on the modules already imported here (unmutated: only the forked
        children import mutants), leaving sys.modules alone for the caller."""
        for case in self.cases:
            start = time.monotonic()
            problem = check_case(case)
            case.seconds = time.monotonic() - start
            if problem is not None:
                raise SystemExit(f"baseline: case {case.id} fails unmutated: {problem}")

    def run(self, mutants: list[Mutant], deadline: float | None = None, progress=None) -> list[Outcome]:
        pending = list(mutants)
        live: dict = {}   # connection -> (process, mutant, start)
        outcomes: list[Outcome] = []
        while pending or live:
            while pending and len(live) < self.jobs and (deadline is None or time.monotonic() < deadline):
                m = pending.pop(0)
                parent, child = self.ctx.Pipe(duplex=False)
                proc = self.ctx.Process(target=_child, args=(child, m.module, m.source, self.order(),
                                                             self.timeout))
                proc.start()
                child.close()
                live[parent] = (proc, m, time.monotonic())
            if not live:
                break
            ready = wait(list(live), timeout=0.5)
            now = time.monotonic()
            for conn in list(live):
                proc, m, start = live[conn]
                outcome = None
                if conn in ready:
                    try:
                        message = conn.recv()
                    except EOFError:
                        proc.join()
                        message = "cpu" if proc.exitcode == -signal.SIGXCPU else \
                            ("<child>", f"child died (exit {proc.exitcode})")
                    if message == "cpu":
                        outcome = Outcome(m.id, "timeout", detail=f"over {self.timeout:g} CPU seconds",
                                          seconds=now - start)
                    elif message is None:
                        outcome = Outcome(m.id, "survived", seconds=now - start)
                    else:
                        outcome = Outcome(m.id, "killed", message[0], message[1], now - start)
                        self.kills[message[0]] = self.kills.get(message[0], 0) + 1
                elif now - start > WALL_FACTOR * self.timeout:
                    proc.kill()
                    outcome = Outcome(m.id, "timeout", detail=f"over {self.timeout:g} s", seconds=now - start)
                if outcome is not None:
                    proc.join()
                    conn.close()
                    del live[conn]
                    outcomes.append(outcome)
                    if progress:
                        progress(m, outcome)
        return outcomes


# -- verdicts ---------------------------------------------------------------------

def verdict_key(module: str, diff: str) -> str:
    """The key of a verdict: the module and the mutated source text (the diff)."""
    return f"{module}\n{diff}"


def load_verdicts(path: Path) -> dict[str, dict]:
    """Verdict records by key; a missing file is no verdicts."""
    if not Path(path).is_file():
        return {}
    data = json.loads(Path(path).read_text(encoding="utf-8"))
    out = {}
    for n, rec in enumerate(data.get("verdicts", [])):
        for name in ("module", "diff", "verdict", "reason"):
            if not isinstance(rec.get(name), str) or not rec[name]:
                raise SystemExit(f"{path}: verdict {n} has no {name}")
        if rec["verdict"] != "equivalent":
            raise SystemExit(f"{path}: verdict {n} is {rec['verdict']!r}; only 'equivalent' is a verdict "
                             f"(a gap needs a conformance case, not a record)")
        out[verdict_key(rec["module"], rec["diff"])] = rec
    return out


def verdict_record(m: Mutant, source: str, reason: str = "") -> dict:
    return {"module": m.module, "line": m.line, "operator": m.operator, "diff": m.diff(source),
            "verdict": "equivalent" if reason else "", "reason": reason}


@dataclass
class Judged:
    """The outcomes of a run held against the verdicts."""
    equivalent: list[tuple[Mutant, dict]]     # survived, with a verdict
    unjudged: list[Mutant]                    # survived, no verdict: a gap or a missing verdict
    contradicted: list[tuple[Mutant, dict]]   # killed although a verdict says equivalent
    unused: list[dict]                        # verdicts of the modules run that match no mutant


def judge(mutants: list[Mutant], outcomes: list[Outcome], sources: dict[str, str],
          verdicts: dict[str, dict]) -> Judged:
    by_id = {o.mutant: o for o in outcomes}
    j = Judged([], [], [], [])
    matched = set()
    for m in mutants:
        o = by_id.get(m.id)
        key = verdict_key(m.module, m.diff(sources[m.module]))
        rec = verdicts.get(key)
        if rec is not None:
            matched.add(key)
        if o is None:
            continue
        if o.status == "survived":
            (j.equivalent.append((m, rec)) if rec else j.unjudged.append(m))
        elif o.status == "killed" and rec is not None:
            j.contradicted.append((m, rec))
    modules = set(sources)
    j.unused = [rec for key, rec in verdicts.items() if key not in matched and rec["module"] in modules]
    return j


def commit_stamp() -> str:
    """The commit the run is on, and whether the normative code had uncommitted changes."""
    def git(*args):
        return subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True).stdout.strip()
    head = git("rev-parse", "HEAD") or "unknown (not a git checkout)"
    normative = ("reference/mbmc/decoder", "reference/mbmc/syntax", "reference/mbmc/entropy")
    dirty = git("status", "--porcelain", "--", *normative)
    return head + (" with uncommitted changes in the normative code" if dirty else "")


def write_report(path: Path, command: str, cases: int, table: dict, judged: Judged, sources: dict) -> None:
    lines = ["# Mutation testing report", "",
             "Written by `tools/mutation_test.py` in one run; do not edit (regenerate it whenever the",
             "normative code changes). How the harness works: `conformance/mutation.md`.", "",
             f"* commit: `{commit_stamp()}`",
             f"* date: {datetime.datetime.now(datetime.timezone.utc).strftime('%Y-%m-%d %H:%M UTC')}",
             f"* command: `{command}`",
             f"* cases: {cases} (bitstreams/)", "", "```", format_summary(table), "```", ""]
    run_total = sum(r["killed"] + r["survived"] + r["timeout"] for r in table.values())
    detected = sum(r["killed"] + r["timeout"] for r in table.values())
    non_eq = run_total - len(judged.equivalent)
    if non_eq:
        lines += [f"Of {run_total} mutants run, {len(judged.equivalent)} survivors have an equivalence verdict; "
                  f"{detected} of the {non_eq} others are detected ({100 * detected / non_eq:.1f} %).", ""]
    lines += ["## Survivors without a verdict (gaps: each needs a conformance case, or a verdict)", ""]
    lines += [f"- `{m.id}` line {m.line}, {m.operator}\n\n  ```diff\n  "
              + m.diff(sources[m.module]).replace("\n", "\n  ") + "\n  ```" for m in judged.unjudged] or ["(none)"]
    lines += ["", "## Killed mutants whose verdict said equivalent (wrong verdicts)", ""]
    lines += [f"- `{m.id}` line {m.line}: {rec['reason']}" for m, rec in judged.contradicted] or ["(none)"]
    lines += ["", "## Survivors with an equivalence verdict", ""]
    lines += [f"- `{m.id}` line {m.line}, {m.operator}: {rec['reason']}" for m, rec in judged.equivalent] \
        or ["(none)"]
    lines += ["", f"## Verdicts that match no mutant any more ({len(judged.unused)}: their lines changed)", ""]
    lines += [f"- `{rec['module']}` line {rec.get('line', '?')}: {rec['reason']}" for rec in judged.unused] \
        or ["(none)"]
    tmp = Path(path).with_suffix(".tmp")
    tmp.write_text("\n".join(lines) + "\n", encoding="utf-8")
    tmp.replace(path)


# -- reporting ------------------------------------------------------------------

def summarise(mutants: list[Mutant], outcomes: list[Outcome]) -> dict:
    by_id = {o.mutant: o for o in outcomes}
    table: dict[str, dict[str, int]] = {}
    for m in mutants:
        o = by_id.get(m.id)
        row = table.setdefault(m.module, {"mutants": 0, "killed": 0, "survived": 0, "timeout": 0, "not_run": 0})
        row["mutants"] += 1
        row[o.status if o else "not_run"] += 1
    return table


def format_summary(table: dict) -> str:
    lines = [f"{'module':<30} {'mutants':>7} {'killed':>7} {'survived':>8} {'timeout':>7} {'not run':>7}"]
    total = {"mutants": 0, "killed": 0, "survived": 0, "timeout": 0, "not_run": 0}
    for module, row in table.items():
        lines.append(f"{module:<30} {row['mutants']:>7} {row['killed']:>7} {row['survived']:>8} "
                     f"{row['timeout']:>7} {row['not_run']:>7}")
        for k in total:
            total[k] += row[k]
    lines.append(f"{'total':<30} {total['mutants']:>7} {total['killed']:>7} {total['survived']:>8} "
                 f"{total['timeout']:>7} {total['not_run']:>7}")
    run = total["killed"] + total["survived"] + total["timeout"]
    if run:
        lines.append(f"kill rate (killed + timed out, of mutants run): "
                     f"{100 * (total['killed'] + total['timeout']) / run:.1f}%")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--module", action="append", help="dotted module to mutate (repeatable); default: all")
    ap.add_argument("--modules", help="comma-separated dotted modules to mutate (with --module: both)")
    ap.add_argument("--sample", type=int, help="mutate a deterministic sample of N mutants per module")
    ap.add_argument("--seed", type=int, default=0, help="seed of the sample")
    ap.add_argument("--only", action="append", help="run only this mutant id (module:number), repeatable")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--timeout", type=float, default=None, help="CPU seconds per mutant (default: 10 x baseline)")
    ap.add_argument("--max-minutes", type=float, default=None, help="stop starting mutants after this")
    ap.add_argument("--suite", type=Path, default=SUITE)
    ap.add_argument("--json", type=Path, help="write every outcome (and survivors' diffs) here")
    ap.add_argument("--list", action="store_true", help="list the mutants and exit")
    ap.add_argument("--verdicts", type=Path, default=VERDICTS, help="equivalence verdicts (default %(default)s)")
    ap.add_argument("--pending", type=Path, help="write the survivors without a verdict here, in the verdicts' format")
    ap.add_argument("--report", type=Path, help="write the run as a Markdown report, stamped with the commit")
    args = ap.parse_args(argv)

    modules = (args.module or []) + [m.strip() for m in (args.modules or "").split(",") if m.strip()]
    modules = list(dict.fromkeys(modules)) or DEFAULT_MODULES
    for module in modules:
        if not module_path(module).is_file():
            print(f"mutation_test: error: no module {module} ({module_path(module)})", file=sys.stderr)
            return 2
    verdicts = load_verdicts(args.verdicts)
    mutants: list[Mutant] = []
    sources = {}
    for module in modules:
        sources[module] = module_path(module).read_text()
        found = mutants_of(module, sources[module])
        if args.sample is not None and len(found) > args.sample:
            found = sorted(random.Random(f"{args.seed}:{module}").sample(found, args.sample), key=lambda m: m.number)
        mutants += found
    if args.only:
        mutants = [m for m in mutants if m.id in set(args.only)]
    if args.list:
        for m in mutants:
            print(f"{m.id:<34} line {m.line:<4} {m.operator:<28} {m.original!r} -> {m.replacement!r}")
        return 0

    runner = Runner(load_cases(args.suite), jobs=args.jobs)
    start = time.monotonic()
    runner.baseline()
    base = time.monotonic() - start
    runner.timeout = args.timeout or max(10.0, 10 * base)
    print(f"{len(mutants)} mutants of {len(modules)} modules; baseline {base:.2f} s for "
          f"{len(runner.cases)} cases; timeout {runner.timeout:.0f} s", flush=True)
    deadline = start + 60 * args.max_minutes if args.max_minutes else None
    done = [0]

    def progress(m, o):
        done[0] += 1
        if o.status != "killed" or done[0] % 100 == 0:
            print(f"[{done[0]}/{len(mutants)}] {o.status:<8} {m.id} line {m.line} {m.operator}: "
                  f"{m.original!r} -> {m.replacement!r}", flush=True)

    outcomes = runner.run(mutants, deadline, progress)
    table = summarise(mutants, outcomes)
    print(format_summary(table))
    judged = judge(mutants, outcomes, sources, verdicts)
    for m in judged.unjudged:
        print(f"survivor without a verdict: {m.id} line {m.line} {m.operator}\n{m.diff(sources[m.module])}")
    for m, rec in judged.contradicted:
        print(f"killed, but its verdict says equivalent: {m.id} line {m.line} ({rec['reason']})")
    if judged.unused:
        print(f"{len(judged.unused)} verdicts of these modules match no mutant (their lines changed)")
    if args.pending:
        args.pending.write_text(json.dumps({"verdicts": [verdict_record(m, sources[m.module])
                                                         for m in judged.unjudged]}, indent=1) + "\n")
    if args.report:
        write_report(args.report, " ".join(["python tools/mutation_test.py"] + (argv if argv is not None
                                                                                else sys.argv[1:])),
                     len(runner.cases), table, judged, sources)
    if args.json:
        by_id = {m.id: m for m in mutants}
        records = []
        for o in outcomes:
            m = by_id[o.mutant]
            rec = asdict(o) | {"line": m.line, "operator": m.operator, "original": m.original,
                               "replacement": m.replacement}
            if o.status != "killed":
                rec["diff"] = m.diff(sources[m.module])
            records.append(rec)
        args.json.write_text(json.dumps({"summary": table, "outcomes": records}, indent=1) + "\n")
    return 1 if judged.unjudged or judged.contradicted else 0


if __name__ == "__main__":
    sys.exit(main())
