"""Every numbered equation of the normative clauses, transcribed from the spec
text and compared with the decoder function printed beside it.

The transcriptions are written from the equations as the spec prints them
(spec/*.md), with exact rational arithmetic (Fraction, floor) where the text
writes a division, and never call the decoder's helpers (Round2, RoundDiv,
Clip3, WrapDiff, window_weight, ...): a difference between text and code then
fails here. Numerals that the spec reads from the code at build time
(``{{=T_BITS}}``) are read from the same constants here; that the spec does
read them, and does not print literals, is checked too.

A new numbered equation in a normative clause fails
``test_every_normative_equation_is_transcribed`` until it is added below.
"""

from __future__ import annotations

import math
import re
from fractions import Fraction
from pathlib import Path

from hypothesis import example, given, settings
from hypothesis import strategies as st

from mbmc.decoder import constant_tables, conventions, gesture, hybrid, posture, transform, window
from mbmc.decoder.posture import SLOPE_BITS, T_BITS
from mbmc.decoder.tables import GestureTable
from mbmc.entropy import context
from mbmc.syntax import levels

SPEC = Path(__file__).resolve().parents[1] / "spec"
SETTINGS = settings(max_examples=300, deadline=None)

SMIN, SMAX = -(1 << 23), (1 << 23) - 1     # eq. sample-range, as the text writes it
samples = st.integers(SMIN, SMAX)
lags = st.integers(1, 1 << 10)             # MaxLagBits 10 (4.8)


# --------------------------------------------------------------------------- the text's helpers

def floor_div(a: int, b: int) -> int:
    return math.floor(Fraction(a, b))


def round2(x: int, n: int) -> int:
    # eq:round2  floor((x + 2^(n-1)) / 2^n) for n >= 1, x for n = 0
    return x if n == 0 else floor_div(x + 2 ** (n - 1), 2 ** n)


def rounddiv(a: int, b: int) -> int:
    # eq:rounddiv  sign(a) floor((|a| + floor(b/2)) / b)
    sign = (a > 0) - (a < 0)
    return sign * floor_div(abs(a) + floor_div(b, 2), b)


def clip3(lo: int, hi: int, x: int) -> int:
    # 4.6.3
    return lo if x < lo else hi if x > hi else x


def wrapdiff(d: int, turn: int) -> int:
    # 4.6.6  Mod(d + floor(T/2), T) - floor(T/2), Mod(a, b) = a - b floor(a / b)
    if turn == 0:
        return d
    half = floor_div(turn, 2)
    a = d + half
    return a - turn * floor_div(a, turn) - half


# --------------------------------------------------------------------------- the equations

def key_slope(v0, v1, v2, r1, r2):
    # eq:key-slope
    d1, d2 = v1 - v0, v2 - v1
    return rounddiv((d1 * r2 ** 2 + d2 * r1 ** 2) * 2 ** 8, r1 * r2 * (r1 + r2))


def end_slope(va, vb, r):
    # eq:end-slope
    return rounddiv((vb - va) * 2 ** 8, r)


def hermite_basis(k, r):
    # eq:hermite-t, eq:hermite-basis
    t = floor_div(k * 2 ** T_BITS, r)
    t2 = round2(t * t, T_BITS)
    t3 = round2(t2 * t, T_BITS)
    return 3 * t2 - 2 * t3, t3 - 2 * t2 + t, t3 - t2


def hermite(v0, v1, s0, s1, k, r):
    # eq:hermite
    h01, h10, h11 = hermite_basis(k, r)
    return clip3(SMIN, SMAX, v0 + round2(h01 * (v1 - v0) * 2 ** SLOPE_BITS + h10 * s0 * r + h11 * s1 * r,
                                         T_BITS + SLOPE_BITS))


RCOS = constant_tables.RCOS


def window_w(k, L):
    # eq:window-index, eq:window
    x = floor_div(k * 2 ** 16, L)
    i, f = floor_div(x, 2 ** 8), x % 2 ** 8
    if i >= 256:
        return RCOS[256]
    return RCOS[i] + round2((RCOS[i + 1] - RCOS[i]) * f, 8)


def mix(a, b, w):
    # eq:mix
    return b + round2((a - b) * w, 15)


def warp(c, k, r):
    # eq:warp-index, eq:warp
    L = len(c)
    x = floor_div(k * (L - 1) * 2 ** 16, r)
    i, f = floor_div(x, 2 ** 16), x % 2 ** 16
    if i >= L - 1:
        return c[L - 1]
    return c[i] + round2((c[i + 1] - c[i]) * f, 16)


def gesture_value(e, prev, k, r, B, turns, j):
    # eq:gesture, with o_j, s_j and W_B of 8.5.4
    column = [e[t][j] for t in range(len(e))]
    o = wrapdiff(prev[j] - e[0][j], turns[j])
    s = prev[j] - e[0][j] - o
    wb = window_w(k, B) if k < B else 0
    return clip3(SMIN, SMAX, warp(column, k, r) + s + round2(o * wb, 15))


def fallback_value(target, prev, k, r, turns, j):
    # eq:fallback, with near_j of 8.5.5
    near = clip3(SMIN, SMAX, prev[j] + wrapdiff(target[j] - prev[j], turns[j]))
    return mix(prev[j], near, window_w(k, r))


def idct(C, N):
    # eq:idct: K' = Min(Kc, N) coefficients
    basis = constant_tables.DCT_BASIS[N]
    return [round2(sum(C[k] * basis[k][i] for k in range(min(len(C), N))), 14) for i in range(N)]


def hybrid_value(p, C, k, r, B):
    # eq:hybrid, N = r + 1; the fade term is absent for k >= B
    res = idct(C, r + 1)
    fade = round2(-res[0] * window_w(k, B), 15) if k < B else 0
    return clip3(SMIN, SMAX, p + res[k] + fade)


def qstep(qp):
    # eq:qstep: (8 + (qp mod 8)) * 2^floor(qp / 8), in units of 2^-3 sample
    return (8 + qp % 8) * 2 ** (qp // 8)


def transform_value(p, C, i, N, P):
    # eq:transform-sample: p plus the prediction P_i plus the N-point inverse transform of C at
    # frame i, shift 14 + 3 = 17
    basis = constant_tables.TRANSFORM_BASIS[N]
    return clip3(SMIN, SMAX, p + P[i] + round2(sum(C[k] * basis[k][i] for k in range(len(C))), 17))


def ltp_value(h, f, T, i):
    # eq:ltp: P_i = h[f - T + 1 + i] - h[f - T], and 0 for T = 0
    return 0 if T == 0 else h[f - T + 1 + i] - h[f - T]


def dictionary_value(E, m, o, i):
    # eq:dictionary: P_i = E[m][o + 1 + i] - E[m][o]
    return E[m][o + 1 + i] - E[m][o]


def adapt(p, n, bit):
    # eq:adapt: d = n + 2
    d = n + 2
    q = p + floor_div(2 ** 15 - p, d) if bit == 0 else p - floor_div(p, d)
    return clip3(32, 2 ** 15 - 32, q), min(n + 1, 62)


# --------------------------------------------------------------------------- the comparisons

@SETTINGS
@given(st.integers(-(1 << 62), 1 << 62), st.integers(0, 40))
@example(-1, 1)          # a half, rounded toward +infinity: 0
@example(-3, 1)          # -1.5 -> -1
def test_round2(x, n):
    assert conventions.Round2(x, n) == round2(x, n)


@SETTINGS
@given(st.integers(-(1 << 62), 1 << 62), st.integers(1, 1 << 40))
@example(-3, 2)          # -1.5 -> -2: halves away from zero
@example(3, 2)
def test_rounddiv(a, b):
    assert conventions.RoundDiv(a, b) == rounddiv(a, b)


def test_sample_range():
    # eq:sample-range
    assert (levels.SAMPLE_MIN, levels.SAMPLE_MAX) == (-8388608, 8388607) == (SMIN, SMAX)


@SETTINGS
@given(samples, samples, samples, lags, lags)
def test_key_slope(v0, v1, v2, r1, r2):
    assert posture.key_slope(v0, v1, v2, r1, r2) == key_slope(v0, v1, v2, r1, r2)


@SETTINGS
@given(samples, samples, lags)
def test_end_slope(va, vb, r):
    assert posture.end_slope(va, vb, r) == end_slope(va, vb, r)


slopes = st.integers(-((1 << 24) - 1) << 8, ((1 << 24) - 1) << 8)   # |S| <= 2^8 (2^24 - 1), Table 1


@SETTINGS
@given(samples, samples, slopes, slopes, lags, st.data())
@example(SMIN, SMAX, -((1 << 24) - 1) << 8, ((1 << 24) - 1) << 8, 1 << 10, None)
def test_hermite(v0, v1, s0, s1, r, data):
    k = r if data is None else data.draw(st.integers(1, r))
    assert posture.hermite_sample(v0, v1, s0, s1, k, r) == hermite(v0, v1, s0, s1, k, r)


@SETTINGS
@given(samples, samples, slopes, slopes, st.integers(1, 64))
def test_hermite_segment(v0, v1, s0, s1, r):
    got = posture.hermite_segment([v0], [v1], [s0], [s1], r)
    assert [row[0] for row in got] == [hermite(v0, v1, s0, s1, k, r) for k in range(1, r + 1)]
    assert got[-1][0] == v1        # 8.4.4: the curve passes through every key


def test_hermite_width_argument_of_table_1():
    # The tight bounds that Table 1 states for the basis functions, over every t of
    # eq:hermite-t, and the width of the sum in eq:hermite they give.
    lo01 = hi01 = lo10 = hi10 = lo11 = hi11 = 0
    one = 1 << T_BITS
    for t in range(one + 1):       # every t = floor(k 2^T_BITS / r) is in 0 .. 2^T_BITS
        t2 = (t * t + (one >> 1)) >> T_BITS
        t3 = (t2 * t + (one >> 1)) >> T_BITS
        h01, h10, h11 = 3 * t2 - 2 * t3, t3 - 2 * t2 + t, t3 - t2
        lo01, hi01 = min(lo01, h01), max(hi01, h01)
        lo10, hi10 = min(lo10, h10), max(hi10, h10)
        lo11, hi11 = min(lo11, h11), max(hi11, h11)
    assert (lo01, hi01) == (0, one)
    assert lo10 == 0 and hi10 == 155345 and hi10 < 0.149 * one
    assert hi11 == 0 and lo11 == -155345
    d = ((1 << 24) - 1) << SLOPE_BITS             # |v1 - v0| 2^SLOPE_BITS
    tangent = (((1 << 24) - 1) << 8) << 10        # |S| r
    bound = hi01 * d + hi10 * tangent + (-lo11) * tangent
    assert bound < 2 ** 60.3 < 2 ** 63
    assert 3 * one * d + 2 * one * tangent >= 2 ** 63   # the loose bounds would not fit


def test_hermite_equations_read_their_numerals_from_the_code():
    text = (SPEC / "08.decoding.md").read_text(encoding="utf-8")
    eq_t = next(line for line in text.splitlines() if "{#eq:hermite-t}" in line)
    eq_w = next(line for line in text.splitlines() if "{#eq:hermite}" in line)
    assert "{{=T_BITS}}" in eq_t and not re.search(r"\b(15|20)\b", eq_t)
    assert "{{=T_BITS+SLOPE_BITS}}" in eq_w and not re.search(r"\b(23|28)\b", eq_w)


@SETTINGS
@given(st.integers(1, 1 << 10), st.data())
@example(1, None)
def test_window(L, data):
    k = L if data is None else data.draw(st.integers(0, L))
    assert window.window_weight(k, L) == window_w(k, L)
    assert window_w(0, L) == 1 << 15 and window_w(L, L) == 0


@SETTINGS
@given(samples, samples, st.integers(0, 1 << 15))
def test_mix(a, b, w):
    assert window.mix(a, b, w) == mix(a, b, w)


@SETTINGS
@given(st.lists(samples, min_size=2, max_size=64), lags, st.data())
def test_warp(c, r, data):
    k = data.draw(st.integers(0, r))
    assert gesture.warp_sample(c, k, r) == warp(c, k, r)
    assert warp(c, 0, r) == c[0] and warp(c, r, r) == c[-1]


turns = st.sampled_from([0, 0, 36000, 360, 3600, 7, 36])


@st.composite
def gesture_inputs(draw):
    K = draw(st.integers(1, 3))
    L = draw(st.integers(2, 16))
    e = [[draw(samples) for _ in range(K)] for _ in range(L)]
    prev = [draw(samples) for _ in range(K)]
    return e, prev, draw(st.integers(1, 64)), draw(st.integers(0, 32)), [draw(turns) for _ in range(K)]


@SETTINGS
@given(gesture_inputs())
def test_gesture(args):
    e, prev, r, B, tu = args
    got = gesture.gesture_segment(e, prev, r, B, tu)
    want = [[gesture_value(e, prev, k, r, B, tu, j) for j in range(len(prev))] for k in range(1, r + 1)]
    assert got == want


@SETTINGS
@given(st.lists(st.tuples(samples, samples, turns), min_size=1, max_size=3), st.integers(1, 1 << 10))
def test_fallback(dofs, r):
    target, prev, tu = (list(x) for x in zip(*dofs))
    got = gesture.fallback_segment(target, prev, r, tu)
    want = [[fallback_value(target, prev, k, r, tu, j) for j in range(len(prev))] for k in range(1, r + 1)]
    assert got == want


coeffs = st.lists(st.integers(-(1 << 30), 1 << 30), min_size=1, max_size=8)   # 9.8.4


@SETTINGS
@given(coeffs, st.integers(1, 65))
def test_idct(C, N):
    assert hybrid.inverse_dct(C[:min(len(C), N)], N) == idct(C, N)


@SETTINGS
@given(samples, coeffs, st.integers(1, 64), st.integers(0, 16))
def test_hybrid(p, C, r, B):
    C = C[:min(len(C), r + 1)]
    assert hybrid.hybrid_dof(p, C, r, B) == [hybrid_value(p, C, k, r, B) for k in range(1, r + 1)]


@SETTINGS
@given(st.integers(0, 127))
def test_qstep(qp):
    assert transform.QStep(qp) == qstep(qp)


@SETTINGS
@given(samples, st.lists(st.integers(-(1 << 33), 1 << 33), max_size=32), st.integers(1, 32),
       st.lists(st.integers(SMIN - SMAX, SMAX - SMIN), min_size=32, max_size=32))
def test_transform_sample(p, C, r, P):
    N = transform.TransformSize(r)
    C = C[:N]
    assert transform.transform_dof(p, tuple(C), r, P) == [transform_value(p, C, i, N, P) for i in range(r)]


@SETTINGS
@given(st.lists(samples, min_size=2, max_size=transform.MAX_LTP_DISTANCE + 1), st.data())
def test_ltp(h, data):
    f = len(h) - 1
    T = data.draw(st.integers(0, f))
    r = data.draw(st.integers(1, max(T, 1)))
    if T:
        r = min(r, T)
    got = transform.segment_prediction([[v] for v in h], None, (T,) if T else (), r, 1)
    assert got == [[ltp_value(h, f, T, i) for i in range(r)]]


@SETTINGS
@given(st.lists(st.lists(samples, min_size=3, max_size=64), min_size=1, max_size=4).filter(
    lambda e: len({len(x) for x in e}) == 1), st.data())
def test_dictionary(E, data):
    L = len(E[0])
    m = data.draw(st.integers(0, len(E) - 1))
    r = data.draw(st.integers(1, min(L - 1, 32)))
    o = data.draw(st.integers(0, L - 1 - r))
    table = GestureTable([[[v] for v in entry] for entry in E], L)
    assert transform.dictionary_prediction(table, m, o, r, 1) == [[dictionary_value(E, m, o, i) for i in range(r)]]


@SETTINGS
@given(st.integers(32, (1 << 15) - 32), st.integers(0, 62), st.integers(0, 1))
def test_adapt(p, n, bit):
    ctx = context.Context()
    ctx.p, ctx.n = p, n
    context.adapt(ctx, bit)
    assert (ctx.p, ctx.n) == adapt(p, n, bit)


def test_rcos():
    # eq:rcos, with the real cosine (the table is its integer form)
    want = [math.floor(2 ** 15 * (1 + math.cos(math.pi * i / 256)) / 2 + 0.5) for i in range(129)]
    want += [2 ** 15 - want[256 - i] for i in range(129, 257)]
    assert list(RCOS) == want and RCOS[128] == 16384


def test_dct_basis():
    # eq:dct-basis, for N = 1 .. 65 and k < Min(N, 8)
    for N in range(1, 66):
        for k in range(min(N, 8)):
            s = math.sqrt((1 if k == 0 else 2) / N)
            want = [math.floor(2 ** 14 * s * math.cos(math.pi * (2 * i + 1) * k / (2 * N)) + 0.5) for i in range(N)]
            assert list(constant_tables.DCT_BASIS[N][k]) == want, (N, k)


def test_dst_basis():
    # eq:dst-basis, for N = 4, 8, 16, 32 and every k, i < N
    for N in (4, 8, 16, 32):
        for k in range(N):
            want = [math.floor(2 ** 14 * math.sqrt(4 / (2 * N + 1)) * math.sin(math.pi * (2 * k + 1) * (i + 1) / (2 * N + 1))
                               + 0.5) for i in range(N)]
            assert list(constant_tables.TRANSFORM_BASIS[N][k]) == want, (N, k)


# --------------------------------------------------------------------------- completeness

TRANSCRIBED = {
    "round2": test_round2, "rounddiv": test_rounddiv, "sample-range": test_sample_range,
    "key-slope": test_key_slope, "end-slope": test_end_slope, "hermite-t": test_hermite,
    "hermite-basis": test_hermite, "hermite": test_hermite, "window-index": test_window, "window": test_window,
    "mix": test_mix, "warp-index": test_warp, "warp": test_warp, "gesture": test_gesture,
    "fallback": test_fallback, "idct": test_idct, "hybrid": test_hybrid, "adapt": test_adapt,
    "rcos": test_rcos, "dct-basis": test_dct_basis, "dst-basis": test_dst_basis, "qstep": test_qstep, "transform-sample": test_transform_sample, "ltp": test_ltp,
    "dictionary": test_dictionary,
}
# Annexes C and D are informative: their equations describe the encoder and the metrics,
# which no decoder function computes.
INFORMATIVE = ("annex.c.encoder.md", "annex.d.metrics.md")


def test_every_normative_equation_is_transcribed():
    labels = set()
    for path in SPEC.glob("*.md"):
        if path.name in INFORMATIVE:
            continue
        labels |= set(re.findall(r"\{#eq:([\w.-]+)\}", path.read_text(encoding="utf-8")))
    assert labels == set(TRANSCRIBED), (f"not transcribed: {sorted(labels - set(TRANSCRIBED))}; "
                                        f"transcribed but gone from the spec: {sorted(set(TRANSCRIBED) - labels)}")
