"""Arithmetic conventions (clause 4.6). Normative.

All decoding is done on integers. ``>>`` is an arithmetic right shift of a
two's-complement integer (floor division by a power of two); ``//`` is only
ever applied to non-negative operands.

These helpers are the bottom of the normative layers: the syntax layer
(``dsl``: CeilLog2 in table expressions), the entropy layer (``context``:
Clip3) and the decoding processes (through :mod:`mbmc.decoder.conventions`,
which re-exports them) all use this one definition.
"""


def Round2(x: int, n: int) -> int:
    # 4.6.1 Round2: x / 2^n rounded to nearest, halves toward +infinity
    if n == 0:
        return x
    return (x + (1 << (n - 1))) >> n


def RoundDiv(a: int, b: int) -> int:
    # 4.6.2 RoundDiv: a / b (b > 0) rounded to nearest, halves away from zero
    if a >= 0:
        return (a + (b >> 1)) // b
    return -((-a + (b >> 1)) // b)


def Clip3(lo: int, hi: int, x: int) -> int:
    # 4.6.3 Clip3
    if x < lo:
        return lo
    if x > hi:
        return hi
    return x


def CeilLog2(x: int) -> int:
    # 4.6.4 CeilLog2: the number of bits needed to code the values 0 .. x - 1
    n = 0
    while (1 << n) < x:
        n += 1
    return n


def Mod(a: int, b: int) -> int:
    # 4.6.5 Mod: the remainder of a / b (b > 0) in 0 .. b - 1, also for negative a
    r = a % b
    return r


def WrapDiff(d: int, turn: int) -> int:
    # 4.6.6 WrapDiff: d reduced modulo a turn into -(turn >> 1) .. turn - (turn >> 1) - 1;
    # turn = 0 (a DOF that does not wrap) leaves d unchanged
    if turn == 0:
        return d
    half = turn >> 1
    return Mod(d + half, turn) - half
