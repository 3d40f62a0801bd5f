"""Broken: the one-sided end slope uses floor division instead of RoundDiv."""
from _harness import run


def patch():
    from mbmc.decoder import posture, reconstruct
    reconstruct.end_slope = lambda a, b, lag: ((b - a) << posture.SLOPE_BITS) // lag


if __name__ == "__main__":
    run(patch)
