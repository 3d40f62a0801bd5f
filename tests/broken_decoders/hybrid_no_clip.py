"""Broken: hybrid samples are not clipped to SampleMin..SampleMax."""
from _harness import run


def patch():
    from mbmc.decoder import hybrid
    hybrid.Clip3 = lambda lo, hi, x: x


if __name__ == "__main__":
    run(patch)
