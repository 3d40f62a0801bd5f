"""Transform groups in the stream (informative, Annex C.12): the layout fields
they need, and their segment_data units.

A transform group's units start a new unit at every random access point and
otherwise hold at most ``file_unit_frames`` frames (``unit_frames`` when
live); the encoder's copy of the group's TransformState runs through the
units in stream order, exactly as the decoder's does (9.9.1).
"""

from __future__ import annotations

import numpy as np

from ..decoder.transform import TransformState, dof_qp
from ..errors import ParameterError
from .dof_weights import dof_weights, qp_offsets, rap_defaults, rest_defaults
from .dictionary import named_dictionary
from .stream_writer import DictionaryShape, chosen_qp_offsets, segment_data_payload


def layout_fields(prepared, params) -> dict:
    """dof_qp_offsets and dof_defaults for the StreamLayout, and the layout hash when the
    layout is named by hash (its own offsets and defaults are then the ones used)."""
    if params.layout is not None:
        ref = params.layout
        ref.check_matches(prepared)
        return {"dof_qp_offsets": list(ref.qp_offsets), "dof_defaults": list(ref.defaults),
                "layout_hash": ref.name, "layout_joints": ref.joints,
                "dictionary_hash": ref.dictionary_digest[:len(ref.name)] if ref.dictionary is not None else None}
    skeleton = prepared.motion.skeleton
    constant = np.all(prepared.samples == prepared.samples[:1], axis=0)
    ideal = qp_offsets(dof_weights(skeleton, prepared.motion.values, prepared.steps))
    offsets = chosen_qp_offsets(skeleton, prepared.steps, ideal, constant)
    return {"dof_qp_offsets": offsets, "dof_defaults": inline_defaults(prepared, params, offsets)}


def inline_defaults(prepared, params, offsets: list[int]) -> list[int]:
    """DofDefault per DOF of an inline layout: chosen against the initial levels of the
    stream's random access points (rap_defaults)."""
    from .encode import rap_interval_frames
    from .transform_coder import qstep8_of
    rest = rest_defaults(prepared.motion.skeleton, prepared.steps)
    interval = rap_interval_frames(params, float(prepared.frame_rate))
    frames = list(range(0, prepared.num_frames, interval)) if interval else [0]
    qstep8 = qstep8_of([dof_qp(params.qp, o) for o in offsets])
    return rap_defaults(prepared.samples[frames], rest, qstep8)


def transform_units(g: int, group, coded, params, level: int) -> list[tuple[int, int, bytes]]:
    """(end frame, group, payload) of each segment_data unit of transform group g."""
    shape = DictionaryShape.of(named_dictionary(params))
    limit = params.unit_frames if params.live else params.file_unit_frames
    rap_frames = {frame: levels for frame, levels in coded.initial}
    state = TransformState(len(group.dofs))
    out, chunk = [], []
    start = frame = 0

    def flush():
        rap = start in rap_frames
        payload = segment_data_payload(g, group, start, level, chunk, 0, 0,
                                       initial_values=rap_frames.get(start), random_access=rap,
                                       transform_state=state, dictionary=shape)
        out.append((frame, g, payload))

    for s in coded.segments:
        if chunk and (frame in rap_frames or frame - start >= limit):
            flush()
            start, chunk = frame, []
        chunk.append(s)
        frame += s.lag
    if not chunk:
        raise ParameterError("a transform group needs at least one segment (two frames)")
    flush()
    return out
