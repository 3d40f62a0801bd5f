"""Arithmetic coding (clause 9, encoder C.2): round trips, limits and known answers."""

from __future__ import annotations

import random

import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from mbmc.entropy import (
    PROB_MIN,
    PROB_ONE,
    TREE_MAX_BITS,
    UVLC_MAX_PREFIX,
    UVLC_MAX_VALUE,
    Context,
    RangeDecoder,
    SvlcModel,
    UvlcModel,
    adapt,
    decode_nonzero_svlc,
    decode_svlc,
    decode_tree,
    decode_uvlc,
    new_contexts,
    new_tree_contexts,
)
from mbmc.entropy.binarization_encoder import encode_nonzero_svlc, encode_svlc, encode_tree, encode_uvlc
from mbmc.entropy.range_encoder import RangeEncoder
from mbmc.errors import BitstreamError, ParameterError

SETTINGS = settings(max_examples=100, deadline=None)
NUM_CTX = 8
BYPASS = NUM_CTX  # context id meaning "bypass bit" in an op list


# --- helpers -------------------------------------------------------------------------------------

def encode_ops(ops: list[tuple[int, int]]) -> tuple[bytes, RangeEncoder]:
    """Encodes (context id or BYPASS, bit) pairs with fresh contexts."""
    enc = RangeEncoder()
    ctxs = new_contexts(NUM_CTX)
    for cid, bit in ops:
        if cid == BYPASS:
            enc.encode_bypass(bit)
        else:
            enc.encode_bit(ctxs[cid], bit)
    return enc.finish(), enc


def decode_ops(payload: bytes, ops: list[tuple[int, int]]) -> tuple[list[int], RangeDecoder]:
    dec = RangeDecoder(payload)
    ctxs = new_contexts(NUM_CTX)
    bits = [dec.decode_bypass() if cid == BYPASS else dec.decode_bit(ctxs[cid]) for cid, _ in ops]
    return bits, dec


def assert_round_trip(ops: list[tuple[int, int]]) -> RangeDecoder:
    payload, enc = encode_ops(ops)
    bits, dec = decode_ops(payload, ops)
    assert bits == [bit for _, bit in ops]
    # The decoder reads exactly the unstripped payload (first byte dropped) ...
    assert dec.position == len(enc.output) - 1
    # ... so stripping trailing zeros costs at most MAX_OVERREAD bytes of overread.
    assert dec.overread <= 4
    return dec


# Bit pools: fair, mostly zeros, mostly ones (so adaptation reaches both ends).
skewed_bits = st.sampled_from([[0, 1], [0] * 15 + [1], [1] * 15 + [0]]).flatmap(
    lambda pool: st.lists(st.tuples(st.integers(0, BYPASS), st.sampled_from(pool)), max_size=1500))


# --- 9.2 probability model -----------------------------------------------------------------------

def test_adaptation_first_steps():
    # d = 2: 16384 + (32768 - 16384) // 2 = 24576; d = 3: 24576 + 8192 // 3 = 27306
    ctx = Context()
    adapt(ctx, 0)
    assert (ctx.p, ctx.n) == (24576, 1)
    adapt(ctx, 0)
    assert (ctx.p, ctx.n) == (27306, 2)
    # d = 4: 27306 - 27306 // 4 = 20480 (27306 // 4 = 6826)
    adapt(ctx, 1)
    assert (ctx.p, ctx.n) == (20480, 3)


def test_adaptation_reachable_states_exhaustive():
    """Every reachable (p, n) keeps p in [63, 32705]: the PROB_MIN clip never binds."""
    seen = {(16384, 0)}
    frontier = [(16384, 0)]
    while frontier:
        nxt = []
        for p, n in frontier:
            for bit in (0, 1):
                d = n + 2
                raw = p + (PROB_ONE - p) // d if bit == 0 else p - p // d
                assert PROB_MIN <= raw <= PROB_ONE - PROB_MIN
                ctx = Context()
                ctx.p, ctx.n = p, n
                adapt(ctx, bit)
                assert ctx.p == raw and ctx.n == min(n + 1, 62)
                if (ctx.p, ctx.n) not in seen:
                    seen.add((ctx.p, ctx.n))
                    nxt.append((ctx.p, ctx.n))
        frontier = nxt
    probs = [p for p, _ in seen]
    assert (len(seen), min(probs), max(probs)) == (52532, 63, 32705)


@pytest.mark.parametrize("bit, extreme", [(0, 32705), (1, 63)])
def test_skewed_extremes(bit, extreme):
    ops = [(0, bit)] * 20000
    dec = assert_round_trip(ops)
    ctx = Context()
    for _ in range(20000):
        adapt(ctx, bit)
    assert (ctx.p, ctx.n) == (extreme, 62)
    # 20000 bits at the extreme probability cost about 20000 * 0.0028 bits.
    assert dec.bytes_consumed < 20


# --- 9.3 - 9.6 decoder and C.2 encoder round trips ------------------------------------------------

@SETTINGS
@given(skewed_bits)
@example([])
@example([(0, 0)])
@example([(0, 1)])
@example([(BYPASS, 1)] * 64)
@example([(3, 1), (BYPASS, 0)] * 300)
def test_round_trip_context_and_bypass_bits(ops):
    assert_round_trip(ops)


class CarryCountingEncoder(RangeEncoder):
    def __init__(self):
        super().__init__()
        self.carries = 0
        self.longest_pending = 0

    def _shift_low(self):
        if self.low >= 1 << 32:
            self.carries += 1
        self.longest_pending = max(self.longest_pending, self.cache_size)
        super()._shift_low()


def test_round_trip_seeded_corpus_exercises_carries():
    """Many random sequences of every skew: exact decode, bounded overread, carries taken."""
    rng = random.Random(20240611)
    carries = longest = 0
    for trial in range(300):
        q = rng.choice([0.0, 0.001, 0.02, 0.2, 0.5, 0.8, 0.98, 1.0])
        bypass_share = rng.choice([0.0, 0.1, 0.5, 1.0])
        ops = [(BYPASS if rng.random() < bypass_share else rng.randrange(NUM_CTX), int(rng.random() < q))
               for _ in range(rng.randrange(0, 600))]
        enc = CarryCountingEncoder()
        ctxs = new_contexts(NUM_CTX)
        for cid, bit in ops:
            enc.encode_bypass(bit) if cid == BYPASS else enc.encode_bit(ctxs[cid], bit)
        payload = enc.finish()
        bits, dec = decode_ops(payload, ops)
        assert bits == [bit for _, bit in ops], f"trial {trial}"
        assert dec.position == len(enc.output) - 1 and dec.overread <= 4
        carries += enc.carries
        longest = max(longest, enc.longest_pending)
    assert carries > 0 and longest >= 3  # carry over at least one pending 0xFF byte


@SETTINGS
@given(st.integers(0, TREE_MAX_BITS).flatmap(
    lambda nbits: st.tuples(st.just(nbits), st.lists(st.integers(0, (1 << nbits) - 1), max_size=120))))
@example((0, [0, 0, 0]))
@example((16, [0, 65535, 65535, 0, 12345]))
def test_round_trip_tree(case):
    nbits, values = case
    enc = RangeEncoder()
    ectx = new_tree_contexts(nbits)
    for v in values:
        encode_tree(enc, ectx, nbits, v)
    payload = enc.finish()
    dec = RangeDecoder(payload)
    dctx = new_tree_contexts(nbits)
    assert [decode_tree(dec, dctx, nbits) for _ in values] == values
    assert dec.overread <= 4
    assert [(c.p, c.n) for c in dctx] == [(c.p, c.n) for c in ectx]
    if nbits == 0:
        assert dec.position == 4 and payload == b""


def test_every_tree_width_round_trips():
    rng = random.Random(7)
    for nbits in range(TREE_MAX_BITS + 1):
        values = [rng.randrange(1 << nbits) for _ in range(50)] + [0, (1 << nbits) - 1]
        enc = RangeEncoder()
        ectx = new_tree_contexts(nbits)
        for v in values:
            encode_tree(enc, ectx, nbits, v)
        dec = RangeDecoder(enc.finish())
        dctx = new_tree_contexts(nbits)
        assert [decode_tree(dec, dctx, nbits) for _ in values] == values, nbits


@SETTINGS
@given(st.lists(st.one_of(st.integers(0, 40), st.integers(0, UVLC_MAX_VALUE)), max_size=80))
@example([0, UVLC_MAX_VALUE, 1, 2, (1 << 23) - 1, 1 << 23, UVLC_MAX_VALUE - 1])
def test_round_trip_uvlc(values):
    enc = RangeEncoder()
    emodel = UvlcModel()
    for v in values:
        encode_uvlc(enc, emodel, v)
    dec = RangeDecoder(enc.finish())
    dmodel = UvlcModel()
    assert [decode_uvlc(dec, dmodel) for _ in values] == values
    assert dec.overread <= 4


@SETTINGS
@given(st.lists(st.one_of(st.integers(-40, 40), st.integers(-UVLC_MAX_VALUE, UVLC_MAX_VALUE)), max_size=80))
@example([0, -1, 1, -UVLC_MAX_VALUE, UVLC_MAX_VALUE, 0, 0])
def test_round_trip_svlc(values):
    enc = RangeEncoder()
    emodel = SvlcModel()
    for v in values:
        encode_svlc(enc, emodel, v)
    dec = RangeDecoder(enc.finish())
    dmodel = SvlcModel()
    assert [decode_svlc(dec, dmodel) for _ in values] == values
    assert dec.overread <= 4


@SETTINGS
@given(st.lists(st.one_of(
    st.tuples(st.just("tree"), st.integers(0, 255)),
    st.tuples(st.just("uvlc"), st.integers(0, 5000)),
    st.tuples(st.just("svlc"), st.integers(-5000, 5000)),
    st.tuples(st.just("bypass"), st.integers(0, 1))), max_size=150))
def test_round_trip_mixed_elements(elements):
    enc = RangeEncoder()
    etree, euvlc, esvlc = new_tree_contexts(8), UvlcModel(), SvlcModel()
    for kind, v in elements:
        {"tree": lambda: encode_tree(enc, etree, 8, v), "uvlc": lambda: encode_uvlc(enc, euvlc, v),
         "svlc": lambda: encode_svlc(enc, esvlc, v), "bypass": lambda: enc.encode_bypass(v)}[kind]()
    dec = RangeDecoder(enc.finish())
    dtree, duvlc, dsvlc = new_tree_contexts(8), UvlcModel(), SvlcModel()
    readers = {"tree": lambda: decode_tree(dec, dtree, 8), "uvlc": lambda: decode_uvlc(dec, duvlc),
               "svlc": lambda: decode_svlc(dec, dsvlc), "bypass": dec.decode_bypass}
    assert [(kind, readers[kind]()) for kind, _ in elements] == elements
    assert dec.overread <= 4


# --- bad input ---------------------------------------------------------------------------------

@SETTINGS
@given(st.binary(max_size=48), st.lists(st.sampled_from(["bit", "bypass", "tree", "uvlc", "svlc"]),
                                        min_size=1, max_size=200))
@example(b"\xff\xff\xff\xff", ["bit"])
@example(b"\xff\xff\xff\xfe", ["bypass"])
@example(b"\xff" * 48, ["uvlc"])
def test_random_bytes_decode_or_raise_bitstream_error(payload, ops):
    try:
        dec = RangeDecoder(payload, unit_name="fuzz")
        ctx, tree, uvlc, svlc = Context(), new_tree_contexts(8), UvlcModel(), SvlcModel()
        for op in ops:
            if op == "bit":
                assert dec.decode_bit(ctx) in (0, 1)
            elif op == "bypass":
                assert dec.decode_bypass() in (0, 1)
            elif op == "tree":
                assert 0 <= decode_tree(dec, tree, 8) < 256
            elif op == "uvlc":
                assert 0 <= decode_uvlc(dec, uvlc) <= UVLC_MAX_VALUE
            else:
                assert abs(decode_svlc(dec, svlc)) <= UVLC_MAX_VALUE
            assert dec.V < dec.R and (1 << 24) <= dec.R <= 0xFFFFFFFF and dec.overread <= 4
    except BitstreamError as err:
        assert err.error_class in ("truncated", "syntax", "range")
        assert err.unit == "fuzz" and err.byte_offset is not None


def test_initial_value_equal_to_range_is_rejected():
    with pytest.raises(BitstreamError) as err:
        RangeDecoder(b"\xff\xff\xff\xff\x00")
    assert err.value.error_class == "syntax"
    RangeDecoder(b"\xff\xff\xff\xfe")  # the largest legal initial value


def test_bypass_value_reaching_odd_range_is_rejected():
    # R = 0xFFFFFFFF (odd), V = R - 1: R >> 1 = 0x7FFFFFFF, V - 0x7FFFFFFF = 0x7FFFFFFF = R.
    dec = RangeDecoder(b"\xff\xff\xff\xfe", unit_name="U", base_offset=10)
    with pytest.raises(BitstreamError) as err:
        dec.decode_bypass()
    assert err.value.error_class == "syntax" and err.value.unit == "U"


def test_overread_beyond_four_bytes_is_truncated():
    dec = RangeDecoder(b"", unit_name="motion_payload", base_offset=100)
    assert dec.overread == 4  # initialisation read four zero bytes past the end
    for _ in range(7):
        dec.decode_bypass()  # R 0xFFFFFFFF >> 7 = 0x01FFFFFF, no renormalisation yet
    with pytest.raises(BitstreamError) as err:
        dec.decode_bypass()  # R = 0x00FFFFFF: renormalisation reads a fifth byte
    assert err.value.error_class == "truncated" and err.value.byte_offset == 100
    assert "unit motion_payload" in str(err.value)


def test_uvlc_prefix_too_long_is_a_range_error():
    enc = RangeEncoder()
    model = UvlcModel()
    for k in range(UVLC_MAX_PREFIX):
        enc.encode_bit(model.prefix[k], 1)
    dec = RangeDecoder(enc.finish())
    with pytest.raises(BitstreamError) as err:
        decode_uvlc(dec, UvlcModel())
    assert err.value.error_class == "range" and "uvlc prefix too long" in str(err.value)


@SETTINGS
@given(st.lists(st.one_of(st.integers(-40, 40), st.integers(-UVLC_MAX_VALUE - 1, UVLC_MAX_VALUE + 1))
                .filter(lambda v: v != 0), max_size=60))
@example([1, -1, UVLC_MAX_VALUE + 1, -UVLC_MAX_VALUE - 1])
def test_nonzero_svlc_is_the_magnitude_minus_one_then_the_sign(values):
    # 9.7: a value that cannot be 0 is coded as the uvlc of |v| - 1 followed by a bypass sign
    # (1 = negative): the same bits as those two codings made by hand, and back again
    enc, by_hand = RangeEncoder(), RangeEncoder()
    model, hand_model = SvlcModel(), SvlcModel()
    for v in values:
        encode_nonzero_svlc(enc, model, v)
        encode_uvlc(by_hand, hand_model.magnitude, abs(v) - 1)
        by_hand.encode_bypass(1 if v < 0 else 0)
    data = enc.finish()
    assert data == by_hand.finish()
    dec, dmodel = RangeDecoder(data), SvlcModel()
    assert [decode_nonzero_svlc(dec, dmodel) for _ in values] == values


def test_nonzero_svlc_one_costs_the_first_prefix_bit_and_the_sign():
    # 9.7 by hand: |1| - 1 = 0 is the single prefix bit 0, then the sign; so +1 and a plain
    # svlc 0 followed by a bypass 0 are the same bits, and -1 the same with a bypass 1
    for value, sign in ((1, 0), (-1, 1)):
        a, b = RangeEncoder(), RangeEncoder()
        encode_nonzero_svlc(a, SvlcModel(), value)
        encode_svlc(b, SvlcModel(), 0)
        b.encode_bypass(sign)
        assert a.finish() == b.finish()


def test_encoder_rejects_bad_arguments():
    enc = RangeEncoder()
    with pytest.raises(ParameterError):
        encode_uvlc(enc, UvlcModel(), UVLC_MAX_VALUE + 1)
    with pytest.raises(ParameterError):
        encode_uvlc(enc, UvlcModel(), -1)
    with pytest.raises(ParameterError):
        encode_svlc(enc, SvlcModel(), -UVLC_MAX_VALUE - 1)
    with pytest.raises(ParameterError):
        encode_nonzero_svlc(enc, SvlcModel(), 0)
    with pytest.raises(ParameterError):
        encode_nonzero_svlc(enc, SvlcModel(), UVLC_MAX_VALUE + 2)
    with pytest.raises(ParameterError):
        encode_tree(enc, new_tree_contexts(3), 3, 8)
    with pytest.raises(ParameterError):
        encode_tree(enc, new_contexts(4), 3, 1)
    with pytest.raises(ParameterError):
        new_tree_contexts(TREE_MAX_BITS + 1)
    with pytest.raises(ParameterError):
        enc.encode_bypass(2)
    enc.finish()
    with pytest.raises(ParameterError):
        enc.encode_bit(Context(), 0)


# --- known answers, derived by hand (not by running the encoder) --------------------------------

def test_known_answer_context_bits():
    # Payload C0 00 00 00, fresh context (p = 16384, n = 0).
    # Init: R = 0xFFFFFFFF, V = 0xC0000000.
    # Bit 1: bound = (0xFFFFFFFF >> 15) * 16384 = 0x1FFFF * 0x4000 = 0x7FFFC000.
    #   V >= bound -> 1; V = 0xC0000000 - 0x7FFFC000 = 0x40004000; R = 0xFFFFFFFF - 0x7FFFC000 = 0x80003FFF.
    #   adapt, d = 2: p = 16384 - 16384 // 2 = 8192, n = 1. R >= 2^24, no renormalisation.
    # Bit 2: bound = (0x80003FFF >> 15) * 8192 = 0x10000 * 0x2000 = 0x20000000.
    #   V >= bound -> 1; V = 0x20004000; R = 0x60003FFF. adapt, d = 3: p = 8192 - 2730 = 5462, n = 2.
    # Bypass: R = 0x60003FFF >> 1 = 0x30001FFF; V = 0x20004000 < R -> 0.
    dec = RangeDecoder(bytes.fromhex("c0000000"))
    ctx = Context()
    assert (dec.R, dec.V) == (0xFFFFFFFF, 0xC0000000)
    assert dec.decode_bit(ctx) == 1
    assert (dec.R, dec.V, ctx.p, ctx.n) == (0x80003FFF, 0x40004000, 8192, 1)
    assert dec.decode_bit(ctx) == 1
    assert (dec.R, dec.V, ctx.p, ctx.n) == (0x60003FFF, 0x20004000, 5462, 2)
    assert dec.decode_bypass() == 0
    assert (dec.R, dec.V, dec.position, dec.overread) == (0x30001FFF, 0x20004000, 4, 0)


def test_known_answer_bypass_bits_and_renormalisation():
    # Payload A5 00 00 00 7E. Init: R = 0xFFFFFFFF, V = 0xA5000000. Bypass k leaves R = 2^(32-k) - 1.
    #   k=1 R=0x7FFFFFFF V>=R -> 1, V = 0x25000001    k=2 R=0x3FFFFFFF -> 0
    #   k=3 R=0x1FFFFFFF -> 1, V = 0x05000002           k=4 R=0x0FFFFFFF -> 0   k=5 R=0x07FFFFFF -> 0
    #   k=6 R=0x03FFFFFF -> 1, V = 0x01000003           k=7 R=0x01FFFFFF -> 0
    #   k=8 R=0x00FFFFFF -> 1, V = 0x00000004; R < 2^24: R = 0xFFFFFF00, V = 0x00000400 | 0x7E = 0x47E.
    # Bits 1010 0101 = the first byte. Then a fresh context bit:
    #   bound = (0xFFFFFF00 >> 15) * 16384 = 0x1FFFF * 0x4000 = 0x7FFFC000 > V -> 0, R = 0x7FFFC000.
    dec = RangeDecoder(bytes.fromhex("a50000007e"))
    assert [dec.decode_bypass() for _ in range(8)] == [1, 0, 1, 0, 0, 1, 0, 1]
    assert (dec.R, dec.V, dec.position) == (0xFFFFFF00, 0x47E, 5)
    ctx = Context()
    assert dec.decode_bit(ctx) == 0
    assert (dec.R, dec.V, ctx.p, ctx.n) == (0x7FFFC000, 0x47E, 24576, 1)


def test_known_answer_encoder_output():
    # One bit 0, fresh context: range = 0x7FFFC000, low = 0. finish emits 00 00 00 00 00;
    # dropping the first and stripping four zeros leaves an empty payload (the decoder reads V = 0).
    enc = RangeEncoder()
    enc.encode_bit(Context(), 0)
    assert enc.finish() == b""
    # One bit 1: low = bound = 0x7FFFC000, range = 0xFFFFFFFF - 0x7FFFC000 = 0x80003FFF, so the
    # interval is [0x7FFFC000, 0xFFFFFFFF). The flush value: 2^32 is not below 0xFFFFFFFF; the
    # next multiple of 2^24 is (0x7FFFC000 + 0xFFFFFF) & ~0xFFFFFF = 0x80000000, which is.
    # Shift 1 emits the initial cache 00, cache = 0x80, low = 0; shift 2 emits 80; shifts 3-5
    # emit 00 00 00. Output 00 80 00 00 00 -> drop the first byte, strip three zeros -> 80.
    enc = RangeEncoder()
    enc.encode_bit(Context(), 1)
    assert enc.finish() == bytes.fromhex("80")
    dec = RangeDecoder(bytes.fromhex("80"))
    assert dec.V == 0x80000000 and dec.overread == 3
    assert dec.decode_bit(Context()) == 1
    # Bits 1, 1 from a fresh context: low = 0x7FFFC000 + 0x20000000 = 0x9FFFC000 (the bound of
    # bit 2 as in the decoder's known answer above), range = 0x60003FFF; low + range = 0xFFFFFFFF,
    # so 2^32 is not in the interval and 0xA0000000 is the flush value -> A0.
    enc = RangeEncoder()
    ctx = Context()
    enc.encode_bit(ctx, 1)
    enc.encode_bit(ctx, 1)
    assert enc.finish() == bytes.fromhex("a0")
