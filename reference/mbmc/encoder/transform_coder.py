"""Transform-mode coding of one group (informative, Annex C.12).

Blocks of ``block`` frames, each DOF predicted from its last decoded sample
and its residual transformed by the normative DST-VII basis (B.3). The
levels, in units of the DOF's step QStep(base_qp + DofQpOffset) / 8
samples, come from RDOQ (``rdoq``) priced by the group's contexts
(``rate_model``), or with mu 0 from a dead-zone quantiser. The coding runs
in closed loop: every block is
predicted from the reconstruction the normative decoder will make of the
one before, computed here with exact integer arithmetic (the same sums,
roundings and clips as :func:`mbmc.decoder.transform.transform_dof`;
``tests/test_transform_mode.py`` checks the two agree).

Random access points restart the prediction from the DOF defaults, so a
decoder can start there; they cost the initial levels and a fresh set of
contexts, which is what ``--rap-interval`` trades.

Long-term prediction (8.8.4, Annex C.12): where the group has coded a
block's length since its random access point, each block also tries the
distances T whose copied motion leaves the smallest residual (a proxy: the
residual's energy in steps, before the transform) and keeps the one of least
D + mu R, or none. The distances are searched in the encoder's own
reconstruction since the random access point, exactly the frames the
decoder will hold.

Dictionary prediction (8.8.5, Annex C.12.3): where the layout names a
dictionary, a block the group's past does not predict also tries the
stretches of the dictionary nearest its motion (``dictionary``) and keeps
the one of least D + mu R, the flag, entry and offset priced with the rest.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..decoder.constant_tables import BASIS_BITS, TRANSFORM_BASIS
from ..decoder.segments import KIND_TRANSFORM
from ..decoder.transform import INITIAL_LTP_DISTANCE, MAX_LTP_DISTANCE, QSTEP_BITS, QStep, TransformSize
from ..syntax.levels import SAMPLE_MAX, SAMPLE_MIN
from .dictionary import DictionarySearch
from .rate_model import RateModel
from .rdoq import rd_levels
from .stream_writer import CodedSegment

DEFAULT_BLOCK = 32
DEFAULT_DEADZONE = 0.12   # rounding offset 0.5 - DEADZONE (0.12 measured 0.4-0.7 % BD-rate better than 0.22 and 0.30)
LTP_CANDIDATES = 3        # distances coded in full per block, the best by the residual-energy proxy
DICT_BIAS_BITS = 0.0      # bits charged a dictionary prediction in the decision beyond its syntax (0: none)


@dataclass
class TransformCoded:
    """One group: (frame, initial levels) per random access point, segments, reconstruction."""
    initial: list[tuple[int, list[int]]]
    segments: list[CodedSegment]
    reconstruction: np.ndarray       # (frames, K) int64, what the decoder outputs


def _basis(n: int) -> np.ndarray:
    return np.array(TRANSFORM_BASIS[n], dtype=np.int64)


def _round2(x: np.ndarray, n: int) -> np.ndarray:
    return (x + (1 << (n - 1))) >> n


def quantise_initial(values: np.ndarray, defaults: np.ndarray, qstep8: np.ndarray) -> tuple[list[int], np.ndarray]:
    """Levels of an initial sample and the sample the decoder rebuilds from them (9.9.2)."""
    levels = np.rint((values - defaults) * 8 / qstep8).astype(np.int64)
    rebuilt = np.clip(defaults + _round2(levels * qstep8, QSTEP_BITS), SAMPLE_MIN, SAMPLE_MAX)
    return [int(v) for v in levels], rebuilt


def code_block(target: np.ndarray, prev: np.ndarray, qstep8: np.ndarray, deadzone: float, mu: float = 0.0,
               pred: np.ndarray | None = None, rates=None):
    """Levels per DOF (trailing zeros dropped) and the decoder's samples for one block.

    target: (lag, K) samples; prev: (K,) last decoded samples; pred: (lag, K) the block's
    long-term prediction (8.8.4), added before the one clip of 8.8.3, or None; rates: the
    block's prices (rate_model.BlockRates) for RDOQ, or None for its formula."""
    lag = target.shape[0]
    n = TransformSize(lag)
    if pred is not None:
        target = target - pred
    padded = np.concatenate([target, np.repeat(target[-1:], n - lag, axis=0)]).astype(np.float64)
    basis = _basis(n)
    coeffs = (basis / (1 << BASIS_BITS)) @ (padded - prev)          # (N, K), in samples
    step = qstep8 / 8.0
    if mu > 0:
        levels = rd_levels(coeffs / step, mu, rates)
    else:
        magnitude = np.floor(np.abs(coeffs) / step + (0.5 - deadzone))
        levels = (np.sign(coeffs) * np.maximum(magnitude, 0)).astype(np.int64)
    scaled = levels * qstep8                                         # (N, K) exact integers
    residual = _round2(basis.T @ scaled, BASIS_BITS + QSTEP_BITS)[:lag]
    recon = np.clip(prev + (residual if pred is None else pred + residual), SAMPLE_MIN, SAMPLE_MAX)
    rows = []
    for j in range(levels.shape[1]):
        nz = np.flatnonzero(levels[:, j])
        count = int(nz[-1]) + 1 if nz.size else 0
        rows.append(tuple(int(v) for v in levels[:count, j]))
    return tuple(rows), recon


def code_transform_group(samples: np.ndarray, qstep8: np.ndarray, defaults: np.ndarray,
                         block: int = DEFAULT_BLOCK, rap_frames: tuple[int, ...] = (),
                         deadzone: float = DEFAULT_DEADZONE, mu: float = 0.0, split_mu: float = 0.0,
                         min_block: int = 8, ltp: bool = True, dictionary: np.ndarray | None = None) -> TransformCoded:
    """Code a group's (frames, K) samples; random access points at frame 0 and ``rap_frames``;
    ``dictionary``: the layout dictionary's (M, L, K) values of the group's DOFs (7.3.6), or None."""
    frames = samples.shape[0]
    samples = samples.astype(np.int64)
    raps = sorted({0, *[f for f in rap_frames if 0 < f < frames - 1]})
    recon = np.empty_like(samples)
    initial, segments = [], []
    coder = _BlockCoder(samples, qstep8, deadzone, mu, split_mu or mu, min_block if split_mu > 0 else block, ltp,
                        dictionary)
    for i, start in enumerate(raps):
        end = raps[i + 1] if i + 1 < len(raps) else frames - 1
        levels, prev = quantise_initial(samples[start], defaults, qstep8)
        initial.append((start, levels))
        if start == 0:
            recon[0] = prev
        coder.random_access(start, end, prev)
        frame = start
        while frame < end:
            lag = min(block, end - frame)
            _, blocks = coder.best_split(frame, lag)
            for coded in blocks:
                coder.commit(frame, coded)
                recon[frame + 1:frame + 1 + coded.lag] = coded.out
                segments.append(CodedSegment(KIND_TRANSFORM, coded.lag, levels=coded.rows, distance=coded.distance,
                                             dictionary=coded.dictionary))
                coder.rate.commit(segments[-1])
                frame += coded.lag
    return TransformCoded(initial, segments, recon)


@dataclass
class _Block:
    lag: int
    rows: tuple
    out: np.ndarray
    distance: int = 0
    dictionary: tuple = ()   # (entry, offset) of a dictionary prediction (8.8.5)


class _BlockCoder:
    """The closed loop of one group: the decoder's samples since the random access point
    (``hist[0]`` its initial sample), from which blocks are predicted and split."""

    def __init__(self, samples, qstep8, deadzone, mu, split_mu, min_block, ltp, dictionary=None):
        self.samples, self.qstep8, self.deadzone, self.mu = samples, qstep8, deadzone, mu
        self.split_mu, self.min_block, self.ltp = split_mu, min_block, ltp
        self.step = qstep8 / 8.0
        self.dictionary = dictionary
        self.search = DictionarySearch(dictionary, self.step) if dictionary is not None else None

    def random_access(self, start: int, end: int, prev: np.ndarray) -> None:
        self.start = start
        self.hist = np.empty((end - start + 1, self.samples.shape[1]), dtype=np.int64)
        self.hist[0] = prev
        self.prev_distance = INITIAL_LTP_DISTANCE   # 9.9.4: the decoder's, at the random access point
        self.rate = RateModel(self.samples.shape[1], self.dictionary)   # 9.9.1: fresh contexts at the point

    def commit(self, frame: int, coded: _Block) -> None:
        pos = frame - self.start
        self.hist[pos + 1:pos + 1 + coded.lag] = coded.out
        if coded.distance:
            self.prev_distance = coded.distance

    def best_split(self, frame: int, lag: int, after=None) -> tuple[float, list[_Block]]:
        """(cost, blocks): one block of ``lag`` frames, or its two halves (each split again),
        whichever costs less. after: the rate_model.History once the blocks provisionally
        coded before this one are, or None after the committed ones."""
        whole, coded = self.best_block(frame, lag, after)
        if lag < 2 * self.min_block or lag & (lag - 1):
            return whole, [coded]
        half, saved = lag // 2, self.prev_distance
        c1, b1 = self.best_split(frame, half, after)
        f = frame
        history = after or self.rate.history()
        for b in b1:              # provisional: the second half predicts from these samples
            self.commit(f, b)
            f += b.lag
            history = history.after(b.rows)
        c2, b2 = self.best_split(frame + half, half, history)
        self.prev_distance = saved   # the caller commits the blocks it keeps
        if c1 + c2 < whole:
            return c1 + c2, b1 + b2
        return whole, [coded]

    def best_block(self, frame: int, lag: int, after=None) -> tuple[float, _Block]:
        """The block without prediction, predicted from the best of the candidate distances, or
        from the best of the dictionary's candidate stretches."""
        pos = frame - self.start
        prev = self.hist[pos]
        target = self.samples[frame + 1:frame + 1 + lag]
        rates = self.rate.block_rates(TransformSize(lag), after)
        available = min(pos, MAX_LTP_DISTANCE)
        flag = available >= lag    # 9.9.4: the decoder reads ltp_flag
        no_ltp = self.split_mu * self.rate.ltp_bits(0, 0) if flag else 0.0
        rows, out = code_block(target, prev, self.qstep8, self.deadzone, self.mu, rates=rates)
        cost = block_cost(target, out, rows, self.qstep8, self.split_mu, rates)
        best = (cost + no_ltp + self.split_mu * self.rate.dictionary_bits(lag, False), _Block(lag, rows, out))
        if self.ltp and flag:
            for distance, pred in self.candidates(pos, lag, target - prev, available):
                best = self._better(best, target, prev, pred, rates,
                                    self.rate.ltp_bits(distance, self.prev_distance), lag, distance=distance)
        if self.search is not None and self.search.length > lag:
            for source, pred in self.search.candidates((target - prev).astype(np.float64), lag):
                best = self._better(best, target, prev, pred, rates, self.rate.ltp_bits(0, 0) if flag else 0.0,
                                    lag, dictionary=source)
        return best

    def _better(self, best, target, prev, pred, rates, syntax_bits: float, lag: int, **source):
        """best, or the block coded after ``pred`` with its prediction syntax, if that costs less."""
        if source.get("dictionary"):
            syntax_bits += self.rate.dictionary_bits(lag, True) + DICT_BIAS_BITS
        rows, out = code_block(target, prev, self.qstep8, self.deadzone, self.mu, pred, rates)
        cost = block_cost(target, out, rows, self.qstep8, self.split_mu, rates) + self.split_mu * syntax_bits
        return (cost, _Block(lag, rows, out, **source)) if cost < best[0] else best

    def candidates(self, pos: int, lag: int, moved: np.ndarray, available: int):
        """(T, prediction) of the LTP_CANDIDATES distances lag .. available whose copied motion
        (8.8.4) is nearest ``moved``, the block's motion from its last sample, in steps."""
        # windows[s] = hist[s .. s + lag], s = pos - T: the frame T back and the lag after it
        first = pos - available
        windows = np.lib.stride_tricks.sliding_window_view(self.hist[first:pos + 1], lag + 1, axis=0)
        windows = windows[:available - lag + 1]                       # s = first .. pos - lag
        preds = windows[:, :, 1:] - windows[:, :, :1]                 # (S, K, lag)
        err = ((moved.T[None] - preds) / self.step[None, :, None]) ** 2
        order = np.argsort(err.sum(axis=(1, 2)), kind="stable")[:LTP_CANDIDATES]
        return [(pos - (first + int(s)), preds[s].T) for s in order]


def qstep8_of(qps) -> np.ndarray:
    return np.array([QStep(int(q)) for q in qps], dtype=np.int64)


SEGMENT_BITS = 4.0   # model bits of a segment's own syntax (kind, lag)


def block_cost(target, out, rows, qstep8, split_mu: float, rates=None) -> float:
    """D + mu R of one coded block: squared error in steps, bits of its levels (priced by
    ``rates``, a rate_model.BlockRates, or by the formula of rdoq)."""
    from .rdoq import count_bits, level_bits
    step = qstep8 / 8.0
    d = float(np.sum(((target - out) / step) ** 2))
    r = SEGMENT_BITS
    if rates is not None:
        return d + split_mu * (r + rates.bits(rows))
    for row in rows:
        r += 0.3 + float(count_bits(len(row)))
        if row:
            r += float(np.sum(level_bits(np.abs(np.array(row)))))
    return d + split_mu * r
