"""Hand-derived values of each decoding process, worked out on paper from the
spec's equations (the derivation is in the comment of each value). Nothing
here is generated: tools/gen_vectors.py never rewrites these numbers, so a
change of the decoder that the package would follow silently fails here."""

from mbmc.decoder.conventions import CeilLog2, Round2, RoundDiv, WrapDiff
from mbmc.decoder.gesture import warp_sample
from mbmc.decoder.hybrid import hybrid_dof, inverse_dct
from mbmc.decoder.posture import end_slope, hermite_sample, key_slope
from mbmc.decoder.window import mix, window_weight
from mbmc.entropy.context import Context, adapt
from mbmc.entropy.range_decoder import RangeDecoder


def test_conventions():
    assert Round2(-3, 1) == -1          # floor((-3 + 1) / 2): halves toward +infinity
    assert RoundDiv(-3, 2) == -2        # -floor((3 + 1) / 2): halves away from zero
    assert RoundDiv(3, 2) == 2
    assert CeilLog2(5) == 3             # 2^3 = 8 >= 5 > 4
    assert WrapDiff(35999, 36000) == -1           # Mod(35999 + 18000, 36000) - 18000
    assert WrapDiff(18000, 36000) == -18000       # Mod(36000, 36000) - 18000: the half turn goes negative


def test_posture_slopes():
    # keys (0, 0), (1, 10), (3, 30): the parabola through them is y = 10 x, slope 10 = 2560 / 2^8;
    # eq. key-slope: (10 * 2^2 + 20 * 1^2) * 2^8 / (1 * 2 * 3) = 15360 / 6 = 2560
    assert key_slope(0, 10, 30, 1, 2) == 2560
    assert end_slope(0, 10, 4) == 640            # 10 * 2^8 / 4


def test_hermite():
    # r = 2, k = 1: t = 2^19, t2 = Round2(2^38, 20) = 2^18, t3 = Round2(2^37, 20) = 2^17;
    # h01 = 3 * 2^18 - 2 * 2^17 = 2^19 (one half), h10 = 2^17 - 2^19 + 2^19 = 2^17 (one eighth)
    # no slopes: 0 + Round2(2^19 * 100 * 2^8, 28) = Round2(100 * 2^27, 28) = 50
    assert hermite_sample(0, 100, 0, 0, 1, 2) == 50
    # S0 = 8 samples/frame (2048), D = 0: Round2(2^17 * 2048 * 2, 28) = Round2(2^29, 28) = floor(2.5) = 2
    assert hermite_sample(0, 0, 2048, 0, 1, 2) == 2
    assert hermite_sample(7, 100, 5000, -5000, 2, 2) == 100    # k = r: the key itself


def test_window_mix_warp():
    assert window_weight(1, 2) == 16384          # x = 2^15, i = 128, f = 0: RCOS[128]
    assert window_weight(0, 5) == 32768 and window_weight(5, 5) == 0
    assert mix(100, 0, 16384) == 50              # Round2(100 * 2^14, 15) = floor(50.5)
    assert warp_sample([0, 100], 1, 2) == 50     # x = 2^15, i = 0, f = 2^15: Round2(100 * 2^15, 16)


def test_hybrid():
    assert inverse_dct([100], 1) == [100]                  # DCT_BASIS[1][0][0] = 2^14
    assert inverse_dct([1000], 2) == [707, 707]            # basis 11585 = 2^14 / sqrt(2), rounded:
    # Round2(11585000, 14) = floor((11585000 + 8192) / 16384) = floor(707.6)
    assert hybrid_dof(10, [0], 1, 0) == [10]


def test_probability_model_and_range_decoder():
    ctx = Context()
    adapt(ctx, 0)
    assert (ctx.p, ctx.n) == (24576, 1)          # 16384 + (32768 - 16384) // 2
    ctx = Context()
    adapt(ctx, 1)
    assert (ctx.p, ctx.n) == (8192, 1)           # 16384 - 16384 // 2
    dec = RangeDecoder(b"\x00\x00\x00\x00")
    assert dec.decode_bit(Context()) == 0        # V = 0 < bound
    assert dec.R == 131071 * 16384               # (0xFFFFFFFF >> 15) * 16384 = 2147467264, no renormalisation
