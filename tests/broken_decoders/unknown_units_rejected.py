"""Broken: units of unknown type are rejected instead of skipped."""
from _harness import run


def patch():
    from mbmc.decoder import decoder
    from mbmc.errors import BitstreamError
    from mbmc.syntax.structures import UNIT_NAMES
    original = decoder.StreamDecoder._decode_unit

    def decode_unit(self, unit):
        if unit.unit_type not in UNIT_NAMES and not self.ended and self.seq is not None:
            raise BitstreamError(f"unknown unit type {unit.unit_type}", error_class="syntax")
        return original(self, unit)
    decoder.StreamDecoder._decode_unit = decode_unit


if __name__ == "__main__":
    run(patch)
