"""The encoder (informative, Annex C): motion in, stream bytes out.

The reconstruction it reports is the normative decoder's output for the
stream it wrote (never a parallel float computation).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..decoder.decoder import TableLibrary, decode_stream
from ..decoder.transform import dof_qp
from ..errors import ParameterError
from ..io.decoded import skeleton_of
from ..motion.motion import Motion
from ..motion.skeleton import Skeleton
from ..syntax.levels import LEVELS, MODE_GESTURE, MODE_HYBRID, MODE_POSTURE, MODE_TRANSFORM, PROFILES
from ..syntax.structures import (UNIT_END_OF_STREAM, UNIT_GESTURE_TABLE, UNIT_LAYOUT, UNIT_POSTURE_TABLE,
                                 UNIT_SEGMENT_DATA, UNIT_SEQUENCE_HEADER, UNIT_TABLE_REF)
from ..syntax.units import split_units
from ..writer.units import build_unit
from .index_writer import with_index
from ..syntax.structures import STREAM_SIGNATURE
from .angles import circular_centres
from .dictionary import dictionary_needs, named_dictionary
from .gesture_coder import code_gesture_group, segmentation_params
from .hybrid_coder import code_hybrid_group, quality_steps
from .params import EncoderParams
from .posture_coder import code_posture_group
from .prepare import PreparedMotion, prepare, step_value
from .stream_writer import (GroupLayout, StreamLayout, gesture_table_payload, posture_table_payload,
                            segment_data_payload, sequence_header_payload, table_ref_payload)
from .tableset import LayoutSignature, TableSet
from .training import train_tables
from .skeleton_precision import coded_skeleton, skeleton_cost, skeleton_lambda
from .transform_coder import TransformCoded, code_transform_group, qstep8_of
from .transform_units import layout_fields, transform_units


@dataclass
class EncodeResult:
    stream: bytes
    reconstruction: np.ndarray      # decoded samples (frames, DOFs) int32
    prepared: PreparedMotion
    layout: StreamLayout
    unit_bytes: dict[str, int]      # bytes per unit kind (with unit headers and CRCs)
    library: TableLibrary           # tables referenced by hash (empty when embedded)
    encoder_reconstruction: np.ndarray | None = None  # the encoder's own closed loop (transform groups)
    decoded_skeleton: Skeleton | None = None  # the skeleton the stream decodes to, when it has one
    coded: list | None = None       # each group's coding decisions (initial levels, segments), in group order

    @property
    def duration(self) -> float:
        return self.prepared.num_frames / float(self.prepared.frame_rate)

    def bits_per_second(self, *, with_tables: bool = True) -> float:
        total = sum(self.unit_bytes.values())
        if not with_tables:
            total -= self.unit_bytes.get("tables", 0)
        return 8 * total / self.duration


def build_layout(prepared: PreparedMotion, params: EncoderParams, modes: list[int], level: int) -> StreamLayout:
    groups = []
    for name, dofs, mode in zip(prepared.group_names, prepared.group_dofs, modes):
        lag_bits = {MODE_HYBRID: min(params.lag_bits, 6),
                    MODE_TRANSFORM: params.block.bit_length() - 1}.get(mode, params.lag_bits)
        groups.append(GroupLayout(
            name=name, mode=mode, dofs=list(dofs), lag_bits=lag_bits,
            blend_length=params.blend_length if mode in (MODE_GESTURE, MODE_HYBRID) else 0,
            coeff_steps=quality_steps(params.quality, params.coefficients) if mode == MODE_HYBRID else [],
            base_qp=params.qp, dof_kinds=[prepared.kinds[d] for d in dofs]))
    profile = min(p for p, (_, allowed) in PROFILES.items() if set(modes) <= allowed)
    m = prepared.motion
    return StreamLayout(
        profile=profile, level=level,
        frame_rate_num=prepared.frame_rate.numerator, frame_rate_den=prepared.frame_rate.denominator,
        num_frames=None if params.live else prepared.num_frames, length_unit=m.length_unit,
        dof_names=list(m.dof_names), dof_kinds=list(prepared.kinds), dof_steps=list(prepared.steps),
        groups=groups, skeleton=m.skeleton if params.include_skeleton else None,
        **(layout_fields(prepared, params) if MODE_TRANSFORM in modes else {}))


def named_layout(prepared: PreparedMotion, params: EncoderParams, modes: list[int]) -> EncoderParams:
    """params naming one layout. Given several (a family's layouts, one per actor: C.12.1),
    of those that describe the clip the one whose skeleton costs it least (skeleton_cost),
    the first of equals."""
    if not isinstance(params.layout, (tuple, list)):
        return params
    if MODE_TRANSFORM not in modes or not params.layout:
        return replace(params, layout=None)   # only transform groups use a named layout
    best, refused = None, None
    for ref in params.layout:
        candidate = replace(params, layout=ref)
        try:
            layout = build_layout(prepared, candidate, modes, 1)
        except ParameterError as exc:   # another skeleton: its joints, channels or steps differ
            refused = refused or exc
            continue
        cost = skeleton_cost(layout, prepared, skeleton_lambda(prepared, candidate))
        if best is None or cost < best[0]:
            best = (cost, candidate)
    if best is None:
        raise refused
    return best[1]


def choose_level(prepared: PreparedMotion, layout: StreamLayout, tables: TableSet, params: EncoderParams) -> int:
    """The lowest level whose limits the stream respects (A.2)."""
    need = {
        "MaxDofs": len(layout.dof_names), "MaxGroups": len(layout.groups),
        "MaxLagBits": max(g.lag_bits for g in layout.groups),
        "MaxFrames": prepared.num_frames,
        "MaxCoeffs": max((len(g.coeff_steps) for g in layout.groups), default=0),
        "MaxBlendLength": max(g.blend_length for g in layout.groups),
        "MaxJoints": layout.skeleton.num_joints if layout.skeleton else 0,
        "MaxPostureEntries": max((t.shape[0] for t in tables.posture.values()), default=0),
        "MaxGestureEntries": max((t.shape[0] for t in tables.gesture.values()), default=0),
        "MaxGestureLength": max((t.shape[1] for t in tables.gesture.values()), default=0),
        "MaxTableSamples": max([t.size for t in tables.posture.values()] +
                               [t.size for t in tables.gesture.values()] + [0]),
    }
    for name, value in dictionary_needs(named_dictionary(params)).items():   # 7.3.6
        need[name] = max(need[name], value)
    for level in sorted(LEVELS):
        limits = LEVELS[level].limits()
        if all(value <= limits[name] for name, value in need.items()):
            if params.level is not None and params.level < level:
                raise ParameterError(f"the stream does not fit level {params.level} (needs level {level})")
            return max(level, params.level or 0)
    worst = [n for n, v in need.items() if v > LEVELS[max(LEVELS)].limits()[n]]
    raise ParameterError(f"the stream exceeds the highest level in {', '.join(worst)}")


def encode(motion: Motion, params: EncoderParams | None = None, *, tables: TableSet | None = None,
           prepared: PreparedMotion | None = None) -> EncodeResult:
    params = params or EncoderParams()
    params.check()
    prepared = prepared or prepare(motion, frame_rate=params.frame_rate)
    unknown = set(params.group_modes) - set(prepared.group_names) - {"default"}
    if unknown:
        raise ParameterError(f"--group-modes names unknown groups {sorted(unknown)}; "
                             f"the groups are {', '.join(prepared.group_names)}")
    modes = [params.mode_of(n) for n in prepared.group_names]
    if set(modes) == {MODE_TRANSFORM}:
        # C.12 One transform group codes the whole body: shared contexts learn faster
        prepared = replace(prepared, group_names=["body"], group_dofs=[list(range(prepared.samples.shape[1]))])
        modes = [MODE_TRANSFORM]
        tables = None  # transform mode uses no tables
    params = named_layout(prepared, params, modes)
    signature = LayoutSignature.of(prepared)
    if tables is None:
        tables = train_tables([prepared], params, modes)
    else:
        tables.signature.check(signature, "the tables")
        _check_tables_cover(tables, prepared, modes)
    layout = build_layout(prepared, params, modes, 1)
    if modes == [MODE_TRANSFORM]:
        layout = coded_skeleton(layout, prepared, params)   # C.12.2: offsets as precise as the rate pays for
    layout.level = choose_level(prepared, layout, tables, params)
    # The coding decisions do not depend on the level, only the unit packing does.
    coded = [_code_group(prepared, params, layout, tables, g) for g in range(len(layout.groups))]
    units, library = _units(params, layout, tables, coded)
    while max(len(p) for _, p in units) > LEVELS[layout.level].MaxUnitSize:
        # A.2 MaxUnitSize: a table unit can outgrow the level its counts fit
        if layout.level == max(LEVELS) or (params.level is not None):
            raise ParameterError(f"a unit of {max(len(p) for _, p in units)} bytes exceeds MaxUnitSize of "
                                 f"level {layout.level}; use smaller tables")
        layout.level += 1
        units, library = _units(params, layout, tables, coded)
    stream = STREAM_SIGNATURE + b"".join(build_unit(t, p) for t, p in units)
    if not params.live and params.index:
        stream = with_index(stream, layout.level)   # a file: seek without scanning (6.9)
    decoded = decode_stream(stream, library=library)
    unit_bytes: dict[str, int] = {"headers": len(STREAM_SIGNATURE)}
    found = split_units(stream)
    for u, end in zip(found, [v.offset for v in found[1:]] + [len(stream)]):
        t = u.unit_type
        kind = "tables" if t in (UNIT_POSTURE_TABLE, UNIT_GESTURE_TABLE, UNIT_TABLE_REF) else \
            "segments" if t == UNIT_SEGMENT_DATA else "headers"
        unit_bytes[kind] = unit_bytes.get(kind, 0) + end - u.offset
    return EncodeResult(stream, decoded.samples(), prepared, layout, unit_bytes, library,
                        _encoder_reconstruction(prepared, layout, coded),
                        skeleton_of(decoded.seq) if decoded.seq.skeleton is not None else None, coded)


def _encoder_reconstruction(prepared, layout, coded) -> np.ndarray | None:
    """The samples the encoder's closed loop predicted from (transform groups only)."""
    if not all(isinstance(c, TransformCoded) for c in coded):
        return None
    out = np.zeros(prepared.samples.shape, dtype=np.int64)
    for group, c in zip(layout.groups, coded):
        out[:, group.dofs] = c.reconstruction
    return out


def _check_tables_cover(tables: TableSet, prepared: PreparedMotion, modes: list[int]) -> None:
    for name, mode in zip(prepared.group_names, modes):
        if mode in (MODE_POSTURE, MODE_GESTURE) and name not in tables.posture:
            raise ParameterError(f"the tables have no posture table for group {name!r}")
        if mode == MODE_GESTURE and name not in tables.gesture:
            raise ParameterError(f"the tables have no gesture table for group {name!r} "
                                 f"(train them with --mode gesture)")


def _units(params, layout, tables, coded):
    """The units of the stream: header, tables, then segment_data units ordered by end frame."""
    level = layout.level
    units = [(UNIT_SEQUENCE_HEADER, sequence_header_payload(layout))]
    library = TableLibrary()
    if layout.layout_hash is not None:
        library.add(UNIT_LAYOUT, params.layout.payload)
        if params.layout.dictionary is not None:
            library.add(UNIT_GESTURE_TABLE, params.layout.dictionary)
    for g, group in enumerate(layout.groups):
        for unit_type, store, build in ((UNIT_POSTURE_TABLE, tables.posture, posture_table_payload),
                                        (UNIT_GESTURE_TABLE, tables.gesture, gesture_table_payload)):
            needed = group.mode in (MODE_POSTURE, MODE_GESTURE) and (unit_type == UNIT_POSTURE_TABLE
                                                                   or group.mode == MODE_GESTURE)
            if needed:
                payload = build(g, store[group.name], level)
                if params.reference_tables:
                    units.append((UNIT_TABLE_REF, table_ref_payload(unit_type, library.add(unit_type, payload))))
                else:
                    units.append((unit_type, payload))
    segment_units = []
    for g, c in enumerate(coded):
        group = layout.groups[g]
        if group.mode == MODE_TRANSFORM:
            segment_units += transform_units(g, group, c, params, level)
            continue
        posture_n = tables.posture[group.name].shape[0] if group.name in tables.posture and group.mode != MODE_HYBRID else 0
        gesture_n = tables.gesture[group.name].shape[0] if group.mode == MODE_GESTURE else 0
        for start, initial, segments in c:   # a random access point at each interval's start (8.1.5)
            for first, end, chunk in _chunks(segments, params, LEVELS[level].MaxSegmentsPerUnit):
                rap = first == 0
                payload = segment_data_payload(g, group, start + first, level, chunk, posture_n, gesture_n,
                                               initial_index=initial if rap and group.mode != MODE_HYBRID else None,
                                               initial_values=initial if rap and group.mode == MODE_HYBRID else None,
                                               random_access=rap)
                segment_units.append((start + end, g, payload))
    segment_units.sort(key=lambda u: (u[0], u[1]))
    units += [(UNIT_SEGMENT_DATA, p) for _, _, p in segment_units]
    units.append((UNIT_END_OF_STREAM, b""))
    return units, library


def _chunks(segments, params, max_segments):
    """(first frame, end frame, segments) of each segment_data unit of a group."""
    limit = params.unit_frames if params.live else params.file_unit_frames
    out, start, frame, chunk = [], 0, 0, []
    for s in segments:
        chunk.append(s)
        frame += s.lag
        if len(chunk) == max_segments or frame - start >= limit:
            out.append((start, frame, chunk))
            start, chunk = frame, []
    if chunk:
        out.append((start, frame, chunk))
    return out


def _searched_dictionary(params: EncoderParams):
    """The dictionary values the transform coder searches: none with ``dictionary`` off."""
    return named_dictionary(params) if params.dictionary else None


def rap_interval_frames(params: EncoderParams, rate: float) -> int:
    """Frames between random access points, the interval rounded to whole frames (0: none
    after frame 0). The block before a random access point ends there, shorter if need be."""
    if params.rap_interval <= 0:
        return 0
    return max(1, int(round(params.rap_interval * rate)))


def _code_group(prepared: PreparedMotion, params: EncoderParams, layout: StreamLayout, tables: TableSet, g: int):
    """A transform group's TransformCoded; for the other modes, (first frame, initial, segments)
    per random access interval: each interval is coded as a clip of its own, so a decoder
    that starts at its random access point (8.1.5) reconstructs what the encoder modelled."""
    group = layout.groups[g]
    dofs = group.dofs
    interval = rap_interval_frames(params, float(prepared.frame_rate))
    raps = tuple(range(interval, prepared.num_frames - 1, interval)) if interval else ()
    if group.mode == MODE_TRANSFORM:
        qps = [dof_qp(group.base_qp, layout.dof_qp_offsets[d]) for d in dofs]
        defaults = np.array([layout.dof_defaults[d] for d in dofs], dtype=np.int64)
        dictionary = _searched_dictionary(params)
        return code_transform_group(prepared.samples[:, dofs], qstep8_of(qps), defaults, params.block,
                                    raps, params.deadzone, params.rdoq, params.split, ltp=params.ltp,
                                    dictionary=dictionary[:, :, dofs] if dictionary is not None else None)
    starts = (0, *raps)
    ends = (*raps, prepared.num_frames - 1)
    return [(a, *_code_interval(prepared, params, group, tables, a, b)) for a, b in zip(starts, ends)]


def _code_interval(prepared: PreparedMotion, params: EncoderParams, group, tables: TableSet, a: int, b: int):
    """(initial, segments) of frames a .. b of a posture, gesture or hybrid group."""
    dofs = group.dofs
    values = prepared.motion.values[a:b + 1, dofs]
    samples = prepared.samples[a:b + 1, dofs]
    steps = np.array([step_value(prepared.steps[d]) for d in dofs])
    skeleton = prepared.motion.skeleton
    max_lag = 1 << group.lag_bits
    if params.live:  # a live unit ends within unit_frames; so does every segment
        max_lag = min(max_lag, params.unit_frames)
    rate = float(prepared.frame_rate)
    if group.mode == MODE_HYBRID:
        base = params.segmentation
        base = replace(base, max_length=min(base.max_length, params.hybrid_max_length),
                       min_length=min(base.min_length, params.hybrid_max_length))
        seg = segmentation_params(rate, max_lag, base)
        from .gesture_segmentation import gesture_segment
        boundaries = gesture_segment(values, seg)
        kinds = [prepared.kinds[d] for d in dofs]
        initial, segments, _ = code_hybrid_group(samples, boundaries, kinds, group.coeff_steps, group.blend_length)
        return initial, segments
    posture = tables.posture[group.name]
    posture_values = posture * steps
    if group.mode == MODE_POSTURE:
        return code_posture_group(skeleton, values, posture, posture_values, dofs, params.distance, max_lag)
    seg = segmentation_params(rate, max_lag, params.segmentation)
    return code_gesture_group(skeleton, values, tables.gesture[group.name], steps, posture_values, dofs,
                              seg, params.threshold, circular_centres(posture_values))
