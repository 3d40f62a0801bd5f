"""Bits of transform levels as the group's contexts would code them (informative, Annex C.12).

RDOQ and the block decisions weigh distortion against rate. A fixed formula
(2 + 2 log2 m bits a level) is wrong where the adaptive contexts have learned
otherwise, and by a lot: measured on Bandai corpus clips at qp 52 .. 82, a
zero inside a count costs 2 to 4 bits, not the formula's 0.6, a last level of
magnitude 1 costs 1.2 to 1.8 bits, not 2, and a count of 0 after a block of
2 .. 7 levels 2 to 3.5 bits, not 0.3. So the encoder keeps a mirror of the
group's TransformState (the writer's contexts, previous levels and ``moved``
flags, updated with every block it commits) and prices each candidate with
the cost, -log2 p, of every bin it would code (9.7) under the contexts'
current p; the long-term prediction's flag and distance (9.9.4) are priced
the same way. The decoder does not depend on this: it is how the encoder
chooses levels, not what it codes.

Against the formula, at the same mu (0.12), the CTC's transform_layout goes
from -62.3 % to -63.6 % BD-rate against the anchor, every clip better
(``tools/ctc_variant.py``); the encoder spends about a tenth more time.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..decoder.conventions import CeilLog2
from ..decoder.transform import (COUNT_NO_PREVIOUS, COUNT_STILL, MAGNITUDE_CLASSES, NO_PREVIOUS, CountClass,
                                 LevelClass, TransformState)
from ..entropy.binarization import UVLC_MAX_PREFIX, UvlcModel
from ..entropy.context import PROB_ONE
from ..entropy.range_encoder import RangeEncoder
from .stream_writer import CodedSegment, DictionaryShape, write_transform_segment

TABLE_VALUES = 256   # uvlc values priced bin by bin; above, the prefix exactly and a bit per suffix bit
MAX_LEVELS = 32      # levels of a DOF's segment at most (the largest transform size, 8.8.2)
_K = np.floor(np.log2(np.arange(TABLE_VALUES) + 1)).astype(np.int64)   # prefix length of each value
_SUFFIX = {}                                                            # k: (values, their suffix bits)
for _k in range(1, int(_K[-1]) + 1):
    _rows = np.flatnonzero(_K == _k)
    _s = _rows + 1 - (1 << _k)
    _SUFFIX[_k] = (_rows, ((_s[:, None] >> (_k - 1 - np.arange(_k))[None]) & 1).astype(np.float64))
_LEVEL_CLASS = np.array([LevelClass(k) for k in range(MAX_LEVELS)])


def uvlc_costs(model: UvlcModel) -> np.ndarray:
    """Bits of uvlc values under ``model``'s contexts (9.7): entry v < TABLE_VALUES the
    value v bin by bin, entry TABLE_VALUES + k a value of prefix length k (its prefix
    exactly, each of its k suffix bits as 1 bit: the suffix of a long value is near-uniform)."""
    p0 = np.array([c.p for c in model.prefix], dtype=np.float64) / PROB_ONE
    ones = np.concatenate([[0.0], np.cumsum(-np.log2(1.0 - p0))])[:len(p0)]
    prefix = ones - np.log2(p0)                                   # prefix of length k, k = 0 .. 23
    table = prefix[_K]
    for k, (rows, bits) in _SUFFIX.items():
        q0 = np.array([c.p for c in model.suffix[k]], dtype=np.float64) / PROB_ONE
        table[rows] += bits @ -np.log2(1.0 - q0) + (1.0 - bits) @ -np.log2(q0)
    return np.concatenate([table, prefix + np.arange(len(p0))])


def price_index(values) -> np.ndarray:
    """Where uvlc_costs prices each value."""
    v = np.asarray(values, dtype=np.int64)
    return np.where(v < TABLE_VALUES, v, TABLE_VALUES + np.floor(np.log2(v + 1.0)).astype(np.int64))


def _nonzero_costs(costs: np.ndarray) -> np.ndarray:
    """Prices of a nonzero svlc's magnitude m (9.7: the uvlc of m - 1), indexed by m as
    price_index indexes (entry 0 impossible); long values keep their prefix length's entry,
    which over-prices m = 2^k - 1 (its uvlc has a prefix one bit shorter) by a bit or two."""
    out = costs.copy()
    out[0] = np.inf
    out[1:TABLE_VALUES] = costs[:TABLE_VALUES - 1]
    return out


@dataclass
class History:
    """What 9.9.1 conditions a DOF's next segment on: its previous segment's magnitudes
    (``levels``, (K, MAX_LEVELS), 0 past its count), its count, whether it has one, and moved."""
    levels: np.ndarray
    counts: np.ndarray
    has_previous: np.ndarray
    moved: np.ndarray

    @classmethod
    def of(cls, state: TransformState) -> "History":
        """The history a group's state holds (its prev_levels and moved)."""
        rows = [() if p is NO_PREVIOUS else p for p in state.prev_levels]
        has_previous = np.array([p is not NO_PREVIOUS for p in state.prev_levels], dtype=bool)
        return cls._of_rows(rows, has_previous, np.array(state.moved, dtype=bool))

    def after(self, rows) -> "History":
        """The history once a segment of ``rows`` is coded (9.9.3)."""
        counts = np.array([len(r) for r in rows], dtype=np.int64)
        return History._of_rows(rows, np.ones_like(self.has_previous), self.moved | (counts > 0))

    @staticmethod
    def _of_rows(rows, has_previous, moved) -> "History":
        levels = np.zeros((len(rows), MAX_LEVELS), dtype=np.int64)
        for j, row in enumerate(rows):
            levels[j, :len(row)] = np.abs(row)
        return History(levels, np.array([len(r) for r in rows], dtype=np.int64), has_previous, moved)

    def count_contexts(self) -> np.ndarray:
        """CountContext of 9.9.1 for every DOF."""
        classes = np.array([CountClass(int(c)) for c in self.counts])
        return np.where(~self.has_previous, COUNT_NO_PREVIOUS, np.where(~self.moved, COUNT_STILL, classes))

    def magnitude_classes(self, n: int) -> np.ndarray:
        """MagnitudeClass of 9.9.1 for coefficients k = 0 .. n - 1 of every DOF, (n, K)."""
        m = np.minimum(self.levels[:, :n].T, 2)
        return np.where(self.has_previous[None], m, MAGNITUDE_CLASSES - 1)


@dataclass
class BlockRates:
    """The prices of an n-point block's levels, from the group's contexts and the history.

    count: (K, W) price of each coeff_count of each DOF (its context chosen); level, last:
    (LevelClass, MagnitudeClass, W) tables of an svlc level and of a last level (a nonzero
    svlc) by magnitude, signs included, W the entries of uvlc_costs; level_class: (n,)
    LevelClass(k); magnitude_class: (n, K) MagnitudeClass of coefficient k of each DOF."""
    count: np.ndarray
    level: np.ndarray
    last: np.ndarray
    level_class: np.ndarray
    magnitude_class: np.ndarray

    def of(self, dofs) -> "BlockRates":
        """The prices of the DOFs ``dofs`` of the group alone."""
        return BlockRates(self.count[dofs], self.level, self.last, self.level_class, self.magnitude_class[:, dofs])

    def levels(self, magnitudes: np.ndarray, last: bool = False) -> np.ndarray:
        """Prices of magnitudes (..., n, K), as levels inside the count or as the last."""
        table = self.last if last else self.level
        return table[self.level_class[:, None], self.magnitude_class, price_index(magnitudes)]

    def counts(self, counts: np.ndarray) -> np.ndarray:
        """Prices of coeff_count values (..., K)."""
        return self.count[np.arange(self.count.shape[0]), price_index(counts)]

    def bits(self, rows) -> float:
        """Bits of every DOF's count and levels."""
        n = len(self.level_class)
        q = np.zeros((n, len(rows)), dtype=np.int64)
        for j, row in enumerate(rows):
            q[:len(row), j] = np.abs(row)
        counts = np.array([len(r) for r in rows], dtype=np.int64)
        k = np.arange(n)[:, None]
        inside = np.where(k < counts[None] - 1, self.levels(q), 0.0)
        final = np.where(k == counts[None] - 1, self.levels(np.maximum(q, 1), last=True), 0.0)
        return float(self.counts(counts).sum() + inside.sum() + final.sum())


class RateModel:
    """The writer's TransformState of one group, mirrored in the encoder's closed loop."""

    def __init__(self, num_dofs: int, dictionary=None):
        self.state = TransformState(num_dofs)
        self.dictionary = dictionary    # (M, L, K) values of the layout's dictionary, or None
        self._enc = RangeEncoder()   # codes the mirror's bits; its bytes are never read
        self._tables = None
        self._history = None

    def commit(self, segment: CodedSegment) -> None:
        """Code ``segment`` into the mirror, as the writer will code it into the stream."""
        write_transform_segment(self._enc, self.state, segment, DictionaryShape.of(self.dictionary))
        self._tables = None
        self._history = None

    def history(self) -> History:
        """The History of the committed segments (History.of the mirror's state), made once
        per kept block however many candidates are priced after it."""
        if self._history is None:
            self._history = History.of(self.state)
        return self._history

    def tables(self):
        """(count, level, last, distance) price tables of every model, from the contexts'
        current p (distance: the svlc of ltp_distance_delta, its sign included)."""
        if self._tables is None:
            s = self.state
            sign = np.where(np.arange(TABLE_VALUES + UVLC_MAX_PREFIX) > 0, 1.0, 0.0)
            count = np.stack([uvlc_costs(m) for m in s.count])
            level = np.stack([np.stack([uvlc_costs(m.magnitude) + sign for m in row]) for row in s.level])
            last = np.stack([np.stack([_nonzero_costs(uvlc_costs(m.magnitude)) + 1.0 for m in row])
                             for row in s.last])
            distance = uvlc_costs(s.ltp_distance.magnitude) + sign
            self._tables = count, level, last, distance
        return self._tables

    def ltp_bits(self, distance: int, prev_distance: int) -> float:
        """Bits of a segment's long-term prediction syntax (9.9.4) where the decoder reads it:
        ltp_flag, and for a distance above 0 its difference from ``prev_distance``."""
        p0 = self.state.ltp_flag[self.state.prev_ltp_flag].p / PROB_ONE
        if distance == 0:
            return float(-np.log2(p0))
        delta = distance - prev_distance
        return float(-np.log2(1.0 - p0)) + float(self.tables()[3][price_index(abs(delta))])

    def dictionary_bits(self, lag: int, used: bool) -> float:
        """Bits of a segment's dictionary syntax (9.9.5) where the decoder reads it: dict_flag,
        and for a prediction its entry and offset (bypass bits, one each)."""
        if self.dictionary is None or self.dictionary.shape[1] <= lag:
            return 0.0
        p0 = self.state.dict_flag[self.state.prev_dict_flag].p / PROB_ONE
        if not used:
            return float(-np.log2(p0))
        m, length = self.dictionary.shape[:2]
        return float(-np.log2(1.0 - p0)) + CeilLog2(m) + CeilLog2(length - lag)

    def block_rates(self, n: int, history: History | None = None) -> BlockRates:
        """Prices for an n-point block after the committed segments, or after ``history``
        (that of blocks provisionally coded before it: the first half of a split)."""
        count, level, last, _ = self.tables()
        h = history or self.history()
        return BlockRates(count[h.count_contexts()], level, last, _LEVEL_CLASS[:n], h.magnitude_classes(n))
