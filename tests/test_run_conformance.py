"""conformance/run_conformance.py: the standalone runner a third party uses.

It must run on a bare Python 3 (no numpy, no import of this package): here it
runs with ``-I -S``, so not even the virtual environment's site-packages are
on its path, and its imports are checked to be standard-library modules.
"""

from __future__ import annotations

import ast
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from mbmc.conformance.checker import load_suite

REPO = Path(__file__).resolve().parents[1]
SUITE = REPO / "bitstreams"
RUNNER = REPO / "conformance" / "run_conformance.py"
MBMC = Path(sys.executable).with_name("mbmc")
REFERENCE = f"{MBMC} decode {{input}} -o {{output}} {{tables}} --quiet"
# one case of each kind and of each expected behaviour, the cases with table files included
SUBSET = ["enc_short_2_frames", "st_empty_payloads", "st_overread_exactly_4", "st_tables_referenced_replaced",
          "inv_bad_signature_only", "inv_overread_5", "inv_missing_table_ref", "inv_table_file_crc",
          "inv_edge_joint_name_line_feed", "inv_bypass_value_reaches_range"]

pytestmark = pytest.mark.skipif(not SUITE.is_dir(), reason="bitstreams/ not generated")


def run(*args, suite=SUITE):
    return subprocess.run([sys.executable, "-I", "-S", str(RUNNER), "--suite", str(suite), *args],
                          capture_output=True, text=True)


def cases_of(*ids):
    out = []
    for i in ids:
        out += ["--case", i]
    return out


def test_runner_imports_only_the_standard_library():
    tree = ast.parse(RUNNER.read_text(encoding="utf-8"))
    modules = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            modules |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            assert node.level == 0, "relative import"
            modules.add(node.module.split(".")[0])
    assert modules - {"__future__"} <= set(sys.stdlib_module_names), modules - set(sys.stdlib_module_names)


def test_reference_decoder_passes_a_subset_and_the_package_matches_its_checksums():
    proc = run("--check", "--decoder", REFERENCE, *cases_of(*SUBSET))
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "package matches SHA256SUMS" in proc.stdout
    assert f"{len(SUBSET)} of {len(SUBSET)} cases passed, 0 failed" in proc.stdout


@pytest.mark.parametrize("decoder, case, why", [
    ("false {input} {output}", "enc_short_2_frames", "exit status 1"),
    (f"{sys.executable} -c \"import sys; open(sys.argv[2], 'wb').write(bytes(8))\" {{input}} {{output}}",
     "st_empty_payloads", "raw output of 8 bytes"),
    ("true {input} {output}", "inv_bad_signature_only", "decoder accepted an invalid stream"),
    (f"{sys.executable} -c \"import sys; sys.exit('[range] no')\" {{input}} {{output}}", "inv_overread_5",
     "error class [range], expected [truncated]"),
    (f"{MBMC} decode {{input}} -o {{output}} --quiet", "st_tables_referenced_replaced", "add {tables}"),
])
def test_a_wrong_decoder_fails(decoder, case, why):
    proc = run("--decoder", decoder, "--case", case)
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert f"FAIL  {case}" in proc.stdout and why in proc.stdout, proc.stdout


def test_require_class_fails_an_untagged_rejection():
    proc = run("--decoder", "false {input} {output}", "--case", "inv_overread_5")
    assert proc.returncode == 0 and "rejected [untagged]" in proc.stdout
    proc = run("--decoder", "false {input} {output}", "--case", "inv_overread_5", "--require-class")
    assert proc.returncode == 1 and "no [class] tag" in proc.stdout


def test_check_finds_a_changed_and_an_unlisted_file(tmp_path):
    copy = tmp_path / "bitstreams"
    shutil.copytree(SUITE, copy)
    stream = copy / "inv_overread_5" / "stream.mbmc"
    data = bytearray(stream.read_bytes())
    data[-1] ^= 1
    stream.write_bytes(bytes(data))
    (copy / "extra.txt").write_text("x")
    (copy / "st_empty_payloads" / "trace.txt").unlink()
    proc = run("--check", suite=copy)
    assert proc.returncode == 1
    assert "inv_overread_5/stream.mbmc: SHA-256 differs" in proc.stderr
    assert "extra.txt: not in SHA256SUMS" in proc.stderr
    assert "st_empty_payloads/trace.txt: listed in SHA256SUMS but missing" in proc.stderr


def expected_ids(profile: int, level: int) -> set:
    # Annex A: a decoder decodes the streams of its profile and level and of those below;
    # a stream of no profile/level (or of one that does not exist) is for every decoder
    out = set()
    for meta_path in SUITE.glob("*/case.json"):
        meta = json.loads(meta_path.read_text())
        p, lv = meta["profile"], meta["level"]
        if (p is None or p not in (0, 1, 2) or p <= profile) and (lv is None or lv not in (1, 2, 3) or lv <= level):
            out.add(meta["id"])
    return out


@pytest.mark.parametrize("profile, level", [(0, 1), (1, 2), (2, 3), (2, 1)])
def test_profile_and_level_lists(profile, level):
    proc = run("--list", "--profile", str(profile), "--level", str(level))
    assert proc.returncode == 0, proc.stderr
    listed = set(proc.stdout.split())
    assert listed == expected_ids(profile, level)
    assert {c.case_id for c in load_suite(SUITE, profile=profile, level=level)} == listed   # mbmc conform


def test_profile_0_level_1_list_holds_the_cases_of_every_decoder_and_not_the_others():
    listed = set(run("--list", "--profile", "0", "--level", "1").stdout.split())
    assert {"inv_unknown_profile", "inv_truncated_signature", "inv_bad_signature_only"} <= listed
    assert "enc_posture_walk" not in listed and "st_lag_max_l3" not in listed
    assert "inv_unknown_level_4" in set(run("--list", "--profile", "2", "--level", "1").stdout.split())


def test_bad_usage_is_one_line_and_exit_2(tmp_path):
    for args, message in [(["--decoder", "x {input}"], "must contain {input} and {output}"),
                          (["--list", "--profile", "7"], "no such case list"),
                          (["--decoder", REFERENCE, "--case", "nope"], "no such case: nope")]:
        proc = run(*args)
        assert proc.returncode == 2 and message in proc.stderr and "Traceback" not in proc.stderr
    proc = run("--list", suite=tmp_path)
    assert proc.returncode == 2 and "no cases" in proc.stderr


def test_mbmc_conform_filters_by_profile_and_level():
    proc = subprocess.run([str(MBMC), "conform", "--decoder", REFERENCE, "--profile", "0", "--level", "2",
                           "--case", "enc_short_2_frames", "--case", "enc_posture_walk"],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "enc_short_2_frames" in proc.stdout and "enc_posture_walk" not in proc.stdout   # profile 2
    assert "1 of 1 cases passed" in proc.stdout
    proc = subprocess.run([str(MBMC), "conform", "--decoder", REFERENCE, "--profile", "5"],
                          capture_output=True, text=True)
    assert proc.returncode != 0 and "--profile must be one of [0, 1, 2]" in proc.stderr
    assert "Traceback" not in proc.stderr
