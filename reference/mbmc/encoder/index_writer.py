"""Writing the index unit (informative; the unit is 6.9, its checks 8.1.7).

The index goes right before the first segment_data unit. Its offsets count
from that unit's first byte, so inserting the index moves none of them: the
points are found in the stream without it (``mbmc.seek.access_points``) and
the index written once.
"""

from __future__ import annotations

from ..seek import scanned_points
from ..writer.syntax import build_syntax
from ..syntax.levels import LEVELS
from ..syntax.structures import INDEX, UNIT_INDEX, UNIT_SEGMENT_DATA, level_limits
from ..syntax.units import split_units
from ..writer.units import build_unit


def index_payload(points: list[tuple[int, int]], level: int) -> bytes:
    """The index unit payload for (frame, offset from the first segment_data unit) points
    after frame 0, in order."""
    rows, frame, offset = [], 0, 0
    for f, o in points:
        rows.append({"point_frame_delta": f - frame, "point_offset_delta": o - offset})
        frame, offset = f, o
    return build_syntax(INDEX, {"num_points": len(rows), "points": rows}, limits=level_limits(level)).to_bytes()


def with_index(stream: bytes, level: int) -> bytes:
    """``stream`` with an index unit before its first segment_data unit, listing its random
    access points after frame 0; the stream as it is when it has none, or more than
    MaxIndexPoints."""
    units = split_units(stream)
    first = next(u.offset for u in units if u.unit_type == UNIT_SEGMENT_DATA)
    points = [(p.frame, p.offset - first) for p in scanned_points(units) if p.frame > 0]
    if not points or len(points) > LEVELS[level].MaxIndexPoints:
        return stream
    return stream[:first] + build_unit(UNIT_INDEX, index_payload(points, level)) + stream[first:]
