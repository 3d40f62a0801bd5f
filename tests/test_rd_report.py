"""tools/rd_report.py: its pooling, headline and spec-splicing logic on made-up
results, and one end-to-end --quick run on a short real clip (skipped when the
clips are absent)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from conftest import mocap_dir, tool_module


def _load_tool():
    return tool_module("rd_report")


rd = _load_tool()


def _point(coder, label, bps, vpsnr, joint):
    return {"coder": coder, "label": label, "payload_bps": bps, "vpsnr_db": vpsnr, "snr_db": vpsnr + 3,
            "joint_rms_cm": joint, "joint_max_cm": 3 * joint}


def _coded(name, kind, seconds, points):
    return rd.Coded(name, {"type": kind, "duration_s": seconds, "frames": int(30 * seconds),
                           "points": points, "general_bps": {}})


def test_pooling_over_the_clips_of_a_type():
    clips = [_coded("a", "dance", 10, [_point("posture", "d=20", 100, 10, 1.0), _point("posture", "d=5", 300, 16, 0.5)]),
             _coded("b", "dance", 30, [_point("posture", "d=20", 500, 14, 2.0)])]
    rows = rd.aggregate(clips)["dance"]["posture"]
    assert [r["label"] for r in rows] == ["d=20"]  # d=5 is missing for clip b: not pooled
    row = rows[0]
    assert row["payload_bps"] == pytest.approx((100 * 10 + 500 * 30) / 40)
    assert row["vpsnr_db"] == pytest.approx(12)
    assert row["joint_rms_cm"] == pytest.approx(math.sqrt((1.0 * 300 + 4.0 * 900) / 1200))
    assert row["joint_max_cm"] == 6.0


def test_lowest_rate_and_interpolated_crossing():
    rows = [{"label": str(b), "payload_bps": b, "vpsnr_db": v, "joint_rms_cm": j}
            for b, v, j in ((100, 10, 8), (1000, 20, 3), (10000, 30, 1))]
    assert rd.lowest_rate(rows, "vpsnr_db", 15)["payload_bps"] == 1000
    assert rd.lowest_rate(rows, "joint_rms_cm", 5)["payload_bps"] == 1000
    assert rd.lowest_rate(rows, "vpsnr_db", 40) is None
    rate, bound = rd.rate_at(rows, "vpsnr_db", 15)
    assert rate == pytest.approx(math.sqrt(100 * 1000)) and not bound  # half way in log rate
    assert rd.rate_at(rows, "vpsnr_db", 5) == (100, True)
    assert rd.rate_at(rows, "vpsnr_db", 31) is None


def test_headline_ratio():
    clips = [_coded("a", "wave", 10, [_point("posture", "d=20", 50, 16, 1), _point("waveform", "q=8", 500, 14, 1),
                                      _point("waveform", "q=4", 5000, 18, 1)])]
    heads = rd.headline(rd.aggregate(clips))
    ratio = heads["wave"]["ratio"]["VPSNR 15 dB"]
    assert ratio["mode"] == "posture" and ratio["model_upper_bound"]
    assert ratio["waveform_bps"] == pytest.approx(500 * 10 ** 0.25)
    assert ratio["ratio"] == pytest.approx(ratio["waveform_bps"] / 50)
    assert heads["wave"]["ratio"]["VPSNR 20 dB"] is None


def test_spec_splice_replaces_only_between_the_markers(tmp_path, monkeypatch):
    spec = tmp_path / "annex.f.performance.md"
    monkeypatch.setattr(rd, "SPEC_FILE", spec)
    rd.update_spec("first\n", [])
    assert "first" in spec.read_text() and spec.read_text().startswith("# Annex F")
    spec.write_text("# Hand-written title\n\nintro\n\n" + rd.BEGIN + "\nold\n" + rd.END + "\n\nafter\n")
    figure = tmp_path / "rd_x.png"
    figure.write_bytes(b"png")
    rd.update_spec("new\n", [figure])
    text = spec.read_text()
    assert text.startswith("# Hand-written title\n\nintro\n\n") and text.endswith("\n\nafter\n")
    assert "new" in text and "old" not in text
    assert (tmp_path / "figures" / "rd_x.png").read_bytes() == b"png"


def test_families_and_types():
    assert rd.family_of("bandai_walk_normal") == "bandai"
    assert rd.family_of("cmu_131_01_start_walk_stop") == "cmu_131"
    assert rd.family_of("cmu_60_04_salsa") == "cmu_daz"
    assert rd.family_of("manipnet_cup1_right_hand") == "manipnet_right"
    assert rd.family_of("manipnet_teapot2_left_hand") == "manipnet_left"
    assert rd.type_of("bandai_run_normal") == "locomotion"
    assert set(rd.QUICK_CLIPS) <= {n for names in rd.CLIP_TYPES.values() for n in names}


def test_quick_run_on_one_short_clip(tmp_path):
    clip = "cmu_131_03_start_hop_stop"
    if not (mocap_dir() / f"{clip}.bvh").exists():
        pytest.skip("real motion-capture clips (../shared/mocap) are absent")
    status = rd.main(["--quick", "--clips", clip, "--max-seconds", "3", "--jobs", "1", "--out", str(tmp_path)])
    results = json.loads((tmp_path / "rd_results.json").read_text())
    assert results["problems"] == [] and status == 0
    points = results["clips"][clip]["points"]
    assert {p["coder"] for p in points} == {"posture", "gesture", "hybrid", "posture_self", "waveform", "xz"}
    assert all(p["payload_bps"] > 0 for p in points)
    assert results["clips"][clip]["train_clips"] == ["cmu_131_01_start_walk_stop"]
    assert (tmp_path / "rd_report.md").read_text().startswith("## Rate-distortion results")
    assert (tmp_path / "rd_vpsnr_other.png").stat().st_size > 1000
