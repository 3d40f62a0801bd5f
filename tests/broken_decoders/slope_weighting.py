"""Broken: the interior key slope weighs each difference by its own lag instead of the other one."""
from _harness import run


def patch():
    from mbmc.decoder import posture, reconstruct
    from mbmc.decoder.conventions import RoundDiv

    def key_slope(prev_value, value, next_value, lag_before, lag_after):
        d1, d2, r1, r2 = value - prev_value, next_value - value, lag_before, lag_after
        return RoundDiv((d1 * r1 * r1 + d2 * r2 * r2) << posture.SLOPE_BITS, r1 * r2 * (r1 + r2))
    reconstruct.key_slope = key_slope


if __name__ == "__main__":
    run(patch)
