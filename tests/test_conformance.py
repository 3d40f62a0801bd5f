"""The conformance package: reproducible, decoded correctly by the reference
decoder, and checked by ``mbmc conform`` (issue 7).

The full byte-for-byte regeneration (``python tools/gen_vectors.py --check``)
takes about 17 s, so it runs here.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from mbmc.cli import main as cli_main
from mbmc.conformance.cases import ALL_CASES, case_by_id
from mbmc.conformance.checker import expand, run_suite, write_junit
from mbmc.conformance.package import build_case, library_of
from mbmc.conformance.stress import generate, random_recipe
from mbmc.decoder.decoder import decode_stream
from mbmc.errors import BitstreamError
from mbmc.io.raw import raw_md5

REPO = Path(__file__).resolve().parents[1]
SUITE = REPO / "bitstreams"
PYTHON = sys.executable
REFERENCE = f"{PYTHON} -m mbmc.cli.main decode {{input}} -o {{output}} {{tables}} --quiet"
SUBSET = ["st_empty_payloads", "st_unknown_units", "st_tables_referenced_replaced", "enc_short_2_frames",
          "inv_crc_payload", "inv_missing_table_ref", "inv_level_num_dofs"]

pytestmark = pytest.mark.skipif(not SUITE.is_dir(), reason="bitstreams/ not generated")


def _cases():
    return sorted(p.parent for p in SUITE.glob("*/case.json"))


def test_package_lists_every_defined_case_and_nothing_else():
    assert {p.name for p in _cases()} == {c.id for c in ALL_CASES}


def test_package_is_small():
    size = sum(p.stat().st_size for p in SUITE.rglob("*") if p.is_file())
    assert size < 20e6


def test_reference_decoder_gives_every_expected_result():
    # In process: the same decoder `mbmc decode` runs, on every case.
    for folder in _cases():
        meta = json.loads((folder / "case.json").read_text())
        tables = (folder / meta["tables"][0]).read_bytes() if meta["tables"] else None
        expected = meta["expected"]
        try:
            decoded = decode_stream((folder / "stream.mbmc").read_bytes(), library=library_of(tables))
        except BitstreamError as exc:
            assert expected["result"] == "error", f"{folder.name}: {exc}"
            assert exc.error_class == expected["error_class"], folder.name
            continue
        assert expected["result"] == "decode", folder.name
        assert raw_md5(decoded.samples()) == expected["md5"], folder.name
        assert (folder / "expected.md5").read_text().strip() == expected["md5"]


def test_regeneration_reproduces_the_package_byte_for_byte():
    proc = subprocess.run([PYTHON, str(REPO / "tools" / "gen_vectors.py"), "--check", "--quiet"],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_stress_generator_is_deterministic():
    for seed in range(3):
        recipe = random_recipe(2, 1, seed)
        assert generate(recipe).stream == generate(dict(recipe)).stream
    case = case_by_id("st_tables_replaced")
    assert build_case(case).stream == (SUITE / case.id / "stream.mbmc").read_bytes()


def test_checker_passes_the_reference_decoder_on_a_subset(tmp_path):
    results = run_suite(SUITE, REFERENCE, only=SUBSET, jobs=2)
    assert [r.status for r in results] == ["pass"] * len(SUBSET), [r.detail for r in results]
    write_junit(tmp_path / "j.xml", results)
    assert 'failures="0"' in (tmp_path / "j.xml").read_text()


def test_checker_reports_the_first_difference_with_its_syntax_element(tmp_path):
    # A "decoder" that copies a wrong raw file: frame 3 of DOF 0 is changed.
    import numpy as np
    from mbmc.io.exr import read_samples_exr
    case = SUITE / "st_live_posture"
    samples = read_samples_exr(case / "expected.exr").samples.copy()
    samples[3, 0] += 1
    bad = tmp_path / "bad.raw"
    bad.write_bytes(samples.astype("<i4").tobytes())
    command = f"{PYTHON} -c \"import shutil,sys; shutil.copy('{bad}', sys.argv[1])\" {{output}} {{input}}"
    [result] = run_suite(SUITE, command, only=["st_live_posture"])
    assert result.status == "fail"
    assert "frame 3, DOF 0" in result.detail and "segment[" in result.detail, result.detail
    assert np.int32  # numpy used above


def test_checker_rejects_a_decoder_that_accepts_invalid_streams():
    command = f"{PYTHON} -c \"import sys; open(sys.argv[1], 'wb').close()\" {{output}} {{input}}"
    [result] = run_suite(SUITE, command, only=["inv_crc_payload"])
    assert result.status == "fail" and "accepted" in result.detail


def test_template_expansion():
    argv = expand("dec {input} -o {output} {tables}", Path("a b.mbmc"), Path("o.raw"), [Path("t.mbmc")])
    assert argv == ["dec", "a b.mbmc", "-o", "o.raw", "--tables", "t.mbmc"]
    assert expand("dec {input} {output} {tables}", Path("i"), Path("o"), [Path("t")], "") == ["dec", "i", "o", "t"]


def test_cli_conform_and_vectors(tmp_path, monkeypatch, capsys):
    assert {"conform", "vectors"} <= set(cli_main.SUBCOMMANDS)
    out = tmp_path / "vec"
    assert cli_main.main(["vectors", "--profile", "1", "--level", "2", "--seed", "5", "--count", "2",
                          "-o", str(out)]) == 0
    first = (out / "vec_p1_l2_s5" / "stream.mbmc").read_bytes()
    assert cli_main.main(["vectors", "--profile", "1", "--level", "2", "--seed", "5", "--count", "1",
                          "-o", str(tmp_path / "again")]) == 0
    assert (tmp_path / "again" / "vec_p1_l2_s5" / "stream.mbmc").read_bytes() == first
    code = cli_main.main(["conform", "--decoder", REFERENCE, "--suite", str(out), "--output-format", "exr",
                          "--junit", str(tmp_path / "j.xml")])
    assert code == 0, capsys.readouterr().out
    assert "2 of 2 cases passed" in capsys.readouterr().out
