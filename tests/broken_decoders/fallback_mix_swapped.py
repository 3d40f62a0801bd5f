"""Broken: the posture fallback mixes with the window weight applied to the target, not the start."""
from _harness import run


def patch():
    from mbmc.decoder import gesture
    original = gesture.mix
    gesture.mix = lambda a, b, weight: original(b, a, weight)


if __name__ == "__main__":
    run(patch)
