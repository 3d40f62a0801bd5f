"""Broken: a hybrid segment's transform size is lag instead of lag + 1 (its last frame repeats)."""
from _harness import run


def patch():
    from mbmc.decoder import hybrid
    original = hybrid.inverse_dct

    def inverse_dct(coeffs, size):
        out = original(coeffs[:size - 1] if size > 2 else coeffs[:1], max(size - 1, 1))
        return out + out[-1:]
    hybrid.inverse_dct = inverse_dct


if __name__ == "__main__":
    run(patch)
