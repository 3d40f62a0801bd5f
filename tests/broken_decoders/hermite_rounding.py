"""Broken: posture.hermite_sample rounds by truncation (Round2 without its offset)."""
from _harness import run


def patch():
    from mbmc.decoder import posture
    posture.Round2 = lambda x, n: x >> n


if __name__ == "__main__":
    run(patch)
