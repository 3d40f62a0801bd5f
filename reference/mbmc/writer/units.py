"""Unit framing on the writing side (informative): a unit is its type, its size code, the
payload and, but in an end_of_stream unit, the CRC that mbmc.syntax.units checks (7.1, 8.1)."""

from __future__ import annotations

from ..syntax.structures import STREAM_SIGNATURE
from ..syntax.units import UnitHeader, UnitLayout, crc_bytes, unit_crc


def build_unit(unit_type: int, payload: bytes) -> bytes:
    header = UnitHeader.build({"unit_type": unit_type, "unit_size": len(payload)})
    crc = unit_crc(header, payload) if crc_bytes(unit_type) else None
    return UnitLayout.build({"unit_type": unit_type, "payload": payload, "unit_crc": crc})


def join_units(units: list[tuple[int, bytes]]) -> bytes:
    return STREAM_SIGNATURE + b"".join(build_unit(t, p) for t, p in units)
