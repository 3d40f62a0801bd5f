#!/usr/bin/env python3
"""Build the MBMC specification: spec/*.md -> spec/build/mbmc.html (one self-contained page).

    python tools/build_spec.py            # build spec/build/mbmc.html
    python tools/build_spec.py --check    # build in memory and run every consistency check; write nothing
    python tools/build_spec.py --report   # also print the drift report (clauses without code, code without clause)

The sources are Markdown, one file per clause. Clause numbers are written in
the headings (``### 8.4.4 Hermite segment reconstruction``) because the
reference decoder cites them in comments; the build checks that they run in
sequence. Directives the build expands:

``{{syntax:NAME}}``          syntax table of mbmc.syntax.structures or mbmc.syntax.segment_syntax (NAME = its name)
``{{code:DOTTED.NAME}}``     source text of a function, method or class, read with inspect.getsource
``{{docstring:MODULE}}``     a module's docstring, quoted (the output formats of mbmc.io.raw / mbmc.io.exr)
``{{table:NAME}}``           a table generated from the code (see GENERATED_TABLES)
``{{=EXPR}}``                inline, also inside equations: the value of EXPR over the constants of
                             the normative code (CONSTANTS), e.g. ``{{=T_BITS+SLOPE_BITS}}``
``[[clause:8.4.4]]``, ``[[table:ID]]``, ``[[eq:ID]]``, ``[[fig:ID]]``, ``[[bib:ID]]``  cross references
``$...$``, ``$$...$$ {#eq:ID}`` equations (MathML, offline, via latex2mathml)
``Table: caption {#table:ID}``  caption of the hand-written table that follows
``![caption](figures/x.png){#fig:ID}``  figure, embedded as a data: URI
``<!-- no-code -->``         after a heading: the clause is deliberately not cited by code
``[N] {#bib:ID} text``       a bibliography entry (bibliography.md)

Any broken reference, unknown directive, missing figure or out-of-sequence
clause number fails the build with the file and line (exit 1), and so does
a ``{{code:...}}`` function printed under a clause other than the one its
first-line comment cites.
"""

from __future__ import annotations

import argparse
import ast
import base64
import html
import importlib
import inspect
import re
import sys
import textwrap
from dataclasses import dataclass, field
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "reference"))

import markdown  # noqa: E402
from latex2mathml.converter import convert as latex_to_mathml  # noqa: E402

SPEC_DIR = REPO / "spec"
OUT = SPEC_DIR / "build" / "mbmc.html"
PACKAGE_DIR = REPO / "reference" / "mbmc"
# Modules whose functions are normative (CONTRIBUTING.md): every clause
# comment in them must cite a clause of the spec.
NORMATIVE = ("decoder", "syntax", "entropy/context.py", "entropy/range_decoder.py",
             "entropy/binarization.py")

CLAUSE_RE = r"(?:[0-9]+(?:\.[0-9]+)*|[A-Z](?:\.[0-9]+)*)"
HEADING_RE = re.compile(r"^(#{1,6})\s+(.*?)\s*$")
NUMBERED_RE = re.compile(rf"^(?:Annex\s+)?({CLAUSE_RE})\s+(.*)$")
REF_RE = re.compile(r"\[\[(clause|table|eq|fig|bib):([^\]]+)\]\]")
VALUE_RE = re.compile(r"\{\{=([^}]+)\}\}")
DIRECTIVE_RE = re.compile(r"\{\{(syntax|code|docstring|table):([^}]+)\}\}")
CAPTION_RE = re.compile(r"^Table:\s*(.*?)\s*\{#table:([\w.-]+)\}\s*$")
FIGURE_RE = re.compile(r"^!\[(.*?)\]\((.*?)\)\{#fig:([\w.-]+)\}\s*$")
DISPLAY_EQ_RE = re.compile(r"^\$\$(.*?)\$\$\s*(?:\{#eq:([\w.-]+)\})?\s*$")
BIB_RE = re.compile(r"^\[(\d+)\]\s*\{#bib:([\w.-]+)\}\s*(.*)$")
# A clause citation in code: a full-line comment "# 8.4.4 Title", a trailing
# "# 7.3.3: note" after code, or a docstring opening with the number.
CITE_LINE_RE = re.compile(rf"^\s*#\s*(?:--\s*)?({CLAUSE_RE}\.[0-9]+)\s+\S")
CITE_TRAIL_RE = re.compile(rf"\S\s+#\s*({CLAUSE_RE}\.[0-9]+):\s")
CITE_DOC_RE = re.compile(rf'^\s*"""({CLAUSE_RE}\.[0-9]+)\s+\S')


class BuildError(Exception):
    """A problem in the sources, with the place it was found."""

    def __init__(self, where: str, message: str):
        super().__init__(f"{where}: {message}")


# --------------------------------------------------------------------------- data model

@dataclass
class Clause:
    number: str | None      # "8.4.4", "A.1", None for unnumbered (front matter)
    title: str
    level: int
    anchor: str
    file: str
    line: int
    no_code: bool = False
    informative: bool = False

    @property
    def label(self) -> str:
        if self.number is None:
            return self.title
        if self.number.isalpha():
            return f"Annex {self.number} {self.title}"
        return f"{self.number} {self.title}"


@dataclass
class Target:
    kind: str
    key: str
    anchor: str
    text: str               # what a reference shows: "8.4.4", "Table 3", "(5)", "Figure 2", "[4]"


@dataclass
class Build:
    html: str = ""
    clauses: list[Clause] = field(default_factory=list)
    targets: dict[tuple[str, str], Target] = field(default_factory=dict)
    code_included: list[str] = field(default_factory=list)
    syntax_included: list[str] = field(default_factory=list)
    tables_included: list[str] = field(default_factory=list)
    equations: int = 0
    citations: dict[str, list[str]] = field(default_factory=dict)   # clause -> ["file:line", ...]
    problems: list[str] = field(default_factory=list)

    def clause_numbers(self) -> set[str]:
        return {c.number for c in self.clauses if c.number}


def spec_files(spec_dir: Path) -> list[Path]:
    """Clause files in document order: 00..NN, then annexes, then the bibliography."""
    def key(p: Path):
        name = p.name
        if name[0].isdigit():
            return (0, name)
        if name.startswith("annex."):
            return (1, name)
        return (2, name)
    return sorted((p for p in spec_dir.glob("*.md") if p.name != "README.md"), key=key)


# --------------------------------------------------------------------------- code citations

def code_citations(package_dir: Path = PACKAGE_DIR) -> dict[str, list[str]]:
    """Clause number -> places in the package that cite it."""
    found: dict[str, list[str]] = {}
    for path in sorted(package_dir.rglob("*.py")):
        rel = path.relative_to(package_dir.parent)
        for i, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            m = CITE_LINE_RE.match(line) or CITE_TRAIL_RE.search(line) or CITE_DOC_RE.match(line)
            if m:
                found.setdefault(m.group(1), []).append(f"{rel}:{i}")
    return found


def is_normative(path: Path, package_dir: Path = PACKAGE_DIR) -> bool:
    rel = path.relative_to(package_dir).as_posix()
    return any(rel == n or rel.startswith(n + "/") for n in NORMATIVE)


def normative_functions(package_dir: Path = PACKAGE_DIR) -> list[tuple[str, str | None]]:
    """(qualified name, clause cited by its first body line or None) of every
    function and method in the normative modules."""
    out = []
    for path in sorted(package_dir.rglob("*.py")):
        if not is_normative(path, package_dir) or path.name == "constant_tables.py":
            continue
        lines = path.read_text(encoding="utf-8").splitlines()
        module = ".".join(path.relative_to(package_dir.parent).with_suffix("").parts)
        tree = ast.parse("\n".join(lines))
        for node, qual in _functions(tree, module):
            out.append((qual, first_clause_comment(lines, node)))
    return out


def first_clause_comment(lines: list[str], node) -> str | None:
    """The clause cited by the first line of a function's body: a comment above
    its first statement, or the comment right after its docstring."""
    first = node.body[0]
    i, top = first.lineno - 2, None
    while i >= node.lineno and lines[i].strip().startswith("#"):
        top, i = i, i - 1
    candidate = lines[top] if top is not None else None
    above = node.lineno - 2 - len(getattr(node, "decorator_list", []))
    if candidate is None and above >= 0 and lines[above].strip().startswith("#"):
        candidate = lines[above]  # a comment directly above the def (reconstruct.py does this)
    if candidate is None and isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant) \
            and isinstance(first.value.value, str) and len(node.body) > 1:
        after = first.end_lineno  # 0-based index of the line after the docstring
        if after < len(lines) and lines[after].strip().startswith("#"):
            candidate = lines[after]
    m = CITE_LINE_RE.match(candidate) if candidate else None
    return m.group(1) if m else None


def printed_clause(obj) -> str | None:
    """The clause a function's first line cites (:func:`first_clause_comment`),
    read from its module's source so that a comment directly above the
    ``def`` counts too."""
    target = inspect.unwrap(obj)
    path = inspect.getsourcefile(target)
    lines = Path(path).read_text(encoding="utf-8").splitlines()
    tree = ast.parse("\n".join(lines))
    qualname = f"{target.__module__}.{target.__qualname__}"
    for node, qual in _functions(tree, target.__module__):
        if qual == qualname:
            return first_clause_comment(lines, node)
    return None


def _functions(tree, module: str):
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            yield node, f"{module}.{node.name}"
        elif isinstance(node, ast.ClassDef):
            for item in node.body:
                if isinstance(item, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    yield item, f"{module}.{node.name}.{item.name}"


# --------------------------------------------------------------------------- generated content

def resolve_object(dotted: str):
    parts = dotted.split(".")
    for cut in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:cut]))
        except ImportError:
            continue
        for name in parts[cut:]:
            obj = getattr(obj, name)
        return obj.fget if isinstance(obj, property) else obj
    raise ImportError(dotted)


def html_table(table_id: str, caption: str, header: list[str], rows: list[list[str]],
               css: str = "") -> str:
    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    body = "\n".join("<tr>" + "".join(f"<td>{c}</td>" for c in row) + "</tr>" for row in rows)
    cls = f' class="{css}"' if css else ""
    return (f'<div class="tablewrap"><table id="{table_id}"{cls}>\n<caption>{caption}</caption>\n'
            f"<thead><tr>{head}</tr></thead>\n<tbody>\n{body}\n</tbody>\n</table></div>")


def syntax_rows(name: str):
    """The rows of a syntax table: a clause 6 structure, or an arithmetic-coded one of 9.8 / 9.9."""
    from mbmc.syntax import dsl, segment_syntax
    from mbmc.syntax.structures import ALL_SYNTAX
    for syntax in ALL_SYNTAX:
        if syntax.name == name:
            return syntax, dsl.render_rows(syntax)
    syntax = segment_syntax.structure(name)
    return syntax, segment_syntax.render_rows(syntax)


def render_syntax(name: str, caption: str, anchor: str) -> str:
    syntax, rows = syntax_rows(name)
    body = []
    for r in rows:
        pad = "&nbsp;" * (4 * r.depth)
        text = html.escape(r.text)
        if r.descriptor:  # a syntax element
            text = f'<span class="element">{text}</span>'
        body.append([f'<span class="syn">{pad}{text}</span>', html.escape(r.descriptor), html.escape(r.legal),
                     f"<code>{html.escape(r.error_class)}</code>" if r.error_class else ""])
    return html_table(anchor, caption, ["Syntax element", "Descriptor", "Legal range", "Error class"], body,
                      "syntax")


def _levels_table():
    from mbmc.syntax.levels import LEVELS
    names = list(next(iter(LEVELS.values())).limits())
    header = ["Limit"] + [f"Level {n}" for n in sorted(LEVELS)]
    rows = [[f"<code>{n}</code>"] + [str(LEVELS[lv].limits()[n]) for lv in sorted(LEVELS)] for n in names]
    return header, rows


def _profiles_table():
    from mbmc.syntax.levels import MODE_NAMES, PROFILES
    header = ["profile", "Name", "group_mode values allowed"]
    rows = [[str(p), html.escape(name), ", ".join(f"{m} ({MODE_NAMES[m]})" for m in sorted(modes))]
            for p, (name, modes) in sorted(PROFILES.items())]
    return header, rows


def _unit_types_table():
    from mbmc.syntax.structures import ALL_SYNTAX, UNIT_NAMES
    syntax_of = {"sequence_header": "sequence_header", "posture_table": "posture_table_unit",
                 "gesture_table": "gesture_table_unit", "table_ref": "table_ref_unit",
                 "layout": "layout_unit", "index": "index_unit",
                 "segment_data": "segment_data_header", "end_of_stream": "end_of_stream_unit"}
    clause_of = {s.name: s.clause for s in ALL_SYNTAX}
    rows = []
    for value, name in sorted(UNIT_NAMES.items()):
        syn = syntax_of[name]
        extra = " followed by segment_data( ) ([[clause:9.8]])" if name == "segment_data" else ""
        rows.append([f"0x{value:02X}", f"<code>{name}</code>",
                     f"{syn}( ) ([[clause:{clause_of[syn]}]]){extra}"])
    rows.append(["all other values", "reserved", "skipped by decoders ([[clause:8.1.2]])"])
    return ["unit_type", "Name", "Payload syntax"], rows


def _channel_types_table():
    from mbmc.syntax.structures import CHANNEL_TYPES
    return ["channel_type", "BVH channel", "dof_kind"], [
        [str(i), f"<code>{n}</code>", "0 (rotation)" if n.endswith("rotation") else "1 (translation)"]
        for i, n in enumerate(CHANNEL_TYPES)]


def _rcos_table():
    from mbmc.decoder.constant_tables import RCOS
    rows = []
    for base in range(0, len(RCOS), 16):
        rows.append([str(base)] + [str(v) for v in RCOS[base:base + 16]])
    return ["i"] + [f"+{k}" for k in range(16)], rows


def _dct_table():
    from mbmc.decoder.constant_tables import DCT_BASIS
    rows = []
    for n in range(1, len(DCT_BASIS)):
        for k, row in enumerate(DCT_BASIS[n]):
            rows.append([str(n), str(k), '<span class="nums">' + " ".join(str(v) for v in row) + "</span>"])
    return ["N", "k", "DCT_BASIS[N][k][i], i = 0 .. N - 1"], rows


def _transform_table():
    from mbmc.decoder.constant_tables import TRANSFORM_BASIS
    rows = []
    for n, basis in TRANSFORM_BASIS.items():
        for k, row in enumerate(basis):
            rows.append([str(n), str(k), '<span class="nums">' + " ".join(str(v) for v in row) + "</span>"])
    return ["N", "k", "TRANSFORM_BASIS[N][k][i], i = 0 .. N - 1"], rows


def _context_init_table():
    from mbmc.decoder.transform_context_init import PREFIX_INIT, SUFFIX_INIT
    from mbmc.decoder.transform import COUNT_CLASSES, INITIAL_CLASSES, LEVEL_CLASSES, MAGNITUDE_CLASSES
    names = ([f"count[{c}]" for c in range(COUNT_CLASSES)]
             + [f"level[{l}][{m}]" for l in range(LEVEL_CLASSES) for m in range(MAGNITUDE_CLASSES)]
             + [f"initial[{t}]" for t in range(INITIAL_CLASSES)]
             + [f"last[{l}][{m}]" for l in range(LEVEL_CLASSES) for m in range(MAGNITUDE_CLASSES)])
    rows = []
    for model, name in enumerate(names):
        prefix = " ".join(f"{k}:{p}/{n}" for m, k, p, n in PREFIX_INIT if m == model)
        suffix = " ".join(f"{k},{i}:{p}/{n}" for m, k, i, p, n in SUFFIX_INIT if m == model)
        rows.append([str(model), f"<code>{name}</code>", f'<span class="nums">{prefix or "-"}</span>',
                     f'<span class="nums">{suffix or "-"}</span>'])
    return ["Model", "uvlc model of", "prefix[k]: k:p/n", "suffix[k][i]: k,i:p/n"], rows


def _name_words_table():
    from mbmc.syntax.name_words import NAME_WORDS
    rows = []
    for base in range(0, len(NAME_WORDS), 8):
        rows.append([str(base)] + [f"<code>{w}</code>" if w != " " else "(space)"
                                   for w in NAME_WORDS[base:base + 8]])
        rows[-1] += [""] * (9 - len(rows[-1]))
    return ["w"] + [f"+{k}" for k in range(8)], rows


# Named constants of the normative code, with the module that defines them:
# the constants table of clause 4.9, and the names a {{=EXPR}} may use.
CONSTANTS = [
        ("mbmc.syntax.levels", "SAMPLE_BITS"), ("mbmc.syntax.levels", "SAMPLE_MIN"),
        ("mbmc.syntax.levels", "SAMPLE_MAX"), ("mbmc.syntax.levels", "MAX_TRANSFORM_SIZE"),
        ("mbmc.syntax.dsl", "MAX_STRING_BYTES"),
        ("mbmc.syntax.name_words", "LITERAL_PIECE"),
        ("mbmc.syntax.bits", "UE_MAX_LEADING_ZEROS"), ("mbmc.syntax.units", "MAX_SIZE_CODE_BYTES"),
        ("mbmc.syntax.units", "ABSOLUTE_MAX_UNIT_SIZE"),
        ("mbmc.entropy.context", "PROB_BITS"), ("mbmc.entropy.context", "PROB_ONE"),
        ("mbmc.entropy.context", "PROB_MIN"), ("mbmc.entropy.context", "PROB_INIT"),
        ("mbmc.entropy.context", "ADAPT_LIMIT"), ("mbmc.entropy.context", "COUNT_MAX"),
        ("mbmc.entropy.range_decoder", "MASK32"), ("mbmc.entropy.range_decoder", "RANGE_TOP"),
        ("mbmc.entropy.range_decoder", "INIT_BYTES"), ("mbmc.entropy.range_decoder", "MAX_OVERREAD"),
        ("mbmc.entropy.binarization", "TREE_MAX_BITS"), ("mbmc.entropy.binarization", "UVLC_MAX_PREFIX"),
        ("mbmc.entropy.binarization", "UVLC_MAX_VALUE"),
        ("mbmc.decoder.constant_tables", "WINDOW_STEPS"), ("mbmc.decoder.constant_tables", "WINDOW_BITS"),
        ("mbmc.decoder.constant_tables", "BASIS_BITS"), ("mbmc.decoder.window", "WINDOW_ONE"),
        ("mbmc.decoder.posture", "SLOPE_BITS"), ("mbmc.decoder.posture", "T_BITS"),
        ("mbmc.decoder.sequence", "MAX_HYBRID_LAG_BITS"), ("mbmc.decoder.segments", "MAX_COEFF_MAGNITUDE"),
        ("mbmc.decoder.segments", "KIND_POSTURE"), ("mbmc.decoder.segments", "KIND_GESTURE"),
        ("mbmc.decoder.segments", "KIND_FALLBACK"), ("mbmc.decoder.segments", "KIND_HYBRID"),
        ("mbmc.syntax.levels", "MODE_POSTURE"), ("mbmc.syntax.levels", "MODE_GESTURE"),
        ("mbmc.syntax.levels", "MODE_HYBRID"), ("mbmc.syntax.levels", "MODE_TRANSFORM"),
        ("mbmc.decoder.segments", "KIND_TRANSFORM"), ("mbmc.decoder.sequence", "MAX_TRANSFORM_LAG_BITS"),
        ("mbmc.decoder.transform", "QSTEP_BITS"), ("mbmc.decoder.transform", "MAX_QP"),
        ("mbmc.decoder.transform", "MAX_SCALED_COEFF"), ("mbmc.decoder.transform", "COUNT_CLASSES"),
        ("mbmc.decoder.transform", "COUNT_NO_PREVIOUS"), ("mbmc.decoder.transform", "COUNT_STILL"),
        ("mbmc.decoder.transform", "LEVEL_CLASSES"), ("mbmc.decoder.transform", "MAGNITUDE_CLASSES"),
        ("mbmc.decoder.transform", "INITIAL_CLASSES"), ("mbmc.decoder.transform", "MAX_LTP_DISTANCE"),
        ("mbmc.decoder.transform", "INITIAL_LTP_DISTANCE"), ("mbmc.decoder.transform", "LTP_FLAG_CONTEXTS"),
]


def constant_value(name: str) -> int:
    for module, n in CONSTANTS:
        if n == name:
            return getattr(importlib.import_module(module), name)
    raise KeyError(name)


def evaluate_value(expr: str, where: str) -> int:
    """The value of a ``{{=EXPR}}``: integers, names of CONSTANTS, + - * // << and parentheses."""
    def ev(node):
        if isinstance(node, ast.Expression):
            return ev(node.body)
        if isinstance(node, ast.Constant) and isinstance(node.value, int):
            return node.value
        if isinstance(node, ast.Name):
            try:
                return constant_value(node.id)
            except KeyError:
                raise BuildError(where, f"{{{{={expr}}}}}: {node.id} is not a constant of the normative code "
                                        f"(add it to CONSTANTS)") from None
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
            return -ev(node.operand)
        ops = {ast.Add: lambda a, b: a + b, ast.Sub: lambda a, b: a - b, ast.Mult: lambda a, b: a * b,
               ast.FloorDiv: lambda a, b: a // b, ast.LShift: lambda a, b: a << b}
        if isinstance(node, ast.BinOp) and type(node.op) in ops:
            return ops[type(node.op)](ev(node.left), ev(node.right))
        raise BuildError(where, f"{{{{={expr}}}}}: only integers, constants and + - * // << are allowed")
    try:
        tree = ast.parse(expr.strip(), mode="eval")
    except SyntaxError:
        raise BuildError(where, f"{{{{={expr}}}}} is not an expression") from None
    return ev(tree)


def expand_values(line: str, where: str) -> str:
    """Replace every ``{{=EXPR}}`` by its value, so that numerals of equations and
    text that are constants of the code are read from the code."""
    return VALUE_RE.sub(lambda m: str(evaluate_value(m.group(1), where)), line)


def _constants_table():
    """Named constants of the normative code, with the module that defines them."""
    rows = []
    for module, name in CONSTANTS:
        value = getattr(importlib.import_module(module), name)
        shown = f"0x{value:X}" if name == "MASK32" else str(value)
        rows.append([f"<code>{name}</code>", shown, f"<code>{module}</code>"])
    return ["Name", "Value", "Defined in"], rows


GENERATED_TABLES = {
    "levels": ("Level limits", _levels_table),
    "profiles": ("Profiles", _profiles_table),
    "unit_types": ("unit_type values", _unit_types_table),
    "channel_types": ("channel_type values", _channel_types_table),
    "rcos": ("RCOS[i], the raised-cosine window in units of 2<sup>-15</sup>, i = 0 .. 256", _rcos_table),
    "dct_basis": ("DCT_BASIS[N][k][i] in units of 2<sup>-14</sup>", _dct_table),
    "transform_basis": ("TRANSFORM_BASIS[N][k][i] in units of 2<sup>-14</sup>", _transform_table),
    "context_init": ("Trained initial states (p, n) of the transform contexts", _context_init_table),
    "name_words": ("NAME_WORDS[w], the words of a name (4.10.4)", _name_words_table),
    "constants": ("Constants of the normative code", _constants_table),
}


# --------------------------------------------------------------------------- the builder

class Builder:
    def __init__(self, spec_dir: Path):
        self.spec_dir = spec_dir
        self.out = Build()
        self.placeholders: list[str] = []
        self.table_no = 0
        self.fig_no = 0
        self.eq_no = 0
        self.refs: list[tuple[str, str, str, int]] = []   # kind, key, file, line
        self.current_clause: str | None = None   # the clause being rendered

    # -- placeholders keep generated HTML away from the Markdown converter
    def hold(self, fragment: str) -> str:
        self.placeholders.append(fragment)
        return f"@@PH{len(self.placeholders) - 1}@@"

    def release(self, text: str) -> str:
        def put(m):
            return self.release(self.placeholders[int(m.group(1))])
        text = re.sub(r"<p>@@PH(\d+)@@</p>", put, text)
        return re.sub(r"@@PH(\d+)@@", put, text)

    def target(self, kind: str, key: str, anchor: str, text: str, where: str) -> None:
        if (kind, key) in self.out.targets:
            raise BuildError(where, f"{kind}:{key} is defined twice")
        self.out.targets[(kind, key)] = Target(kind, key, anchor, text)

    # -- pass 1: headings, captions, equations, figures, bibliography -> numbered targets
    def scan(self, files: list[Path]) -> None:
        previous: list[str] | None = None
        for path in files:
            in_code = False
            lines = path.read_text(encoding="utf-8").splitlines()
            for i, line in enumerate(lines, 1):
                where = f"{path.name}:{i}"
                if line.startswith("```"):
                    in_code = not in_code
                if in_code:
                    continue
                m = HEADING_RE.match(line)
                if m:
                    previous = self.heading(m, lines, i, path.name, previous)
                    continue
                for kind, name in DIRECTIVE_RE.findall(line):
                    self.generated_target(kind, name.strip(), where)
                if (m := CAPTION_RE.match(line)):
                    self.table_no += 1
                    self.target("table", m.group(2), f"table-{m.group(2)}", f"Table {self.table_no}", where)
                elif (m := FIGURE_RE.match(line)):
                    self.fig_no += 1
                    self.target("fig", m.group(3), f"fig-{m.group(3)}", f"Figure {self.fig_no}", where)
                elif (m := DISPLAY_EQ_RE.match(line)):
                    self.eq_no += 1
                    if m.group(2):
                        self.target("eq", m.group(2), f"eq-{m.group(2)}", f"({self.eq_no})", where)
                elif (m := BIB_RE.match(line)):
                    self.target("bib", m.group(2), f"bib-{m.group(2)}", f"[{m.group(1)}]", where)
        self.out.equations = self.eq_no

    def heading(self, m, lines, i, fname, previous):
        level, text = len(m.group(1)), m.group(2)
        where = f"{fname}:{i}"
        nm = NUMBERED_RE.match(text)
        nxt = lines[i] if i < len(lines) else ""
        no_code = "<!-- no-code -->" in nxt
        informative = "(informative)" in text or "<!-- informative -->" in nxt
        if nm and level <= 4:
            number, title = nm.group(1), nm.group(2)
            parts = number.split(".")
            if len(parts) != level:
                raise BuildError(where, f"clause {number} needs heading level {len(parts)}, has {level}")
            self.check_sequence(parts, previous, where)
            anchor = f"clause-{number}"
            clause = Clause(number, title, level, anchor, fname, i, no_code, informative)
            self.target("clause", number, anchor, number if not number.isalpha() else f"Annex {number}", where)
            previous = parts
        else:
            slug = re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-")
            clause = Clause(None, text, level, f"sec-{slug}", fname, i, no_code, informative)
        # A clause inherits "informative" from its parent (an informative annex or clause).
        parent = next((c for c in reversed(self.out.clauses) if c.level < clause.level), None)
        if parent is not None and parent.informative:
            clause.informative = True
        self.out.clauses.append(clause)
        return previous

    @staticmethod
    def check_sequence(parts: list[str], previous: list[str] | None, where: str) -> None:
        """Each number follows the one before: a first child (.1), the next sibling,
        or the next number of an ancestor. Annexes go A, B, C, ..."""
        def succ(x: str) -> str:
            return chr(ord(x) + 1) if x.isalpha() else str(int(x) + 1)
        if previous is None:
            ok = len(parts) == 1
        else:
            ok = parts == previous + ["1"]
            for depth in range(1, len(previous) + 1):
                if parts == previous[:depth - 1] + [succ(previous[depth - 1])]:
                    ok = True
            if len(parts) == 1 and parts[0] == "A" and not previous[0].isalpha():
                ok = True  # the first annex after the last numbered clause
        if not ok:
            raise BuildError(where, f"clause {'.'.join(parts)} does not follow {'.'.join(previous or [])}")

    def generated_target(self, kind: str, name: str, where: str) -> None:
        if kind == "syntax":
            self.table_no += 1
            self.target("table", f"syntax-{name}", f"syntax-{name}", f"Table {self.table_no}", where)
        elif kind == "table":
            if name not in GENERATED_TABLES:
                raise BuildError(where, f"unknown generated table {name!r} (known: {', '.join(GENERATED_TABLES)})")
            self.table_no += 1
            self.target("table", name, f"table-{name}", f"Table {self.table_no}", where)

    # -- pass 2: render
    def render_file(self, path: Path) -> str:
        lines = path.read_text(encoding="utf-8").splitlines()
        out: list[str] = []
        in_code = False
        code_buf: list[str] = []
        code_buf_lang = ""
        clause_iter = iter([c for c in self.out.clauses if c.file == path.name])
        for i, line in enumerate(lines, 1):
            where = f"{path.name}:{i}"
            if line.startswith("```"):
                if in_code:
                    out.append(self.hold(code_block("\n".join(code_buf), code_buf_lang)))
                    code_buf, in_code = [], False
                else:
                    in_code, code_buf_lang = True, line[3:].strip()
                continue
            if in_code:
                code_buf.append(line)
                continue
            line = expand_values(line, where)
            m = HEADING_RE.match(line)
            if m:
                c = next(clause_iter)
                self.current_clause = c.number
                tag = f"h{min(c.level + 1, 6)}"
                num = f'<span class="num">{html.escape(c.number if not c.number.isalpha() else "Annex " + c.number)}</span> ' \
                    if c.number else ""
                out.append(self.hold(f'<{tag} id="{c.anchor}">{num}{self.inline(c.title, where)}'
                                     f'<a class="self" href="#{c.anchor}">¶</a></{tag}>'))
                continue
            if (m := CAPTION_RE.match(line)):
                t = self.out.targets[("table", m.group(2))]
                out.append(self.hold(f'<p class="caption" id="{t.anchor}">{t.text} — '
                                     f'{self.inline(m.group(1), where)}</p>'))
                continue
            if (m := FIGURE_RE.match(line)):
                out.append(self.hold(self.figure(m, where)))
                continue
            if (m := DISPLAY_EQ_RE.match(line)):
                out.append(self.hold(self.display_equation(m, where)))
                continue
            if (m := BIB_RE.match(line)):
                t = self.out.targets[("bib", m.group(2))]
                out.append(self.hold(f'<p class="bib" id="{t.anchor}">{t.text} {self.inline(m.group(3), where)}</p>'))
                continue
            stripped = line.strip()
            dm = DIRECTIVE_RE.fullmatch(stripped)
            if dm:
                out.append("")
                out.append(self.hold(self.directive(dm.group(1), dm.group(2).strip(), where)))
                out.append("")
                continue
            if DIRECTIVE_RE.search(line):
                raise BuildError(where, "a {{...}} directive must stand alone on its line")
            out.append(self.inline(line, where, hold=True))
        if in_code:
            raise BuildError(f"{path.name}:{len(lines)}", "unterminated code block")
        return markdown.markdown("\n".join(out), extensions=["tables", "sane_lists"])

    def inline(self, text: str, where: str, hold: bool = False) -> str:
        """Math, references and code spans of one line. With ``hold`` the results are
        placeholders (the line then goes through Markdown); otherwise HTML."""
        pieces = re.split(r"(`[^`]*`)", text)
        result = []
        for piece in pieces:
            if piece.startswith("`") and piece.endswith("`") and len(piece) >= 2:
                frag = f"<code>{html.escape(piece[1:-1])}</code>"
                result.append(self.hold(frag) if hold else frag)
                continue

            def math(m):
                try:
                    frag = latex_to_mathml(m.group(1), display="inline")
                except Exception as exc:  # latex2mathml raises assorted exceptions
                    raise BuildError(where, f"bad equation ${m.group(1)}$: {exc}") from None
                return self.hold(frag) if hold else frag
            piece = re.sub(r"(?<!\\)\$([^$]+?)\$", math, piece)

            def ref(m):
                frag = self.reference(m.group(1), m.group(2).strip(), where)
                return self.hold(frag) if hold else frag
            piece = REF_RE.sub(ref, piece)
            if not hold:
                piece = markdown.markdown(piece).removeprefix("<p>").removesuffix("</p>")
            result.append(piece)
        return "".join(result)

    def reference(self, kind: str, key: str, where: str) -> str:
        t = self.out.targets.get((kind, key))
        if t is None and kind == "table":
            t = self.out.targets.get((kind, f"syntax-{key}"))
        if t is None:
            raise BuildError(where, f"broken reference [[{kind}:{key}]]")
        return f'<a class="ref" href="#{t.anchor}">{html.escape(t.text)}</a>'

    def display_equation(self, m, where: str) -> str:
        try:
            mathml = latex_to_mathml(m.group(1).strip(), display="block")
        except Exception as exc:
            raise BuildError(where, f"bad equation: {exc}") from None
        label = m.group(2)
        number = self.out.targets[("eq", label)].text if label else ""
        anchor = f' id="eq-{label}"' if label else ""
        return f'<div class="equation"{anchor}><div class="math">{mathml}</div><div class="eqno">{number}</div></div>'

    def figure(self, m, where: str) -> str:
        src = self.spec_dir / m.group(2)
        if not src.is_file():
            raise BuildError(where, f"figure {m.group(2)} not found")
        data = base64.b64encode(src.read_bytes()).decode("ascii")
        t = self.out.targets[("fig", m.group(3))]
        caption = self.inline(m.group(1), where)
        return (f'<figure id="{t.anchor}"><img alt="{html.escape(m.group(1))}" src="data:image/png;base64,{data}">'
                f"<figcaption>{t.text} — {caption}</figcaption></figure>")

    def directive(self, kind: str, name: str, where: str) -> str:
        try:
            if kind == "syntax":
                t = self.out.targets[("table", f"syntax-{name}")]
                self.out.syntax_included.append(name)
                syntax, _ = syntax_rows(name)
                frag = render_syntax(name, f"{t.text} — {html.escape(name)}( ) syntax", t.anchor)
                return self.release_refs(frag, where)
            if kind == "table":
                t = self.out.targets[("table", name)]
                caption, fn = GENERATED_TABLES[name]
                header, rows = fn()
                self.out.tables_included.append(name)
                css = "numbers" if name in ("rcos", "dct_basis", "transform_basis", "context_init") else ""
                return self.release_refs(html_table(t.anchor, f"{t.text} — {caption}", header, rows, css), where)
            if kind == "code":
                obj = resolve_object(name)
                cited = printed_clause(obj)
                if cited != self.current_clause:
                    raise BuildError(where, f"{{{{code:{name}}}}} is printed under clause {self.current_clause}, "
                                            f"but its first line cites {cited or 'no clause'}: print it "
                                            f"under the clause it cites, or correct its comment")
                source = textwrap.dedent(inspect.getsource(obj)).rstrip()
                module = inspect.getmodule(obj).__name__
                self.out.code_included.append(name)
                label = f'<div class="codelabel">{html.escape(module.replace(".", "/"))}.py — ' \
                        f'<code>{html.escape(obj.__qualname__)}</code></div>'
                return f'<div class="normative-code">{label}{code_block(source, "python")}</div>'
            if kind == "docstring":
                obj = resolve_object(name)
                doc = inspect.getdoc(obj) or ""
                return f'<div class="quoted"><div class="codelabel">docstring of <code>{html.escape(name)}</code>' \
                       f'</div><pre>{html.escape(doc)}</pre></div>'
        except (ImportError, AttributeError, KeyError, TypeError, OSError) as exc:
            raise BuildError(where, f"{{{{{kind}:{name}}}}} cannot be expanded: {exc!r}") from None
        raise BuildError(where, f"unknown directive {kind}")

    def release_refs(self, fragment: str, where: str) -> str:
        return REF_RE.sub(lambda m: self.reference(m.group(1), m.group(2).strip(), where), fragment)


def code_block(source: str, lang: str) -> str:
    try:
        from pygments import highlight
        from pygments.formatters import HtmlFormatter
        from pygments.lexers import get_lexer_by_name
        lexer = get_lexer_by_name(lang or "text")
        return highlight(source, lexer, HtmlFormatter(noclasses=True, nowrap=False, style="friendly",
                                                      cssstyles="background:none"))
    except Exception:  # no pygments or unknown language: plain text is fine
        return f"<pre><code>{html.escape(source)}</code></pre>"


# --------------------------------------------------------------------------- checks and report

def check_citations(build: Build, citations: dict[str, list[str]]) -> list[str]:
    """Code citing a clause the spec does not have."""
    numbers = build.clause_numbers()
    return [f"{places[0]}: cites clause {num}, which the spec does not have"
            for num, places in sorted(citations.items()) if num not in numbers]


def decoding_leaves(build: Build) -> list[Clause]:
    """Leaf clauses of the decoding process (8.x, 9.x)."""
    numbered = [c for c in build.clauses if c.number and c.number.split(".")[0] in ("8", "9")]
    numbers = {c.number for c in numbered}
    return [c for c in numbered if "." in c.number
            and not any(n.startswith(c.number + ".") for n in numbers)]


def uncovered_leaves(build: Build, citations: dict[str, list[str]]) -> list[Clause]:
    return [c for c in decoding_leaves(build) if c.number not in citations and not c.no_code]


def drift_report(build: Build, citations: dict[str, list[str]]) -> str:
    lines = ["Drift report", "============", ""]
    lines.append("Clauses with no code citing them (numbered clauses of 4, 6-9 and Annexes A-B):")
    normative_roots = {"4", "6", "7", "8", "9", "A", "B"}
    cited = set(citations)
    for c in build.clauses:
        if c.number and c.number.split(".")[0] in normative_roots and c.number not in cited \
                and not any(n.startswith(c.number + ".") for n in cited):
            mark = " [no-code]" if c.no_code else ""
            lines.append(f"  {c.number} {c.title}{mark}")
    lines += ["", "Code citing no clause of the spec:"]
    bad = check_citations(build, citations)
    lines += [f"  {b}" for b in bad] or ["  (none)"]
    lines += ["", "Normative functions without a clause comment on their first line:"]
    missing = [q for q, cited_no in normative_functions() if cited_no is None]
    lines += [f"  {q}" for q in missing] or ["  (none)"]
    lines += ["", "Normative functions with a clause comment but not printed in the spec:"]
    printed = set(build.code_included)
    notprinted = [q for q, n in normative_functions() if n is not None
                  and q.removeprefix("mbmc.") not in {p.removeprefix("mbmc.") for p in printed}]
    lines += [f"  {q}" for q in notprinted] or ["  (none)"]
    lines += ["", f"Decoding-process leaves not cited and not marked no-code: "
                  f"{[c.number for c in uncovered_leaves(build, citations)] or 'none'}"]
    return "\n".join(lines)


# --------------------------------------------------------------------------- page

CSS = """
body { font-family: "DejaVu Serif", Georgia, serif; max-width: 62em; margin: 2em auto; padding: 0 1.5em;
       line-height: 1.45; color: #111; }
h1, h2, h3, h4, h5 { font-family: "DejaVu Sans", Helvetica, Arial, sans-serif; }
h2 { border-bottom: 2px solid #335; padding-bottom: .2em; margin-top: 2.2em; }
.num { color: #335; margin-right: .4em; }
a.self { visibility: hidden; margin-left: .3em; color: #999; text-decoration: none; }
h2:hover a.self, h3:hover a.self, h4:hover a.self, h5:hover a.self { visibility: visible; }
.tablewrap { overflow-x: auto; max-width: 100%; }
table { border-collapse: collapse; margin: 1em 0; font-size: 92%; }
th, td { border: 1px solid #99a; padding: .2em .6em; vertical-align: top; }
th { background: #e8e8f0; }
caption, p.caption { font-weight: bold; font-family: "DejaVu Sans", sans-serif; text-align: left;
                     padding: .3em 0; caption-side: top; }
table.syntax td:first-child { font-family: "DejaVu Sans Mono", monospace; white-space: nowrap; }
table.syntax td { font-family: "DejaVu Sans Mono", monospace; }
table.syntax .element { font-weight: bold; }
table.syntax { min-width: 40em; }
table.numbers td { font-family: "DejaVu Sans Mono", monospace; font-size: 85%; text-align: right; }
table.numbers .nums { display: block; text-align: left; word-spacing: .3em; max-width: 48em; }
pre { background: #f6f6f9; border: 1px solid #ccd; padding: .6em; overflow-x: auto; font-size: 88%; }
div.highlight pre { background: #f6f6f9; }
@media print { pre { white-space: pre-wrap; overflow-wrap: anywhere; } @page { size: A4; margin: 18mm 16mm; } }
.normative-code, .quoted { margin: 1em 0; }
.codelabel { font-family: "DejaVu Sans", sans-serif; font-size: 85%; color: #335; margin-bottom: -.5em; }
.equation { display: flex; align-items: center; margin: 1em 0; }
.equation .math { flex: 1; text-align: center; }
.equation .eqno { min-width: 4em; text-align: right; }
figure { margin: 1.5em 0; text-align: center; }
figure img { max-width: 100%; border: 1px solid #ccd; }
figcaption { font-weight: bold; font-family: "DejaVu Sans", sans-serif; margin-top: .4em; }
nav.toc ul { list-style: none; padding-left: 1.2em; }
nav.toc > ul { padding-left: 0; }
nav.toc a { text-decoration: none; }
p.bib { padding-left: 2.5em; text-indent: -2.5em; }
.note { font-size: 92%; }
"""


def toc(clauses: list[Clause]) -> str:
    items, depth = [], 0
    for c in clauses:
        if c.level > 3:
            continue
        while depth < c.level:
            items.append("<ul>")
            depth += 1
        while depth > c.level:
            items.append("</ul>")
            depth -= 1
        label = html.escape(c.label)
        items.append(f'<li><a href="#{c.anchor}">{label}</a></li>')
    items += ["</ul>"] * depth
    return '<nav class="toc" id="toc"><h2>Contents</h2>' + "\n".join(items) + "</nav>"


def build(spec_dir: Path = SPEC_DIR) -> Build:
    files = spec_files(spec_dir)
    if not files:
        raise BuildError(str(spec_dir), "no Markdown sources")
    b = Builder(spec_dir)
    b.scan(files)
    bodies = [b.render_file(p) for p in files]
    title = "MBMC — Model-Based Motion Coding — Bitstream and decoding process specification"
    front = b.release(bodies[0])
    main_text = b.release("\n".join(bodies[1:]))
    contents = toc([c for c in b.out.clauses if c.file != files[0].name])
    b.out.html = (f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
                  f"<title>{html.escape(title)}</title><style>{CSS}</style></head>\n<body>\n"
                  f"{front}\n{contents}\n{main_text}\n</body></html>\n")
    return b.out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="Build the MBMC specification to one HTML page.")
    parser.add_argument("--check", action="store_true", help="build in memory, run the checks, write nothing")
    parser.add_argument("--report", action="store_true", help="print the drift report")
    parser.add_argument("--spec-dir", type=Path, default=SPEC_DIR, help="Markdown sources (default spec/)")
    parser.add_argument("--out", type=Path, default=None, help="output HTML (default SPEC_DIR/build/mbmc.html)")
    parser.add_argument("--pdf", action="store_true",
                        help="also write the PDF beside the HTML (needs WeasyPrint: pip install weasyprint==70.0)")
    args = parser.parse_args(argv)
    try:
        result = build(args.spec_dir)
    except BuildError as exc:
        print(f"build_spec: error: {exc}", file=sys.stderr)
        return 1
    citations = code_citations()
    problems = check_citations(result, citations)
    problems += [f"{c.file}:{c.line}: decoding-process clause {c.number} is cited by no code "
                 f"(cite it, or mark it <!-- no-code -->)" for c in uncovered_leaves(result, citations)]
    if args.report:
        print(drift_report(result, citations))
    for p in problems:
        print(f"build_spec: error: {p}", file=sys.stderr)
    if problems:
        return 1
    if not args.check:
        out = args.out or args.spec_dir / "build" / "mbmc.html"
        out.parent.mkdir(parents=True, exist_ok=True)
        tmp = out.with_suffix(".tmp")
        tmp.write_text(result.html, encoding="utf-8")
        tmp.replace(out)
        print(f"build_spec: wrote {out} ({len(result.html) // 1024} KiB, {len(result.clauses)} clauses, "
              f"{len(result.code_included)} code blocks, {result.equations} display equations)")
        if args.pdf:
            return write_pdf(out)
    return 0


def write_pdf(html_path: Path) -> int:
    """The page as PDF, with WeasyPrint (an optional dependency: pages follow
    the print rules of the CSS; code lines wrap instead of scrolling)."""
    try:
        import weasyprint
    except ImportError:
        print("build_spec: error: --pdf needs WeasyPrint (pip install weasyprint==70.0)", file=sys.stderr)
        return 1
    pdf = html_path.with_suffix(".pdf")
    tmp = pdf.with_suffix(".tmp.pdf")
    weasyprint.HTML(str(html_path)).write_pdf(str(tmp))
    tmp.replace(pdf)
    print(f"build_spec: wrote {pdf} ({pdf.stat().st_size // 1024} KiB)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
