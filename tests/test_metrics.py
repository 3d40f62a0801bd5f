"""Error metrics (mbmc.metrics) and ``mbmc eval``.

SNR and VPSNR are checked against sums written out by hand here, joint
errors against a rigid shift whose answer is known, and ``mbmc eval`` against
the encoder's own reconstruction.
"""

from __future__ import annotations

import argparse
import json
import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from mbmc.errors import BitstreamError, MbmcError, ParameterError
from mbmc.metrics import (VPSNR_WEIGHTS, angle_error, dequantise, evaluate, joint_errors_cm,
                          json_safe, position_vpsnr_db, snr_db, vpsnr_db)
from mbmc.motion.builtin import builtin_motion
from mbmc.motion.motion import Motion
from mbmc.motion.skeleton import Joint, Skeleton
from mbmc.motion.signal import sample_original

SETTINGS = settings(max_examples=40, deadline=None)


def hand_vpsnr(x0: np.ndarray, e: np.ndarray) -> float:
    """The definition with explicit loops: backward differences of order k on
    the frames where they exist."""
    x = x0 - x0.mean(axis=0)
    num = den = 0.0
    for k, a in enumerate(VPSNR_WEIGHTS):
        dx, de = x.copy(), e.copy()
        for _ in range(k):
            dx = np.array([dx[n] - dx[n - 1] for n in range(1, len(dx))])
            de = np.array([de[n] - de[n - 1] for n in range(1, len(de))])
        num += a * float((dx ** 2).sum())
        den += a * float((de ** 2).sum())
    return 10 * math.log10(num / den)


def test_identical_motion_is_infinite():
    x = np.cumsum(np.random.default_rng(1).normal(size=(50, 3)), axis=0)
    assert snr_db(x, x) == math.inf
    assert vpsnr_db(x, x) == math.inf


def test_snr_and_vpsnr_match_hand_computation():
    rng = np.random.default_rng(7)
    x = np.cumsum(rng.normal(size=(12, 2)), axis=0) * 10
    e = rng.normal(size=(12, 2))
    xm = x - x.mean(axis=0)
    assert snr_db(x, x + e) == pytest.approx(10 * math.log10((xm ** 2).sum() / (e ** 2).sum()), rel=1e-12)
    assert vpsnr_db(x, x + e) == pytest.approx(hand_vpsnr(x, e), rel=1e-12)


def test_constant_offset_counts_only_in_the_zeroth_difference():
    x = np.array([[0.0], [1.0], [3.0], [2.0], [5.0]])
    c = 0.5
    # D^k x by hand: [-2.2,-1.2,0.8,-0.2,2.8] (k=0), [1,2,-1,3], [1,-3,4], [-4,7]
    energies = [(x - x.mean()).__pow__(2).sum(), 1 + 4 + 1 + 9, 1 + 9 + 16, 16 + 49]
    num = sum(a * s for a, s in zip(VPSNR_WEIGHTS, energies))
    den = VPSNR_WEIGHTS[0] * 5 * c * c
    assert vpsnr_db(x, x + c) == pytest.approx(10 * math.log10(num / den), rel=1e-12)


def test_still_motion():
    x = np.full((6, 2), 3.0)
    assert snr_db(x, x) == math.inf           # still and exact
    assert snr_db(x, x + 1.0) == -math.inf    # still original, any error


@SETTINGS
# Values on a 0.1 grid: motion-like magnitudes. (Hypothesis found that a
# signal of 1e-38 vanishes when an offset of 1 is added: float rounding, not
# a property of the metric; the example below is that case on the grid.)
@given(hnp.arrays(np.float64, st.tuples(st.integers(5, 30), st.integers(1, 4)),
                  elements=st.integers(-1000, 1000).map(lambda v: v / 10)),
       st.floats(0.1, 10), st.floats(-50, 50))
@example(x=np.array([[0.1], [0.0], [0.0], [0.0], [0.0]]), scale=1.0, offset=1.0)
def test_scaling_the_error_moves_the_ratio_by_20_log10(x, scale, offset):
    e = np.sin(np.arange(x.size, dtype=np.float64)).reshape(x.shape) + 0.1
    if np.ptp(x) == 0:
        x = x + np.arange(x.shape[0])[:, None]
    base_snr, base_vpsnr = snr_db(x, x + e), vpsnr_db(x, x + e)
    # an error scaled by s changes both by -20 log10 s; a constant added to
    # both motions changes nothing (means are removed, differences ignore it)
    assert snr_db(x, x + scale * e) == pytest.approx(base_snr - 20 * math.log10(scale), abs=1e-9)
    assert vpsnr_db(x, x + scale * e) == pytest.approx(base_vpsnr - 20 * math.log10(scale), abs=1e-9)
    assert vpsnr_db(x + offset, x + offset + e) == pytest.approx(base_vpsnr, abs=1e-6)


def test_whole_turns_are_not_errors_for_rotations():
    x = np.linspace(-170, 170, 20)[:, None]
    turned = x + 360.0
    assert vpsnr_db(x, turned, rotation=[True]) == math.inf
    assert snr_db(x, turned, rotation=[True]) == math.inf
    assert vpsnr_db(x, turned) < 0              # plain numbers: 360 is an error
    # a decoded angle that changes branch half way has not moved either
    half = x.copy()
    half[10:] -= 360.0
    assert vpsnr_db(x, half, rotation=[True]) == math.inf
    assert angle_error(np.array([[181.0, 359.0]]), [True, False]).tolist() == [[-179.0, 359.0]]


def test_joint_error_of_a_rigid_shift():
    motion = builtin_motion("walk", seconds=1)
    skeleton = motion.skeleton
    root_x = skeleton.dof_names.index(next(n for n in skeleton.dof_names if n.endswith("Xposition")))
    assert skeleton.dof_joint[root_x] == 0
    shifted = motion.values.copy()
    shifted[:, root_x] += 2.0
    rms, worst = joint_errors_cm(skeleton, motion.values, shifted, length_unit_cm=5.64)
    assert rms == pytest.approx(2 * 5.64) and worst == pytest.approx(2 * 5.64)
    assert joint_errors_cm(skeleton, motion.values, motion.values) == (0.0, 0.0)
    with pytest.raises(ParameterError):
        joint_errors_cm(skeleton, motion.values, shifted, length_unit_cm=0)


def test_evaluate_accepts_every_input_form():
    from mbmc.encoder.encode import encode
    from mbmc.encoder.params import EncoderParams
    motion = builtin_motion("wave", seconds=3)
    result = encode(motion, EncoderParams(mode="posture"))
    from_result = evaluate(result, length_unit_cm=1.0)
    values = dequantise(result.reconstruction, result.prepared.steps)
    from_values = evaluate(values, result.prepared)
    from_samples = evaluate(result.reconstruction, result.prepared.motion, steps=result.prepared.steps)
    assert from_result["reference"] == from_values["reference"] == "prepared"
    assert from_samples["reference"] == "original"  # a Motion: the caller says it is the original
    for other in (from_values, from_samples):
        assert {k: v for k, v in other.items() if k != "reference"} == \
            {k: v for k, v in from_result.items() if k != "reference"}
    assert set(from_result) >= {"snr_db", "vpsnr_db", "joint_rms_cm", "joint_max_cm", "frames", "dofs"}
    assert 0 < from_result["joint_rms_cm"] <= from_result["joint_max_cm"]
    no_skeleton = evaluate(values, result.prepared.motion.values)
    assert no_skeleton["joint_rms_cm"] is None
    with pytest.raises(ParameterError):
        evaluate(values[:-1], result.prepared)
    with pytest.raises(ParameterError):
        evaluate(values)


def _point_skeleton() -> Skeleton:
    """One root joint with three position channels and an End Site 1 unit up:
    forward kinematics is (x, y, z) and (x, y + 1, z), by hand."""
    return Skeleton([Joint("root", -1, (0.0, 0.0, 0.0), ["Xposition", "Yposition", "Zposition"],
                           end_site=(0.0, 1.0, 0.0))])


def test_position_vpsnr_by_hand():
    skeleton = _point_skeleton()
    x = np.array([0.0, 1.0, 3.0, 2.0, 5.0])
    original = np.stack([x, np.zeros(5), np.zeros(5)], axis=1)
    c = 0.5
    decoded = original + [c, 0.0, 0.0]
    # Both points move along x as x does; the other four coordinates are still.
    # Signal energies of one x column by hand (as in the test above), twice;
    # the error is c in two columns, in D^0 only.
    energies = [((x - x.mean()) ** 2).sum(), 1 + 4 + 1 + 9, 1 + 9 + 16, 16 + 49]
    num = 2 * sum(a * e for a, e in zip(VPSNR_WEIGHTS, energies))
    den = 2 * VPSNR_WEIGHTS[0] * 5 * c * c
    assert position_vpsnr_db(skeleton, original, decoded) == pytest.approx(10 * math.log10(num / den), rel=1e-12)
    m = evaluate(decoded, original, skeleton=skeleton, length_unit_cm=10.0)
    assert m["position_vpsnr_db"] == pytest.approx(10 * math.log10(num / den), rel=1e-12)
    assert m["joint_rms_cm"] == pytest.approx(5.0) and m["joint_max_cm"] == pytest.approx(5.0)  # 0.5 unit of 10 cm


def test_position_vpsnr_ignores_the_euler_branch():
    # One joint with three rotations about distinct axes; (a, b, c) and
    # (a + 180, 180 - b, c + 180) are the same rotation.
    skeleton = Skeleton([Joint("root", -1, (0.0, 0.0, 0.0), ["Zrotation", "Xrotation", "Yrotation"],
                               end_site=(0.0, 10.0, 0.0))])
    t = np.linspace(0, 1, 20)
    original = np.stack([30 * t, 20 + 10 * t, -40 * t], axis=1)
    other_branch = np.stack([original[:, 0] + 180, 180 - original[:, 1], original[:, 2] + 180], axis=1)
    m = evaluate(other_branch, original, skeleton=skeleton)
    assert m["joint_rms_cm"] < 1e-9
    assert m["position_vpsnr_db"] > 150          # exact up to float rounding
    assert m["vpsnr_db"] < 0                     # the DOF-space figure sees other angles


def test_joint_error_poses_the_decoded_motion_on_the_decoded_skeleton():
    # Same angles, a child bone 1 unit longer in the decoded skeleton: the root is
    # exact, the child joint and its end site are 1 unit off, so the RMS over the
    # 3 points is sqrt(2/3) units and the maximum 1 unit (hand-derived).
    def skeleton(length):
        return Skeleton([Joint("root", -1, (0.0, 0.0, 0.0), ["Zrotation"]),
                         Joint("child", 0, (length, 0.0, 0.0), ["Zrotation"], end_site=(5.0, 0.0, 0.0))])
    values = np.zeros((4, 2))
    m = evaluate(values, values, skeleton=skeleton(10.0), decoded_skeleton=skeleton(11.0), length_unit_cm=2.0)
    assert m["joint_rms_cm"] == pytest.approx(2.0 * math.sqrt(2 / 3))
    assert m["joint_max_cm"] == pytest.approx(2.0)
    assert evaluate(values, values, skeleton=skeleton(10.0))["joint_rms_cm"] == 0.0


def test_sample_original_decimates_without_a_filter():
    skeleton = _point_skeleton()
    values = np.zeros((13, 3))
    values[4, 0] = 7.0                           # a spike on a kept frame
    values[5, 1] = 3.0                           # and one on a dropped frame
    motion = Motion(skeleton, 120.0, values)
    at30 = sample_original(motion, 30.0)
    assert at30.frame_rate == 30.0
    assert at30.values.tolist() == values[[0, 4, 8, 12]].tolist()   # (13 - 1) // 4 + 1 frames, exact
    # A BVH frame time of 0.0083333 s is 120.0005 Hz: still plain decimation.
    assert sample_original(Motion(skeleton, 1 / 0.0083333, values), 30.0).values.tolist() == \
        values[[0, 4, 8, 12]].tolist()


def test_sample_original_interpolates_and_keeps_the_files_branch():
    # 60 Hz -> 40 Hz: instants at input frames 0, 1.5, 3, 4.5, 6. A rotation
    # ramping 4 degrees a frame through +180, written wrapped as files do:
    # 170 174 178 -178 -174 -170 -166. The cubic through the unwrapped ramp
    # gives 170 176 182 188 194; each is put back on the branch of the
    # nearest input frame (0, 2, 3, 4, 6; numpy rounds 4.5 to 4).
    skeleton = Skeleton([Joint("root", -1, (0.0, 0.0, 0.0), ["Xposition", "Zrotation"])])
    ramp = np.array([170.0, 174, 178, -178, -174, -170, -166])
    position = np.arange(7) * 3.0                # linear: the cubic reproduces it
    motion = Motion(skeleton, 60.0, np.stack([position, ramp], axis=1))
    at40 = sample_original(motion, 40.0)
    assert at40.values[:, 0] == pytest.approx([0.0, 4.5, 9.0, 13.5, 18.0], abs=1e-12)
    assert at40.values[:, 1] == pytest.approx([170.0, 176.0, -178.0, -172.0, -166.0], abs=1e-12)


def test_evaluate_takes_an_original_motion_to_the_coded_instants():
    skeleton = _point_skeleton()
    values = np.cumsum(np.random.default_rng(3).normal(size=(9, 3)), axis=0)
    motion = Motion(skeleton, 120.0, values)
    decoded = values[[0, 4, 8]] + [0.0, 0.0, 2.0]
    m = evaluate(decoded, motion, skeleton=skeleton, frame_rate=30.0)
    assert m["reference"] == "original" and m["frames"] == 3
    assert m["joint_rms_cm"] == pytest.approx(2.0) and m["joint_max_cm"] == pytest.approx(2.0)


def test_json_safe():
    assert json.loads(json.dumps(json_safe({"a": math.inf, "b": [1.5, -math.inf], "c": "x"}))) == \
        {"a": None, "b": [1.5, None], "c": "x"}


# ---------------------------------------------------------------- mbmc eval

def _eval_parser():
    from mbmc.cli import eval as eval_cli
    parser = argparse.ArgumentParser()
    eval_cli.register(parser.add_subparsers())
    return parser


def _run_eval(argv, capsys) -> str:
    args = _eval_parser().parse_args(["eval", *argv])
    assert args.func(args) == 0
    return capsys.readouterr().out


@pytest.fixture(scope="module")
def coded(tmp_path_factory):
    from mbmc.encoder.encode import encode
    from mbmc.encoder.params import EncoderParams
    from mbmc.io.bvh import write_bvh
    d = tmp_path_factory.mktemp("eval")
    motion = builtin_motion("wave", seconds=4)
    write_bvh(motion, d / "ref.bvh")
    result = encode(motion, EncoderParams(mode="posture"))
    (d / "s.mbmc").write_bytes(result.stream)
    return d, motion, result


def test_eval_reports_the_encoders_figures(coded, capsys):
    d, motion, result = coded
    report = json.loads(_run_eval(["--stream", str(d / "s.mbmc"), "--reference", str(d / "ref.bvh"), "--json"],
                                  capsys))
    expected = evaluate(result, motion)
    assert expected["reference"] == "original"
    assert report["frames"] == motion.num_frames
    assert "coded instants" in report["reference"]
    for key in ("snr_db", "vpsnr_db", "joint_rms_cm", "joint_max_cm", "position_vpsnr_db"):
        assert report[key] == pytest.approx(expected[key], rel=1e-3, abs=1e-3)
    assert report["bits_per_second"] == pytest.approx(result.bits_per_second())
    assert report["bits_per_second_without_tables"] == pytest.approx(result.bits_per_second(with_tables=False))
    assert report["bits_per_frame"] == pytest.approx(8 * len(result.stream) / motion.num_frames)
    assert sum(report["unit_bytes"].values()) == len(result.stream)
    text = _run_eval(["--stream", str(d / "s.mbmc"), "--reference", str(d / "ref.bvh")], capsys)
    assert "VPSNR" in text and "bit/s" in text


def test_eval_refuses_another_motion(coded, tmp_path):
    from mbmc.io.bvh import write_bvh
    d, motion, _ = coded
    write_bvh(builtin_motion("wave", seconds=3), tmp_path / "short.bvh")
    args = _eval_parser().parse_args(["eval", "--stream", str(d / "s.mbmc"),
                                      "--reference", str(tmp_path / "short.bvh")])
    with pytest.raises(MbmcError, match="frames"):
        args.func(args)


def test_eval_with_referenced_tables(tmp_path, capsys):
    from mbmc.encoder.encode import encode
    from mbmc.encoder.params import EncoderParams
    from mbmc.encoder.prepare import prepare
    from mbmc.encoder.table_file import table_file_bytes
    from mbmc.encoder.training import train_tables
    from mbmc.io.bvh import write_bvh
    motion = builtin_motion("walk", seconds=3)
    params = EncoderParams(mode="posture", reference_tables=True)
    prepared = prepare(motion)
    modes = [params.mode_of(n) for n in prepared.group_names]
    tables = train_tables([prepared], params, modes)
    result = encode(motion, params, tables=tables, prepared=prepared)
    (tmp_path / "s.mbmc").write_bytes(result.stream)
    (tmp_path / "t.mbmc").write_bytes(table_file_bytes(tables, prepared, params, modes))
    write_bvh(motion, tmp_path / "ref.bvh")
    base = ["--stream", str(tmp_path / "s.mbmc"), "--reference", str(tmp_path / "ref.bvh"), "--json"]
    args = _eval_parser().parse_args(["eval", *base])
    with pytest.raises(BitstreamError):
        args.func(args)
    report = json.loads(_run_eval([*base, "--tables", str(tmp_path / "t.mbmc")], capsys))
    assert report["vpsnr_db"] == pytest.approx(evaluate(result, motion)["vpsnr_db"], abs=1e-3)


def test_eval_compares_with_the_files_own_frames_at_120_hz(tmp_path, capsys):
    """A 120 Hz file coded at 30 Hz: the reference is every 4th frame of the
    file, unfiltered, so a still first second followed by motion is compared
    with exactly those frames; the prepared reference is reported only under
    its own label."""
    from mbmc.encoder.encode import encode
    from mbmc.encoder.params import EncoderParams
    from mbmc.io.bvh import read_bvh, write_bvh
    motion = builtin_motion("wave", seconds=2, frame_rate=120.0)
    write_bvh(motion, tmp_path / "ref.bvh")
    motion = read_bvh(tmp_path / "ref.bvh")      # the file's values, as eval reads them
    result = encode(motion, EncoderParams(mode="hybrid"))
    (tmp_path / "s.mbmc").write_bytes(result.stream)
    report = json.loads(_run_eval(["--stream", str(tmp_path / "s.mbmc"), "--reference", str(tmp_path / "ref.bvh"),
                                   "--json", "--prepared-reference"], capsys))
    decoded = dequantise(result.reconstruction, result.prepared.steps)
    rms, worst = joint_errors_cm(motion.skeleton, motion.values[::4], decoded)
    assert report["joint_rms_cm"] == pytest.approx(rms, rel=1e-9)
    assert report["joint_max_cm"] == pytest.approx(worst, rel=1e-9)
    assert "every 4th frame" in report["reference"]
    prepared = joint_errors_cm(motion.skeleton, result.prepared.motion.values, decoded)[0]
    assert report["prepared_reference"]["joint_rms_cm"] == pytest.approx(prepared, rel=1e-9)
    # The encoder decimates plainly when the rates divide (C.1), so here the prepared reference
    # is the file's every 4th frame too (its Euler branches may differ; positions do not)
    assert prepared == pytest.approx(rms, rel=1e-9)
