"""Joint error at fixed rates (mbmc.ctc.low_rate, Annex G.9) against hand-derived
values, and the model configurations' training rule (mbmc.ctc.models)."""

from __future__ import annotations

import math

import pytest

from mbmc.ctc.configs import REGISTRY
from mbmc.ctc.low_rate import ANCHOR_LADDER, TRANSFORM_LADDER, configurations, error_at, table


def _points(*pairs):
    return [{"bps": r, "joint_rms_cm": e} for r, e in pairs]


def test_read_between_two_points_in_log_log():
    # halfway in log rate between (100, 8 cm) and (400, 2 cm): the geometric mean, 4 cm
    points = _points((100.0, 8.0), (400.0, 2.0))
    assert error_at(points, 200.0) == pytest.approx(4.0)
    # a quarter of the way (log 141.42 = log 100 + log(400/100) / 4): 8 * (1/4)^(1/4)
    assert error_at(points, 100.0 * 4 ** 0.25) == pytest.approx(8.0 * 0.25 ** 0.25)
    assert error_at(points, 100.0) == pytest.approx(8.0)
    assert error_at(points, 400.0) == pytest.approx(2.0)


def test_nothing_is_extrapolated():
    points = _points((100.0, 8.0), (400.0, 2.0))
    assert error_at(points, 99.0) is None
    assert error_at(points, 401.0) is None
    assert error_at([], 250.0) is None


def test_a_dominated_point_is_dropped_before_reading():
    # (200, 9 cm) costs more than (100, 8 cm) for a worse error: the curve skips it
    points = _points((100.0, 8.0), (200.0, 9.0), (400.0, 2.0))
    assert error_at(points, 200.0) == pytest.approx(4.0)


def test_the_anchor_ladder_runs_coarse_to_fine_in_half_octaves():
    assert ANCHOR_LADDER[0] == 1024.0 and ANCHOR_LADDER[-1] == 1 / 16
    assert all(math.isclose(a / b, math.sqrt(2)) for a, b in zip(ANCHOR_LADDER, ANCHOR_LADDER[1:]))
    anchor, *rest = configurations(["transform"])
    assert anchor.name == "dct16" and anchor.knobs == ANCHOR_LADDER
    assert [c.name for c in rest] == ["transform"]


def test_the_transform_ladder_is_as_dense_as_the_anchors():
    # 8 qp is an octave of step (8.8.1), so 4 qp is the anchor's half octave
    assert TRANSFORM_LADDER[0] == 94 and TRANSFORM_LADDER[-1] == 14
    assert all(a - b == 4 for a, b in zip(TRANSFORM_LADDER, TRANSFORM_LADDER[1:]))
    _, transform, posture = configurations(["transform", "posture_model"])
    assert transform.knobs == TRANSFORM_LADDER
    assert posture.knobs == REGISTRY["posture_model"].knobs


def test_table_rows_hold_every_configuration_at_every_rate():
    clips = {"c": {"type": "wave", "configs": {
        "dct16": {"points": _points((100.0, 16.0), (1000.0, 1.0))},
        "transform": {"points": _points((300.0, 3.0), (600.0, 1.0))}}}}
    rows = table(clips, ["transform"], rates=(250.0, 500.0))
    assert [r["rate"] for r in rows] == [250.0, 500.0]
    assert rows[0]["transform"] is None                        # below its lowest point
    assert rows[0]["dct16"] == pytest.approx(16.0 * (1 / 16) ** (math.log(2.5) / math.log(10)))
    assert rows[1]["transform"] == pytest.approx(3.0 * (1 / 3) ** (math.log(5 / 3) / math.log(2)))


def test_a_model_is_trained_on_the_corpus_or_else_never_on_the_coded_clip(tmp_path, monkeypatch):
    from mbmc.ctc.clips import load_clip
    from mbmc.ctc.models import model_training_clips
    from mbmc.io.bvh import write_bvh
    from mbmc.motion.builtin import builtin_motion
    for i, name in enumerate(("cmu_131_a", "cmu_131_b", "bandai_x")):   # different files: a copy would not count
        write_bvh(builtin_motion("walk", seconds=0.4 + 0.1 * i), tmp_path / f"{name}.bvh")
    corpus = tmp_path / "corpus"
    (corpus / "bandai").mkdir(parents=True)
    write_bvh(builtin_motion("wave", seconds=0.4), corpus / "bandai" / "d1_wave.bvh")
    monkeypatch.setenv("MBMC_CORPUS_DIR", str(corpus))
    # cmu_131 has no corpus: the other clip of the family
    assert [p.stem for p in model_training_clips(load_clip(tmp_path / "cmu_131_a.bvh"))] == ["cmu_131_b"]
    # bandai has one: the corpus only, the same model for every test clip
    assert [p.stem for p in model_training_clips(load_clip(tmp_path / "bandai_x.bvh"))] == ["d1_wave"]
