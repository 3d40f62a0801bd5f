"""The conformance package catches deliberately broken decoders (issue 7).

Each mutant in ``tests/broken_decoders/`` patches one normative function of
the reference decoder and then runs ``mbmc decode``. ``mbmc conform`` runs
it, as it would any third-party decoder, over cases of the committed
package that catch it (the full package catches every one as well; a run
over all 130 cases per mutant would take several minutes). The reference
decoder passes the same cases.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from mbmc.conformance.checker import run_suite

REPO = Path(__file__).resolve().parents[1]
SUITE = REPO / "bitstreams"
MUTANTS_DIR = Path(__file__).resolve().parent / "broken_decoders"

# mutant -> cases of the package that must fail it
CATCHERS = {
    "hermite_rounding": ["st_clip_posture", "enc_profile0_wave"],
    "rcos_entry": ["st_lag_sweep_gesture", "st_random_p2_l1"],
    "dct_basis_entry": ["enc_hybrid_dance", "enc_live_hybrid"],
    "crc_ignored": ["inv_crc_payload", "inv_crc_field"],
    "stale_adaptation": ["enc_no_skeleton"],
    "slope_weighting": ["st_lag_sweep_posture", "st_clip_posture"],
    "warp_rounding": ["st_gesture_smallest", "st_clip_gesture"],
    "blend_off_by_one": ["st_gesture_blend_max", "st_gesture_smallest"],
    "svlc_sign_coeff1": ["enc_hybrid_dance"],
    "unknown_units_rejected": ["st_unknown_units"],
    "end_slope_floor": ["st_posture_table_max_l1", "st_lag_max_l3"],
    "uvlc_suffix_context": ["enc_no_skeleton"],
    "fallback_mix_swapped": ["st_gesture_all_fallback", "st_gesture_blend_0"],
    "hybrid_no_clip": ["st_hybrid_coeff_extremes", "st_hybrid_every_size"],
    "overread_unlimited": ["inv_range_payload_truncated"],
    "hybrid_lag_off_by_one": ["enc_no_skeleton"],
}

pytestmark = pytest.mark.skipif(not SUITE.is_dir(), reason="bitstreams/ not generated")


def _command(program: str) -> str:
    return f"{sys.executable} {program} {{input}} -o {{output}} {{tables}} --quiet"


def test_every_mutant_has_catchers():
    mutants = {p.stem for p in MUTANTS_DIR.glob("*.py") if not p.stem.startswith("_")}
    assert mutants == set(CATCHERS)
    assert len(mutants) >= 10


@pytest.mark.parametrize("mutant", sorted(CATCHERS))
def test_package_fails_the_broken_decoder(mutant):
    results = run_suite(SUITE, _command(str(MUTANTS_DIR / f"{mutant}.py")), only=CATCHERS[mutant], jobs=2)
    assert len(results) == len(CATCHERS[mutant])
    failed = [r for r in results if r.status == "fail"]
    assert failed, f"{mutant} passed {CATCHERS[mutant]}"


def test_reference_decoder_passes_the_same_cases():
    cases = sorted({c for cs in CATCHERS.values() for c in cs})
    reference = f"{sys.executable} -m mbmc.cli.main decode {{input}} -o {{output}} {{tables}} --quiet"
    results = run_suite(SUITE, reference, only=cases, jobs=2)
    assert all(r.status == "pass" for r in results), [(r.case_id, r.detail) for r in results if r.status != "pass"]
