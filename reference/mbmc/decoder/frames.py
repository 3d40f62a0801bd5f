"""Decoded frames as the decoder holds and outputs them (clause 8.7).

A frame is D samples; frames are kept frame-major in one array of 32-bit
integers. Samples are 24-bit (7.2), so int32 holds them exactly, and an
array holds a sample in 4 bytes where a list of Python ints takes 60 to
200: that is what bounds a decoder's memory by what one unit codes (A.3)
rather than by the length of the stream.

:class:`Frames` is the decoder's output: a sequence of frames (``len``,
indexing, slicing, iteration give frames as lists of ints) over the flat
``samples`` array, which the writers take without copying.
"""

from __future__ import annotations

from array import array

# The array type of samples: C int, 32 bits on every platform the project supports.
SAMPLE_TYPE = "i"
if array(SAMPLE_TYPE).itemsize != 4:  # pragma: no cover - no such platform is supported
    raise ImportError("the decoder needs a 32-bit C int for its sample arrays")


def sample_array(count: int = 0) -> array:
    """``count`` samples, all 0 (made by repetition: no temporary of the same size)."""
    return array(SAMPLE_TYPE, [0]) * count


def joined(batches: list[array]) -> array:
    """The batches one after another; a single non-empty batch is returned as it is."""
    full = [b for b in batches if b]
    if len(full) == 1:
        return full[0]
    out = sample_array()
    for b in full:
        out.extend(b)
    return out


class Frames:
    """Frames of ``dofs`` samples each, over one flat sample array."""

    __slots__ = ("dofs", "samples")

    def __init__(self, dofs: int, samples: array | None = None):
        self.dofs = dofs
        self.samples = samples if samples is not None else sample_array()

    def __len__(self) -> int:
        return len(self.samples) // self.dofs if self.dofs else 0

    def __getitem__(self, index):
        if isinstance(index, slice):
            start, stop, step = index.indices(len(self))
            if step != 1:
                raise ValueError("frames are sliced with step 1 only")
            stop = max(start, stop)
            return Frames(self.dofs, self.samples[start * self.dofs:stop * self.dofs])
        if index < 0:
            index += len(self)
        if not 0 <= index < len(self):
            raise IndexError("frame index out of range")
        return self.samples[index * self.dofs:(index + 1) * self.dofs].tolist()

    def __iter__(self):
        for i in range(len(self)):
            yield self[i]

    def extend(self, other) -> None:
        """Append frames: another Frames (the same D, or any D while this one is empty) or lists."""
        if isinstance(other, Frames):
            if not other.samples:
                return
            if self.samples and other.dofs != self.dofs:
                raise ValueError(f"frames of {other.dofs} samples added to frames of {self.dofs}")
            self.dofs = other.dofs
            self.samples.extend(other.samples)
        else:
            for row in other:
                self.samples.extend(row)

    def __iadd__(self, other) -> "Frames":
        self.extend(other)
        return self

    def __add__(self, other) -> "Frames":
        out = Frames(self.dofs, array(SAMPLE_TYPE, self.samples))
        out.extend(other)
        return out

    def __eq__(self, other) -> bool:
        if isinstance(other, Frames):
            return len(self) == len(other) and (not self.samples or
                                                (self.dofs == other.dofs and self.samples == other.samples))
        if isinstance(other, list):
            return list(self) == other
        return NotImplemented

    def rows(self) -> list[list[int]]:
        return list(self)
