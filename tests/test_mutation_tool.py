"""tools/mutation_test.py: mutant generation on a tiny source, and one run of
killed, surviving and looping mutants against a few conformance cases."""

import ast
import json
from pathlib import Path

import pytest
from conftest import tool_module


def _tool():
    return tool_module("mutation_test")


mt = _tool()

TINY = '''"""Module docstring 7."""


def f(a: int, b: int) -> int:
    """Docstring 5."""
    if a < b:
        raise ValueError(f"{a + 1} is too small")
    return a + 2
'''


def test_mutants_of_tiny_source():
    mutants = mt.mutants_of("tiny", TINY)
    ops = sorted(m.operator for m in mutants)
    assert ops == sorted(["negate if condition", "compare < -> <=", "return 0", "binop + -> -",
                          "constant 2 -> 3", "constant 2 -> 1"])
    original = ast.dump(ast.parse(TINY))
    for m in mutants:
        assert ast.dump(ast.parse(m.source)) != original   # compiles, and is a change
        assert m.line in (6, 8)                             # never the docstrings or the raise
        assert m.diff(TINY).startswith("-")


def test_replacement_keeps_precedence():
    source = "def g(a, b, c):\n    return a - b * c\n"
    m = next(m for m in mt.mutants_of("tiny", source) if m.operator == "binop * -> +")
    assert "a - (b + c)" in m.source


@pytest.fixture(scope="module")
def cases():
    # three quick decodable cases and one invalid one keep this test fast (a short stream
    # is not always quick: st_overread_exactly_4 is 56 bytes and 1210 frames)
    quick = ("st_empty_payloads", "enc_short_2_frames", "st_gesture_smallest", "inv_truncated_signature")
    return [c for c in mt.load_cases() if c.id in quick]


def test_runner_kills_survives_and_times_out(cases):
    module = "mbmc.syntax.arith"
    source = mt.module_path(module).read_text()
    broken = next(m for m in mt.mutants_of(module, source)
                  if m.operator == "binop + -> -" and "(1 << (n - 1))" in m.original)
    unchanged = mt.Mutant(module, 900, 1, "none", "", "", source)
    looping = mt.Mutant(module, 901, 1, "loop", "", "",
                        source.replace("    if n == 0:\n", "    while True:\n        pass\n    if n == 0:\n", 1))
    runner = mt.Runner(cases, jobs=2, timeout=3.0)
    runner.baseline()
    outcomes = {o.mutant: o for o in runner.run([broken, unchanged, looping])}
    assert outcomes[broken.id].status == "killed"
    assert outcomes[broken.id].case in {c.id for c in cases}
    assert outcomes[unchanged.id].status == "survived"
    assert outcomes[looping.id].status == "timeout"
    table = mt.summarise([broken, unchanged, looping], list(outcomes.values()))
    assert table[module] == {"mutants": 3, "killed": 1, "survived": 1, "timeout": 1, "not_run": 0}


def test_verdicts_are_keyed_by_module_and_mutated_text(tmp_path):
    source = "def g(a: int) -> int:\n    return a + 2\n"
    mutants = mt.mutants_of("tiny", source)
    plus = next(m for m in mutants if m.operator == "binop + -> -")
    three = next(m for m in mutants if m.operator == "constant 2 -> 3")
    path = tmp_path / "verdicts.json"
    path.write_text(json.dumps({"verdicts": [mt.verdict_record(plus, source, "a is always 0 here")]}))
    verdicts = mt.load_verdicts(path)
    outcomes = [mt.Outcome(plus.id, "survived"), mt.Outcome(three.id, "survived")]
    judged = mt.judge([plus, three], outcomes, {"tiny": source}, verdicts)
    assert [m.id for m, _ in judged.equivalent] == [plus.id]
    assert [m.id for m in judged.unjudged] == [three.id]          # a survivor without a verdict
    # the same mutation of a changed line: the verdict is void
    changed = "def g(a: int) -> int:\n    return a + 2  # changed\n"
    moved = next(m for m in mt.mutants_of("tiny", changed) if m.operator == "binop + -> -")
    judged = mt.judge([moved], [mt.Outcome(moved.id, "survived")], {"tiny": changed}, verdicts)
    assert [m.id for m in judged.unjudged] == [moved.id] and len(judged.unused) == 1
    # a killed mutant whose verdict says equivalent: the verdict was wrong
    judged = mt.judge([plus], [mt.Outcome(plus.id, "killed", "case")], {"tiny": source}, verdicts)
    assert [m.id for m, _ in judged.contradicted] == [plus.id]


def test_a_verdict_needs_a_reason(tmp_path):
    path = tmp_path / "verdicts.json"
    path.write_text(json.dumps({"verdicts": [{"module": "m", "diff": "-a\n+b", "verdict": "equivalent",
                                              "reason": ""}]}))
    with pytest.raises(SystemExit, match="has no reason"):
        mt.load_verdicts(path)


def test_modules_option_runs_a_subset(capsys):
    assert mt.main(["--modules", "mbmc.decoder.window,mbmc.decoder.mix_nope", "--list"]) == 2
    assert mt.main(["--modules", "mbmc.decoder.window", "--list"]) == 0
    listed = capsys.readouterr().out.splitlines()
    assert listed and all(line.startswith("mbmc.decoder.window:") for line in listed[-5:])
