"""Broken: context adaptation never updates the bit count n (stale adaptation state)."""
from _harness import run


def patch():
    from mbmc.entropy import context, range_decoder
    original = context.adapt

    def adapt(ctx, bit):
        n = ctx.n
        original(ctx, bit)
        ctx.n = n
    range_decoder.adapt = adapt


if __name__ == "__main__":
    run(patch)
