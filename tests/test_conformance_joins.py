"""Starting a decoder mid-stream in the conformance package (spec 8.1.5, E.5):
the cases' expected.joins, the checkers' {start}, and what they catch.

The evidence for each join's MD5 is not the reference's own joined decode:
by 8.1.5 a decoder started at a random access point outputs the frames of a
decode from the start, so each join must be the tail of expected.exr.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from mbmc.conformance.checker import run_suite
from mbmc.conformance.suite import read_case
from mbmc.io.exr import read_samples_exr
from mbmc.io.raw import raw_md5

REPO = Path(__file__).resolve().parents[1]
SUITE = REPO / "bitstreams"
PYTHON = sys.executable
DECODE = f"{PYTHON} -m mbmc.cli.main decode {{input}} -o {{output}} {{tables}}"
REFERENCE = DECODE + " {start} --quiet"
JOIN_CASES = ["st_random_access_aligned", "inv_joined_mid_stream"]

pytestmark = pytest.mark.skipif(not SUITE.is_dir(), reason="bitstreams/ not generated")


def _meta(case_id: str) -> dict:
    return json.loads((SUITE / case_id / "case.json").read_text())


def test_every_decodable_join_is_the_tail_of_the_whole_decode():
    seen = 0
    for path in sorted(SUITE.glob("*/case.json")):
        expected = json.loads(path.read_text())["expected"]
        if expected["result"] != "decode" or "joins" not in expected:
            continue
        whole = read_samples_exr(path.parent / "expected.exr").samples
        for join in expected["joins"]:
            tail = whole[join["start"]:]
            assert (join["frames"], join["dofs"]) == tail.shape, path.parent.name
            assert join["md5"] == raw_md5(tail), (path.parent.name, join["start"])
            seen += 1
    assert seen >= 10   # the aligned stress case and the encoder's random access points


def test_the_aligned_case_joins_every_mode_at_every_point():
    meta = _meta("st_random_access_aligned")
    assert [j["start"] for j in meta["expected"]["joins"]] == [31, 46, 61, 91, 121]
    # hand-checked shape: 130 frames, so a start at frame 121 leaves 9
    assert meta["expected"]["joins"][-1]["frames"] == 9


def test_the_joined_stream_is_invalid_from_its_start_and_exact_from_its_points():
    meta = _meta("inv_joined_mid_stream")
    assert meta["expected"]["error_class"] == "syntax"
    assert "not 0" in meta["expected"]["reference_message"]
    assert [j["start"] for j in meta["expected"]["joins"]] == [51, 63, 76]
    # the whole live stream the case was cut from, decoded from its start
    from mbmc.conformance.stress import generate
    from mbmc.decoder.decoder import decode_stream
    whole = decode_stream(generate(meta["recipe"]["of"]).stream).samples()
    assert whole.shape == (100, 7)
    for join in meta["expected"]["joins"]:
        assert join["md5"] == raw_md5(whole[join["start"]:])


def test_the_checker_runs_every_join_with_start():
    results = run_suite(SUITE, REFERENCE, only=JOIN_CASES, jobs=2)
    assert [r.status for r in results] == ["pass", "pass"], [r.detail for r in results]
    details = {r.case_id: r.detail for r in results}
    assert details["st_random_access_aligned"].endswith("5 starts mid-stream match")
    assert details["inv_joined_mid_stream"].endswith("3 starts mid-stream match")


def test_a_template_without_start_runs_no_join():
    results = run_suite(SUITE, DECODE + " --quiet", only=JOIN_CASES)
    assert [r.status for r in results] == ["pass", "pass"]
    assert not any("mid-stream" in r.detail for r in results)


def test_a_decoder_that_ignores_start_fails(tmp_path):
    # {start} becomes "--start frame:N" in sh's $0 and $1: the script never reads them
    template = f"sh -c '{PYTHON} -m mbmc.cli.main decode {{input}} -o {{output}} --quiet' {{start}}"
    [result] = run_suite(SUITE, template, only=["st_random_access_aligned"])
    assert result.status == "fail"
    assert result.detail.startswith("started at frame 31: raw output of 5200 bytes, expected 99 frames")


def test_a_decoder_that_decodes_from_frame_0_and_cuts_fails_the_joined_stream(tmp_path):
    # Passes a join on a whole stream, but a stream that starts mid-way needs a real join.
    script = tmp_path / "cut.py"
    script.write_text(
        "import sys\n"
        "from mbmc.decoder.decoder import decode_stream\n"
        "from mbmc.io.raw import write_raw\n"
        "args = sys.argv[1:]\n"
        "start = int(args[args.index('--start') + 1][len('frame:'):]) if '--start' in args else 0\n"
        "try:\n"
        "    samples = decode_stream(open(args[0], 'rb').read()).samples()\n"
        "except Exception as exc:\n"
        "    sys.exit(f'cut: {exc}')\n"
        "write_raw(args[1], samples[start:])\n")
    template = f"{PYTHON} {script} {{input}} {{output}} {{start}}"
    results = {r.case_id: r for r in run_suite(SUITE, template, only=JOIN_CASES)}
    assert results["st_random_access_aligned"].status == "pass"
    assert results["inv_joined_mid_stream"].status == "fail"
    assert results["inv_joined_mid_stream"].detail.startswith("started at frame 51: exit status 1")


def test_the_standalone_runner_runs_the_joins():
    proc = subprocess.run([PYTHON, str(REPO / "conformance" / "run_conformance.py"), "--suite", str(SUITE),
                           "--decoder", REFERENCE, "--case", JOIN_CASES[0], "--case", JOIN_CASES[1]],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "5 starts mid-stream match" in proc.stdout and "3 starts mid-stream match" in proc.stdout


def test_the_standalone_runner_fails_a_wrong_join(tmp_path):
    suite = tmp_path / "suite"
    import shutil
    shutil.copytree(SUITE / "st_random_access_aligned", suite / "st_random_access_aligned")
    meta_path = suite / "st_random_access_aligned" / "case.json"
    meta = json.loads(meta_path.read_text())
    meta["expected"]["joins"][2]["md5"] = "0" * 32
    meta_path.write_text(json.dumps(meta))
    proc = subprocess.run([PYTHON, str(REPO / "conformance" / "run_conformance.py"), "--suite", str(suite),
                           "--decoder", REFERENCE], capture_output=True, text=True)
    assert proc.returncode == 1
    assert "started at frame 61: raw output of 2760 bytes, MD5 differs" in proc.stdout


@pytest.mark.parametrize("joins, problem", [
    ("x", "expected.joins must be a list"),
    ([1], "each expected.joins entry must be an object"),
    ([{"start": 0, "frames": 1, "dofs": 1, "md5": "0" * 32}], "expected.joins[].start must be a whole number >= 1"),
    ([{"start": 1, "frames": True, "dofs": 1, "md5": "0" * 32}], "expected.joins[].frames"),
    ([{"start": 1, "frames": 1, "dofs": 1, "md5": "0" * 31}], "expected.joins[].md5"),
    ([{"start": 1, "frames": 1, "dofs": 1, "md5": "0" * 32}] * 65, "at most 64 entries"),
])
def test_a_malformed_join_fails_its_case_and_is_never_run(tmp_path, joins, problem):
    folder = tmp_path / "c"
    folder.mkdir()
    (folder / "case.json").write_text(json.dumps(
        {"id": "c", "kind": "stress", "expected": {"result": "decode", "frames": 2, "dofs": 1,
                                                   "md5": "0" * 32, "joins": joins}}))
    case = read_case(folder, tmp_path.resolve())
    assert problem in case.problem


def test_join_arrays_are_int32_little_endian():
    # the MD5s above are of the raw form (8.7): little-endian int32, frame-major
    samples = np.array([[1, -2], [3, 4]])
    assert raw_md5(samples) == __import__("hashlib").md5(samples.astype("<i4").tobytes()).hexdigest()
