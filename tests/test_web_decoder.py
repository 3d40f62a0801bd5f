"""The TypeScript decoder in web/ against the conformance package and the
reference decoder's arithmetic.

Needs node and a built web/ (``cd web && npm ci && npm run build``, which
.ci/run does); the tests skip with that message otherwise. The table check
needs neither.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from mbmc.conformance.checker import run_suite
from mbmc.decoder.conventions import Round2, RoundDiv, WrapDiff
from mbmc.decoder.gesture import warp_sample
from mbmc.decoder.hybrid import inverse_dct
from mbmc.decoder.posture import end_slope, hermite_segment, key_slope
from mbmc.decoder.transform import (MAX_LTP_DISTANCE, MAX_SCALED_COEFF, CountClass, CountContext, LevelClass, QStep, TransformSize, dof_qp,
                                    segment_prediction, transform_segment)
from mbmc.decoder.window import mix, window_weight

REPO = Path(__file__).resolve().parents[1]
WEB = REPO / "web"
CLI = WEB / "dist" / "mbmc-decode.js"
NODE = shutil.which("node")
TEMPLATE = f"{NODE} {CLI} {{input}} {{output}} {{tables}} {{start}}"

needs_web = pytest.mark.skipif(
    NODE is None or not CLI.is_file(),
    reason="node or the built web decoder is absent (cd web && npm ci && npm run build)")

SAMPLE = 2 ** 23


def _failures(results) -> list[str]:
    return [f"{r.case_id}: {r.detail}" for r in results if r.status != "pass"]


def test_constant_tables_match_the_normative_module():
    result = subprocess.run([sys.executable, str(REPO / "tools" / "gen_web_tables.py"), "--check"],
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stderr


@needs_web
def test_whole_conformance_package():
    results = run_suite(REPO / "bitstreams", TEMPLATE, output_format="raw", jobs=2)
    assert len(results) == len(list((REPO / "bitstreams").glob("*/case.json")))
    assert not _failures(results), "\n".join(_failures(results))
    invalid = [r for r in results if r.kind == "invalid"]
    # Every invalid case is rejected with the class tag, not merely a non-zero exit.
    assert invalid and all("untagged" not in r.detail for r in invalid)


@needs_web
def test_output_does_not_depend_on_chunking():
    # E.1: the frames and the first error are the same however the input is split.
    cases = ["enc_posture_walk", "enc_gesture_walk", "enc_hybrid_dance", "enc_mixed_counting",
             "enc_tables_referenced", "enc_live_hybrid", "st_many_units_interleaved", "st_unknown_units",
             "st_tables_replaced", "enc_transform_walk", "enc_transform_layout_ref", "enc_transform_live",
             "inv_crc_payload", "inv_truncated_in_unit", "inv_unit_size_over_level_limit",
             "inv_limit_MaxUnitSize_l1_past", "inv_unit_after_end", "inv_first_unit_not_header"]
    for chunk in (1, 4093):
        results = run_suite(REPO / "bitstreams", f"{NODE} {CLI} --chunk {chunk} {{input}} {{output}} {{tables}}",
                            only=cases, jobs=2)
        assert len(results) == len(cases)
        assert not _failures(results), "\n".join(_failures(results))


@needs_web
def test_fresh_random_vectors(tmp_path):
    # Streams the package does not hold: the vector generator's random streams at every profile.
    for profile in (0, 1, 2):
        subprocess.run([sys.executable, "-m", "mbmc.cli.main", "vectors", "--profile", str(profile), "--level", "2",
                        "--seed", "1600", "--count", "2", "-o", str(tmp_path / f"p{profile}")],
                       check=True, capture_output=True)
        results = run_suite(tmp_path / f"p{profile}", TEMPLATE)
        assert len(results) == 2 and not _failures(results), "\n".join(_failures(results))


@needs_web
def test_cli_errors_are_one_line(tmp_path):
    missing = subprocess.run([NODE, str(CLI), str(tmp_path / "none.mbmc"), str(tmp_path / "o.raw")],
                             capture_output=True, text=True)
    assert missing.returncode == 1
    assert missing.stderr.startswith("mbmc: error: ") and missing.stderr.count("\n") == 1
    usage = subprocess.run([NODE, str(CLI)], capture_output=True, text=True)
    assert usage.returncode == 2 and "usage:" in usage.stderr
    bad = tmp_path / "bad.mbmc"
    bad.write_bytes(b"MBMC\x01\x02ab\x00\x00\x00\x00")
    crc = subprocess.run([NODE, str(CLI), str(bad), str(tmp_path / "o.raw")], capture_output=True, text=True)
    assert crc.returncode == 1 and "[crc]" in crc.stderr and crc.stderr.count("\n") == 1
    assert not (tmp_path / "o.raw").exists()


def _oracle(cases: list) -> list:
    result = subprocess.run([NODE, str(WEB / "scripts" / "arith-oracle.mjs")], input=json.dumps(cases),
                            capture_output=True, text=True, check=True)
    return json.loads(result.stdout)


samples = st.integers(-SAMPLE, SAMPLE - 1)
lags = st.integers(1, 1024)
extreme_samples = st.sampled_from([-SAMPLE, SAMPLE - 1, 0, 1, -1])
slopes = st.integers(-(2 ** 32) + 1, 2 ** 32 - 1)


@needs_web
@settings(max_examples=15, deadline=None)
@given(st.lists(st.tuples(st.one_of(samples, extreme_samples), st.one_of(samples, extreme_samples),
                          st.one_of(samples, extreme_samples), st.one_of(lags, st.just(1024)),
                          st.one_of(lags, st.just(1024))), min_size=1, max_size=60))
@example([(-SAMPLE, SAMPLE - 1, -SAMPLE, 1024, 1024), (SAMPLE - 1, -SAMPLE, SAMPLE - 1, 1024, 1024),
          (-SAMPLE, SAMPLE - 1, -SAMPLE, 1, 1024), (SAMPLE - 1, -SAMPLE, SAMPLE - 1, 1024, 1)])
def test_slopes_match_the_reference_at_every_width(keys):
    # 8.4.2 / 8.4.3: |num| approaches 2^53 at the extremes, where plain doubles stop being exact.
    cases = [["key_slope", list(k)] for k in keys] + [["end_slope", [k[0], k[1], k[3]]] for k in keys]
    want = [key_slope(*k) for k in keys] + [end_slope(k[0], k[1], k[3]) for k in keys]
    assert _oracle(cases) == want


@needs_web
@settings(max_examples=15, deadline=None)
@given(st.lists(st.tuples(samples, samples, slopes, slopes, st.integers(1, 64)), min_size=1, max_size=30))
@example([(-SAMPLE, SAMPLE - 1, 2 ** 32 - 1, -(2 ** 32) + 1, 64), (0, 0, 2 ** 32 - 1, 2 ** 32 - 1, 3),
          (SAMPLE - 1, -SAMPLE, -(2 ** 32) + 1, 2 ** 32 - 1, 1), (5, 9, 300, -200, 17),
          # Sample 397 of this segment: the sum's terms near 2^60 cancel to an unclipped value
          # that double arithmetic rounds to 145770; the exact value is 145769.
          (0, 435189, -1972791695, -3110728795, 1023)])
def test_hermite_matches_the_reference_up_to_2_61(segments):
    # 8.4.4: the Hermite sum exceeds 2^53 for large slopes; the TS decoder switches to BigInt there.
    cases = [["hermite_segment", list(s)] for s in segments]
    want = [[row[0] for row in hermite_segment([v0], [v1], [s0], [s1], lag)] for v0, v1, s0, s1, lag in segments]
    assert _oracle(cases) == want


arith_cases = st.tuples(
    st.integers(1, 64), st.integers(0, 64), st.integers(-(2 ** 24) + 1, 2 ** 24 - 1),
    st.lists(samples, min_size=2, max_size=64), st.integers(1, 1024),
    st.lists(st.integers(-(2 ** 30), 2 ** 30), min_size=1, max_size=8), st.integers(1, 65),
    st.integers(-(2 ** 40), 2 ** 40), st.integers(0, 2 ** 20))


@needs_web
@settings(max_examples=15, deadline=None)
@given(st.lists(arith_cases, min_size=1, max_size=30))
def test_windows_warp_and_transform_match_the_reference(batch):
    cases, want = [], []
    for length, k, diff, column, lag, coeffs, size, x, turn in batch:
        k = min(k, length)
        kk = min(k, lag)
        size = max(size, len(coeffs))
        cases += [["window_weight", [k, length]], ["mix", [diff, 0, window_weight(k, length)]],
                  ["warp_sample", [column, kk, lag]], ["inverse_dct", [coeffs, size]],
                  ["Round2", [x, 15]], ["RoundDiv", [x, max(1, turn)]], ["WrapDiff", [x % (2 ** 25), turn]]]
        want += [window_weight(k, length), mix(diff, 0, window_weight(k, length)), warp_sample(column, kk, lag),
                 inverse_dct(coeffs, size), Round2(x, 15), RoundDiv(x, max(1, turn)), WrapDiff(x % (2 ** 25), turn)]
    assert _oracle(cases) == want


def _transform_block(draw):
    lag = draw(st.integers(1, 32))
    k = draw(st.integers(1, 3))
    size = TransformSize(lag)
    coeff = st.one_of(st.integers(-MAX_SCALED_COEFF, MAX_SCALED_COEFF),
                      st.sampled_from([-MAX_SCALED_COEFF, MAX_SCALED_COEFF, 0, -1]))
    prev = draw(st.lists(st.one_of(samples, extreme_samples), min_size=k, max_size=k))
    coeffs = [draw(st.lists(coeff, min_size=0, max_size=size)) for _ in range(k)]
    # the group's samples since its random access point, the last of them prev (8.8.4), and a
    # distance T: 0, or lag .. the frames before the last one
    earlier = draw(st.lists(st.lists(st.one_of(samples, extreme_samples), min_size=k, max_size=k), max_size=40))
    history = [*earlier, prev]
    distance = draw(st.sampled_from([0, *range(lag, len(history))]))
    return prev, coeffs, lag, history, distance


@needs_web
@settings(max_examples=10, deadline=None)
@given(st.lists(st.integers(1, 300), min_size=1, max_size=12))
def test_history_keeps_the_last_ltp_samples(chunks):
    # 8.8.4: the TypeScript ring of MaxLtpDistance + 1 samples against a plain list, across its
    # wrap (it moves its contents when full, every MaxLtpDistance + 1 frames or so)
    pushes, frames = [], []
    for n in chunks:
        pushes.append(list(range(len(frames), len(frames) + n)))
        frames += pushes[-1]
    backs = list(range(min(len(frames), MAX_LTP_DISTANCE + 1)))
    assert _oracle([["history", [pushes, backs]]]) == [[frames[-1 - b] for b in backs]]


@needs_web
@settings(max_examples=15, deadline=None)
@given(st.lists(st.composite(lambda draw: _transform_block(draw))(), min_size=1, max_size=20))
@example([([0], [[-MAX_SCALED_COEFF] * 32], 32, [[0]], 0),
           ([0], [[MAX_SCALED_COEFF, -MAX_SCALED_COEFF] * 16], 32, [[0]], 0),
           ([-SAMPLE], [[-MAX_SCALED_COEFF] * 4], 3, [[-SAMPLE]], 0),
           ([SAMPLE - 1], [[-1, -1, -1, -1, -1, -1, -1, -1]], 5, [[SAMPLE - 1]], 0),
           # sums just below a negative half: Round2 by 17 shall floor the exact integer
           ([0, 7], [[-(2 ** 16) - 1], [-(3 * 2 ** 16) + 1, 2 ** 33 - 3]], 4, [[0, 7]], 0),
           # a prediction that swings the whole sample range, clipped at both ends (8.8.3, 8.8.4)
           ([SAMPLE - 1], [[MAX_SCALED_COEFF]], 2, [[-SAMPLE], [SAMPLE - 1], [-SAMPLE], [SAMPLE - 1]], 2),
           ([-SAMPLE], [[-MAX_SCALED_COEFF]], 1, [[SAMPLE - 1], [-SAMPLE], [-SAMPLE]], 2)])
def test_transform_matches_the_reference_up_to_2_52(blocks):
    # 8.8.3: the inverse DCT sum of up to 32 terms of 2^33 x 2^14 approaches 2^52; 8.8.1, 8.8.2, 9.9.1
    cases = [["transform_segment", list(block)] for block in blocks]
    want = [transform_segment(prev, coeffs, lag, segment_prediction(history, None, (distance,) if distance else (),
                                                                   lag, len(prev)))
            for prev, coeffs, lag, history, distance in blocks]
    cases += [["TransformSize", [r]] for r in range(1, 33)] + [["QStep", [qp]] for qp in range(128)]
    want += [TransformSize(r) for r in range(1, 33)] + [QStep(qp) for qp in range(128)]
    cases += [["dof_qp", [b, o]] for b in (0, 5, 64, 127) for o in (-64, -6, 0, 64)]
    want += [dof_qp(b, o) for b in (0, 5, 64, 127) for o in (-64, -6, 0, 64)]
    cases += [["CountClass", [c]] for c in range(33)] + [["LevelClass", [k]] for k in range(32)]
    want += [CountClass(c) for c in range(33)] + [LevelClass(k) for k in range(32)]
    contexts = [(prev, moved) for prev in (None, [], [1], [0, 1], [2, -1, 1, 1]) for moved in (False, True)]
    cases += [["CountContext", [prev, moved]] for prev, moved in contexts]
    want += [CountContext(prev, moved) for prev, moved in contexts]
    assert _oracle(cases) == want


@needs_web
def test_join_at_every_random_access_point(tmp_path):
    # 8.1.5 / 8.2.1: started at a random access point (header and tables, then the units
    # from the point on), the decoder outputs the frames after it as a decode from the start.
    import numpy as np
    from mbmc.decoder.decoder import StreamDecoder, load_table_library
    from mbmc.seek import access_points
    from mbmc.syntax.structures import UNIT_SEGMENT_DATA
    from mbmc.syntax.units import split_units
    joined = 0
    for case in ("enc_transform_walk", "enc_transform_dance_fine", "enc_transform_layout_ref"):
        folder = REPO / "bitstreams" / case
        data = (folder / "stream.mbmc").read_bytes()
        tables = [str(folder / t) for t in json.loads((folder / "case.json").read_text())["tables"]]
        head_end = next(u.offset for u in split_units(data) if u.unit_type == UNIT_SEGMENT_DATA)
        for point in access_points(data)[1:]:
            stream = tmp_path / f"{case}_{point.frame}.mbmc"
            stream.write_bytes(data[:head_end] + data[point.offset:])
            ref = StreamDecoder(library=load_table_library(tables), join=True)
            want = ref.feed(stream.read_bytes()) + ref.finish()
            out = tmp_path / "out.raw"
            subprocess.run([NODE, str(CLI), "--join", str(stream), str(out), *tables], check=True, capture_output=True)
            got = np.frombuffer(out.read_bytes(), dtype="<i4").reshape(len(want), -1)
            assert len(want) > 0 and (got == np.array(want)).all(), f"{case} from frame {point.frame}"
            joined += 1
            # without --join the same stream is rejected: its first unit is not at frame 0
            plain = subprocess.run([NODE, str(CLI), str(stream), str(out), *tables], capture_output=True, text=True)
            assert plain.returncode == 1 and "[syntax]" in plain.stderr
    assert joined >= 3
