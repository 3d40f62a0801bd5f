"""Broken: the arithmetic decoder reads any number of zero bytes past its payload."""
from _harness import run


def patch():
    from mbmc.entropy import range_decoder
    range_decoder.MAX_OVERREAD = 1 << 30


if __name__ == "__main__":
    run(patch)
