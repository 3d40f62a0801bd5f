"""``mbmc conform`` against bad decoders and bad suites (issue 15, items 5-10).

The checker exists to run other people's decoders, so each misbehaviour of
``tests/hostile_decoders/decoder.py`` must end as a per-case result, never
as a crash of the run; a suite whose case.json is malformed or points
outside the suite fails those cases and nothing else.
"""

from __future__ import annotations

import json
import os
import shutil
import sys
import tracemalloc
from pathlib import Path

import pytest

from mbmc.cli import main as cli_main
from mbmc.conformance.bounded_process import BoundedBuffer
from mbmc.conformance.checker import expand, run_suite, write_junit
from mbmc.errors import ParameterError

REPO = Path(__file__).resolve().parents[1]
SUITE = REPO / "bitstreams"
HOSTILE = Path(__file__).resolve().parent / "hostile_decoders" / "decoder.py"
PYTHON = sys.executable
REFERENCE = f"{PYTHON} -m mbmc.cli.main decode {{input}} -o {{output}} {{tables}} --quiet"
DECODE_CASE = "enc_short_2_frames"
INVALID_CASE = "inv_crc_payload"
TABLES_CASE = "st_tables_referenced_replaced"

pytestmark = pytest.mark.skipif(not SUITE.is_dir(), reason="bitstreams/ not generated")


def hostile(behaviour: str, *extra: str) -> str:
    return f"{PYTHON} {HOSTILE} {behaviour} {{input}} {{output}} " + " ".join(extra)


def one(template: str, case: str = DECODE_CASE, **kw):
    [result] = run_suite(SUITE, template, only=[case], **kw)
    return result


def copy_suite(tmp_path: Path, *cases: str) -> Path:
    suite = tmp_path / "suite"
    for case in cases:
        shutil.copytree(SUITE / case, suite / case)
    return suite


def edit_case(folder: Path, **changes) -> None:
    meta = json.loads((folder / "case.json").read_text())
    meta.update(changes)
    (folder / "case.json").write_text(json.dumps(meta))


def process_is_gone(pid: int) -> bool:
    """True once ``pid`` has exited (a zombie waiting for its reaper counts)."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] == "Z"
    except FileNotFoundError:
        return True


def wait_gone(pid: int, polls: int = 500) -> bool:
    import time
    for _ in range(polls):   # SIGKILL is asynchronous: give it up to a few seconds
        if process_is_gone(pid):
            return True
        time.sleep(0.01)
    return False


# -- decoders -----------------------------------------------------------------

def test_non_utf8_output_of_a_correct_decoder_passes():
    result = one(hostile("binary_noise"))
    assert result.status == "pass", result.detail


def test_non_utf8_stderr_of_a_rejecting_decoder_is_read():
    result = one(hostile("binary_noise_failing"), INVALID_CASE)
    assert result.status == "pass" and "[crc]" in result.detail, result.detail


@pytest.mark.parametrize("behaviour", ["corrupt_exr", "truncated_exr"])
def test_corrupt_exr_output_fails_the_case(behaviour):
    result = one(hostile(behaviour), output_format="exr")
    assert result.status == "fail" and "cannot read the output" in result.detail, result.detail


def test_timeout_kills_the_decoders_children(tmp_path):
    pidfile = tmp_path / "child.pid"
    result = one(hostile("hang_with_child", str(pidfile)), timeout=3)
    assert result.status == "fail" and "timed out" in result.detail
    assert wait_gone(int(pidfile.read_text())), "the decoder's child outlived the timeout"


def test_a_child_left_behind_is_killed_and_the_case_still_judged(tmp_path):
    pidfile = tmp_path / "child.pid"
    result = one(hostile("exit_leaving_child", str(pidfile)), timeout=60)
    assert result.status == "pass", result.detail
    assert wait_gone(int(pidfile.read_text())), "the decoder's child outlived the case"


def test_huge_stderr_is_not_kept_in_memory():
    tracemalloc.start()
    try:
        result = one(hostile("loud", "24"), INVALID_CASE)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert result.status == "pass", result.detail
    assert peak < 4e6, f"checker peak allocation {peak / 1e6:.1f} MB for 24 MB of stderr"


def test_last_line_of_a_huge_stderr_is_reported():
    result = one(hostile("loud", "4"))
    assert result.status == "fail" and result.detail.endswith("the last line"), result.detail


def test_huge_raw_output_is_not_read_whole():
    # 16 GB of (sparse) zero frames after the right samples: read whole,
    # this would exhaust memory; the checker reads only the expected length.
    frame_bytes = 99 * 4
    tracemalloc.start()
    try:
        result = one(hostile("huge_raw", str(frame_bytes * 40_000_000)))
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert result.status == "fail" and result.detail.startswith("40000002 frames, expected 2 (the first 2 match)"), result.detail
    assert peak < 20e6


def test_bounded_buffer_keeps_head_and_tail():
    buf = BoundedBuffer(keep=4)
    for chunk in (b"ab", b"cdef", b"ghij", b"kl"):
        buf.write(chunk)
    assert (bytes(buf.head), bytes(buf.tail), buf.dropped) == (b"abcd", b"ijkl", 4)
    assert buf.text() == "abcd\n[... 4 bytes not kept ...]\nijkl"


# -- bad suites -----------------------------------------------------------------

def test_malformed_case_json_fails_that_case_only(tmp_path):
    suite = copy_suite(tmp_path, DECODE_CASE, INVALID_CASE)
    (suite / DECODE_CASE / "case.json").write_text('{"id": "x", "expected": ')
    results = {r.case_id: r for r in run_suite(suite, REFERENCE)}
    assert results[DECODE_CASE].status == "fail" and "not valid JSON" in results[DECODE_CASE].detail
    assert results[INVALID_CASE].status == "pass"


@pytest.mark.parametrize("meta", [[1, 2], {"id": "x", "kind": "stress", "expected": {"result": "decode"}},
                                  {"id": "x", "kind": "stress", "expected": {"result": "error", "error_class": 3}}])
def test_case_json_without_the_needed_fields_fails_the_case(tmp_path, meta):
    suite = copy_suite(tmp_path, DECODE_CASE)
    (suite / DECODE_CASE / "case.json").write_text(json.dumps(meta))
    [result] = run_suite(suite, REFERENCE)
    assert result.status == "fail" and result.detail.startswith("case.json: "), result.detail


@pytest.mark.parametrize("entry", ["/etc/passwd", "../../../../../../etc/passwd", "tables/../../../outside.mbmc"])
def test_table_entries_outside_the_suite_are_refused(tmp_path, entry):
    suite = copy_suite(tmp_path, TABLES_CASE)
    (tmp_path / "outside.mbmc").write_bytes(b"MBMC")
    edit_case(suite / TABLES_CASE, tables=[entry])
    log = tmp_path / "argv.log"
    spy = f"{PYTHON} -c \"import sys; open('{log}', 'w').write(repr(sys.argv))\" {{input}} {{output}} {{tables}}"
    [result] = run_suite(suite, spy)
    assert result.status == "fail" and "outside the suite" in result.detail, result.detail
    assert not log.exists(), "the decoder was run with a path outside the suite"


def test_a_symbolic_link_out_of_the_suite_is_refused(tmp_path):
    suite = copy_suite(tmp_path, DECODE_CASE)
    stream = suite / DECODE_CASE / "stream.mbmc"
    (tmp_path / "elsewhere.mbmc").write_bytes(stream.read_bytes())
    stream.unlink()
    stream.symlink_to(tmp_path / "elsewhere.mbmc")
    [result] = run_suite(suite, REFERENCE)
    assert result.status == "fail" and "outside the suite" in result.detail, result.detail


def test_unreadable_expected_exr_fails_that_case_and_the_run_goes_on(tmp_path):
    suite = copy_suite(tmp_path, DECODE_CASE, INVALID_CASE)
    (suite / DECODE_CASE / "expected.exr").write_bytes(b"v/1\x01garbage")
    # A decoder that writes one wrong sample, so the checker must read expected.exr.
    wrong = tmp_path / "wrong.raw"
    wrong.write_bytes(bytes(2 * 99 * 4))
    command = f"{PYTHON} -c \"import shutil,sys; shutil.copy('{wrong}', sys.argv[1])\" {{output}} {{input}}"
    results = {r.case_id: r for r in run_suite(suite, command)}
    assert results[DECODE_CASE].status == "fail"
    assert "expected.exr cannot be read" in results[DECODE_CASE].detail, results[DECODE_CASE].detail
    assert results[INVALID_CASE].status == "fail" and "accepted" in results[INVALID_CASE].detail


def test_a_folder_named_like_a_placeholder_is_not_expanded(tmp_path):
    suite = tmp_path / "{output}"
    shutil.copytree(SUITE / DECODE_CASE, suite / DECODE_CASE)
    [result] = run_suite(suite, REFERENCE)
    assert result.status == "pass", result.detail


def test_case_paths_reach_a_shell_quoted(tmp_path):
    suite = tmp_path / "s $(touch PWNED) `touch PWNED2`; touch PWNED3"
    shutil.copytree(SUITE / DECODE_CASE, suite / DECODE_CASE)
    reference = f"sh -c 'cd {tmp_path} && {PYTHON} -m mbmc.cli.main decode {{input}} -o {{output}} --quiet'"
    [result] = run_suite(suite, reference)
    assert result.status == "pass", result.detail
    assert not list(tmp_path.glob("PWNED*"))


# -- the template and options ---------------------------------------------------------

def test_template_words_and_embedded_placeholders():
    argv = expand("dec --in={input} {output} {tables}", Path("a b/{output}.mbmc"), Path("o.raw"), [Path("t")])
    assert argv == ["dec", "--in='a b/{output}.mbmc'", "o.raw", "--tables", "t"]


@pytest.mark.parametrize("template, message", [
    ("dec 'unclosed {input} {output}", "No closing quotation"),
    ("dec {input}", "must contain {output}"),
    ("dec {input} {output} --t={tables}", "{tables} must be a word of its own"),
    ("{input} {output}", "must start with the decoder program"),
    ("", "empty"),
])
def test_bad_templates_are_parameter_errors(template, message):
    with pytest.raises(ParameterError, match=message):
        run_suite(SUITE, template, only=[DECODE_CASE])


@pytest.mark.parametrize("argv, message", [
    (["--decoder", "dec 'x {input} {output}"], "No closing quotation"),
    (["--decoder", REFERENCE, "--timeout", "nan"], "--timeout must be a positive number"),
    (["--decoder", REFERENCE, "--timeout", "-1"], "--timeout must be a positive number"),
    (["--decoder", REFERENCE, "--jobs", "0"], "--jobs must be at least 1"),
])
def test_cli_reports_bad_options_in_one_line(capsys, argv, message):
    assert cli_main.main(["conform", *argv, "--case", DECODE_CASE]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("mbmc: error: ") and message in err[0], err


def test_junit_holds_only_xml_characters(tmp_path):
    from mbmc.conformance.checker import Result
    write_junit(tmp_path / "j.xml", [Result("c", "stress", "fail", "bad \x00\x1b[31m \ufffe text", 0.1)])
    import xml.etree.ElementTree as ET
    failure = ET.parse(tmp_path / "j.xml").find("testcase/failure")
    assert "bad" in failure.text and "\x00" not in failure.text


def test_conform_help_documents_the_template_rules(capsys):
    with pytest.raises(SystemExit):
        cli_main.main(["conform", "--help"])
    out = capsys.readouterr().out
    assert "shell-quoted" in out and "one pass" in out and "inside the package" in out
    assert os.path.exists(REPO / "conformance" / "README.md")
    readme = (REPO / "conformance" / "README.md").read_text()
    assert "shell-quoted" in readme and "one pass" in readme
