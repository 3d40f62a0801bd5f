"""Group reconstruction (clause 8.2): turns a group's segments into samples,
frame by frame, in stream order. Normative.

Every group keeps the frame of its last known sample and that sample. A
posture group must see the key after next before it can reconstruct a
segment (the slope at key m needs key m + 1), so its output runs one
segment behind its input: the coding delay of posture mode (8.4.1). The
other modes reconstruct each segment as soon as it is parsed.
"""

from __future__ import annotations

from collections import deque

from ..syntax.levels import MODE_HYBRID, MODE_POSTURE, MODE_TRANSFORM, SAMPLE_MAX, SAMPLE_MIN
from .conventions import Clip3, WrapDiff
from .frames import sample_array
from .gesture import fallback_segment, gesture_segment
from .hybrid import hybrid_segment
from .posture import end_slope, hermite_segment, key_slope
from .segments import KIND_FALLBACK, KIND_GESTURE, KIND_POSTURE, KIND_TRANSFORM
from .transform import MAX_LTP_DISTANCE, TransformState, segment_prediction, transform_segment


class GroupReconstruction:
    def __init__(self, group):
        # 8.2 Group reconstruction: the state of one group, set when the sequence header is decoded
        self.group = group
        self.next_frame = 0        # the first frame not yet coded (segment data continues here)
        self.ready = sample_array()  # reconstructed frames not yet output, K samples each, frame-major
        self.ready_start = 0       # frame of the first frame in ready
        self.last: list[int] | None = None  # the sample at frame next_frame - 1
        # Posture mode: keys waiting for their successor (frame, values) and the slope at keys[-2].
        self.keys: list[tuple[int, list[int]]] = []
        self.pending_slope: list[int] | None = None
        self.transform: TransformState | None = None  # transform mode: contexts across units
        # Transform mode: the last MaxLtpDistance + 1 samples since the random access point (8.8.4)
        self.history: deque = deque(maxlen=MAX_LTP_DISTANCE + 1)
        self.finished = False

    def random_access(self, first_frame: int) -> None:
        # 8.2.1 A random access point: finish what earlier units left (the last posture
        # segment, as at the end of the stream), then forget every other state
        if self.next_frame > 0:
            self.finish()
            self.finished = False
        else:
            # A decoder that starts here outputs the frames after first_frame (8.1.5)
            self.ready_start = first_frame + 1 if first_frame > 0 else 0
        self.keys = []
        self.pending_slope = None
        if self.group.mode == MODE_TRANSFORM:
            self.transform = TransformState(len(self.group.dofs))
            self.history.clear()

    def start(self, first_frame: int, values: list[int]) -> None:
        # 8.2.1 Initial sample at first_frame: frame 0 is output; at a later random
        # access point the sample only predicts what follows (the frame is output
        # already, or, by a decoder that starts there, not at all)
        if first_frame == 0:
            self._append([values])
        self.last = values
        self.next_frame = first_frame + 1
        if self.group.mode == MODE_TRANSFORM:
            self.history.append(values)
        if self.group.mode == MODE_POSTURE:
            self.keys = [(first_frame, values)]

    def add_segment(self, segment, posture_table, gesture_table) -> None:
        # 8.2.2 Segment reconstruction, by segment kind
        lag = segment.lag
        if segment.kind == KIND_POSTURE:
            self._add_key(self.next_frame - 1 + lag, posture_table.entries[segment.index])
        elif segment.kind == KIND_GESTURE:
            entry = gesture_table.entries[segment.index]
            self._emit(gesture_segment(entry, self.last, lag, self.group.blend_length, self.group.turns))
        elif segment.kind == KIND_FALLBACK:
            self._emit(fallback_segment(posture_table.entries[segment.index], self.last, lag,
                                        self.group.turns))
        elif segment.kind == KIND_TRANSFORM:
            pred = segment_prediction(self.history, self.group.dictionary, segment.source, lag, len(self.last))
            rows = transform_segment(self.last, segment.coeffs, lag, pred)
            self.history.extend(rows)
            self._emit(rows)
        else:
            self._emit(hybrid_segment(self.last, [list(c) for c in segment.coeffs], lag,
                                      self.group.blend_length))
        self.next_frame += lag

    def _emit(self, rows: list[list[int]]) -> None:
        # 8.2.2 The appended frames go to ready; the last of them becomes last
        self._append(rows)
        self.last = rows[-1]

    def _append(self, rows: list[list[int]]) -> None:
        for row in rows:
            self.ready.extend(row)

    def _add_key(self, frame: int, entry: list[int]) -> None:
        # 8.4.1 Posture keys: the entry moved by whole turns next to the previous key (so a
        # joint is never interpolated through a turn); a segment is reconstructed once the
        # key after its end is known
        prev = self.keys[-1][1]
        turns = self.group.turns
        values = [Clip3(SAMPLE_MIN, SAMPLE_MAX, prev[j] + WrapDiff(entry[j] - prev[j], turns[j]))
                  for j in range(len(entry))]
        self.keys.append((frame, values))
        if len(self.keys) == 3:
            (f0, v0), (f1, v1), (f2, v2) = self.keys
            slope1 = [key_slope(v0[j], v1[j], v2[j], f1 - f0, f2 - f1) for j in range(len(v1))]
            self._posture_segment(slope1)
            self.keys.pop(0)
        self.last = values

    def _posture_segment(self, slope_end: list[int]) -> None:
        # 8.4.1 Reconstruct keys[0] -> keys[1] with the slope at keys[1] given.
        (f0, v0), (f1, v1) = self.keys[0], self.keys[1]
        if self.pending_slope is None:
            self.pending_slope = [end_slope(v0[j], v1[j], f1 - f0) for j in range(len(v0))]
        self._append(hermite_segment(v0, v1, self.pending_slope, slope_end, f1 - f0))
        self.pending_slope = slope_end

    def finish(self) -> None:
        # 8.4.3 The last posture segment uses the one-sided slope at the last key
        if self.group.mode == MODE_POSTURE and len(self.keys) == 2:
            (f0, v0), (f1, v1) = self.keys
            self._posture_segment([end_slope(v0[j], v1[j], f1 - f0) for j in range(len(v0))])
        self.finished = True   # the keys are dropped by random_access(), or never read again

    @property
    def available_until(self) -> int:
        """Frames before this one are reconstructed."""
        return self.ready_start + len(self.ready) // len(self.group.dofs)

    def take(self, count: int):
        """The first ``count`` frames of ready (K samples each, frame-major), removed from it."""
        n = count * len(self.group.dofs)
        if n == len(self.ready):    # all of it (the usual case): hand the array over, no copy
            samples, self.ready = self.ready, sample_array()
        else:
            samples = self.ready[:n]
            del self.ready[:n]
        self.ready_start += count
        return samples


__all__ = ["GroupReconstruction", "MODE_HYBRID"]
