"""Broken: one entry of the raised-cosine table RCOS is off by one."""
from _harness import run


def patch():
    from mbmc.decoder import window
    table = list(window.RCOS)
    table[100] += 1
    window.RCOS = table


if __name__ == "__main__":
    run(patch)
