"""Shared by the deliberately broken decoders: apply one patch to the
reference decoder, then run ``mbmc decode`` with the command-line arguments.

Usage of every mutant: ``python tests/broken_decoders/NAME.py IN.mbmc -o OUT.raw [--tables T]``.
"""

import sys


def run(patch) -> None:
    patch()
    from mbmc.cli.main import main
    sys.exit(main(["decode", *sys.argv[1:]]))
