"""The specification build (tools/build_spec.py) and the consistency of the
spec with the code.

The tables printed in the built HTML are parsed back out of the HTML and
compared with the code's own data (levels, profiles, constant tables,
syntax definitions), so a change on either side that is not carried to the
other fails here.
"""

from __future__ import annotations

import html
import inspect
import re
import shutil
import sys
from html.parser import HTMLParser
from pathlib import Path

import pytest

from mbmc.decoder import constant_tables
from mbmc.syntax import dsl
from mbmc.syntax.levels import LEVELS, MODE_NAMES, PROFILES
from mbmc.syntax.structures import ALL_SYNTAX, UNIT_NAMES

from conftest import tool_module

REPO = Path(__file__).resolve().parents[1]
SPEC = REPO / "spec"

build_spec = tool_module("build_spec")
gen_tables = tool_module("gen_tables")


@pytest.fixture(scope="module")
def built():
    return build_spec.build(SPEC)


class _Tables(HTMLParser):
    """Collects every <table id=...> as a list of rows of cell texts."""

    def __init__(self):
        super().__init__()
        self.tables: dict[str, list[list[str]]] = {}
        self.ids: set[str] = set()
        self.hrefs: list[str] = []
        self._current: str | None = None
        self._row: list[str] | None = None
        self._cell: list[str] | None = None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            self.ids.add(a["id"])
        if tag == "a" and a.get("href", "").startswith("#"):
            self.hrefs.append(a["href"][1:])
        if tag == "table" and "id" in a:
            self._current = a["id"]
            self.tables[self._current] = []
        elif tag == "tr" and self._current:
            self._row = []
        elif tag in ("td", "th") and self._row is not None:
            self._cell = []

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._cell is not None:
            self._row.append(" ".join("".join(self._cell).split()))
            self._cell = None
        elif tag == "tr" and self._row is not None:
            self.tables[self._current].append(self._row)
            self._row = None
        elif tag == "table":
            self._current = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell.append(data.replace("\xa0", " "))


@pytest.fixture(scope="module")
def parsed(built):
    p = _Tables()
    p.feed(built.html)
    return p


def _body_rows(table):
    return table[1:]  # the first row is the header


# -- the build --------------------------------------------------------------------------

def test_build_succeeds_and_checks_pass(capsys):
    assert build_spec.main(["--check"]) == 0
    assert "error" not in capsys.readouterr().err


def test_page_is_self_contained(built):
    assert "<math" in built.html
    assert not re.search(r'(src|href)="https?://', built.html), "the page must not need the network"
    assert 'src="data:image/png;base64,' in built.html


def test_every_clause_has_an_anchor_and_the_toc_links_it(built, parsed):
    for clause in built.clauses:
        assert clause.anchor in parsed.ids
    for number in ("4.6.1", "6.3.1", "8.4.4", "9.8.5", "A.2", "B.2", "E.2"):
        assert f"clause-{number}" in parsed.ids


def test_every_internal_link_resolves(parsed):
    missing = [h for h in parsed.hrefs if h not in parsed.ids]
    assert not missing


def test_every_display_equation_is_mathml(built):
    blocks = re.findall(r'<div class="equation"[^>]*>(.*?)</div></div>', built.html, flags=re.S)
    assert len(blocks) == built.equations > 20
    assert all("<math" in b for b in blocks)


# -- syntax tables ---------------------------------------------------------------------------

def _fields(body):
    """Every Field of a syntax body, by an independent walk of the definitions."""
    for element in body:
        if isinstance(element, dsl.Field):
            yield element
        elif isinstance(element, (dsl.If, dsl.Loop)):
            yield from _fields(element.body)


@pytest.mark.parametrize("syntax", ALL_SYNTAX, ids=lambda s: s.name)
def test_every_syntax_structure_is_a_table(syntax, parsed):
    table = parsed.tables.get(f"syntax-{syntax.name}")
    assert table is not None, f"no syntax table for {syntax.name}"
    rows = _body_rows(table)
    assert rows[0][0] == f"{syntax.name}( ) {{"
    printed = [(r[0].strip(), r[1], r[2]) for r in rows if r[1]]
    expected = [(f.name, f.descriptor.spec(), f.range_text()) for f in _fields(syntax.body)]
    assert printed == expected
    if syntax.byte_aligned_end:
        assert rows[-2][0].strip() == "trailing_bits( )"


def test_syntax_rows_keep_the_nesting(parsed):
    # The rendered rows, with their indentation, are exactly render_rows.
    for syntax in ALL_SYNTAX:
        rows = _body_rows(parsed.tables[f"syntax-{syntax.name}"])
        assert [r[0].strip() for r in rows] == [html.unescape(r.text) for r in dsl.render_rows(syntax)]


def test_unit_types_table(parsed):
    rows = _body_rows(parsed.tables["table-unit_types"])
    listed = {int(r[0], 16): r[1] for r in rows if r[0].startswith("0x")}
    assert listed == UNIT_NAMES


# -- levels, profiles, constant tables -------------------------------------------------------------

def test_level_limits_equal_the_code(parsed):
    rows = _body_rows(parsed.tables["table-levels"])
    header = parsed.tables["table-levels"][0]
    levels = [int(h.split()[1]) for h in header[1:]]
    assert levels == sorted(LEVELS)
    printed = {r[0]: [int(v) for v in r[1:]] for r in rows}
    names = [n for n in vars(LEVELS[1]) if n != "level"]
    assert sorted(printed) == sorted(names)
    for name, values in printed.items():
        assert values == [getattr(LEVELS[lv], name) for lv in levels], name


def test_profiles_equal_the_code(parsed):
    rows = _body_rows(parsed.tables["table-profiles"])
    assert len(rows) == len(PROFILES)
    for row in rows:
        profile = int(row[0])
        name, modes = PROFILES[profile]
        assert row[1] == name
        assert {int(m.split()[0]) for m in row[2].split(",")} == set(modes)
        assert all(MODE_NAMES[m] in row[2] for m in modes)


def test_rcos_equals_the_code_and_the_generator(parsed):
    rows = _body_rows(parsed.tables["table-rcos"])
    values = []
    for row in rows:
        assert int(row[0]) == len(values)
        values += [int(v) for v in row[1:] if v]
    assert values == list(constant_tables.RCOS)
    assert values == gen_tables.raised_cosine_table()


def test_dct_basis_equals_the_code_and_the_generator(parsed):
    rows = _body_rows(parsed.tables["table-dct_basis"])
    printed: dict[int, list[list[int]]] = {}
    for n, k, values in rows:
        printed.setdefault(int(n), []).append([int(v) for v in values.split()])
        assert int(k) == len(printed[int(n)]) - 1
    assert sorted(printed) == list(range(1, len(constant_tables.DCT_BASIS)))
    for n, basis in printed.items():
        assert basis == [list(r) for r in constant_tables.DCT_BASIS[n]], n
        assert basis == gen_tables.dct_basis(n), n


# -- code and clauses ----------------------------------------------------------------------------

def test_every_clause_cited_by_code_exists(parsed):
    citations = build_spec.code_citations()
    assert len(citations) > 40
    missing = {num: places for num, places in citations.items() if f"clause-{num}" not in parsed.ids}
    assert not missing


def test_every_normative_function_clause_comment_cites_an_existing_clause(parsed):
    functions = build_spec.normative_functions()
    cited = [(q, n) for q, n in functions if n is not None]
    assert len(cited) > 40
    assert not [(q, n) for q, n in cited if f"clause-{n}" not in parsed.ids]


def test_every_decoding_process_leaf_is_cited_or_marked(built):
    citations = build_spec.code_citations()
    leaves = build_spec.decoding_leaves(built)
    assert len(leaves) > 30
    assert not [c.number for c in leaves if c.number not in citations and not c.no_code]


def _text(fragment: str) -> str:
    return html.unescape(re.sub(r"<[^>]+>", "", fragment))


def test_code_blocks_are_the_decoder_source(built):
    blocks = re.findall(r'<div class="normative-code">(.*?)</div>\s*</div>', built.html, flags=re.S)
    assert len(blocks) == len(built.code_included)
    texts = [_text(b) for b in blocks]
    for name in built.code_included:
        obj = build_spec.resolve_object(name)
        source = inspect.getsource(obj)
        lines = [ln.strip() for ln in source.splitlines() if ln.strip()]
        assert any(all(ln in t for ln in lines) for t in texts), name


def test_key_decoder_functions_are_printed(built):
    for name in ("mbmc.decoder.posture.hermite_sample", "mbmc.decoder.posture.key_slope",
                 "mbmc.decoder.window.window_weight", "mbmc.decoder.gesture.warp_sample",
                 "mbmc.decoder.hybrid.inverse_dct", "mbmc.entropy.range_decoder.RangeDecoder.decode_bit",
                 "mbmc.entropy.context.adapt", "mbmc.decoder.conventions.Round2"):
        assert name in built.code_included


def test_performance_annex_keeps_its_generated_region():
    text = (SPEC / "annex.f.performance.md").read_text(encoding="utf-8")
    begin, end = "<!-- BEGIN GENERATED: rd_report -->", "<!-- END GENERATED: rd_report -->"
    assert text.count(begin) == 1 and text.count(end) == 1 and text.index(begin) < text.index(end)


def test_sources_have_one_sentence_per_line():
    offenders = []
    for path in build_spec.spec_files(SPEC):
        in_code = in_generated = False
        for i, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            if line.startswith("```"):
                in_code = not in_code
            if line.startswith("<!-- BEGIN GENERATED"):
                in_generated = True
            elif line.startswith("<!-- END GENERATED"):
                in_generated = False
            # Generated regions are rewritten by their tool, never edited in review.
            if in_code or in_generated or line.startswith("|") or "$" in line:
                continue
            if re.search(r"[a-z)\]*]\. [A-Z]", line):
                offenders.append(f"{path.name}:{i}")
    assert not offenders


# -- broken sources fail the build ------------------------------------------------------------

def _mini_spec(tmp_path: Path, body: str) -> Path:
    d = tmp_path / "spec"
    d.mkdir()
    (d / "00.front.md").write_text("# Title\n\nFront.\n", encoding="utf-8")
    (d / "01.scope.md").write_text(body, encoding="utf-8")
    return d


def test_a_broken_reference_fails_with_file_and_line(tmp_path, capsys):
    d = _mini_spec(tmp_path, "# 1 Scope\n\nSee [[clause:1]].\n\nSee [[clause:9.9.9]].\n")
    assert build_spec.main(["--check", "--spec-dir", str(d)]) == 1
    err = capsys.readouterr().err
    assert "01.scope.md:5" in err and "clause:9.9.9" in err


@pytest.mark.parametrize("body, message", [
    ("# 1 Scope\n\nSee [[table:nothing]].\n", "table:nothing"),
    ("# 1 Scope\n\n{{code:mbmc.decoder.posture.no_such_function}}\n", "no_such_function"),
    ("# 1 Scope\n\n## 1.2 Skipped a number\n", "does not follow"),
    ("# 1 Scope\n\n![x](figures/none.png){#fig:x}\n", "not found"),
    ("# 1 Scope\n\n{{table:no_such_table}}\n", "no_such_table"),
    # a function printed under a clause other than the one its first line cites
    ("# 1 Scope\n\n{{code:mbmc.decoder.posture.key_slope}}\n",
     "printed under clause 1, but its first line cites 8.4.2"),
    ("# 1 Scope\n\n$x = {{=NO_SUCH_CONSTANT}}$\n", "NO_SUCH_CONSTANT is not a constant of the normative code"),
    ("# 1 Scope\n\n$x = {{=T_BITS ** 2}}$\n", "only integers, constants"),
])
def test_bad_sources_fail_the_build(tmp_path, capsys, body, message):
    d = _mini_spec(tmp_path, body)
    assert build_spec.main(["--check", "--spec-dir", str(d)]) == 1
    assert message in capsys.readouterr().err


def test_constants_in_equations_come_from_the_code(tmp_path):
    from mbmc.decoder.posture import SLOPE_BITS, T_BITS
    d = _mini_spec(tmp_path, "# 1 Scope\n\n$$x = {{=T_BITS+SLOPE_BITS}} + y$$ {#eq:x}\n\nT_BITS is {{=T_BITS}}.\n")
    html_text = build_spec.build(d).html
    assert f"<mn>{T_BITS + SLOPE_BITS}</mn>" in html_text and f"T_BITS is {T_BITS}." in html_text
    assert "{{=" not in html_text


def test_a_good_mini_spec_builds(tmp_path):
    d = _mini_spec(tmp_path, "# 1 Scope\n\n## 1.1 Part\n\nSee [[clause:1.1]] and $x^2$.\n\n"
                             "$$a = b$$ {#eq:ab}\n\nBy [[eq:ab]].\n")
    out = tmp_path / "out.html"
    shutil.rmtree(out, ignore_errors=True)
    # The mini spec has no 8.x / 9.x clauses, so only the code-citation check can fail it;
    # build() itself must succeed and resolve the references.
    result = build_spec.build(d)
    assert 'href="#clause-1.1"' in result.html and 'href="#eq-ab"' in result.html


def test_the_unit_layer_is_declared_with_construct_as_4_9_says():
    # 4.9: the byte-aligned unit layer is construct; the payload syntax the project's DSL
    import construct

    from mbmc.syntax import dsl, units
    text = (REPO / "spec" / "04.conventions.md").read_text()
    assert "`mbmc.syntax.units.UnitHeader` and `UnitLayout`" in text
    assert isinstance(units.UnitHeader, construct.Construct) and isinstance(units.UnitLayout, construct.Construct)
    assert "`mbmc.syntax.dsl`: `Field`, `If`, `Loop`" in text
    assert all(hasattr(dsl, name) for name in ("Field", "If", "Loop"))
