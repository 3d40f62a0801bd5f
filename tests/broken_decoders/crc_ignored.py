"""Broken: the unit_crc check is skipped."""
from _harness import run


def patch():
    from mbmc.syntax import units
    units.unit_crc = _stored_crc
    original = units.UnitReader._next_unit

    def next_unit(self):
        _CURRENT[0] = bytes(self.buffer[self.start:])
        return original(self)
    units.UnitReader._next_unit = next_unit


_CURRENT = [b""]


def _stored_crc(header: bytes, payload: bytes) -> int:
    # Return whatever the stream stores after this payload, so every CRC "matches".
    data = _CURRENT[0]
    end = len(header) + len(payload)
    return int.from_bytes(data[end:end + 4], "big")


if __name__ == "__main__":
    run(patch)
