"""The MOTION block of a BVH file: frame lines into a frames x DOFs array.

Most of a BVH file is frame lines, so this is where memory goes. Lines are
taken one at a time (from an open file they are never all in memory),
converted with numpy a block of values at a time, and written into one
preallocated float64 array: the peak is about the array (8 bytes a value)
plus one block, not a list of every token (which costs about 60 bytes a
value).

The ``Frames:`` header is never trusted for allocation: the array holds
at most as many frames as the input's size allows (a frame line takes at
least two characters a value) and grows if that were ever wrong.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterator

import numpy as np

from ..errors import BvhError

# A decimal number as BVH files write it. Python's float() also takes
# "nan", "inf" and "1_000"; none of those belong in a BVH file.
NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")
# Characters a MOTION block made only of decimal numbers can contain.
_NOT_NUMERIC_CHARS = str.maketrans("", "", "0123456789eE+-. \t\n")
# Values converted per numpy call: big enough to amortise the call, small
# enough that the block's token strings (~60 bytes each) stay a few MB.
BLOCK_VALUES = 1 << 13


def parse_number(token: str, what: str, path: str | None, line: int) -> float:
    if not NUMBER.fullmatch(token):
        raise BvhError(f"{what}: expected a number, found {token!r}", path=path, line=line)
    value = float(token)
    if not math.isfinite(value):
        raise BvhError(f"{what}: {token!r} is too large to be a finite number",
                       path=path, line=line)
    return value


class FrameTable:
    """Frames x DOFs values, filled a block of frame lines at a time."""

    def __init__(self, num_dofs: int, declared: int, frames_line: int, input_chars: int,
                 path: str | None):
        self.num_dofs = num_dofs
        self.declared = declared
        self.frames_line = frames_line
        self.path = path
        capacity = min(declared, input_chars // (2 * num_dofs) + 1)
        self.values = np.empty((capacity, num_dofs), dtype=np.float64)
        self.rows = 0
        self.block_tokens: list[str] = []
        self.block_lines: list[tuple[int, str]] = []

    def add_line(self, number: int, text: str, tokens: list[str]) -> None:
        if len(tokens) != self.num_dofs:
            raise BvhError(f"frame line has {len(tokens)} values, expected {self.num_dofs} "
                           f"(one per channel)", path=self.path, line=number)
        if self.rows + len(self.block_lines) >= self.declared:
            raise BvhError(f"frame line {self.declared + 1} is beyond Frames: {self.declared} "
                           f"(line {self.frames_line})", path=self.path, line=number)
        self.block_tokens += tokens
        self.block_lines.append((number, text))
        if len(self.block_tokens) >= BLOCK_VALUES:
            self.flush()

    def flush(self) -> None:
        if not self.block_lines:
            return
        block = self._convert()
        end = self.rows + len(block)
        if end > len(self.values):   # cannot happen by the size bound; grow rather than fail
            self.values = np.resize(self.values, (max(end, 2 * len(self.values)), self.num_dofs))
        self.values[self.rows:end] = block
        self.rows = end
        self.block_tokens, self.block_lines = [], []

    def finish(self) -> np.ndarray:
        self.flush()
        if self.declared > self.rows:
            raise BvhError(f"Frames: says {self.declared} but only {self.rows} frame lines follow "
                           f"(file truncated?)", path=self.path, line=self.frames_line)
        return self.values[:self.rows]

    def _convert(self) -> np.ndarray:
        """The block as numbers; only digits, signs, '.' and 'e' take the
        fast path, anything else is explained line by line."""
        values = None
        if not "".join(self.block_tokens).translate(_NOT_NUMERIC_CHARS):
            try:
                values = np.array(self.block_tokens, dtype=np.float64)
            except ValueError:
                values = None
        if values is None or not np.isfinite(values).all():
            self._explain_bad_number()
        return values.reshape(len(self.block_lines), self.num_dofs)

    def _explain_bad_number(self) -> None:
        """Find the first value that is not a finite decimal number and raise."""
        for number, text in self.block_lines:
            for column, token in enumerate(text.split(), 1):
                parse_number(token, f"value {column}", self.path, number)
        # The fast path and this scan disagree: report it rather than guess.
        raise BvhError("MOTION block could not be converted to numbers", path=self.path,
                       line=self.block_lines[0][0])


def read_frame_lines(lines: Iterator[tuple[int, str]], table: FrameTable) -> np.ndarray:
    """Feed the numbered lines after ``Frame Time:`` to ``table``; blank lines are skipped."""
    for number, text in lines:
        tokens = text.split()
        if tokens:
            table.add_line(number, text, tokens)
    return table.finish()
