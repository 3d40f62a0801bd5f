"""Broken: the gesture time warp truncates instead of rounding its interpolation."""
from _harness import run


def patch():
    from mbmc.decoder import gesture
    gesture.Round2 = lambda x, n: x >> n


if __name__ == "__main__":
    run(patch)
