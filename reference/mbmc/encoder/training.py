"""Table training (informative, seed 8.4.1 and 8.4.2): posture and gesture
tables of every group from one or more prepared training motions of one
layout.

Training is written as map and reduce so that a corpus can be spread over
many processes or machines (:mod:`mbmc.encoder.cluster`) with the same
result as on one:

1. per clip, :func:`summarise_clip`: the layout, the frame rate and, per
   group, the sums of sin and cos of its DOF angles (for the circular
   centres of :mod:`mbmc.encoder.angles`);
2. reduce, :func:`reduce_centres`: the centres from those sums, added in
   clip order;
3. per clip, :func:`clip_features`: the group's joint positions and
   canonical samples (posture VQ), and its time-normalised gesture
   segments;
4. reduce, :func:`tables_from_features`: the features concatenated in clip
   order and the greedy passes of 8.4.1/8.4.2 run over them.

Every reduction takes its inputs in clip order and the per-clip steps do
not depend on the other clips, so tables are identical for any split of the
work. The per-clip steps are row-wise (forward kinematics, segmentation of
one clip), so for one clip the result is exactly that of the former
whole-corpus computation.

With ``clip_candidates`` a clip's features are first thinned by the same
greedy pass run on that clip alone (at the requested spacing): only those
candidates reach the reduction, which then needs memory for the candidates
rather than for every training frame. Every frame is then within twice the
spacing of an entry instead of once; this is the setting for corpora larger
than one machine holds.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import ParameterError, SkeletonMismatchError
from ..syntax.levels import MODE_GESTURE, MODE_HYBRID, MODE_TRANSFORM
from .corpus import check_same_skeleton
from .angles import canonical, segments_to_window
from .gesture_coder import (MEASURE, WINDOW_A, WINDOW_B, normalised_segments, segmentation_params)
from .gesture_segmentation import gesture_segment, normalise_segment
from .gesture_table import select_gestures
from .group_positions import group_positions
from .params import EncoderParams
from .posture_table import build_posture_table, select_postures
from .prepare import PreparedMotion, step_value
from .tableset import LayoutSignature, TableSet

__all__ = ["train_tables", "ClipSummary", "ClipFeatures", "summarise_clip", "reduce_centres",
           "clip_features", "tables_from_features", "gesture_tables", "refit_gesture_tables",
           "check_summaries"]


@dataclass
class ClipSummary:
    """What the reduction needs from a clip before its features: small."""

    name: str
    signature: LayoutSignature
    skeleton: tuple                      # Skeleton.signature(): joint names, parents, channels
    frame_rate: float
    frames: int
    sin_sums: dict[str, np.ndarray]      # group -> (K,) sum over frames of sin(angle)
    cos_sums: dict[str, np.ndarray]


@dataclass
class ClipFeatures:
    """One clip's training vectors per table group."""

    positions: dict[str, np.ndarray] = field(default_factory=dict)   # (n, P) float, posture VQ
    samples: dict[str, np.ndarray] = field(default_factory=dict)     # (n, K) int, canonical branch
    segments: dict[str, np.ndarray] = field(default_factory=dict)    # (S, L, K) float, windowed
    fallback: dict[str, np.ndarray] = field(default_factory=dict)    # (L, K): the clip's first frames


def _table_groups(prepared: PreparedMotion, modes: list[int]):
    for name, dofs, mode in zip(prepared.group_names, prepared.group_dofs, modes):
        if mode not in (MODE_HYBRID, MODE_TRANSFORM):
            yield name, list(dofs), mode


def summarise_clip(prepared: PreparedMotion, modes: list[int], name: str | None = None) -> ClipSummary:
    """``name``: what errors call the clip (its path); the motion's name by default."""
    sin_sums, cos_sums = {}, {}
    for group, dofs, _ in _table_groups(prepared, modes):
        radians = np.deg2rad(prepared.motion.values[:, dofs])
        sin_sums[group] = np.sin(radians).sum(axis=0)
        cos_sums[group] = np.cos(radians).sum(axis=0)
    return ClipSummary(name or prepared.motion.name, LayoutSignature.of(prepared),
                       prepared.motion.skeleton.signature(), float(prepared.frame_rate),
                       prepared.num_frames, sin_sums, cos_sums)


def check_summaries(summaries: list[ClipSummary]) -> None:
    """Every clip has the first clip's skeleton (joint names, hierarchy,
    channels), group layout and frame rate, or an error naming the first clip
    that differs and how."""
    if not summaries:
        raise ParameterError("no training motion")
    check_same_skeleton([(s.name, s.skeleton) for s in summaries])
    first = summaries[0]
    for other in summaries[1:]:
        diff = first.signature.difference(other.signature)
        if diff:
            raise SkeletonMismatchError(f"its coding layout is not that of {first.name}: {diff}",
                                        path=other.name)
        if other.frame_rate != first.frame_rate:
            raise ParameterError(f"coded at {other.frame_rate:g} Hz where {first.name} is at "
                                 f"{first.frame_rate:g} Hz", path=other.name)


def reduce_centres(summaries: list[ClipSummary]) -> dict[str, np.ndarray]:
    """Circular mean (degrees) of every table group's DOFs over all clips.

    The sums are added in clip order; for one clip this is exactly
    ``angles.circular_centres`` of its values."""
    frames = sum(s.frames for s in summaries)
    centres = {}
    for name in summaries[0].sin_sums:
        sin_total, cos_total = summaries[0].sin_sums[name], summaries[0].cos_sums[name]
        for s in summaries[1:]:
            sin_total = sin_total + s.sin_sums[name]
            cos_total = cos_total + s.cos_sums[name]
        centres[name] = np.rad2deg(np.arctan2(sin_total / frames, cos_total / frames))
    return centres


def clip_features(prepared: PreparedMotion, params: EncoderParams, modes: list[int],
                  centres: dict[str, np.ndarray], *, skeleton=None,
                  clip_candidates: bool = False) -> ClipFeatures:
    """``skeleton``: the one whose bones give the joint positions of every
    clip, the first clip's (clips of one skeleton family may differ in bone
    lengths; the posture table spaces entries in one body's positions).
    Default: the clip's own."""
    out = ClipFeatures()
    skeleton = skeleton or prepared.motion.skeleton
    seg = segmentation_params(float(prepared.frame_rate), 1 << params.lag_bits, params.segmentation)
    for name, dofs, mode in _table_groups(prepared, modes):
        steps = np.array([step_value(prepared.steps[d]) for d in dofs])
        rotation = skeleton.dof_is_rotation[dofs]
        raw = prepared.motion.values[:, dofs]
        values, samples, _ = canonical(raw, prepared.samples[:, dofs], rotation, steps, centres[name])
        positions = group_positions(skeleton, values, dofs)
        if clip_candidates:
            keep = select_postures(positions, params.table_distance)
            positions, samples = positions[keep], samples[keep]
        out.positions[name], out.samples[name] = positions, samples
        if mode == MODE_GESTURE:
            boundaries = gesture_segment(raw, seg)
            if len(boundaries) > 1:
                segments = segments_to_window(normalised_segments(raw, boundaries, params.gesture_length),
                                              centres[name], rotation)
            else:
                segments = np.zeros((0, params.gesture_length, len(dofs)))
            if clip_candidates and segments.shape[0]:
                segments = segments[select_gestures(segments, params.gesture_table_threshold,
                                                    a=WINDOW_A, b=WINDOW_B, measure=MEASURE)]
            out.segments[name] = segments
            out.fallback[name] = normalise_segment(raw[:2], params.gesture_length)
    return out


def tables_from_features(signature: LayoutSignature, features: list[ClipFeatures],
                         prepared_first: PreparedMotion, params: EncoderParams,
                         modes: list[int]) -> TableSet:
    """The greedy passes over every clip's features, in clip order."""
    tables = TableSet(signature)
    for name, dofs, mode in _table_groups(prepared_first, modes):
        positions = np.concatenate([f.positions[name] for f in features])
        samples = np.concatenate([f.samples[name] for f in features])
        table = build_posture_table(samples, positions, params.table_distance,
                                    max_entries=params.max_posture_entries)
        tables.posture[name] = samples[table.frames]
    tables.gesture = gesture_tables(features, prepared_first, params, modes)
    return tables


def gesture_tables(features: list[ClipFeatures], prepared_first: PreparedMotion, params: EncoderParams,
                   modes: list[int]) -> dict[str, np.ndarray]:
    """The gesture tables alone (a model refitted to fewer entries keeps its posture tables)."""
    out = {}
    for name, dofs, mode in _table_groups(prepared_first, modes):
        if mode != MODE_GESTURE:
            continue
        segments = np.concatenate([f.segments[name] for f in features])
        if segments.shape[0] == 0:  # no clip long enough to segment: its first frames
            segments = np.stack([f.fallback[name] for f in features])
        kept = select_gestures(segments, params.gesture_table_threshold, a=WINDOW_A, b=WINDOW_B,
                               max_entries=params.max_gesture_entries, measure=MEASURE)
        steps = np.array([step_value(prepared_first.steps[d]) for d in dofs])
        out[name] = np.rint(segments[kept] / steps).astype(np.int64)
    return out


def refit_gesture_tables(model, params: EncoderParams) -> None:
    """Retrain a TrainedModel's gesture tables (mbmc.encoder.cluster) under ``params``."""
    model.tables.gesture = gesture_tables(model.features, model.first, params, model.modes)


def train_tables(prepared_list: list[PreparedMotion], params: EncoderParams, modes: list[int], *,
                 clip_candidates: bool = False) -> TableSet:
    """Tables from prepared clips held in memory (one process)."""
    if not prepared_list:
        raise ParameterError("no training motion")
    summaries = [summarise_clip(p, modes) for p in prepared_list]
    check_summaries(summaries)
    centres = reduce_centres(summaries)
    skeleton = prepared_list[0].motion.skeleton
    features = [clip_features(p, params, modes, centres, skeleton=skeleton, clip_candidates=clip_candidates)
                for p in prepared_list]
    return tables_from_features(summaries[0].signature, features, prepared_list[0], params, modes)
