"""The syntax-level stress generator: valid streams that do not come from the encoder.

A recipe (a JSON-able dict) fixes the shape of a stream; everything it leaves
open is drawn from ``random.Random(recipe["seed"])`` in one fixed order, so
the same recipe gives the same bytes. The generator writes unit payloads
with the declarative syntax and the encoder's low-level payload writers
(:mod:`mbmc.encoder.stream_writer`), never through ``encode()``, so it can
put every syntax element where the encoder never would: at the edges of its
legal range and down every decoding branch.

Recipe keys (all optional except ``seed``, ``profile``, ``level``):

=================== ==========================================================
num_dofs            int, or "max" (MaxDofs); default random 1..12
num_groups          int, or "max" (MaxGroups, at most num_dofs); default random
modes               list of group modes (0 posture, 1 gesture, 2 hybrid)
lag_bits            int, list per group, or "max"; default random
blend               int, "max" or "random" (gesture and hybrid groups)
num_coeffs          int, "max" or "random" (hybrid groups)
frames              total frame count (>= 2); default random 2..90
live                true: no frame count in the header
posture_entries     int, "max" or "random"; gesture_entries, gesture_length likewise
values              table values: random | small | extreme | constant
lags                random | max | min | sweep (1, 2, .. 2^lag_bits, repeating)
coeffs              random | max | zero | small
indices             random | run0 | runmax (long runs of one symbol)
fallback            random | never | always (gesture groups)
units_per_group     int (segment_data units per group); default 1..3
unknown_units       list of [unit_type, payload_length]
replace_tables      true: new tables for every table group mid-stream
reference_tables    true: tables by hash (table_ref), shipped in a table file
table_for_hybrid    true: hybrid groups get (unused) posture tables too
skeleton            none | random | all_channels
header              plain | extreme (frame rate, steps, names, offsets at their edges)
dof_steps           random | extreme | degree (every step 1 degree or length unit)
interleave          random | group (all units of group 0, then group 1, ...)
random_access       first (each group's first unit) | every (every segment_data unit) |
                    aligned (random access points at frames 0, R, 2R, .. in every group, R = rap_every;
                    no table replacement; all units of one interval before the next interval's)
rap_every           int, the interval R of random_access = aligned
index               true: an index unit listing the random access points after frame 0 (6.9)
=================== ==========================================================
"""

from __future__ import annotations

import copy

import random
from dataclasses import dataclass, field

import numpy as np

from ..decoder.decoder import TableLibrary, decode_stream
from ..decoder.segments import (KIND_FALLBACK, KIND_GESTURE, KIND_HYBRID, KIND_POSTURE, KIND_TRANSFORM,
                                MAX_COEFF_MAGNITUDE)
from ..encoder.stream_writer import (CodedSegment, GroupLayout, gesture_table_payload,
                                     posture_table_payload, segment_data_payload, table_ref_payload)
from ..entropy.binarization import UVLC_MAX_VALUE
from ..errors import ParameterError
from ..syntax.levels import (LEVELS, MODE_GESTURE, MODE_HYBRID, MODE_POSTURE, MODE_TRANSFORM, PROFILES,
                             SAMPLE_MAX, SAMPLE_MIN)
from ..syntax.structures import (STREAM_SIGNATURE, UNIT_END_OF_STREAM, UNIT_GESTURE_TABLE, UNIT_POSTURE_TABLE,
                                 UNIT_SEGMENT_DATA, UNIT_SEQUENCE_HEADER, UNIT_TABLE_REF)
from ..writer.units import build_unit
from ..decoder.sequence import MAX_HYBRID_LAG_BITS, MAX_TRANSFORM_LAG_BITS, ancestry
from ..decoder.transform import MAX_SCALED_COEFF, AvailableAfter, TransformSize, TransformState, QStep, dof_qp
from .builders import header_values, join, sequence_header

# Bytes kept free below MaxUnitSize for a unit's fixed parts.
_UNIT_MARGIN = 64


@dataclass
class Generated:
    """A generated stream, with the table file its table_ref units need."""
    stream: bytes
    tables: bytes | None = None          # a table file (signature + table units), or None
    library: TableLibrary = field(default_factory=TableLibrary)


@dataclass
class _Group:
    index: int
    mode: int
    dofs: list[int]
    kinds: list[int]
    lag_bits: int
    blend: int = 0
    coeff_steps: list[tuple[int, int]] = field(default_factory=list)
    tables: list[dict] = field(default_factory=list)   # per epoch: {"posture": arr, "gesture": arr}
    base_qp: int = 0
    qps: list[int] = field(default_factory=list)       # transform: each DOF's qp (8.8.1)
    transform_state: TransformState | None = None     # transform: contexts across units

    def layout(self) -> GroupLayout:
        return GroupLayout(f"g{self.index}", self.mode, self.dofs, self.lag_bits, self.blend, self.coeff_steps,
                           self.base_qp, self.kinds)


def generate(recipe: dict) -> Generated:
    """The stream of a stress recipe; the reference decoder must accept it."""
    out = _Generator(recipe).run()
    try:
        decode_stream(out.stream, library=out.library)
    except Exception as exc:  # a generated stream the reference rejects is a generator bug
        raise AssertionError(f"stress generator bug: recipe {recipe} gives a stream the reference "
                             f"decoder rejects: {exc}") from exc
    return out


class _Generator:
    def __init__(self, recipe: dict):
        self.r = recipe
        self.rng = random.Random(recipe["seed"])
        self.profile = recipe["profile"]
        self.level = recipe["level"]
        if self.profile not in PROFILES or self.level not in LEVELS:
            raise ParameterError(f"unknown profile {self.profile} or level {self.level}")
        self.L = LEVELS[self.level]

    def opt(self, key, default=None):
        return self.r.get(key, default)

    # -- layout ----------------------------------------------------------------
    def run(self) -> Generated:
        rng, L = self.rng, self.L
        joints, kinds = self._skeleton_and_kinds()
        num_dofs = len(kinds)
        groups = self._groups(num_dofs, kinds)
        frames = self.opt("frames") or rng.randint(2, 90)
        if not 2 <= frames <= L.MaxFrames:
            raise ParameterError(f"frames must be 2..{L.MaxFrames}")
        for g in groups:
            self._tables(g)
        hv = self._header(num_dofs, kinds, groups, frames, joints)
        units: list[tuple[int, bytes]] = [(UNIT_SEQUENCE_HEADER, sequence_header(hv))]
        library = TableLibrary()
        table_units: list[tuple[int, bytes]] = []
        for g in groups:
            units += self._table_units(g, 0, library, table_units)
        if self.opt("random_access", "first") == "aligned":
            units += self._aligned_units(groups, frames)
        else:
            queues = [self._segment_units(g, frames, library, table_units) for g in groups]
            units += self._interleave(queues)
        units = self._insert_unknown(units)
        units.append((UNIT_END_OF_STREAM, b""))
        for t, p in units:
            if len(p) > L.MaxUnitSize:
                raise AssertionError(f"stress generator bug: a {t:#x} unit of {len(p)} bytes")
        tables = STREAM_SIGNATURE + b"".join(build_unit(t, p) for t, p in table_units) if table_units else None
        stream = join(units)
        if self.opt("index"):
            from ..encoder.index_writer import with_index
            stream = with_index(stream, self.level)
        return Generated(stream, tables, library)

    def _skeleton_and_kinds(self):
        rng, L = self.rng, self.L
        n = self.opt("num_dofs")
        n = L.MaxDofs if n == "max" else n or rng.randint(1, 12)
        style = self.opt("skeleton", "none")
        if style == "none":
            return None, [rng.randint(0, 1) for _ in range(n)]
        joints, kinds = [], []
        channel_types = list(range(6))
        while len(kinds) < n and len(joints) < L.MaxJoints:
            left = n - len(kinds)
            if style == "all_channels":
                count = min(len(joints) % 7, left) if len(joints) < 7 else min(rng.randint(0, 6), left)
            else:
                count = min(rng.randint(0, 6), left)
            if len(joints) == L.MaxJoints - 1:
                count = min(left, 6)
            chans = rng.sample(channel_types, count) if style != "all_channels" or len(joints) >= 7 \
                else channel_types[:count]
            kinds += [1 if c < 3 else 0 for c in chans]
            big = style == "all_channels" and len(joints) < 2
            off = [(-(1 << 31), (1 << 31) - 1, 0)[a] if big else rng.randint(-10 ** 6, 10 ** 6) for a in range(3)]
            end = [rng.randint(-(1 << 31), (1 << 31) - 1) for _ in range(3)] if rng.random() < 0.4 else None
            # BVH (depth-first) order: the parent is the previous joint, one of its ancestors, or none (7.3.4)
            chain = ancestry([{"joint_parent": j["parent"]} for j in joints], len(joints) - 1)
            joints.append({"name": f"j{len(joints)}", "parent": rng.choice(chain + [-1]),
                           "offset": off, "channels": chans, "end_site": end})
        if len(kinds) != n:
            raise ParameterError(f"a skeleton of at most {L.MaxJoints} joints cannot carry {n} DOFs")
        return joints, kinds

    def _groups(self, num_dofs: int, kinds: list[int]) -> list[_Group]:
        rng, L = self.rng, self.L
        count = self.opt("num_groups")
        count = min(L.MaxGroups, num_dofs) if count == "max" else count or rng.randint(1, min(4, num_dofs))
        allowed = sorted(PROFILES[self.profile][1])
        modes = self.opt("modes") or [rng.choice(allowed) for _ in range(count)]
        modes = (modes * count)[:count]
        order = list(range(num_dofs))
        rng.shuffle(order)
        cuts = sorted(rng.sample(range(1, num_dofs), count - 1)) if count > 1 else []
        parts = [order[a:b] for a, b in zip([0] + cuts, cuts + [num_dofs])]
        lag_opt = self.opt("lag_bits")
        groups = []
        for g, (mode, dofs) in enumerate(zip(modes, parts)):
            top = {MODE_HYBRID: min(L.MaxLagBits, MAX_HYBRID_LAG_BITS),
                   MODE_TRANSFORM: min(L.MaxLagBits, MAX_TRANSFORM_LAG_BITS)}.get(mode, L.MaxLagBits)
            if lag_opt == "max":
                lag_bits = top
            elif isinstance(lag_opt, list):
                lag_bits = lag_opt[g % len(lag_opt)]
            elif isinstance(lag_opt, int):
                lag_bits = lag_opt
            else:
                lag_bits = rng.randint(0, top)
            group = _Group(g, mode, dofs, [kinds[d] for d in dofs], min(lag_bits, top))
            if mode in (MODE_GESTURE, MODE_HYBRID):
                group.blend = self._choice_or_random("blend", L.MaxBlendLength, 0)
            if mode == MODE_TRANSFORM:
                group.base_qp = self._choice_or_random("base_qp", 127, 0)
            if mode == MODE_HYBRID:
                nc = self._choice_or_random("num_coeffs", L.MaxCoeffs, 1)
                group.coeff_steps = [self._coeff_step_pair() for _ in range(nc)]
            groups.append(group)
        return groups

    def _choice_or_random(self, key: str, top: int, bottom: int) -> int:
        value = self.opt(key, "random")
        if value == "max":
            return top
        if value == "random":
            return self.rng.randint(bottom, top)
        return int(value)

    def _coeff_step_pair(self) -> tuple[int, int]:
        if self.opt("dof_steps") == "extreme":
            return self.rng.choice([(1, 1 << 20), (1 << 20, 1), (1, 1), (1 << 20, 1 << 20)])
        return self.rng.randint(1, 1 << self.rng.randint(0, 12)), self.rng.randint(1, 1 << self.rng.randint(0, 12))

    def _header(self, num_dofs, kinds, groups, frames, joints) -> dict:
        rng = self.rng
        extreme = self.opt("header") == "extreme"
        if self.opt("dof_steps") == "extreme":
            steps = [rng.choice([(1, -12), (1 << 20, 6), (1, 0), (1 << 20, -12), (1, 1)]) for _ in range(num_dofs)]
        elif self.opt("dof_steps") == "degree":
            steps = [(1, 0)] * num_dofs   # 1 degree: TurnSamples 360, with exponent 0 (7.3.2)
        else:
            steps = [(rng.randint(1, 1000), rng.randint(-4, 0)) for _ in range(num_dofs)]
        if extreme:
            names = [("\u00e9" * 32) if i % 2 else f"d{i}" for i in range(num_dofs)]
            rate = rng.choice([(1 << 20, 1), (1, 1 << 20)])
            unit = "\u00b5" * 31 + "xx"   # 64 bytes of UTF-8
        else:
            names, rate, unit = None, (rng.choice([24, 30, 60, 120]), 1), "cm"
        offsets = [rng.choice([-64, 64, 0]) if extreme else rng.randint(-16, 16) for _ in range(num_dofs)]
        # dof_default_delta: with a skeleton, from the joint's offset for position channels (7.3.2)
        defaults = [rng.choice([SAMPLE_MIN, SAMPLE_MAX]) if extreme else rng.randint(-(1 << 12), 1 << 12)
                    for _ in range(num_dofs)]
        for g in groups:
            g.qps = [dof_qp(g.base_qp, offsets[d]) for d in g.dofs]
        return header_values(
            profile=self.profile, level=self.level, dof_kinds=kinds, dof_steps=steps,
            groups=[{"name": f"g{g.index}", "mode": g.mode, "dofs": g.dofs, "lag_bits": g.lag_bits,
                     "blend_length": g.blend, "coeff_steps": g.coeff_steps, "base_qp": g.base_qp,
                     "contiguous": bool(self.opt("contiguous"))
                     and g.dofs == list(range(g.dofs[0], g.dofs[0] + len(g.dofs)))}
                    for g in groups],
            num_frames=None if self.opt("live") else frames, frame_rate=rate, dof_names=names,
            length_unit=unit, joints=joints, qp_offsets=offsets, default_deltas=defaults)

    # -- tables ------------------------------------------------------------------
    def _tables(self, g: _Group) -> None:
        epochs = 2 if self.opt("replace_tables") else 1
        needs_posture = g.mode in (MODE_POSTURE, MODE_GESTURE) or self.opt("table_for_hybrid")
        for _ in range(epochs):
            t = {}
            if needs_posture:
                t["posture"] = self._table_values(g, self._entries("posture_entries", g, 1), 1)
            if g.mode == MODE_GESTURE:
                length = self._gesture_length(g)
                t["gesture"] = self._table_values(g, self._entries("gesture_entries", g, length), length)
            g.tables.append(t)

    def _entries(self, key: str, g: _Group, length: int) -> int:
        L = self.L
        top = L.MaxPostureEntries if key == "posture_entries" else L.MaxGestureEntries
        per_entry = len(g.dofs) * length
        top = min(top, L.MaxTableSamples // per_entry, (L.MaxUnitSize - _UNIT_MARGIN) * 8 // (per_entry * 24 + 1))
        value = self.opt(key, "random")
        if value == "max":
            return top
        if value == "random":
            return self.rng.randint(1, min(top, 40))
        return min(int(value), top)

    def _gesture_length(self, g: _Group) -> int:
        value = self.opt("gesture_length", "random")
        if value == "max":
            return self.L.MaxGestureLength
        if value == "random":
            return self.rng.randint(2, 12)
        return int(value)

    def _table_values(self, g: _Group, entries: int, length: int) -> np.ndarray:
        rng = self.rng
        style = self.opt("values", "random")
        k = len(g.dofs)
        arr = np.zeros((entries, length, k), dtype=np.int64)
        for j in range(k):
            if style == "constant":
                arr[:, :, j] = rng.randint(SAMPLE_MIN, SAMPLE_MAX)
                continue
            if style == "extreme":
                pick = [SAMPLE_MIN, SAMPLE_MAX, SAMPLE_MIN + 1, SAMPLE_MAX - 1, 0]
                col = [rng.choice(pick) if rng.random() < 0.7 else rng.randint(SAMPLE_MIN, SAMPLE_MAX)
                       for _ in range(entries * length)]
                if entries * length >= 2:   # both ends in every column: column_bits 24
                    col[0], col[-1] = SAMPLE_MIN, SAMPLE_MAX
            elif style == "small":
                col = [rng.randint(-200, 200) for _ in range(entries * length)]
            else:
                centre = rng.randint(-(1 << 20), 1 << 20)
                spread = 1 << rng.randint(0, 16)
                col = [max(SAMPLE_MIN, min(SAMPLE_MAX, centre + rng.randint(-spread, spread)))
                       for _ in range(entries * length)]
            arr[:, :, j] = np.array(col, dtype=np.int64).reshape(entries, length)
        return arr[:, 0, :] if length == 1 else arr

    def _table_units(self, g: _Group, epoch: int, library: TableLibrary, table_units: list) -> list:
        out = []
        t = g.tables[epoch]
        for unit_type, key, build in ((UNIT_POSTURE_TABLE, "posture", posture_table_payload),
                                      (UNIT_GESTURE_TABLE, "gesture", gesture_table_payload)):
            if key not in t:
                continue
            payload = build(g.index, t[key], self.level)
            if self.opt("reference_tables"):
                table_units.append((unit_type, payload))
                out.append((UNIT_TABLE_REF, table_ref_payload(unit_type, library.add(unit_type, payload))))
            else:
                out.append((unit_type, payload))
        return out

    # -- segments ------------------------------------------------------------------
    def _lags(self, g: _Group, total: int) -> list[int]:
        rng, style = self.rng, self.opt("lags", "random")
        top = 1 << g.lag_bits
        lags, left, i = [], total, 0
        while left > 0:
            if style == "max":
                lag = top
            elif style == "min":
                lag = 1
            elif style == "sweep":
                lag = i % top + 1
            else:
                lag = rng.randint(1, top)
            lag = min(lag, left)
            lags.append(lag)
            left -= lag
            i += 1
        return lags

    def _segment_units(self, g: _Group, frames: int, library: TableLibrary, table_units: list) -> list:
        rng, L = self.rng, self.L
        lags = self._lags(g, frames - 1)
        count = self.opt("units_per_group") or rng.randint(1, 3)
        count = max(1, min(count, len(lags)))
        if len(g.tables) > 1:
            count = max(count, 2)
        count = min(max(count, -(-len(lags) // L.MaxSegmentsPerUnit)), len(lags))
        cuts = sorted(rng.sample(range(1, len(lags)), count - 1)) if count > 1 else []
        chunks = [lags[a:b] for a, b in zip([0] + cuts, cuts + [len(lags)])]
        replace_at = len(chunks) // 2 if len(g.tables) > 1 and len(chunks) > 1 else None
        units, frame, epoch = [], 0, 0
        for c, chunk in enumerate(chunks):
            if c == replace_at:
                epoch = 1
                units += self._table_units(g, 1, library, table_units)
            units += self._chunk_units(g, epoch, frame, chunk, first=c == 0)
            frame += sum(chunk)
        return units

    def _aligned_units(self, groups: list[_Group], frames: int) -> list:
        """Every group's units with random access points at frames 0, R, 2R, .. (8.1.5).
        Each group's interval is cut into units of at most ALIGNED_UNIT_FRAMES frames; an
        interval's units go in the order of their first frames (groups at one frame in
        random order), all before the next interval's."""
        every = self.opt("rap_every")
        if not isinstance(every, int) or every < 1:
            raise ParameterError(f"rap_every must be a whole number >= 1, not {every!r}")
        units = []
        for start in range(0, frames - 1, every):
            length = min(every, frames - 1 - start)
            tagged = []
            for g in groups:
                frame, piece = start, []
                lags = self._lags(g, length)
                for i, lag in enumerate(lags):
                    piece.append(lag)
                    if sum(piece) >= ALIGNED_UNIT_FRAMES or len(piece) == self.L.MaxSegmentsPerUnit \
                            or i == len(lags) - 1:
                        tagged += [(frame, self.rng.random(), u)
                                   for u in self._chunk_units(g, 0, frame, piece, first=frame == start)]
                        frame += sum(piece)
                        piece = []
            units += [u for _, _, u in sorted(tagged, key=lambda t: t[:2])]
        return units

    def _chunk_units(self, g: _Group, epoch: int, first_frame: int, lags: list[int], *, first: bool) -> list:
        """One segment_data unit, split in two when it would exceed MaxUnitSize."""
        t = g.tables[epoch]
        p_n = len(t["posture"]) if "posture" in t else 0
        g_n = len(t["gesture"]) if "gesture" in t else 0
        rap = first or self.opt("random_access", "first") == "every"
        # 9.9.4: the frames a long-term prediction may reach back, as the decoder counts them
        available = 0 if rap or g.transform_state is None else g.transform_state.available
        segments = []
        for lag in lags:
            segments.append(self._segment(g, lag, p_n, g_n, available))
            available = AvailableAfter(available, lag)
        initial_index = initial_values = None
        if rap:
            if g.mode == MODE_TRANSFORM:
                initial_values = [self._level(q) for q in g.qps]
                g.transform_state = TransformState(len(g.dofs))
            elif g.mode == MODE_HYBRID:
                initial_values = self._initial_values(g)
            else:
                initial_index = self._index(p_n)
        # a copy of the contexts to code the halves from if the unit is too large; the units
        # of random_access = aligned are short, and the final size check catches one that is not
        aligned = self.opt("random_access", "first") == "aligned"
        saved = None if aligned or len(lags) == 1 else copy.deepcopy(g.transform_state)
        payload = segment_data_payload(g.index, g.layout(), first_frame, self.level, segments, p_n, g_n,
                                       initial_index=initial_index, initial_values=initial_values,
                                       random_access=rap, transform_state=g.transform_state)
        if len(payload) <= self.L.MaxUnitSize or saved is None:
            return [(UNIT_SEGMENT_DATA, payload)]
        half = len(lags) // 2
        g.transform_state = saved
        return (self._chunk_units(g, epoch, first_frame, lags[:half], first=first)
                + self._chunk_units(g, epoch, first_frame + sum(lags[:half]), lags[half:], first=False))

    def _index(self, n: int) -> int:
        style = self.opt("indices", "random")
        if style == "run0":
            return 0
        if style == "runmax":
            return n - 1
        return self.rng.randrange(n)

    def _segment(self, g: _Group, lag: int, p_n: int, g_n: int, available: int = 0) -> CodedSegment:
        if g.mode == MODE_POSTURE:
            return CodedSegment(KIND_POSTURE, lag, self._index(p_n))
        if g.mode == MODE_GESTURE:
            style = self.opt("fallback", "random")
            fallback = style == "always" or (style == "random" and self.rng.random() < 0.3)
            if fallback:
                return CodedSegment(KIND_FALLBACK, lag, self._index(p_n))
            return CodedSegment(KIND_GESTURE, lag, self._index(g_n))
        if g.mode == MODE_TRANSFORM:
            size = TransformSize(lag)
            counts = [self.rng.choice([0, size, self.rng.randint(0, size)]) for _ in g.dofs]
            rows = tuple(self._trimmed([self._level(q) for _ in range(c)]) for c, q in zip(counts, g.qps))
            distance = 0
            if available >= lag and self.rng.random() < 0.5:   # 8.8.4: the nearest, the farthest, any
                distance = self.rng.choice([lag, available, self.rng.randint(lag, available)])
            return CodedSegment(KIND_TRANSFORM, lag, levels=rows, distance=distance)
        count = min(len(g.coeff_steps), lag + 1)
        rows = tuple(tuple(self._coeff(g.coeff_steps[k][kind]) for k in range(count)) for kind in g.kinds)
        return CodedSegment(KIND_HYBRID, lag, levels=rows)

    @staticmethod
    def _trimmed(levels: list[int]) -> tuple:
        # 9.9.3: a count ends at its last non-zero level, so trailing zeros are dropped
        while levels and levels[-1] == 0:
            levels = levels[:-1]
        return tuple(levels)

    def _level(self, qp: int) -> int:
        return self._coeff_limit(min(UVLC_MAX_VALUE, MAX_SCALED_COEFF // QStep(qp)))

    def _coeff(self, step: int) -> int:
        return self._coeff_limit(min(UVLC_MAX_VALUE, MAX_COEFF_MAGNITUDE // step))

    def _coeff_limit(self, top: int) -> int:
        rng, style = self.rng, self.opt("coeffs", "random")
        if style == "zero":
            return 0
        if style == "max":
            return rng.choice([top, -top])
        if style == "small":
            return rng.randint(-3, 3)
        return rng.randint(-1, 1) * rng.randint(0, min(top, 1 << rng.randint(0, 14)))

    def _initial_values(self, g: _Group) -> list[int]:
        if self.opt("values") == "extreme":
            return [self.rng.choice([SAMPLE_MIN, SAMPLE_MAX]) for _ in g.dofs]
        return [self.rng.randint(-(1 << 16), 1 << 16) for _ in g.dofs]

    # -- unit order ------------------------------------------------------------------
    def _interleave(self, queues: list[list]) -> list:
        if self.opt("interleave", "random") == "group":
            return [u for q in queues for u in q]
        queues = [list(q) for q in queues]
        out = []
        while any(queues):
            q = self.rng.choice([q for q in queues if q])
            out.append(q.pop(0))
        return out

    def _insert_unknown(self, units: list) -> list:
        for unit_type, length in self.opt("unknown_units", []):
            payload = bytes(self.rng.randrange(256) for _ in range(length))
            units.insert(self.rng.randint(1, len(units)), (unit_type, payload))
        return units


ALIGNED_UNIT_FRAMES = 64   # random_access = aligned: frames of a group's unit at most (a few segments more)


def random_recipe(profile: int, level: int, seed: int) -> dict:
    """A recipe for ``mbmc vectors``: a random mix of the generator's options."""
    rng = random.Random(f"recipe:{profile}:{level}:{seed}")
    recipe = {"seed": seed, "profile": profile, "level": level,
              "values": rng.choice(["random", "small", "extreme", "constant"]),
              "lags": rng.choice(["random", "random", "max", "min", "sweep"]),
              "coeffs": rng.choice(["random", "random", "max", "small"]),
              "indices": rng.choice(["random", "random", "run0", "runmax"]),
              "live": rng.random() < 0.2,
              "replace_tables": rng.random() < 0.3,
              "skeleton": rng.choice(["none", "random"]),
              "dof_steps": rng.choice(["random", "extreme"])}
    if rng.random() < 0.3:
        recipe["unknown_units"] = [[rng.choice([0x00, 0x07, 0x11, 0x7F, 0xFF]), rng.randint(0, 40)]]
    return recipe


__all__ = ["Generated", "generate", "random_recipe", "KIND_GESTURE", "KIND_FALLBACK", "KIND_HYBRID",
           "MODE_GESTURE"]
