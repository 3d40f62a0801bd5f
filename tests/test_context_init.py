"""Trained initial states of the transform contexts (9.9.1, Table B.4) and their trainer.

The table is data: these tests check that every row is a state a context may hold and
names a context that exists, that a transform group's contexts start in it, and that the
trainer (tools/train_context_init.py) picks the states its objective says on bit
sequences whose best state is known by hand.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import pytest

from mbmc.decoder.transform import (COUNT_CLASSES, INIT_CLASSES, INITIAL_CLASSES, LEVEL_CLASSES, MAGNITUDE_CLASSES,
                                    InitClass, TransformState, transform_models)
from mbmc.decoder.transform_context_init import PREFIX_INIT, SUFFIX_INIT
from mbmc.entropy.binarization import UVLC_MAX_PREFIX
from mbmc.entropy.context import COUNT_MAX, PROB_MIN, PROB_ONE
from conftest import tool_module

MODELS = COUNT_CLASSES + 2 * LEVEL_CLASSES * MAGNITUDE_CLASSES + INITIAL_CLASSES   # count, level, initial, last


def _tool():
    return tool_module("train_context_init")


def test_every_row_is_a_legal_state_of_an_existing_context():
    assert MODELS == 89 and len(PREFIX_INIT) > 0 and len(SUFFIX_INIT) > 0   # 7 + 40 + 2 + 40 (9.9.1)
    seen = set()
    for c, m, k, p, n in PREFIX_INIT:
        assert 0 <= c < INIT_CLASSES and 0 <= m < MODELS and 0 <= k < UVLC_MAX_PREFIX
        assert PROB_MIN <= p <= PROB_ONE - PROB_MIN and 0 <= n <= COUNT_MAX
        assert (c, m, k) not in seen
        seen.add((c, m, k))
    for c, m, k, i, p, n in SUFFIX_INIT:
        assert 0 <= c < INIT_CLASSES and 0 <= m < MODELS and 1 <= k < UVLC_MAX_PREFIX and 0 <= i < k
        assert PROB_MIN <= p <= PROB_ONE - PROB_MIN and 0 <= n <= COUNT_MAX
        assert (c, m, k, i) not in seen
        seen.add((c, m, k, i))
    assert {row[0] for row in PREFIX_INIT} == set(range(INIT_CLASSES))   # every class is trained


@pytest.mark.parametrize("qp, init_class", [(0, 0), (23, 0), (24, 1), (47, 1), (48, 2), (71, 2), (72, 3),
                                             (127, 3)])
def test_init_class_is_base_qp_over_24_at_most_3(qp, init_class):
    # 9.9.1, by hand: 23 // 24 = 0, 24 // 24 = 1, 71 // 24 = 2, 72 // 24 = 3, 127 // 24 = 5 -> 3
    assert InitClass(qp) == init_class


@pytest.mark.parametrize("qp", [10, 30, 50, 90])
def test_a_transform_group_starts_in_its_class_rows_and_elsewhere_fresh(qp):
    models = transform_models(TransformState(3, qp))
    assert len(models) == MODELS
    c = qp // 24
    listed = {(m, k): (p, n) for cc, m, k, p, n in PREFIX_INIT if cc == c}
    for m, model in enumerate(models):
        for k, ctx in enumerate(model.prefix):
            assert (ctx.p, ctx.n) == listed.get((m, k), (16384, 0))
    rows = [row for row in SUFFIX_INIT if row[0] == c]
    for _, m, k, i, p, n in (rows[0], rows[-1]):
        assert (models[m].suffix[k][i].p, models[m].suffix[k][i].n) == (p, n)
    assert (models[0].suffix[23][22].p, models[0].suffix[23][22].n) == (16384, 0)


def test_the_trainer_simulates_the_adaptation_of_9_2():
    # hand-derived: from (16384, 0) a 0 bit costs 1 bit and moves p to 16384 + 16384 // 2 =
    # 24576; a second 0 then costs -log2(24576 / 32768) = 0.415 bits
    tool = _tool()
    bits = np.zeros((1, 2), np.uint8)
    cost = tool.simulate(bits, np.ones((1, 2), bool), np.array([16384]), np.array([0]))
    assert abs(cost[0] - (1 + np.log2(4 / 3))) < 1e-12


def test_the_trainer_trusts_a_constant_bit_and_not_a_coin():
    tool = _tool()
    always = [bytes(40)] * 50                             # a context that always codes 0
    p, n, gain = tool.train_context(always)
    assert p == 32768 - 32 and gain > 0                   # the largest p a context may hold
    rng = np.random.default_rng(7)
    coin = [bytes(rng.integers(0, 2, 40, dtype=np.uint8)) for _ in range(200)]
    p, n, gain = tool.train_context(coin)                 # a fair coin: p near one half, kept steady
    assert abs(p - 16384) < 2500 and n >= 16 and gain > 0


def _decoded_or_error(stream: bytes):
    from mbmc.decoder.decoder import decode_stream
    from mbmc.errors import BitstreamError
    try:
        return [list(frame) for frame in decode_stream(stream).frames]
    except BitstreamError as exc:
        return exc.error_class


@pytest.mark.parametrize("wrong", [
    lambda qp: min((qp + 1) // 24, 3),     # every boundary one qp lower
    lambda qp: min((qp - 1) // 24, 3),     # ... one qp higher
    lambda qp: min(qp // 24, 4),           # no clip at class 3: qp 96 has no states (fresh contexts)
    lambda qp: min(qp // 25, 3),           # 25 qps a class
])
def test_the_init_class_case_catches_a_decoder_with_other_classes(monkeypatch, wrong):
    """st_transform_init_classes (conformance) decodes differently, or not at all, with the
    classes of a decoder that draws a boundary elsewhere: its groups sit on both sides of
    each boundary (23/24, 47/48, 71/72) and past the last class (96)."""
    import mbmc.decoder.transform as transform
    from mbmc.conformance.invalid import transform_init_classes
    stream = transform_init_classes()
    right = _decoded_or_error(stream)
    assert isinstance(right, list) and len(right) == 4
    monkeypatch.setattr(transform, "InitClass", wrong)
    assert _decoded_or_error(stream) != right


def test_a_class_starts_from_the_pooled_state_and_keeps_its_own_only_where_it_pays():
    tool = _tool()
    rng = np.random.default_rng(1)
    zeros = [bytes(40)] * 60
    coin = [bytes(rng.integers(0, 2, 40, dtype=np.uint8)) for _ in range(60)]
    records = {(0, 5, "p", 0): zeros, (3, 5, "p", 0): zeros, (1, 5, "p", 0): coin}
    table, saved = tool.train_table(records, 100.0, 1)
    pooled = tool.train_context(zeros + coin + zeros)[:2]      # the epochs in key order: class 0, 1, 3
    own = tool.train_context(coin, pooled)
    assert own[2] >= 100                                       # a coin is far from the pooled odds
    assert table[(1, 5, "p", 0)] == own[:2]
    assert table[(2, 5, "p", 0)] == pooled                     # no epochs: the pooled state
    for c in (0, 3):                                           # all zeros: own state short of the gain
        assert tool.train_context(zeros, pooled)[2] < 100 and table[(c, 5, "p", 0)] == pooled
    assert saved > 0
