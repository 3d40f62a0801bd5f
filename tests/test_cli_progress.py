"""Progress on stderr for long encodes (issue 15, item 14).

``mbmc encode`` names its steps on stderr once it has run for
``LOG_INTERVAL_S`` (at once on a terminal); quick runs stay silent in a log.
"""

from __future__ import annotations

import mbmc.cli.progress as progress
from mbmc.cli import main as cli_main


def test_a_long_encode_names_its_steps(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(progress, "LOG_INTERVAL_S", 0.0)   # every step counts as long
    assert cli_main.main(["encode", "builtin:walk", "-o", str(tmp_path / "o.mbmc")]) == 0
    err = capsys.readouterr().err.splitlines()
    steps = [line for line in err if line.endswith(" ...")]
    assert steps == ["mbmc encode: reading builtin:walk ...", "mbmc encode: preparing (resampling, quantising) ...",
                     "mbmc encode: training tables, coding and verifying ...",
                     f"mbmc encode: writing {tmp_path / 'o.mbmc'} ..."], err
    assert err[-1].startswith("mbmc encode: done in "), err


def test_a_quick_encode_prints_nothing_on_stderr(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(progress, "LOG_INTERVAL_S", 1e9)
    assert cli_main.main(["encode", "builtin:wave", "-o", str(tmp_path / "o.mbmc")]) == 0
    assert capsys.readouterr().err == ""
