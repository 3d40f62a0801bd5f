"""Broken: gesture segments blend over blend_length + 1 frames."""
from _harness import run


def patch():
    from mbmc.decoder import gesture, reconstruct
    original = gesture.gesture_segment
    reconstruct.gesture_segment = lambda entry, prev, lag, blend, turns: original(entry, prev, lag, blend + 1, turns)


if __name__ == "__main__":
    run(patch)
