"""8.1.7 The index unit: where each random access point's first unit lies.

The decoder checks, unit by unit, that every point the index lists is where
it says: a segment_data unit starts at the point's byte offset, marked
random_access at the point's frame, and every other group's first unit
after it is one too (the point is one a decoder may start at, 8.1.5). It
holds only the index's own entries, at most MaxIndexPoints.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class IndexCheck:
    points: list[tuple[int, int]]       # (frame, byte offset from the first segment_data unit)
    num_groups: int
    base: int | None = None             # stream offset of the first segment_data unit
    next: int = 0                       # the first point not yet reached
    waiting: set[int] = field(default_factory=set)   # groups yet to show their unit at the last point

    @classmethod
    def of(cls, values: dict, num_groups: int) -> "IndexCheck":
        # 8.1.7 Each point's frame and offset accumulate the deltas from frame 0 and offset 0 (7.9)
        points, frame, offset = [], 0, 0
        for point in values["points"]:
            frame += point["point_frame_delta"]
            offset += point["point_offset_delta"]
            points.append((frame, offset))
        return cls(points, num_groups)

    def unit(self, offset: int, segment: tuple[int, int, bool] | None) -> str | None:
        """Check one unit at stream byte ``offset`` (``segment``: its seg_group, first_frame
        and random_access, None for a unit of another type); a message when it breaks the index."""
        # 8.1.7 A unit against the first point not yet reached; units before the first
        # segment_data unit are not indexed
        if self.base is None:
            if segment is None:
                return None
            self.base = offset
        at = offset - self.base
        if segment is not None and segment[0] in self.waiting:
            g, first, rap = segment
            frame = self.points[self.next - 1][0]
            if not rap or first != frame:
                return f"group {g}'s first unit after index point {self.next - 1} is not a random access point " \
                       f"at frame {frame}"
            self.waiting.discard(g)
        if self.next == len(self.points) or at < self.points[self.next][1]:
            return None
        frame, where = self.points[self.next]
        if at > where:
            return f"index point {self.next} names byte {where} after the first segment_data unit, " \
                   f"which is not the start of a unit"
        if self.waiting:
            return f"group {min(self.waiting)} has no unit at index point {self.next - 1} before the next point"
        if segment is None or not segment[2] or segment[1] != frame:
            return f"index point {self.next} names a unit that is not a random access point at frame {frame}"
        self.waiting = set(range(self.num_groups)) - {segment[0]}
        self.next += 1
        return None

    def end(self) -> str | None:
        """At end_of_stream: every point reached, and every group seen at the last."""
        # 8.1.7 The end_of_stream unit: no point left, no group missing at the last one
        if self.next < len(self.points):
            return f"index point {self.next} names byte {self.points[self.next][1]}, past the last unit"
        if self.waiting:
            return f"group {min(self.waiting)} has no unit at index point {self.next - 1}"
        return None
