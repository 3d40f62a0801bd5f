"""Each target of tools/fuzz.py runs (issue 15, item 11): a short,
count-bounded run without atheris, so the fuzzer cannot rot unnoticed
(its decoder seeds once named groups its skeleton lacked, and it failed
at start-up). A finding fails the test and is saved under the run's
corpus folder, which the failure message names.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

FUZZ = Path(__file__).resolve().parents[1] / "tools" / "fuzz.py"
RUNS = 200


@pytest.mark.parametrize("target", ["decoder", "bvh"])
def test_fuzz_target_runs_clean(tmp_path, target):
    proc = subprocess.run([sys.executable, str(FUZZ), "--target", target, "--runs", str(RUNS), "--no-atheris",
                           "--seed", "15", "--corpus", str(tmp_path)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert f"{target}: {RUNS} inputs" in proc.stdout and "0 kinds of failure found" in proc.stdout, proc.stdout
    assert not any(tmp_path.iterdir())
