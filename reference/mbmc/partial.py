"""Decoding a subset of a stream's groups (informative).

Each segment_data unit belongs to one group (seg_group, 6.7) and its
arithmetic-coded payload depends only on that group's state (9.8), so a
reader that wants some groups (a hand-tracking client: the hands) parses the
header of every unit and decodes the payloads of its groups only. The other
groups are not reconstructed at all; the output holds the DOFs of the chosen
groups, in DOF order, and equals those columns of a full decode bit for bit.

The checks that involve every group (the skew check of 8.1.5, the end of
stream of 8.1.6) are made over the chosen groups; the unit layer (CRC,
sizes), the sequence header, the tables and the index are checked as in a
full decode.
"""

from __future__ import annotations

from dataclasses import replace

from .decoder.decoder import StreamDecoder
from .decoder.frames import Frames, sample_array
from .errors import ParameterError
from .syntax.structures import SEGMENT_DATA_HEADER


def group_numbers(seq, names: list[str]) -> list[int]:
    """The group numbers of ``names`` (a ParameterError names the stream's groups)."""
    known = [g.name for g in seq.groups]
    missing = [n for n in names if n not in known]
    if missing or not names:
        raise ParameterError(f"no group {', '.join(map(repr, missing)) or '(none named)'}; "
                             f"the stream's groups are {', '.join(known)}")
    return sorted({known.index(n) for n in names})


def subset_info(seq, chosen: list[int]):
    """The SequenceInfo of the output: the chosen groups' DOFs, in DOF order."""
    dofs = sorted(d for g in chosen for d in seq.groups[g].dofs)
    return replace(seq, dof_names=tuple(seq.dof_names[d] for d in dofs),
                   dof_kinds=tuple(seq.dof_kinds[d] for d in dofs),
                   dof_steps=tuple(seq.dof_steps[d] for d in dofs), skeleton=None)


class GroupSubsetDecoder(StreamDecoder):
    """A StreamDecoder that reconstructs only the groups numbered in ``chosen``."""

    def __init__(self, chosen: list[int], **kwargs):
        super().__init__(**kwargs)
        self.chosen = sorted(chosen)
        self.decoded_units = 0      # segment_data payloads decoded (for tools)
        self.skipped_units = 0      # segment_data payloads not decoded

    @property
    def output_dofs(self) -> int:
        return sum(len(self.seq.groups[g].dofs) for g in self.chosen) if self.seq else 0

    def feed(self, data: bytes) -> Frames:
        return Frames(self.output_dofs, super().feed(data).samples)

    def finish(self) -> Frames:
        return Frames(self.output_dofs, super().finish().samples)

    def _segment_data(self, unit) -> None:
        header, _ = self._parse(SEGMENT_DATA_HEADER, unit)
        if header["seg_group"] in self.chosen:
            self.decoded_units += 1
            return super()._segment_data(unit)
        # another group's unit: its header only (the index check reads it, 8.1.7)
        self.skipped_units += 1
        self.last_segment = (header["seg_group"], header["first_frame"], header["random_access"] == 1)

    def _groups(self):
        return [self.groups[g] for g in self.chosen]

    def _check_skew(self, unit) -> None:
        coded = [g.next_frame for g in self._groups() if g.next_frame > 0 or not self.join]
        if coded and max(coded) - min(coded) > self.seq.level.MaxGroupSkew:
            raise self._error(f"group frames differ by {max(coded) - min(coded)}, more than "
                              f"MaxGroupSkew {self.seq.level.MaxGroupSkew}", unit, "level")

    def _end_of_stream(self, unit) -> None:
        if unit.payload:
            raise self._error("end_of_stream payload is not empty", unit, "syntax")
        for g in self._groups():
            g.finish()
        ends = {g.next_frame for g in self._groups()}
        if len(ends) != 1 or 0 in ends or (self.seq.num_frames is not None and ends != {self.seq.num_frames}):
            raise self._error(f"the chosen groups end at frames {sorted(e - 1 for e in ends)}", unit, "syntax")
        self.ended = True

    def _take_frames(self):
        groups = self._groups()
        ready = min(g.available_until for g in groups) - self.frames_out
        if ready <= 0:
            return sample_array()
        order = sorted(d for g in groups for d in g.group.dofs)
        column = {d: i for i, d in enumerate(order)}
        D = len(order)
        self.frames_out += ready
        frames = sample_array(ready * D)
        for group in groups:
            part = group.take(ready)
            K = len(group.group.dofs)
            for j, dof in enumerate(group.group.dofs):
                frames[column[dof]::D] = part[j::K]
        return frames
