"""Coding efficiency of the arithmetic coder (clause 9) against zeroth-order entropy.

For each test source this codes N symbols with the reference encoder, decodes
them again (the figures are only reported for streams that round-trip), and
compares the payload size with N * H, where H is the entropy of the
*empirical* symbol distribution of that very sequence. No adaptive coder can
reach N * H on short sequences: it must learn the distribution while coding.
To separate that unavoidable learning cost from the coder's own losses
(finite adaptation window, 15-bit probabilities, flushing) the table also
gives the size an ideal adaptive coder with the same binarization would reach:
a Krichevsky-Trofimov estimator per context (counts since the start, no
window, exact arithmetic).

Sources (fixed seeds, so every run prints the same table):
  tree: alphabets of 16, 64, 256 symbols, coded with decode_tree-style
        binarisation (one adaptive tree per alphabet); uniform, geometric
        (ratio 1 - 8/A, mean about A/8) and Zipf (exponent 1) distributions.
  uvlc: geometric non-negative integers of several means, one UvlcModel.

Usage: python tools/entropy_efficiency.py [--quick]
Prints the table; writes nothing. This is an informative tool (floats are fine here).
"""

from __future__ import annotations

import argparse
import math
import random
import sys
from collections import Counter

from mbmc.entropy import UvlcModel, decode_tree, decode_uvlc, new_tree_contexts
from mbmc.entropy.binarization_encoder import encode_tree, encode_uvlc
from mbmc.entropy.range_decoder import RangeDecoder
from mbmc.entropy.range_encoder import RangeEncoder

TARGET_EXCESS_PERCENT = 3.0
LENGTHS = (1_000, 10_000, 100_000)
ALPHABETS = ((16, 4), (64, 6), (256, 8))  # (symbols, tree bits)
UVLC_MEANS = (0.5, 4.0, 50.0, 1000.0)


def empirical_bits(values: list[int]) -> float:
    """N * H of the empirical distribution of ``values``."""
    n = len(values)
    return -sum(c * math.log2(c / n) for c in Counter(values).values())


def kt_bits(counts: dict[int, list[int]]) -> float:
    """Code length of ideal sequential KT estimators, one per context, given final (zeros, ones)."""
    total = 0.0
    for zeros, ones in counts.values():
        log_p = (math.lgamma(zeros + 0.5) + math.lgamma(ones + 0.5)
                 - math.lgamma(zeros + ones + 1) - math.log(math.pi))
        total -= log_p / math.log(2)
    return total


def tree_bin_counts(values: list[int], nbits: int) -> dict[int, list[int]]:
    counts: dict[int, list[int]] = {}
    for v in values:
        m = 1
        for i in range(nbits - 1, -1, -1):
            bit = (v >> i) & 1
            counts.setdefault(m, [0, 0])[bit] += 1
            m = 2 * m + bit
    return counts


def uvlc_bin_counts(values: list[int]) -> dict[tuple, list[int]]:
    counts: dict[tuple, list[int]] = {}
    for v in values:
        k = (v + 1).bit_length() - 1
        s = v + 1 - (1 << k)
        for i in range(k):
            counts.setdefault(("p", i), [0, 0])[1] += 1
        counts.setdefault(("p", k), [0, 0])[0] += 1
        for i in range(k):
            counts.setdefault(("s", k, i), [0, 0])[(s >> (k - 1 - i)) & 1] += 1
    return counts


def code_tree(values: list[int], nbits: int) -> int:
    enc = RangeEncoder()
    ctxs = new_tree_contexts(nbits)
    for v in values:
        encode_tree(enc, ctxs, nbits, v)
    payload = enc.finish()
    dec = RangeDecoder(payload)
    dctxs = new_tree_contexts(nbits)
    if any(decode_tree(dec, dctxs, nbits) != v for v in values):
        sys.exit(f"round trip failed (tree, {nbits} bits)")
    return 8 * len(payload)


def code_uvlc(values: list[int]) -> int:
    enc = RangeEncoder()
    model = UvlcModel()
    for v in values:
        encode_uvlc(enc, model, v)
    payload = enc.finish()
    dec = RangeDecoder(payload)
    dmodel = UvlcModel()
    if any(decode_uvlc(dec, dmodel) != v for v in values):
        sys.exit("round trip failed (uvlc)")
    return 8 * len(payload)


def tree_weights(kind: str, size: int) -> list[float]:
    if kind == "uniform":
        return [1.0] * size
    if kind == "geometric":
        ratio = 1.0 - 8.0 / size
        return [ratio ** k for k in range(size)]
    return [1.0 / (k + 1) for k in range(size)]  # Zipf, exponent 1


def geometric_values(rng: random.Random, mean: float, n: int) -> list[int]:
    """Geometric on 0, 1, 2, ... with the given mean (success probability 1 / (mean + 1))."""
    q = mean / (mean + 1.0)
    log_q = math.log(q)
    return [int(math.log(1.0 - rng.random()) / log_q) for _ in range(n)]


def row(label: str, n: int, coded: int, entropy: float, ideal: float) -> str:
    excess = 100.0 * (coded - entropy) / entropy if entropy else float("inf")
    ideal_excess = 100.0 * (ideal - entropy) / entropy if entropy else float("inf")
    verdict = "yes" if excess <= TARGET_EXCESS_PERCENT else "no"
    return (f"{label:<22} {n:>7} {entropy / n:>8.4f} {coded / n:>8.4f} {excess:>8.2f} "
            f"{ideal_excess:>8.2f} {(coded - ideal) / n:>9.4f}  {verdict}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="only lengths 1,000 and 10,000")
    args = parser.parse_args(argv)
    lengths = LENGTHS[:2] if args.quick else LENGTHS

    print(f"{'source':<22} {'N':>7} {'H b/sym':>8} {'coded':>8} {'excess%':>8} "
          f"{'KT exc%':>8} {'vs KT':>9}  <=3%")
    for size, nbits in ALPHABETS:
        for kind in ("uniform", "geometric", "zipf"):
            weights = tree_weights(kind, size)
            for n in lengths:
                rng = random.Random(f"tree-{size}-{kind}-{n}")
                values = rng.choices(range(size), weights, k=n)
                coded = code_tree(values, nbits)
                ideal = kt_bits(tree_bin_counts(values, nbits))
                print(row(f"tree A={size} {kind}", n, coded, empirical_bits(values), ideal))
    for mean in UVLC_MEANS:
        for n in lengths:
            rng = random.Random(f"uvlc-{mean}-{n}")
            values = geometric_values(rng, mean, n)
            coded = code_uvlc(values)
            ideal = kt_bits(uvlc_bin_counts(values))
            print(row(f"uvlc geometric m={mean:g}", n, coded, empirical_bits(values), ideal))
    print("\ncoded, H: bits per symbol; excess%: coded vs N*H (empirical zeroth-order entropy);\n"
          "KT exc%: ideal adaptive coder with the same binarization vs N*H (learning cost);\n"
          "vs KT: bits per symbol this coder spends above that ideal adaptive coder.")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
