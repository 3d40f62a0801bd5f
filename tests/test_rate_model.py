"""The encoder's rate model (encoder.rate_model): prices of levels under the group's contexts."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from mbmc.decoder.transform import TransformState
from mbmc.encoder.rate_model import TABLE_VALUES, History, RateModel, price_index, uvlc_costs
from mbmc.encoder.rdoq import rd_levels
from mbmc.encoder.stream_writer import CodedSegment
from mbmc.decoder.segments import KIND_TRANSFORM
from mbmc.entropy.binarization import UvlcModel
from mbmc.entropy.binarization_encoder import encode_uvlc
from mbmc.entropy.range_encoder import RangeEncoder


def test_fresh_contexts_price_the_exp_golomb_length():
    # 9.7 by hand: with every context at p = 1/2, a value v with a prefix of k = floor(log2(v + 1))
    # one bits costs k + 1 prefix bits and k suffix bits: 0 -> 1, 1..2 -> 3, 3..6 -> 5, 255 -> 17
    costs = uvlc_costs(UvlcModel())
    assert costs[0] == 1.0 and costs[1] == costs[2] == 3.0
    assert all(costs[v] == 5.0 for v in range(3, 7)) and costs[7] == 7.0
    assert costs[TABLE_VALUES - 1] == 2 * 8 + 1


class _Spy(RangeEncoder):
    """A range encoder that adds up -log2 p of every context-coded bit it codes, and apart
    those coded with the contexts ``prefix``."""

    def __init__(self, prefix):
        super().__init__()
        self.bits, self.prefix_bits, self.prefix = 0.0, 0.0, prefix

    def encode_bit(self, ctx, bit):
        p0 = ctx.p / 32768.0
        cost = -math.log2(p0 if bit == 0 else 1.0 - p0)
        self.bits += cost
        if any(ctx is c for c in self.prefix):
            self.prefix_bits += cost
        super().encode_bit(ctx, bit)


@given(st.lists(st.integers(0, 3000), min_size=1, max_size=40), st.integers(0, 3000))
@settings(max_examples=60, deadline=None)
def test_prices_are_the_bits_the_encoder_codes(history, value):
    # after any history of coded values, the price of a value is what coding it costs: the
    # sum over the bins encode_uvlc codes of -log2 of their probability at that moment
    model = UvlcModel()
    enc = RangeEncoder()
    for v in history:
        encode_uvlc(enc, model, v)
    price = float(uvlc_costs(model)[price_index(value)])
    spy = _Spy(model.prefix)
    encode_uvlc(spy, model, value)
    if value < TABLE_VALUES:
        assert math.isclose(price, spy.bits, rel_tol=1e-9)
    else:   # past the table: the prefix exactly, each of its k suffix bits 1 bit
        k = (value + 1).bit_length() - 1
        assert math.isclose(price, spy.prefix_bits + k, rel_tol=1e-9)


def test_mirror_follows_the_writers_state():
    # a committed segment updates previous levels and moved flags as 9.9.3 says
    rate = RateModel(3)
    rate.commit(CodedSegment(KIND_TRANSFORM, 8, levels=((2, -1), (), (1,))))
    assert rate.state.prev_levels == [[2, -1], [], [1]]
    assert rate.state.moved == [True, False, True]
    fresh = TransformState(3)
    assert rate.state.count[5].prefix[0].p != fresh.count[5].prefix[0].p   # count[5] coded 3 counts


def _priced_cost(x, levels, mu, rates):
    """D + mu R of levels for coefficients x (steps), R as the prices give it."""
    d = float(np.sum((np.abs(x) - np.abs(levels)) ** 2))
    rows = []
    for j in range(x.shape[1]):
        nz = np.flatnonzero(levels[:, j])
        rows.append(levels[:int(nz[-1]) + 1 if nz.size else 0, j])
    return d + mu * rates.bits(rows)


@given(st.lists(st.floats(-6, 6, allow_nan=False), min_size=16, max_size=16), st.sampled_from([0.05, 0.12, 0.4]),
       st.lists(st.integers(-2, 2), min_size=2, max_size=2))
@settings(max_examples=80, deadline=None)
def test_priced_rdoq_is_no_worse_than_the_formula_under_its_prices(values, mu, history):
    # the formula's levels are one of the choices the priced search weighs (each level round(|x|),
    # one less, or 0; the count ends at a non-zero level), so under the prices they cannot cost less
    x = np.array(values).reshape(8, 2)
    rate = RateModel(2)
    rate.commit(CodedSegment(KIND_TRANSFORM, 8, levels=tuple((h,) if h else () for h in history)))
    rates = rate.block_rates(8)
    priced = rd_levels(x, mu, rates)
    assert np.all(np.sign(priced) * np.sign(x) >= 0)
    for other in (rd_levels(x, mu), np.zeros_like(priced), rd_levels(x, 0.0)):
        assert _priced_cost(x, priced, mu, rates) <= _priced_cost(x, other, mu, rates) + 1e-9


@given(st.lists(st.lists(st.lists(st.integers(-3, 3), max_size=6), min_size=3, max_size=3), max_size=4))
@settings(max_examples=60, deadline=None)
def test_history_classes_are_the_decoders(segments):
    # the encoder's vectorised contexts are those of 9.9.1 (the decoder's CountContext and
    # MagnitudeClass) after any segments; rows end at a non-zero level, as coded
    from mbmc.decoder.transform import CountContext, MagnitudeClass
    rows_list = [tuple(tuple(r[:max((i + 1 for i, v in enumerate(r) if v), default=0)]) for r in seg)
                 for seg in segments]
    rate = RateModel(3)
    for rows in rows_list:
        rate.commit(CodedSegment(KIND_TRANSFORM, 8, levels=rows))
    state = rate.state
    h = History.of(state)
    assert h.count_contexts().tolist() == [CountContext(p, m) for p, m in zip(state.prev_levels, state.moved)]
    assert h.magnitude_classes(8).tolist() == [[MagnitudeClass(p, k) for p in state.prev_levels] for k in range(8)]
