"""Unit framing on the writing side (informative): a unit is its type, its size code, the
payload and the CRC that mbmc.syntax.units checks (7.1, 8.1)."""

from __future__ import annotations

from ..syntax.structures import STREAM_SIGNATURE
from ..syntax.units import UnitHeader, UnitLayout, unit_crc


def build_unit(unit_type: int, payload: bytes) -> bytes:
    header = UnitHeader.build({"unit_type": unit_type, "unit_size": len(payload)})
    return UnitLayout.build({"unit_type": unit_type, "payload": payload,
                             "unit_crc": unit_crc(header, payload)})


def join_units(units: list[tuple[int, bytes]]) -> bytes:
    return STREAM_SIGNATURE + b"".join(build_unit(t, p) for t, p in units)
