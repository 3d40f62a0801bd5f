"""mbmc decode --start/--end and mbmc info STREAM (random access from the command line)."""

from __future__ import annotations

import json

import numpy as np

from mbmc.cli.main import main


def _raw(path, dofs):
    return np.frombuffer(path.read_bytes(), dtype="<i4").reshape(-1, dofs)


def test_decode_a_range_equals_the_same_frames_of_the_full_decode(tmp_path, capsys):
    stream = tmp_path / "walk.mbmc"
    assert main(["encode", "builtin:walk", "-o", str(stream), "--rap-interval", "1", "--qp", "40"]) == 0
    full, part = tmp_path / "full.raw", tmp_path / "part.raw"
    assert main(["decode", str(stream), "-o", str(full), "--quiet"]) == 0
    # 2.5 s at 30 Hz is frame 75; frame:100 ends the range (exclusive)
    assert main(["decode", str(stream), "-o", str(part), "--start", "2.5", "--end", "frame:100", "--quiet"]) == 0
    assert np.array_equal(_raw(part, 99), _raw(full, 99)[75:100])
    capsys.readouterr()
    assert main(["info", str(stream), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    frames = [p["frame"] for p in info["random_access_points"]]
    assert frames[:3] == [0, 30, 60] and info["groups"] == ["body (transform, 99 DOFs)"]


def test_a_bad_start_is_a_one_line_error(tmp_path, capsys):
    stream = tmp_path / "walk.mbmc"
    assert main(["encode", "builtin:walk", "-o", str(stream), "--qp", "60"]) == 0
    capsys.readouterr()
    assert main(["decode", str(stream), "-o", str(tmp_path / "x.raw"), "--start", "soon"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "neither seconds nor frame:N" in err[0]
