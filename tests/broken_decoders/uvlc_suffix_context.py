"""Broken: uvlc suffix bits of every length share the contexts of length 1."""
from _harness import run


def patch():
    from mbmc.entropy import binarization

    def decode_uvlc(dec, model):
        k = 0
        while dec.decode_bit(model.prefix[k]) == 1:
            k = k + 1
            if k == binarization.UVLC_MAX_PREFIX:
                raise dec.error("uvlc prefix too long", "range")
        s = 0
        for i in range(k):
            s = 2 * s + dec.decode_bit(model.suffix[1][i])
        return (1 << k) - 1 + s
    binarization.decode_uvlc = decode_uvlc


if __name__ == "__main__":
    run(patch)
