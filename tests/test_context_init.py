"""Trained initial states of the transform contexts (9.9.1, Table B.4) and their trainer.

The table is data: these tests check that every row is a state a context may hold and
names a context that exists, that a transform group's contexts start in it, and that the
trainer (tools/train_context_init.py) picks the states its objective says on bit
sequences whose best state is known by hand.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mbmc.decoder.transform import (COUNT_CLASSES, INITIAL_CLASSES, LEVEL_CLASSES, MAGNITUDE_CLASSES, TransformState,
                                    transform_models)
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
    for m, k, p, n in PREFIX_INIT:
        assert 0 <= m < MODELS and 0 <= k < UVLC_MAX_PREFIX
        assert PROB_MIN <= p <= PROB_ONE - PROB_MIN and 0 <= n <= COUNT_MAX
        assert (m, k) not in seen
        seen.add((m, k))
    for m, k, i, p, n in SUFFIX_INIT:
        assert 0 <= m < MODELS and 1 <= k < UVLC_MAX_PREFIX and 0 <= i < k   # suffix[k] has k bits
        assert PROB_MIN <= p <= PROB_ONE - PROB_MIN and 0 <= n <= COUNT_MAX
        assert (m, k, i) not in seen
        seen.add((m, k, i))


def test_a_transform_group_starts_in_the_table_and_elsewhere_fresh():
    models = transform_models(TransformState(3))
    assert len(models) == MODELS
    listed = {(m, k): (p, n) for m, k, p, n in PREFIX_INIT}
    for m, model in enumerate(models):
        for k, ctx in enumerate(model.prefix):
            assert (ctx.p, ctx.n) == listed.get((m, k), (16384, 0))
    m, k, i, p, n = SUFFIX_INIT[-1]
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
