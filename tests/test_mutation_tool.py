"""tools/mutation_test.py: mutant generation on a tiny source, and one run of
killed, surviving and looping mutants against a few conformance cases."""

import ast
import importlib.util
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def _tool():
    spec = importlib.util.spec_from_file_location("mutation_test", ROOT / "tools" / "mutation_test.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules["mutation_test"] = module
    spec.loader.exec_module(module)
    return module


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
    # three small decodable cases and one invalid one keep this test fast
    all_cases = sorted(mt.load_cases(), key=lambda c: len(c.stream))
    decodable = [c for c in all_cases if c.expected["result"] == "decode"][:3]
    invalid = [c for c in all_cases if c.expected["result"] == "error"][:1]
    return decodable + invalid


def test_runner_kills_survives_and_times_out(cases):
    module = "mbmc.decoder.conventions"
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
