"""Broken: one DCT basis entry (N = 9, k = 1, i = 3) is off by one."""
from _harness import run


def patch():
    from mbmc.decoder import hybrid
    basis = {n: [list(row) for row in rows] for n, rows in hybrid.DCT_BASIS.items()} \
        if isinstance(hybrid.DCT_BASIS, dict) else [[list(row) for row in rows] for rows in hybrid.DCT_BASIS]
    basis[9][1][3] += 1
    hybrid.DCT_BASIS = basis


if __name__ == "__main__":
    run(patch)
