"""``mbmc info``: text and JSON summaries of a BVH file, and its errors."""

from __future__ import annotations

import json

import pytest

from mbmc.cli import main as cli_main

SMALL = """\
HIERARCHY
ROOT hip
{
\tOFFSET 0 0 0
\tCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
\tJOINT knee
\t{
\t\tOFFSET 0 -10 0
\t\tCHANNELS 3 Zrotation Xrotation Yrotation
\t\tEnd Site
\t\t{
\t\t\tOFFSET 0 -5 0
\t\t}
\t}
}
MOTION
Frames: 4
Frame Time: 0.0333333
0 90 0 0 0 0 10 0 0
1 90 0 0 0 0 20 0 0
2 90 0 0 0 0 30 0 0
3 90 0 0 0 0 40 0 0
"""
DOF_NAMES = ["hip.Xposition", "hip.Yposition", "hip.Zposition", "hip.Zrotation",
             "hip.Yrotation", "hip.Xrotation", "knee.Zrotation", "knee.Xrotation",
             "knee.Yrotation"]


@pytest.fixture(autouse=True)
def only_info_registered(monkeypatch):
    """Build the real ``mbmc`` parser with just this subcommand, so the test
    does not depend on the other subcommands being importable."""
    monkeypatch.setattr(cli_main, "SUBCOMMANDS", ["info"])


@pytest.fixture
def small_bvh(tmp_path):
    path = tmp_path / "small.bvh"
    path.write_text(SMALL)
    return path


def test_info_json(small_bvh, capsys):
    assert cli_main.main(["info", str(small_bvh), "--json"]) == 0
    out = capsys.readouterr().out
    summary = json.loads(out)
    assert set(summary) == {"file", "joints", "dofs", "rotation_dofs", "translation_dofs",
                            "frames", "frame_rate", "duration_s", "groups"}
    assert summary["file"] == str(small_bvh)
    assert (summary["joints"], summary["dofs"]) == (2, 9)
    assert (summary["rotation_dofs"], summary["translation_dofs"]) == (6, 3)
    assert summary["frames"] == 4
    assert summary["frame_rate"] == pytest.approx(30.00003)
    assert summary["duration_s"] == pytest.approx(4 * 0.0333333)
    # Every DOF is in exactly one group of the default map.
    assert summary["groups"] and all(isinstance(g, str) for g in summary["groups"])
    grouped = [d for dofs in summary["groups"].values() for d in dofs]
    assert sorted(grouped) == sorted(DOF_NAMES)


def test_info_text(small_bvh, capsys):
    assert cli_main.main(["info", str(small_bvh)]) == 0
    out = capsys.readouterr().out
    assert str(small_bvh) in out
    assert "9 (6 rotation, 3 translation)" in out
    assert "frames:      4" in out
    assert "30 fps" in out and "0.133 s" in out
    summary = json.loads(_run_json(small_bvh, capsys))
    for group in summary["groups"]:
        assert group in out


def _run_json(path, capsys) -> str:
    cli_main.main(["info", str(path), "--json"])
    return capsys.readouterr().out


def test_info_reports_bad_bvh_on_one_line(tmp_path, capsys):
    path = tmp_path / "bad.bvh"
    path.write_text(SMALL.replace("2 90 0 0 0 0 30 0 0", "2 90 0 0 0 0 30 0"))
    assert cli_main.main(["info", str(path)]) == 1
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err == (f"mbmc: error: {path}:line 21: frame line has 8 values, "
                            f"expected 9 (one per channel)\n")


def test_info_missing_file(tmp_path, capsys):
    assert cli_main.main(["info", str(tmp_path / "absent.bvh")]) == 1
    err = capsys.readouterr().err
    assert err.startswith("mbmc: error: ") and "absent.bvh" in err and err.count("\n") == 1


def test_info_usage_error_exits_2(capsys):
    with pytest.raises(SystemExit) as exit_info:
        cli_main.main(["info"])
    assert exit_info.value.code == 2
