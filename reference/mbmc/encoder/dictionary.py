"""The layout's dictionary (informative, Annex C.12.3): which corpus motion it holds,
and which stretch of it predicts a block.

A dictionary (7.3.6) is a gesture table over every DOF of the layout. Here
its entries are ENTRY_LENGTH-frame stretches of the family's training
clips, cut end to end and picked evenly over all of them, as many as the
level allows (MaxGestureEntries, MaxTableSamples). A block predicts only
from the motion inside one entry (8.8.5), so each entry is stored from its
own first frame (it starts at 0) with rotations continuous inside it: the
values stay small and the prediction is unchanged.

The encoder looks for the stretch whose motion from its first frame is
nearest the block's motion from its last sample, in quantiser steps. The
full distance over every start of every entry would be (entries x starts x
lag x DOFs); it is first measured at three frames of the block (a quarter,
half way, the end), as one matrix-vector product with each start's motion
to those frames (made once per lag), then in full for the nearest
DICT_PROBED, and the best DICT_CANDIDATES are coded in full by the
transform coder.
"""

from __future__ import annotations

import numpy as np

from ..decoder.sequence import turn_samples
from ..errors import ParameterError
from ..syntax.levels import LEVELS

ENTRY_LENGTH = 64        # frames of an entry: MaxGestureLength at level 2, twice the longest lag
DICTIONARY_LEVEL = 2     # the level whose limits bound the dictionary's size
DICT_PROBED = 32         # starts measured in full after the three-frame probe
DICT_CANDIDATES = 4      # starts coded in full per block


def named_dictionary(params):
    """(M, L, D) values of the dictionary the named layout of ``params`` names (7.3.6), or None."""
    layout = params.layout
    return getattr(layout, "dictionary_values", None) if layout is not None else None


def has_entry(clips, length: int = ENTRY_LENGTH) -> bool:
    """Whether some clip is long enough for a dictionary entry of ``length`` frames."""
    return any(c.num_frames >= length for c in clips)


def max_entries(num_dofs: int, level: int = DICTIONARY_LEVEL, length: int = ENTRY_LENGTH) -> int:
    """The most entries of ``length`` frames a dictionary of ``num_dofs`` DOFs may hold at ``level``."""
    limits = LEVELS[level]
    return min(limits.MaxGestureEntries, limits.MaxTableSamples // (length * num_dofs))


def dictionary_entries(prepared_list, entries: int | None = None, length: int = ENTRY_LENGTH) -> np.ndarray:
    """(M, length, D) int64: M stretches of ``length`` frames of the clips, cut end to end, picked
    evenly over all of them; each from its first frame, rotations without jumps of a turn."""
    if not prepared_list:
        raise ParameterError("a dictionary needs training clips")
    first = prepared_list[0]
    turns = np.array([turn_samples(k, *s) for k, s in zip(first.kinds, first.steps)], dtype=np.float64)
    chunks = [p.samples[i:i + length] for p in prepared_list
              for i in range(0, p.num_frames - length + 1, length)]
    if not chunks:
        raise ParameterError(f"no training clip has {length} frames for a dictionary entry")
    wanted = max_entries(len(turns), length=length) if entries is None else entries
    if wanted < 1:
        raise ParameterError(f"a dictionary needs at least one entry, got {wanted}")
    picked = np.unique(np.linspace(0, len(chunks) - 1, min(wanted, len(chunks))).round().astype(int))
    return np.stack([_from_first_frame(chunks[i].astype(np.int64), turns) for i in picked])


def _from_first_frame(chunk: np.ndarray, turns: np.ndarray) -> np.ndarray:
    """The chunk minus its first frame, each rotation moved by whole turns to within half a
    turn of the frame before (turn 0: a translation, never moved)."""
    step = np.diff(chunk, axis=0).astype(np.float64)
    safe = np.where(turns > 0, turns, 1.0)
    step -= np.where(turns > 0, np.round(step / safe) * turns, 0.0)
    out = np.zeros_like(chunk)
    out[1:] = np.cumsum(np.rint(step).astype(np.int64), axis=0)
    return out


class DictionarySearch:
    """The stretches of one group's dictionary (M, L, K) nearest a block's motion."""

    def __init__(self, entries: np.ndarray, step: np.ndarray):
        self.entries = entries.astype(np.int64)
        self.length = entries.shape[1]
        self.flat = self.entries.reshape(-1, entries.shape[2]).astype(np.float64)
        self.weight = 1.0 / step
        self._probes: dict = {}

    def candidates(self, moved: np.ndarray, lag: int, count: int = DICT_CANDIDATES) -> list:
        """((entry, offset), prediction) of the ``count`` nearest starts: prediction (lag, K)
        as the decoder forms it (8.8.5), moved (lag, K) the block's motion from its last sample."""
        starts, probe, motion, norms = self._probe(lag)
        # |a - b|^2 = |a|^2 - 2 a.b + |b|^2 over the probed frames, weighted: one product per block
        target = (moved[probe] * self.weight).ravel()
        err = norms - 2.0 * (motion @ target)
        near = starts[np.argsort(err, kind="stable")[:DICT_PROBED]]
        full = np.array([(((self.flat[s + 1:s + 1 + lag] - self.flat[s] - moved) * self.weight) ** 2).sum()
                         for s in near])
        # a stretch that leaves more to code than no prediction at all is not worth coding in full
        still = float(((moved * self.weight) ** 2).sum())
        out = []
        for n in np.argsort(full, kind="stable")[:count]:
            if full[n] >= still:
                break
            entry, offset = divmod(int(near[n]), self.length)
            frames = self.entries[entry]
            out.append(((entry, offset), frames[offset + 1:offset + 1 + lag] - frames[offset]))
        return out

    def _probe(self, lag: int):
        """Every start of a lag-frame stretch, the probed frames, each start's weighted motion to
        them (starts, 3 K) and its squared norm; made once per lag (a coder meets a few lags)."""
        if lag not in self._probes:
            m = self.entries.shape[0]
            starts = (np.arange(m)[:, None] * self.length + np.arange(self.length - lag)[None]).ravel()
            probe = sorted({max(0, lag // 4 - 1), max(0, lag // 2 - 1), lag - 1})
            base = self.flat[starts]
            motion = np.concatenate([(self.flat[starts + 1 + i] - base) * self.weight for i in probe], axis=1)
            self._probes[lag] = starts, probe, motion, (motion ** 2).sum(axis=1)
        return self._probes[lag]


def dictionary_payload(entries: np.ndarray) -> bytes:
    """The gesture_table payload of a dictionary (7.3.6: group 0, every DOF of the layout)."""
    from .stream_writer import gesture_table_payload
    return gesture_table_payload(0, entries, DICTIONARY_LEVEL)


def dictionary_needs(values: np.ndarray | None) -> dict:
    """The level limits a stream whose layout names this (M, L, D) dictionary must allow (7.3.6)."""
    if values is None:
        return {}
    m, length, d = values.shape
    return {"MaxGestureEntries": m, "MaxGestureLength": length, "MaxTableSamples": m * length * d}
