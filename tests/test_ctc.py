"""The common test conditions (mbmc.ctc, tools/ctc.py): BD-rate against
hand-derived cases, the training rule on made-up folders, the registry and
report plumbing end to end on a built-in motion, and one --quick run on a
short real clip (skipped when the clips are absent)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from conftest import mocap_dir, tool_module
from mbmc.ctc import report
from mbmc.ctc.bdrate import bd_rate, curve, summarise
from mbmc.ctc.clips import CtcClip, training_clips
from mbmc.ctc.configs import ANCHOR, REGISTRY, Coded, Config, register, select, unregister
from mbmc.ctc.run import results_with_bd, run_clips
from mbmc.errors import ParameterError
from mbmc.motion.builtin import builtin_motion


def _points(rates, key, values):
    return [{"bps": r, key: v} for r, v in zip(rates, values)]


# ---------------------------------------------------------------- BD-rate

RATES = [1000.0, 2000.0, 4000.0, 8000.0]


def test_half_the_rate_at_the_same_quality_is_minus_50_percent():
    anchor = _points(RATES, "vpsnr_db", [30.0, 33.0, 36.0, 39.0])
    test = _points([r / 2 for r in RATES], "vpsnr_db", [30.0, 33.0, 36.0, 39.0])
    result = bd_rate(anchor, test, "vpsnr")
    assert result.percent == pytest.approx(-50.0, abs=1e-9)
    assert result.overlap == 1.0 and result.reason == ""


def test_a_shifted_straight_line_by_hand():
    # log2 rate rises by 1 every 3 dB on both curves; the test reaches each
    # quality 1 dB later, i.e. at 2^(-1/3) of the anchor's rate. PCHIP
    # reproduces straight lines, so the BD-rate is exactly 2^(-1/3) - 1.
    anchor = _points(RATES, "vpsnr_db", [30.0, 33.0, 36.0, 39.0])
    test = _points(RATES, "vpsnr_db", [31.0, 34.0, 37.0, 40.0])
    result = bd_rate(anchor, test, "vpsnr")
    assert result.percent == pytest.approx(100 * (2 ** (-1 / 3) - 1), abs=1e-9)   # -20.63 %
    assert result.overlap == pytest.approx(8 / 9)


def test_joint_error_axis_lower_is_better():
    # Anchor: the joint error halves with every rate doubling. A test with
    # half the anchor's error at every rate reaches each error one doubling
    # earlier: -50 %. Taking the error itself as "quality" would give +100 %.
    anchor = _points(RATES, "joint_rms_cm", [8.0, 4.0, 2.0, 1.0])
    test = _points(RATES, "joint_rms_cm", [4.0, 2.0, 1.0, 0.5])
    assert bd_rate(anchor, test, "joint").percent == pytest.approx(-50.0, abs=1e-9)
    assert bd_rate(test, anchor, "joint").percent == pytest.approx(100.0, abs=1e-9)


def test_dominated_and_exact_points_are_dropped():
    anchor = _points(RATES, "vpsnr_db", [30.0, 33.0, 36.0, 39.0])
    test = _points([r / 2 for r in RATES] + [5000.0, 6000.0], "vpsnr_db",
                   [30.0, 33.0, 36.0, 39.0, 35.0, math.inf])
    rates, qualities, dropped = curve(test, "vpsnr")
    assert rates == [500.0, 1000.0, 2000.0, 4000.0] and dropped == 2
    result = bd_rate(anchor, test, "vpsnr")
    assert result.percent == pytest.approx(-50.0, abs=1e-9) and result.dropped == 2


def test_no_overlap_and_too_few_points_are_na_with_a_reason():
    anchor = _points(RATES, "vpsnr_db", [30.0, 33.0, 36.0, 39.0])
    far = _points(RATES, "vpsnr_db", [10.0, 11.0, 12.0, 13.0])
    result = bd_rate(anchor, far, "vpsnr")
    assert result.percent is None and "do not overlap" in result.reason
    flat = _points(RATES, "vpsnr_db", [35.0, 35.0, 35.0, 35.0])   # one usable point
    result = bd_rate(anchor, flat, "vpsnr")
    assert result.percent is None and "1 usable point" in result.reason
    failed = [{"label": "x", "error": "ParameterError: no"}] * 4
    assert bd_rate(anchor, failed, "vpsnr").percent is None


def test_low_overlap_is_flagged_not_hidden():
    anchor = _points(RATES, "vpsnr_db", [30.0, 33.0, 36.0, 39.0])
    test = _points(RATES, "vpsnr_db", [37.0, 40.0, 43.0, 46.0])   # common 37..39 of 9 dB
    result = bd_rate(anchor, test, "vpsnr")
    assert result.percent is not None and result.overlap == pytest.approx(2 / 9)
    assert "overlap only 22%" in result.reason


def test_summary_means_per_type_and_overall():
    def clip(kind, factor):
        return {"type": kind, "configs": {
            ANCHOR: {"points": _points(RATES, "vpsnr_db", [30.0, 33.0, 36.0, 39.0])},
            "x": {"points": _points([r * factor for r in RATES], "vpsnr_db", [30.0, 33.0, 36.0, 39.0])}}}
    clips = {"a": clip("dance", 0.5), "b": clip("dance", 1.0), "c": clip("wave", 2.0),
             "d": {"type": "wave", "configs": {ANCHOR: clip("wave", 1)["configs"][ANCHOR],
                                               "x": {"points": _points(RATES, "vpsnr_db", [1.0, 2, 3, 4])}}}}
    summary = summarise(clips, ANCHOR)["x"]
    assert summary["per_clip"]["a"]["vpsnr"]["bd_rate_percent"] == pytest.approx(-50.0)
    assert summary["by_type"]["dance"]["vpsnr"] == {"mean_percent": pytest.approx(-25.0), "clips": 2, "of": 2}
    assert summary["by_type"]["wave"]["vpsnr"] == {"mean_percent": pytest.approx(100.0), "clips": 1, "of": 2}
    assert summary["mean"]["vpsnr"]["mean_percent"] == pytest.approx((-50 + 0 + 100) / 3)
    assert summary["per_clip"]["a"]["joint"]["bd_rate_percent"] is None   # these points have no joint error


# ---------------------------------------------------------------- training rule

def test_training_clips_never_include_the_coded_clip(tmp_path):
    source, corpus = tmp_path / "mocap", tmp_path / "corpus"
    (corpus / "bandai").mkdir(parents=True)
    (corpus / "manipnet").mkdir(parents=True)
    source.mkdir()
    for name in ("bandai_a", "bandai_b", "cmu_60_x", "manipnet_cup_left_hand", "manipnet_cup_right_hand"):
        (source / f"{name}.bvh").write_text(f"clip {name}")
    (corpus / "bandai" / "copy_of_a.bvh").write_text("clip bandai_a")       # same bytes as the coded clip
    (corpus / "bandai" / "other.bvh").write_text("another clip")
    (corpus / "manipnet" / "mug_left_hand.bvh").write_text("left")
    (corpus / "manipnet" / "mug_right_hand.bvh").write_text("right")
    got = training_clips(source / "bandai_a.bvh", source=source, corpus=corpus)
    assert [p.name for p in got] == ["bandai_b.bvh", "other.bvh"]
    got = training_clips(source / "manipnet_cup_left_hand.bvh", source=source, corpus=corpus)
    assert [p.name for p in got] == ["mug_left_hand.bvh"]     # the same hand only, never the clip
    # A corpus MANIFEST's hash is trusted (no re-hashing of hundreds of files).
    (corpus / "bandai" / "MANIFEST.tsv").write_text(
        "other.bvh\trepo\tpath\t" + __import__("hashlib").sha256(b"clip bandai_a").hexdigest() + "\n")
    got = training_clips(source / "bandai_a.bvh", source=source, corpus=corpus)
    assert [p.name for p in got] == ["bandai_b.bvh"]


# ---------------------------------------------------------------- registry and plumbing

@pytest.fixture
def half_anchor():
    """A made-up configuration: the anchor's reconstruction at half its bits, so
    its BD-rate against the anchor is -50 % on every axis, by construction."""
    @register("half_anchor", REGISTRY[ANCHOR].knobs, knob_name="q")
    def half(clip, q):
        coded = REGISTRY[ANCHOR].encode(clip, q)
        return Coded(coded.reconstruction, bits=coded.rate_bits / 2)

    @register("wrong_shape", (1, 2))
    def wrong(clip, knob):
        return Coded(np.zeros((3, 3)), bits=8)
    yield
    unregister("half_anchor")
    unregister("wrong_shape")


def _builtin_clip() -> CtcClip:
    motion = builtin_motion("wave", seconds=3, frame_rate=120.0)
    return CtcClip("wave", motion, length_unit_cm=1.0, kind="wave", family="builtin")


def test_end_to_end_plumbing_on_a_builtin_motion(half_anchor, tmp_path):
    clip = _builtin_clip()
    assert clip.frames == (motion_frames := clip.motion.num_frames - 1) // 4 + 1 and motion_frames > 0
    results = results_with_bd(run_clips([clip], ["half_anchor", "wrong_shape"], quick=True))
    points = results["clips"]["wave"]["configs"]
    assert [p["label"] for p in points[ANCHOR]["points"]] == ["q=64", "q=4", "q=1", "q=0.0625"]
    for a, h in zip(points[ANCHOR]["points"], points["half_anchor"]["points"]):
        assert h["bps"] == pytest.approx(a["bps"] / 2) and h["joint_rms_cm"] == a["joint_rms_cm"]
    assert all("error" in p and "(3, 3)" in p["error"] for p in points["wrong_shape"]["points"])
    bd = results["bd_rate"]["half_anchor"]
    for axis in ("joint", "vpsnr", "position_vpsnr"):
        assert bd["per_clip"]["wave"][axis]["bd_rate_percent"] == pytest.approx(-50.0, abs=1e-6)
        assert bd["mean"][axis]["mean_percent"] == pytest.approx(-50.0, abs=1e-6)
    assert results["bd_rate"]["wrong_shape"]["per_clip"]["wave"]["joint"]["bd_rate_percent"] is None
    settings = {"command": "test", "commit": "abc", "machine": "m", "jobs": 1, "elapsed_s": 1.0,
                "configs": [ANCHOR, "half_anchor", "wrong_shape"]}
    text = report.markdown(results, settings)
    assert "| wave | wave | -50.0% | -50.0% | -50.0% | n/a | n/a | n/a |" in text
    assert "wrong_shape, wave, knob=1: failed" in text
    annex = tmp_path / "annex.md"
    annex.write_text(f"# Annex\n\nkept\n\n{report.BEGIN}\nold\n{report.END}\n\ntail\n")
    report.update_annex(annex, text)
    new = annex.read_text()
    assert "old" not in new and "kept" in new and new.rstrip().endswith("tail") and "-50.0%" in new
    assert report.plot_clip("wave", results["clips"]["wave"], tmp_path).is_file()


def test_a_configuration_is_a_name_knobs_and_a_function():
    config = Config("c", (1, 2, 3, 4, 5, 6), lambda clip, k: None)
    assert config.quick_knobs() == (1, 3, 4, 6)
    assert Config("c", (1, 2), lambda clip, k: None).quick_knobs() == (1, 2)
    assert [c.name for c in select(["hybrid"])] == [ANCHOR, "hybrid"]     # the anchor always runs
    with pytest.raises(ParameterError, match="unknown configuration"):
        select(["no_such_mode"])
    with pytest.raises(ParameterError):
        Coded(np.zeros((1, 1))).rate_bits


# ---------------------------------------------------------------- tools/ctc.py on a real clip

def _load_tool():
    return tool_module("ctc")


def test_quick_run_on_a_short_real_clip(tmp_path):
    if not (mocap_dir() / "bandai_run_normal.bvh").is_file():
        pytest.skip("real motion-capture clips (../shared/mocap) are absent")
    tool = _load_tool()
    annex_before = tool.ANNEX.read_text(encoding="utf-8")
    rc = tool.main(["--quick", "--clips", "bandai_run_normal", "--configs", "hybrid", "--jobs", "1",
                    "--out", str(tmp_path), "--json", str(tmp_path / "r.json")])
    assert rc == 0
    results = json.loads((tmp_path / "r.json").read_text())
    clip = results["clips"]["bandai_run_normal"]
    assert clip["frames"] == 68 and clip["training_clips"] > 0
    hybrid = clip["configs"]["hybrid"]["points"]
    assert len(hybrid) == 4 and all(p["bps"] > 0 and p["joint_rms_cm"] > 0 for p in hybrid)
    # the hybrid stream counts every byte: at least its ~1 kB header over 2.3 s
    assert min(p["bps"] for p in hybrid) > 8 * 900 / clip["duration_s"]
    bd = results["bd_rate"]["hybrid"]["per_clip"]["bandai_run_normal"]["joint"]
    assert bd["bd_rate_percent"] is not None or "overlap" in bd["reason"]
    assert (tmp_path / "rd_bandai_run_normal.png").is_file() and (tmp_path / "ctc_report.md").is_file()
    assert tool.ANNEX.read_text(encoding="utf-8") == annex_before     # only a full run rewrites it
    assert tool.main(["--clips", "no_such_clip", "--out", str(tmp_path)]) == 2


def test_worse_than_anchor_finds_the_crossing_hand_derived():
    # anchor: 1 cm at 1000 bit/s, 0.1 cm at 10000 (quality 20 t dB, t = log10(rate) - 3); test:
    # 2 cm at 1000, 0.01 cm at 10000 (-6.02 + 46.02 t dB): they cross at t = 6.02 / 26.02 = 0.2314,
    # 1703 bit/s; below it the test is worse, by 6.02 dB at 1000 bit/s
    from mbmc.ctc.bdrate import worse_than_anchor
    anchor = [{"bps": 1000.0, "joint_rms_cm": 1.0}, {"bps": 10000.0, "joint_rms_cm": 0.1}]
    test = [{"bps": 1000.0, "joint_rms_cm": 2.0}, {"bps": 10000.0, "joint_rms_cm": 0.01}]
    w = worse_than_anchor(anchor, test, samples=4001)
    assert w["covered"] == (1000.0, 10000.0)
    assert len(w["worse"]) == 1 and w["worse"][0][0] == 1000.0
    assert w["worse"][0][1] == pytest.approx(10 ** (3 + 6.0206 / 26.0206), rel=2e-3)
    assert w["worst_db"] == pytest.approx(6.0206, abs=1e-3)
    assert worse_than_anchor(test, anchor, samples=4001)["worse"][0][0] == pytest.approx(1703, rel=1e-3)


def test_a_family_layout_is_never_trained_on_the_clip_it_codes(tmp_path, monkeypatch):
    # Three clips of one family and an empty corpus: the training set of clip b is a and c,
    # that of c is a and b. Both start with a, so a cache keyed by the first training clip
    # gave c the layout trained for b, which holds c.
    import mbmc.encoder.layout_file as layout_file
    from mbmc.ctc import configs
    from mbmc.ctc.clips import load_clip
    from mbmc.io.bvh import write_bvh
    from mbmc.motion.builtin import builtin_motion
    for i, name in enumerate(["cmu_131_a", "cmu_131_b", "cmu_131_c"]):
        write_bvh(builtin_motion("walk", seconds=0.5 + 0.1 * i), tmp_path / f"{name}.bvh")
    monkeypatch.setenv("MBMC_CORPUS_DIR", str(tmp_path / "no_corpus"))
    trained_on = []
    real = layout_file.family_layouts
    monkeypatch.setattr(layout_file, "family_layouts",
                        lambda prepared, others, **kw: trained_on.append(len(prepared) + len(others))
                        or real(prepared, others, **kw))
    monkeypatch.setattr(configs, "_LAYOUTS", {})
    seen = {}
    for name in ("cmu_131_b", "cmu_131_c"):
        clip = load_clip(tmp_path / f"{name}.bvh")
        assert all(p.stem != name for p in clip.training_clips())
        seen[name] = configs.family_layouts(clip)
    assert trained_on == [2, 2]                      # one layout per training set, none reused
    assert seen["cmu_131_b"][0].digest != seen["cmu_131_c"][0].digest


def test_ctc_compare_gives_the_bd_rate_of_a_change(tmp_path):
    # a change that halves every point's rate at the same quality is -50% (hand-derived),
    # and a clip only one run holds is left out
    tool = tool_module("ctc_compare")
    points = [{"bps": r, "bits": r, "joint_rms_cm": e} for r, e in ((300, 9.0), (800, 4.0), (2000, 1.5), (6000, 0.4))]
    before = {"clips": {"a": {"configs": {"x": {"points": points}}}}}
    after = {"clips": {"a": {"configs": {"x": {"points": [dict(p, bps=p["bps"] / 2) for p in points]}}},
                       "b": {"configs": {"x": {"points": points}}}}}
    [(clip, percent, _)] = tool.compare(before, after, "x", "joint")
    assert clip == "a" and percent == pytest.approx(-50.0, abs=1e-6)
